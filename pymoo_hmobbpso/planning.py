"""One call for a robotics user: :func:`plan` plans a verified Pareto front of paths.

The package's best configuration, in one function (``docs/plan.md``):

1. **the limit's class** — the true shortest path (visibility graph) and the shortest paths
   keeping a ladder of clearances (:func:`~pymoo_hmobbpso.encodings.clearance_routes`), each
   moved off the corners it would touch, so the front starts from the exact length-clearance
   trade-off of every homotopy class that ladder visits;
2. **a swarm in the paper's frame** with m = max(8, ``n_lines="auto"``) lines (the search
   capped at :data:`AUTO_CAP`), seeded by the
   exact encoded planners (``PlannerSampling``), for the smoothness-safety trade-offs;
3. **a swarm in a route frame** along the true shortest path, seeded with the clearance
   routes projected onto its lines, for smooth variants of the shortest class;
4. every collision-free candidate is scored by one function (``path_objectives`` of the
   paper's ``PathPlanning``: length, smoothness with theta_0 against S->T, safety), the
   non-dominated ones go through :func:`~pymoo_hmobbpso.postprocess.refine_front` (never
   worse in any objective, verified by the compiled kernel).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
from pymoo.core.sampling import Sampling
from pymoo.operators.sampling.rnd import FloatRandomSampling

from pymoo_hmobbpso.checks import check_float, check_int
from pymoo_hmobbpso.encodings import (
    RoutePlanning,
    auto_lines,
    clearance_routes,
    route_frame,
)
from pymoo_hmobbpso.errors import HMOBBPSOError, NoPathError
from pymoo_hmobbpso.optimise import optimise
from pymoo_hmobbpso.planners import PlannerSampling, PlannerSeedingWarning, shortest_path
from pymoo_hmobbpso.postprocess import path_objectives, refine_front
from pymoo_hmobbpso.problem import PathPlanning
from pymoo_hmobbpso.registry import ALGORITHMS, check_algorithm, display_name, make_algorithm
from pymoo_hmobbpso.scenario import Scenario

__all__ = ["Plan", "plan", "default_algorithm", "PLAN_EVALUATIONS", "AUTO_CAP"]

#: Evaluations of each of the two swarm runs when no time limit is given.
PLAN_EVALUATIONS = 4000
#: Largest m plan() tries for the S-T frame (the limit itself comes from the routes).
AUTO_CAP = 32
#: Shares of a time limit for the S-T-frame swarm and the route-frame swarm (the rest is
#: left for the reference routes and the refinement).
_TIME_SHARES = (0.4, 0.25)


def default_algorithm() -> str:
    """The best swarm of the registry: ``"hmobbpso2"`` when it exists, else ``"nsga2"``."""
    return "hmobbpso2" if "hmobbpso2" in ALGORITHMS else "nsga2"


@dataclass(frozen=True)
class Plan:
    """A verified, non-dominated set of collision-free paths and what produced it.

    ``F`` (n, 3): length, smoothness (degrees, theta_0 against S->T), safety exp(-alpha d)
    of each path, as the paper's ``PathPlanning`` scores polylines; ``paths``: (k, 2)
    vertex arrays in world coordinates from S to T; ``clearance`` (n,): each path's minimum
    distance to the obstacles. Sorted by length. ``shortest_length`` is the true shortest
    path's length (the physical limit), ``encoding`` the encodings used, ``algorithm`` the
    swarm's name, ``n_eval`` the swarms' evaluations, ``wall_time`` / ``cpu_time`` seconds.
    """

    F: np.ndarray
    paths: list[np.ndarray]
    clearance: np.ndarray
    scenario: Scenario = field(repr=False)
    shortest_length: float
    encoding: dict[str, Any]
    algorithm: str
    n_eval: int
    wall_time: float
    cpu_time: float
    seed: int
    alpha: float = 1.0
    wall_clearance: bool = False

    def __len__(self) -> int:
        return len(self.paths)

    @property
    def best_length(self) -> float:
        """The shortest path's length."""
        return float(self.F[:, 0].min())

    @property
    def gap(self) -> float:
        """best length / true shortest path - 1."""
        return self.best_length / self.shortest_length - 1.0

    def problem(self) -> PathPlanning:
        """The paper's problem that scored ``F`` (for ``refine_front``, plotting, outputs)."""
        return PathPlanning(self.scenario, alpha=self.alpha, wall_clearance=self.wall_clearance)


