"""The design of a study: run specs (:class:`RunSpec`) and their expansion (:func:`plan_study`)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from pymoo_hmobbpso.checks import check_float, check_int
from pymoo_hmobbpso.errors import ScenarioError, StudyError
from pymoo_hmobbpso.registry import (
    ALGORITHMS,
    VARIANTS,
    check_algorithm,
    check_variant,
    uses_variant,
)
from pymoo_hmobbpso.scenario import Scenario
from pymoo_hmobbpso.study.store import STUDY_FORMAT, STUDY_VERSION, scenario_digest

#: The paper's two experiments (section V.A, V.B).
DEFAULT_MAPS = ("paper-exp1", "paper-exp2")
#: The DE scale factor F the paper uses on each of its maps; other maps get DEFAULT_F.
PAPER_F = {"paper-exp1": 0.5, "paper-exp2": 0.7}
DEFAULT_F = 0.5


def variant_slug(variant: str | None) -> str:
    """A DE variant in file names: ``current-to-best/1`` -> ``currenttobest1``, None -> ``none``."""
    return (variant or "none").replace("/", "").replace("-", "")


@dataclass(frozen=True)
class RunSpec:
    """Everything that defines one run; two runs with equal specs give equal results."""

    map: str
    algorithm: str
    variant: str | None
    F: float | None
    seed: int
    n_gen: int
    pop_size: int
    n_lines: int = 8

    @property
    def filename(self) -> str:
        """``<algorithm>_<variant>_F<F>_N<pop>_G<gen>_m<lines>_s<seed>.json``."""
        f = "none" if self.F is None else f"{self.F:g}"
        return (f"{self.algorithm}_{variant_slug(self.variant)}_F{f}_N{self.pop_size}"
                f"_G{self.n_gen}_m{self.n_lines}_s{self.seed:03d}.json")

    @property
    def relpath(self) -> str:
        """Path of the run file inside the study folder."""
        return f"runs/{self.map}/{self.filename}"

    @property
    def label(self) -> str:
        v = f" {self.variant} F={self.F:g}" if self.variant else ""
        return f"{self.algorithm}{v} seed {self.seed} on {self.map}"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _split(values: str | Iterable[str] | None) -> list[str]:
    if values is None:
        return []
    if isinstance(values, str):
        values = [values]
    out: list[str] = []
    for v in values:
        out.extend(x.strip() for x in str(v).split(",") if x.strip())
    return list(dict.fromkeys(out))  # unique, in order




def _scale_factor(value: Any, what: str) -> float:
    return check_float(value, what, 0.0, 2.0, low_open=True, error=StudyError)


def plan_study(maps: str | Iterable[str] = DEFAULT_MAPS,
               algorithms: str | Iterable[str] = ALGORITHMS,
               variants: str | Iterable[str] = VARIANTS, runs: int = 30, n_gen: int = 200,
               pop_size: int = 50, F: float | Mapping[str, float] | None = None,
               n_lines: int = 8) -> tuple[list[RunSpec], dict[str, Scenario], dict[str, Any]]:
    """Validate a design and expand it: (run specs, scenarios by map name, manifest dict).

    ``F`` is the DE scale factor: None uses :data:`PAPER_F` (0.5 on other maps), a number
    applies to every map, a mapping gives it per map name. Raises :class:`StudyError`.
    """
    runs = check_int(runs, "runs", 1, StudyError)
    n_gen = check_int(n_gen, "n_gen", 1, StudyError)
    pop_size = check_int(pop_size, "pop_size", 2, StudyError)
    n_lines = check_int(n_lines, "n_lines", 1, StudyError)
    map_names, algo_names, var_names = _split(maps), _split(algorithms), _split(variants)
    if not map_names:
        raise StudyError("no maps given")
    if not algo_names:
        raise StudyError("no algorithms given")
    try:
        algo_names = list(dict.fromkeys(check_algorithm(a) for a in algo_names))
        var_names = [check_variant(v) for v in var_names]
    except ValueError as exc:
        raise StudyError(str(exc)) from None
    swarms = [a for a in algo_names if uses_variant(a)]
    if swarms and not var_names:
        raise StudyError("no DE variants given for the swarms")

    scenarios: dict[str, Scenario] = {}
    for m in map_names:
        try:
            sc = Scenario.load(m)
        except ScenarioError as exc:
            raise StudyError(str(exc)) from None
        name = sc.name or Path(m).stem
        if name in scenarios:
            raise StudyError(f"two maps are named {name!r}; give each map a distinct name")
        if "/" in name or name.startswith("."):
            raise StudyError(f"map name {name!r} cannot be used as a folder name")
        scenarios[name] = sc

    factors: dict[str, float] = {}
    for name in scenarios:
        if F is None:
            factors[name] = PAPER_F.get(name, DEFAULT_F)
        elif isinstance(F, Mapping):
            factors[name] = _scale_factor(F.get(name, PAPER_F.get(name, DEFAULT_F)), f"F[{name}]")
        else:
            factors[name] = _scale_factor(F, "F")

    specs: list[RunSpec] = []
    for name in scenarios:
        for algo in algo_names:
            for variant in (var_names if uses_variant(algo) else [None]):
                for seed in range(1, runs + 1):
                    specs.append(RunSpec(name, algo, variant,
                                         factors[name] if variant else None,
                                         seed, n_gen, pop_size, n_lines))
    manifest = {
        "format": STUDY_FORMAT, "version": STUDY_VERSION,
        "maps": {n: {"F": factors[n], "sha256": scenario_digest(sc), "scenario": sc.to_dict()}
                 for n, sc in scenarios.items()},
        "algorithms": algo_names, "variants": var_names if swarms else [],
        "seeds": list(range(1, runs + 1)), "n_gen": n_gen, "pop_size": pop_size,
        "n_lines": n_lines, "runs": [s.relpath for s in specs],
    }
    return specs, scenarios, manifest
