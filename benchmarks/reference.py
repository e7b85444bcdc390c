"""Reference fronts per map for the HMOBBPSO2 benchmarks, and the measures against them.

When ``PathPlanning.pareto_front()`` exists (the exact Pareto front of the encoding) it is
the reference. Until then the reference is **provisional**: the non-dominated union of the
exact planners' paths (shortest, safest, trade-offs) and the final fronts of long runs
(30,000 evaluations, seeds 1, 2) of HMOBBPSO2 and NSGA-II, random and planner
seeded; the benchmarks then add every front they measure to it, so no run can exceed it.
It is stored in ``benchmarks/results/reference_fronts.json``.

Measures (``hv_ratio``, ``length_gap``): objectives normalised by the reference's ideal
and nadir, reference point 1.1 in every objective, HV ratio = HV(run) / HV(reference); the
length gap is the run's best length over the encoded optimum minus one.

    python benchmarks/reference.py            # (re)build the provisional fronts
"""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path

import numpy as np
from pymoo.indicators.hv import HV
from pymoo.optimize import minimize

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's package
from pymoo_hmobbpso.planners import (  # noqa: E402
    NoPathError,
    PlannerSampling,
    safest_encoded_path,
    shortest_encoded_path,
    tradeoff_encoded_paths,
)
from pymoo_hmobbpso.problem import PathPlanning  # noqa: E402
from pymoo_hmobbpso.scenario import Scenario  # noqa: E402
from pymoo_hmobbpso.swarm.domination import non_dominated, unique_rows  # noqa: E402

RESULTS = Path(__file__).parent / "results"
STORE = RESULTS / "reference_fronts.json"
MAPS = ("cluttered", "narrow-passage", "nonconvex", "paper-exp1", "paper-exp2")
REF = 1.1


def feasible_front(problem, X) -> np.ndarray:
    """F of the collision-free, non-dominated rows of X, re-evaluated: (n, 3)."""
    if X is None or len(np.atleast_2d(X)) == 0:
        return np.zeros((0, problem.n_obj))
    out = problem.evaluate(np.atleast_2d(X), return_as_dictionary=True)
    F = out["F"][out["G"][:, 0] <= 0]
    return pareto(F)


def pareto(F: np.ndarray) -> np.ndarray:
    F = np.asarray(F, dtype=float).reshape(-1, 3) if len(F) else np.zeros((0, 3))
    if len(F) == 0:
        return F
    F = F[unique_rows(F)]
    return F[non_dominated(F)]


def planner_points(problem) -> np.ndarray:
    try:
        X = [shortest_encoded_path(problem).x, safest_encoded_path(problem).x]
        X += [p.x for p in tradeoff_encoded_paths(problem, 24)]
    except NoPathError:
        return np.zeros((0, 3))
    return feasible_front(problem, np.asarray(X))


def encoded_optimum(name: str) -> float:
    return float(shortest_encoded_path(PathPlanning(Scenario.builtin(name))).length)


def exact_front(problem):
    """The exact front when the package has it (``PathPlanning.pareto_front``), else None."""
    fn = getattr(problem, "pareto_front", None)
    if fn is None:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            pf = fn()
    except Exception:  # noqa: BLE001 - the provisional one then
        return None
    return None if pf is None or len(pf) == 0 else np.asarray(pf, dtype=float)


def load() -> dict[str, np.ndarray]:
    if not STORE.exists():
        return {}
    return {k: np.asarray(v, dtype=float) for k, v in json.loads(STORE.read_text()).items()}


def save(fronts: dict[str, np.ndarray]) -> None:
    RESULTS.mkdir(exist_ok=True)
    STORE.write_text(json.dumps({k: np.round(v, 10).tolist() for k, v in fronts.items()}))


class Reference:
    """A map's reference front; ``add`` unions measured fronts into a provisional one."""

    def __init__(self, name: str, problem=None, stored: dict | None = None) -> None:
        self.name = name
        problem = problem or PathPlanning(Scenario.builtin(name))
        pf = exact_front(problem)
        self.exact = pf is not None
        if pf is None:
            stored = load() if stored is None else stored
            pf = stored.get(name, planner_points(problem))
        self.F = pareto(pf)

    @property
    def label(self) -> str:
        return "exact (PathPlanning.pareto_front)" if self.exact else "provisional"

    def add(self, F: np.ndarray) -> None:
        if not self.exact and len(F):
            self.F = pareto(np.vstack([self.F, F]))

    def hv_ratio(self, F: np.ndarray) -> float:
        if len(F) == 0:
            return 0.0
        ideal, nadir = self.F.min(axis=0), self.F.max(axis=0)
        span = np.where(nadir > ideal, nadir - ideal, 1.0)
        hv = HV(ref_point=np.full(3, REF))
        return float(hv((F - ideal) / span) / hv((self.F - ideal) / span))


def planner_reference(name: str, problem) -> Reference:
    """A generated map's provisional reference: the planners' paths (runs are added later)."""
    ref = Reference.__new__(Reference)
    ref.name, ref.exact = name, False
    ref.F = pareto(planner_points(problem))
    return ref


def map_problem(name: str) -> PathPlanning:
    """A built-in map, or a generated one by its ``kind-seed`` name (``benchmarks/mapgen.py``)."""
    if name in Scenario.builtin_names():
        return PathPlanning(Scenario.builtin(name))
    from benchmarks.mapgen import from_name

    return PathPlanning(from_name(name))


def length_gap(F: np.ndarray, optimum: float) -> float:
    return float("nan") if len(F) == 0 else float(F[:, 0].min() / optimum - 1.0)


def build(maps=MAPS, seeds=(1, 2), n_eval=30000) -> None:
    from pymoo.algorithms.moo.nsga2 import NSGA2

    from pymoo_hmobbpso.swarm.hmobbpso2 import HMOBBPSO2

    makers = {
        "hmobbpso2": lambda: HMOBBPSO2(),
        "hmobbpso2+planner": lambda: HMOBBPSO2(sampling="planner"),
        "nsga2": lambda: NSGA2(pop_size=50),
        "nsga2+planner": lambda: NSGA2(pop_size=50, sampling=PlannerSampling()),
    }
    fronts = load()
    for name in maps:
        problem = PathPlanning(Scenario.builtin(name))
        parts = [planner_points(problem)]
        for label, make in makers.items():
            for seed in seeds:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    res = minimize(problem, make(), ("n_eval", n_eval), seed=seed)
                parts.append(feasible_front(problem, res.X))
            print(name, label, "done", flush=True)
        if name in fronts:
            parts.append(fronts[name])
        fronts[name] = pareto(np.vstack([p for p in parts if len(p)]))
        print(name, len(fronts[name]), "points", flush=True)
        save(fronts)


if __name__ == "__main__":
    build(maps=tuple(sys.argv[1:]) or MAPS)


def run_logged(run_one, tasks, jobs: int, log: Path | None) -> list[dict]:
    """``run_one`` over ``tasks`` in ``jobs`` processes; each finished run is appended to the
    JSON-lines ``log`` at once (when given), so a stopped benchmark keeps what it finished."""
    from concurrent.futures import ProcessPoolExecutor

    runs = []
    with ProcessPoolExecutor(max(jobs, 1)) as ex:
        for r in ex.map(run_one, tasks, chunksize=2):
            runs.append(r)
            if log:
                with log.open("a") as f:
                    f.write(json.dumps(r) + "\n")
    return runs