class _SeededSampling(Sampling):
    """Given rows first (clipped to the bounds), the rest uniform in the bounds."""

    def __init__(self, rows: np.ndarray) -> None:
        super().__init__()
        self.rows = np.asarray(rows, dtype=float)

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        S = np.clip(self.rows[:n_samples], problem.xl, problem.xu)
        R = FloatRandomSampling()._do(problem, n_samples - len(S), random_state=random_state)
        return np.vstack([S, R])


def _algorithm(name: str, pop_size: int, sampling: Sampling):
    algo = make_algorithm(name, pop_size=pop_size)
    if hasattr(algo, "initialization"):  # pymoo's genetic algorithms
        algo.initialization.sampling = sampling
    if hasattr(algo, "sampling"):  # the package's swarms
        algo.sampling = sampling
    return algo


def _termination(n_eval: int, seconds: float | None):
    from pymoo.termination.max_eval import MaximumFunctionCallTermination

    if seconds is None:
        return MaximumFunctionCallTermination(n_eval)
    from pymoo.core.termination import TerminateIfAny
    from pymoo.termination.max_time import TimeBasedTermination

    return TerminateIfAny(MaximumFunctionCallTermination(n_eval),
                          TimeBasedTermination(max(seconds, 0.05)))


def _non_dominated(F: np.ndarray) -> np.ndarray:
    keep = np.ones(len(F), dtype=bool)
    for i in range(len(F)):
        le = np.all(F <= F[i], axis=1)
        lt = np.any(F < F[i], axis=1)
        if np.any(le & lt) or np.any(le[:i] & ~lt[:i] & keep[:i]):
            keep[i] = False
    return np.flatnonzero(keep)


def plan(scenario: Scenario, seed: int = 1, time_limit: float | None = None, *,
         algorithm: str | None = None, tol: float = 0.005, alpha: float = 1.0,
         wall_clearance: bool = False, n_eval: int = PLAN_EVALUATIONS, pop_size: int = 50,
         n_lines: int | str = "auto") -> Plan:
    """Plan a verified Pareto front of collision-free paths with the package's best setup.

    Parameters
    ----------
    scenario
        The map (a :class:`~pymoo_hmobbpso.Scenario`; its robot radius applies).
    seed
        Seed of both swarm runs; with ``time_limit=None`` the result repeats exactly.
    time_limit
        Seconds (wall clock) the two swarm runs may take together, split 40 % / 25 % of the
        limit (``n_eval`` does not apply then). The reference routes and the
        refinement come on top (usually well under a second and a few seconds). None: each
        swarm runs exactly ``n_eval`` evaluations.
    algorithm
        A registry name; default :func:`default_algorithm` (the best swarm available).
    tol
        Tolerance of ``n_lines="auto"`` for the S-T frame (relative length gap).
    n_lines
        Lines of the S-T frame: ``"auto"`` (max(8, :func:`auto_lines` capped at
        :data:`AUTO_CAP`)) or an int, which skips the search.
    alpha, wall_clearance
        The safety objective, as in :class:`~pymoo_hmobbpso.PathPlanning`.

    Raises :class:`~pymoo_hmobbpso.NoPathError` when S and T are not connected.
    """
    wall0, cpu0 = time.perf_counter(), time.process_time()
    if not isinstance(scenario, Scenario):
        raise HMOBBPSOError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    seed = check_int(seed, "seed", 0)
    if time_limit is not None:
        time_limit = check_float(time_limit, "time_limit", 0.0, low_open=True)
    name = check_algorithm(default_algorithm() if algorithm is None else algorithm)
    run = _Runs(name, check_int(pop_size, "pop_size", 2), check_int(n_eval, "n_eval", 1),
                time_limit, seed)
    judge = PathPlanning(scenario, alpha=alpha, wall_clearance=wall_clearance)

    true = shortest_path(scenario)
    routes = clearance_routes(scenario)
    candidates = [W for _, W in routes]
    m, auto, front_st, found = _st_frame_search(scenario, n_lines, tol, alpha, wall_clearance,
                                                run)
    candidates += found
    frame = route_frame(scenario, true.waypoints)
    front_rt, found = _route_frame_search(scenario, frame, judge, [W for _, W in routes], run)
    candidates += found
    front = _refined_front(judge, candidates)
    return Plan(
        F=front.F, paths=front.paths, clearance=front.clearance, scenario=scenario,
        shortest_length=float(true.length),
        encoding={"st": {"n_lines": m, "auto_n_lines": None if auto is None else auto.n_lines,
                         "auto_gap": None if auto is None else auto.gap, "tol": tol,
                         "reached": auto is not None and auto.reached},
                  "route": {"n_lines": frame.n_lines, "corners": int(frame.corner.sum()),
                            "route": "true shortest path"},
                  "clearance_routes": len(routes)},
        algorithm=display_name(name), n_eval=int(front_st.n_eval + front_rt.n_eval),
        wall_time=time.perf_counter() - wall0, cpu_time=time.process_time() - cpu0,
        seed=seed, alpha=float(alpha), wall_clearance=bool(wall_clearance))


