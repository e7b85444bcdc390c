"""The design of a study: run specs (:class:`RunSpec`) and their expansion (:func:`plan_study`)."""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass
from functools import lru_cache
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
from pymoo_hmobbpso.study.schema import check_name
from pymoo_hmobbpso.study.store import (
    STUDY_FORMAT,
    STUDY_VERSION,
    _canonical,
    scenario_digest,
)

#: The paper's two experiments (section V.A, V.B).
DEFAULT_MAPS = ("paper-exp1", "paper-exp2")
#: The DE scale factor F the paper uses on each of its maps; other maps get DEFAULT_F.
PAPER_F = {"paper-exp1": 0.5, "paper-exp2": 0.7}
DEFAULT_F = 0.5
#: Longest run file name in bytes (a temporary name adds about 20 to it).
MAX_FILENAME_BYTES = 220
#: Most runs in one study (the paper's has 780).
MAX_RUNS = 1_000_000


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


def _check_budget(runs: Any, n_gen: Any, pop_size: Any, n_lines: Any) -> tuple[int, ...]:
    return (check_int(runs, "runs", 1, StudyError), check_int(n_gen, "n_gen", 1, StudyError),
            check_int(pop_size, "pop_size", 2, StudyError),
            check_int(n_lines, "n_lines", 1, StudyError))


def _check_methods(algorithms: Any, variants: Any) -> tuple[list[str], list[str]]:
    """Known, distinct algorithm and variant names; the variants only if a swarm uses them."""
    algo_names, var_names = _split(algorithms), _split(variants)
    if not algo_names:
        raise StudyError("no algorithms given")
    try:
        algo_names = list(dict.fromkeys(check_algorithm(a) for a in algo_names))
        var_names = [check_variant(v) for v in var_names]
    except ValueError as exc:
        raise StudyError(str(exc)) from None
    if not any(uses_variant(a) for a in algo_names):
        return algo_names, []
    if not var_names:
        raise StudyError("no DE variants given for the swarms")
    return algo_names, var_names


def _load_maps(maps: Any) -> dict[str, Scenario]:
    """The scenarios by name; every name must be distinct and usable as a folder name."""
    map_names = _split(maps)
    if not map_names:
        raise StudyError("no maps given")
    scenarios: dict[str, Scenario] = {}
    for m in map_names:
        try:
            sc = Scenario.load(m)
        except (ScenarioError, OSError, ValueError) as exc:  # e.g. a NUL in a path
            raise StudyError(str(exc) or f"cannot load map {m!r:.80}") from None
        name = check_name(sc.name or Path(m).stem, "map name")
        if name in scenarios:
            raise StudyError(f"two maps are named {name!r}; give each map a distinct name")
        scenarios[name] = sc
    return scenarios


def _scale_factors(names: Iterable[str], F: Any) -> dict[str, float]:
    """The DE scale factor of each map: the paper's, one for all, or one per map."""
    if F is None:
        return {n: PAPER_F.get(n, DEFAULT_F) for n in names}
    if isinstance(F, Mapping):
        return {n: _scale_factor(F.get(n, PAPER_F.get(n, DEFAULT_F)), f"F[{n}]") for n in names}
    return {n: _scale_factor(F, "F") for n in names}


def _expand(names: Iterable[str], algos: list[str], variants: list[str],
            factors: Mapping[str, float], runs: int, n_gen: int, pop_size: int,
            n_lines: int) -> list[RunSpec]:
    names = list(names)
    settings = sum(len(variants) if uses_variant(a) else 1 for a in algos)
    if len(names) * settings * runs > MAX_RUNS:
        raise StudyError(f"the design has {len(names) * settings * runs} runs; at most "
                         f"{MAX_RUNS} per study")
    specs = [RunSpec(name, algo, variant, factors[name] if variant else None, seed, n_gen,
                     pop_size, n_lines)
             for name in names for algo in algos
             for variant in (variants if uses_variant(algo) else [None])
             for seed in range(1, runs + 1)]
    longest = max(specs, key=lambda s: len(s.filename.encode("utf-8")))
    if len(longest.filename.encode("utf-8")) > MAX_FILENAME_BYTES:
        raise StudyError(f"run file name {longest.filename[:60]!r}... is too long; "
                         "use smaller numbers")
    return specs


def _manifest(scenarios: Mapping[str, Scenario], factors: Mapping[str, float],
              algos: list[str], variants: list[str], runs: int, n_gen: int, pop_size: int,
              n_lines: int, specs: list[RunSpec]) -> dict[str, Any]:
    return {
        "format": STUDY_FORMAT, "version": STUDY_VERSION,
        "maps": {n: {"F": factors[n], "sha256": scenario_digest(sc), "scenario": sc.to_dict()}
                 for n, sc in scenarios.items()},
        "algorithms": algos, "variants": variants,
        "seeds": list(range(1, runs + 1)), "n_gen": n_gen, "pop_size": pop_size,
        "n_lines": n_lines, "runs": [s.relpath for s in specs],
    }


def plan_study(maps: str | Iterable[str] = DEFAULT_MAPS,
               algorithms: str | Iterable[str] = ALGORITHMS,
               variants: str | Iterable[str] = VARIANTS, runs: int = 30, n_gen: int = 200,
               pop_size: int = 50, F: float | Mapping[str, float] | None = None,
               n_lines: int = 8) -> tuple[list[RunSpec], dict[str, Scenario], dict[str, Any]]:
    """Validate a design and expand it: (run specs, scenarios by map name, manifest dict).

    ``F`` is the DE scale factor: None uses :data:`PAPER_F` (0.5 on other maps), a number
    applies to every map, a mapping gives it per map name. Every name that becomes part of
    a path is checked here, before any work. Raises :class:`StudyError`.
    """
    runs, n_gen, pop_size, n_lines = _check_budget(runs, n_gen, pop_size, n_lines)
    algos, var_names = _check_methods(algorithms, variants)
    scenarios = _load_maps(maps)
    factors = _scale_factors(scenarios, F)
    specs = _expand(scenarios, algos, var_names, factors, runs, n_gen, pop_size, n_lines)
    manifest = _manifest(scenarios, factors, algos, var_names, runs, n_gen, pop_size, n_lines,
                         specs)
    return specs, scenarios, manifest


@lru_cache(maxsize=16)
def _cached_problem(scenario_json: str, n_lines: int):
    from pymoo_hmobbpso.problem import PathPlanning

    return PathPlanning(Scenario.from_dict(json.loads(scenario_json)), n_lines=n_lines)


def problem_of(scenario: Mapping[str, Any], n_lines: int):
    """The :class:`~pymoo_hmobbpso.problem.PathPlanning` of a scenario dict (cached)."""
    return _cached_problem(_canonical(dict(scenario)), n_lines)