@dataclass(frozen=True)
class _Runs:
    """How :func:`plan`'s two swarm runs are made: algorithm, size, budget, seed."""

    name: str
    pop_size: int
    n_eval: int
    time_limit: float | None
    seed: int

    def run(self, problem: Any, sampling: Any, k: int) -> Any:
        """Swarm run ``k`` (0: S-T frame, 1: route frame) on ``problem``; its Front."""
        cap = self.n_eval if self.time_limit is None else 10**9
        share = None if self.time_limit is None else _TIME_SHARES[k] * self.time_limit
        return optimise(problem, _algorithm(self.name, self.pop_size, sampling),
                        termination=_termination(cap, share), seed=self.seed)


def _st_frame_search(scenario: Scenario, n_lines: int | str, tol: float, alpha: float,
                     wall_clearance: bool, runs: _Runs) -> tuple[int, Any, Any, list]:
    """The paper's frame with m = max(8, auto) lines, seeded by the exact encoded planners:
    (m, the auto-lines result or None, the run's Front, its paths as waypoints)."""
    auto = None
    if n_lines == "auto":
        try:
            auto = auto_lines(scenario, tol, max_lines=AUTO_CAP, alpha=alpha,
                              wall_clearance=wall_clearance)
        except NoPathError:  # no S-T-frame path at all (e.g. the way out is behind S)
            pass
        m = 8 if auto is None else max(8, auto.n_lines)
    else:
        m = check_int(n_lines, "n_lines", 1)
    st = PathPlanning(scenario, n_lines=m, alpha=alpha, wall_clearance=wall_clearance)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlannerSeedingWarning)
        # no finer lattice for the extra samples: its cost grows with the lines (9 s at
        # 16 on paper-exp2), and this front is refined exactly afterwards
        front = runs.run(st, PlannerSampling(fill_resolution=0), 0)
    return m, auto, front, list(st.waypoints(front.X)) if len(front) else []


def _route_frame_search(scenario: Scenario, frame: Any, judge: PathPlanning,
                        seeds: list[np.ndarray], runs: _Runs) -> tuple[Any, list]:
    """A route frame along the true shortest path, seeded with the clearance routes: the
    run's Front and its paths as waypoints."""
    rp = RoutePlanning(scenario, frame, alpha=judge.alpha, wall_clearance=judge.wall_clearance,
                       heading=judge.u)
    rows = np.unique(np.asarray([frame.project(W) for W in seeds]), axis=0)
    front = runs.run(rp, _SeededSampling(rows), 1)
    return front, list(rp.waypoints(front.X)) if len(front) else []


def _refined_front(judge: PathPlanning, candidates: list[np.ndarray]) -> _SortedFront:
    """One judge for every candidate path, then the never-worse refinement of the
    non-dominated ones, sorted by length (then smoothness, then safety)."""
    cleaned = []
    for W in candidates:
        keep = np.ones(len(W), dtype=bool)
        keep[1:] = np.any(W[1:] != W[:-1], axis=1)
        cleaned.append(W[keep])
    F, cv, _ = path_objectives(judge, cleaned)
    ok = np.flatnonzero(cv == 0)
    nd = ok[_non_dominated(F[ok])]
    front = refine_front(judge, paths=[cleaned[i] for i in nd])
    order = np.lexsort(front.F.T[::-1])
    return _SortedFront(front.F[order], [front.paths[i] for i in order],
                        front.clearance[order])


class _SortedFront(NamedTuple):
    F: np.ndarray
    paths: list[np.ndarray]
    clearance: np.ndarray
