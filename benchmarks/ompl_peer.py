"""OMPL as a peer: sampling-based planners and this package's algorithms at equal CPU time.

Every contender gets the same map, seed and budget in **CPU seconds** (``time.process_time``,
all threads of this process; the machine may be shared, so wall time would measure the
neighbours). Every path it returns is judged by one function, :func:`measure`:

- valid iff its ends are the map's S and T and the package's collision kernel
  (``path_collisions_and_clearance`` on the scenario's inflated obstacles, touching counts)
  gives 0 collisions; shapely re-checks every path (``intersects`` with the inflated
  obstacles) and disagreements are counted and reported;
- length gap: length of the shortest valid path of the run / the true shortest path
  (visibility graph, ``shortest_path``) - 1;
- clearance: the kernel's minimum distance of that path to the inflated obstacles (walls not
  counted), and the largest clearance among the run's valid paths.

Contenders:

- OMPL 2.0.1 (``pip install "pymoo-hmobbpso[ompl]"``): ``RRTstar``, ``InformedRRTstar``,
  ``BITstar``, ``PRMstar`` with the path-length objective (cost threshold 0, so they use the whole
  budget) and ``RRTstar-clearance`` with a length + clearance objective
  (``MultiOptimizationObjective``: length + ``CLEARANCE_WEIGHT`` x integral of
  1 / (clearance + ``CLEARANCE_EPS``), a Python ``OptimizationObjective``). States are checked by
  the package's kernel on a zero-length segment, motions by a Python ``MotionValidator`` that
  runs the kernel on the whole segment, so OMPL plans under exactly the rule it is judged by.
  They are anytime: one run per seed, continued with ``solve()`` in short slices until each
  budget's CPU time is spent, and the best exact solution is taken at each budget.
- ``hmobbpso`` (``HMOBBPSO()``) and ``nsga2`` (pymoo ``NSGA2(pop_size=50)``) on
  ``PathPlanning(scenario)``, stopped when the run has used the budget's CPU time; their final
  feasible set is the run's set of paths. ``hmobbpso+refine`` and ``nsga2+refine``: the same
  run's final set (stored in the results) put through ``postprocess.refine_front``; their CPU
  time is the run's plus the refinement's.

More contenders plug in by name: a callable ``(scenario, seed, cpu_budget) -> list of (k, 2)
waypoint arrays`` registered with :func:`contender`, or ``--contenders package.module:function``.

    python benchmarks/ompl_peer.py --quick                     # 1 map, 2 seeds, 0.5 s
    nice -n 5 python benchmarks/ompl_peer.py                   # everything: ~3,700 CPU s
    python benchmarks/ompl_peer.py --contenders hmobbpso+refine --resume   # add to stored runs
    python benchmarks/ompl_peer.py --resume --merge other.json  # one table from several files
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import platform
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import LineString

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's package
from pymoo_hmobbpso import PathPlanning, Scenario  # noqa: E402
from pymoo_hmobbpso.geometry import TOUCH_TOL, path_collisions_and_clearance  # noqa: E402
from pymoo_hmobbpso.planners import NoPathError, shortest_path  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
BUDGETS = (0.5, 2.0, 5.0)
SEEDS = 10
POP = 50
#: Weight of the clearance term in RRTstar-clearance's objective (length has weight 1).
CLEARANCE_WEIGHT = 5.0
#: Added to the clearance before inverting it, so that touching costs a finite amount.
CLEARANCE_EPS = 0.5
#: Wall seconds of one solve() slice of an anytime planner (the CPU clock is read between).
SLICE = 0.1

Paths = list[np.ndarray]


# ====================================================================== registry
@dataclass(frozen=True)
class Contender:
    """A planner in the benchmark.

    ``run(scenario, seed, cpu_budget) -> paths`` for a plain contender; an anytime one
    (``anytime=True``) takes all budgets at once, ``run(scenario, seed, budgets)``, and returns
    one ``(cpu_seconds_used, paths)`` per budget, in the order given. ``base`` names the
    contender whose stored final set a post-processing contender starts from.
    """

    name: str
    run: Callable
    anytime: bool = False
    base: str | None = None
    description: str = ""


CONTENDERS: dict[str, Contender] = {}


def contender(name: str, anytime: bool = False, base: str | None = None,
              description: str = "") -> Callable[[Callable], Callable]:
    """Register ``fn`` as a contender under ``name`` (a decorator)."""
    def deco(fn: Callable) -> Callable:
        CONTENDERS[name] = Contender(name, fn, anytime, base, description or (fn.__doc__ or ""))
        return fn
    return deco


def resolve(name: str) -> Contender:
    """A registered contender, or ``package.module:function`` imported as a plain one."""
    if name in CONTENDERS:
        return CONTENDERS[name]
    if ":" in name:
        mod, _, attr = name.partition(":")
        fn = getattr(importlib.import_module(mod), attr)
        return Contender(name, fn)
    raise SystemExit(f"unknown contender {name!r}; known: {', '.join(CONTENDERS)} "
                     f"(or package.module:function)")


# ====================================================================== the one judge
@dataclass
class Judge:
    """One map's collision rule, clearance measure and length reference."""

    scenario: Scenario
    reference: float

    def __post_init__(self) -> None:
        self.union = shapely.union_all(self.scenario.effective_polygons)
        shapely.prepare(self.union)

    def measure(self, paths: Sequence[np.ndarray]) -> dict:
        """Validity, length and clearance of every path; the run's summary."""
        sc = self.scenario
        lengths, clears = [], []
        n_bad_shape = n_conflict = n_shapely_only = 0
        dist_err = 0.0
        for W in paths:
            W = np.asarray(W, dtype=float)
            if W.ndim != 2 or W.shape[1] != 2 or len(W) < 2 or not np.all(np.isfinite(W)):
                n_bad_shape += 1
                continue
            ends = (np.hypot(*(W[0] - sc.start)) <= 1e-9 and np.hypot(*(W[-1] - sc.target)) <= 1e-9)
            cv, d = path_collisions_and_clearance(W[None], sc.parts)
            line = LineString(W)
            s_hit = bool(self.union.intersects(line))
            kernel_ok = bool(cv[0] == 0)
            if kernel_ok and s_hit:
                n_conflict += 1  # kernel says free, shapely says it touches: never accepted
            elif not kernel_ok and not s_hit:
                n_shapely_only += 1  # within TOUCH_TOL of an obstacle: kernel is stricter
            if not (ends and kernel_ok and not s_hit):
                continue
            dist_err = max(dist_err, abs(float(self.union.distance(line)) - float(d[0])))
            lengths.append(float(np.hypot(*np.diff(W, axis=0).T).sum()))
            clears.append(float(d[0]))
        rec: dict = {"n_paths": len(paths), "n_valid": len(lengths),
                     "kernel_free_shapely_hit": n_conflict, "within_touch_tol": n_shapely_only,
                     "bad_shape": n_bad_shape, "clearance_vs_shapely": dist_err}
        if lengths:
            k = int(np.argmin(lengths))
            rec.update(length=lengths[k], gap=lengths[k] / self.reference - 1.0,
                       clearance=clears[k], max_clearance=max(clears))
        return rec


# ====================================================================== OMPL
def _ompl_problem(scenario: Scenario, seed: int, planner: str, objective: str):
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)  # setSeed complains once the first generator exists
    ou.RNG.setSeed(int(seed))
    ou.setLogLevel(ou.LOG_ERROR)
    parts = scenario.parts
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    x0, y0, x1, y1 = scenario.bounds
    bounds.setLow(0, x0)
    bounds.setLow(1, y0)
    bounds.setHigh(0, x1)
    bounds.setHigh(1, y1)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    seg = np.empty((1, 2, 2))

    def point_free(s) -> bool:
        seg[0, 0, 0] = seg[0, 1, 0] = s[0]
        seg[0, 0, 1] = seg[0, 1, 1] = s[1]
        return bool(path_collisions_and_clearance(seg, parts, clearance=False)[0][0] == 0)

    def clearance(x: float, y: float) -> float:
        seg[0, 0, 0] = seg[0, 1, 0] = x
        seg[0, 0, 1] = seg[0, 1, 1] = y
        return float(path_collisions_and_clearance(seg, parts)[1][0])

    class SegmentValidator(ob.MotionValidator):
        """The whole segment against the package's kernel: no resolution, no skipped walls."""

        def checkMotion(self, a, b) -> bool:  # noqa: N802 - OMPL's name
            seg[0, 0, 0] = a[0]
            seg[0, 0, 1] = a[1]
            seg[0, 1, 0] = b[0]
            seg[0, 1, 1] = b[1]
            return bool(path_collisions_and_clearance(seg, parts, clearance=False)[0][0] == 0)

    class InverseClearance(ob.OptimizationObjective):
        """Integral of 1 / (clearance + eps) along a motion (Simpson's rule)."""

        def stateCost(self, s):  # noqa: N802
            return ob.Cost(1.0 / (CLEARANCE_EPS + clearance(s[0], s[1])))

        def motionCost(self, a, b):  # noqa: N802
            ax, ay, bx, by = a[0], a[1], b[0], b[1]
            f = [1.0 / (CLEARANCE_EPS + clearance(x, y))
                 for x, y in ((ax, ay), (0.5 * (ax + bx), 0.5 * (ay + by)), (bx, by))]
            return ob.Cost(math.hypot(bx - ax, by - ay) * (f[0] + 4 * f[1] + f[2]) / 6.0)

    ss.setStateValidityChecker(point_free)
    si = ss.getSpaceInformation()
    validator = SegmentValidator(si)
    si.setMotionValidator(validator)
    start, goal = space.allocState(), space.allocState()
    start[0], start[1] = float(scenario.start[0]), float(scenario.start[1])
    goal[0], goal[1] = float(scenario.target[0]), float(scenario.target[1])
    ss.setStartAndGoalStates(start, goal)
    keep = [validator, start, goal]
    if objective == "length":
        obj = ob.PathLengthOptimizationObjective(si)
    else:
        obj = ob.MultiOptimizationObjective(si)
        length = ob.PathLengthOptimizationObjective(si)
        clear = InverseClearance(si)
        obj.addObjective(length, 1.0)
        obj.addObjective(clear, CLEARANCE_WEIGHT)
        keep += [length, clear]
    obj.setCostThreshold(ob.Cost(0.0))
    ss.setOptimizationObjective(obj)
    pl = getattr(og, planner)(si)
    ss.setPlanner(pl)
    ss.setup()
    keep += [obj, pl, si]
    return ss, keep


def _ompl_contender(planner: str, objective: str = "length") -> Callable:
    def run(scenario: Scenario, seed: int, budgets: Sequence[float]) -> list[tuple[float, Paths]]:
        ss, _keep = _ompl_problem(scenario, seed, planner, objective)
        out: list[tuple[float, Paths]] = []
        used = 0.0
        for b in budgets:
            while used < b - 1e-3:
                t0 = time.process_time()
                ss.solve(min(SLICE, b - used))
                used += time.process_time() - t0
            paths: Paths = []
            if ss.haveExactSolutionPath():
                p = ss.getSolutionPath()
                paths.append(np.array([[p.getState(i)[0], p.getState(i)[1]]
                                       for i in range(p.getStateCount())]))
            out.append((used, paths))
        return out
    run.__doc__ = f"OMPL {planner}, {objective} objective"
    return run


for _name in ("RRTstar", "InformedRRTstar", "BITstar", "PRMstar"):
    contender(_name, anytime=True, description=f"OMPL {_name}, path length")(
        _ompl_contender(_name))
contender("RRTstar-clearance", anytime=True,
          description=f"OMPL RRTstar, length + {CLEARANCE_WEIGHT:g} x int 1/(clearance+"
                      f"{CLEARANCE_EPS:g})")(_ompl_contender("RRTstar", "clearance"))


# ====================================================================== this package, pymoo
class CPUTimeTermination:
    """Stop a pymoo run once this process has used ``budget`` CPU seconds since creation."""

    def __new__(cls, budget: float):
        from pymoo.core.termination import Termination

        class _T(Termination):
            def __init__(self) -> None:
                super().__init__()
                self.t0 = time.process_time()

            def _update(self, algorithm) -> float:
                return (time.process_time() - self.t0) / budget

        return _T()


def _front(make: Callable, scenario: Scenario, seed: int, budget: float) -> np.ndarray:
    """Decision vectors of the final set of a CPU-time-limited pymoo run (feasible or not)."""
    from pymoo.optimize import minimize

    problem = PathPlanning(scenario)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, make(), CPUTimeTermination(budget), seed=seed, verbose=False)
    if res.X is None:
        return np.zeros((0, problem.n_var))
    return np.atleast_2d(np.asarray(res.X, dtype=float))


def _hmobbpso():
    from pymoo_hmobbpso import HMOBBPSO

    return HMOBBPSO(pop_size=POP)


def _nsga2():
    from pymoo.algorithms.moo.nsga2 import NSGA2

    return NSGA2(pop_size=POP)


def _pymoo_contender(make: Callable) -> Callable:
    def run(scenario: Scenario, seed: int, budget: float) -> Paths:
        X = _front(make, scenario, seed, budget)
        run.last_X = X  # stored with the record, for the +refine contenders
        return list(PathPlanning(scenario).waypoints(X)) if len(X) else []
    return run


contender("hmobbpso", description=f"HMOBBPSO(pop_size={POP}), PathPlanning(m=8)")(
    _pymoo_contender(_hmobbpso))
contender("nsga2", description=f"pymoo NSGA2(pop_size={POP}), PathPlanning(m=8)")(
    _pymoo_contender(_nsga2))


def _refined(X: np.ndarray, scenario: Scenario) -> Paths:
    from pymoo_hmobbpso.postprocess import refine_front

    if len(X) == 0:
        return []
    return list(refine_front(PathPlanning(scenario), X).paths)


for _b in ("hmobbpso", "nsga2"):
    contender(f"{_b}+refine", base=_b, description=f"{_b}'s final set + refine_front")(_refined)


# ====================================================================== harness
def _key(r: dict) -> tuple:
    return (r["map"], r["contender"], float(r["budget"]), int(r["seed"]))


def run_map(name: str, contenders: list[Contender], seeds: Sequence[int],
            budgets: Sequence[float], done: dict[tuple, dict], log=print) -> list[dict]:
    """All runs of one map not yet in ``done``; returns the new records."""
    sc = Scenario.builtin(name)
    judge = Judge(sc, shortest_path(sc).length)
    new: list[dict] = []

    def add(c: Contender, seed: int, budget: float, cpu: float, paths: Paths, **extra) -> None:
        rec = {"map": name, "contender": c.name, "budget": budget, "seed": seed, "cpu": cpu,
               "reference": judge.reference, **judge.measure(paths), **extra}
        done[_key(rec)] = rec
        new.append(rec)
        log(f"  {name:15s} {c.name:18s} {budget:4.1f}s seed {seed:2d}: cpu {cpu:6.2f} "
            f"valid {rec['n_valid']}/{rec['n_paths']} gap "
            f"{100 * rec['gap']:.3f}%" if "gap" in rec else
            f"  {name:15s} {c.name:18s} {budget:4.1f}s seed {seed:2d}: cpu {cpu:6.2f} unsolved")

    for c in contenders:
        for seed in seeds:
            todo = [b for b in budgets if (name, c.name, float(b), seed) not in done]
            if not todo:
                continue
            if c.anytime:
                for b, (cpu, paths) in zip(todo, c.run(sc, seed, todo), strict=True):
                    add(c, seed, float(b), cpu, paths)
                continue
            for b in todo:
                extra: dict = {}
                if c.base is not None:
                    base = done.get((name, c.base, float(b), seed))
                    if base is None or "X" not in base:
                        log(f"  {name} {c.name}: no stored {c.base} run for {b} s seed {seed}")
                        continue
                    t0 = time.process_time()
                    paths = c.run(np.asarray(base["X"], dtype=float).reshape(-1, 8), sc)
                    cpu = base["cpu"] + time.process_time() - t0
                    extra["refine_cpu"] = cpu - base["cpu"]
                else:
                    t0 = time.process_time()
                    paths = c.run(sc, seed, float(b))
                    cpu = time.process_time() - t0
                    X = getattr(c.run, "last_X", None)
                    if X is not None:
                        extra["X"] = np.asarray(X).tolist()
                        c.run.last_X = None
                add(c, seed, float(b), cpu, paths, **extra)
    return new


def _median(v: list[float]) -> float:
    return float(np.median(v)) if v else float("nan")


def summarize(records: list[dict], maps: Sequence[str], contenders: Sequence[str],
              budgets: Sequence[float]) -> list[dict]:
    """One row per map, contender and budget: solved count and medians over solved runs."""
    rows = []
    for m in maps:
        for c in contenders:
            for b in budgets:
                rs = [r for r in records if r["map"] == m and r["contender"] == c
                      and float(r["budget"]) == float(b)]
                if not rs:
                    continue
                ok = [r for r in rs if r["n_valid"] > 0]
                rows.append({
                    "map": m, "contender": c, "budget": b, "runs": len(rs), "solved": len(ok),
                    "gap_median": _median([r["gap"] for r in ok]),
                    "gap_worst": max((r["gap"] for r in ok), default=float("nan")),
                    "clearance_median": _median([r["clearance"] for r in ok]),
                    "max_clearance_median": _median([r["max_clearance"] for r in ok]),
                    "cpu_median": _median([r["cpu"] for r in rs]),
                    "reference": rs[0]["reference"],
                    "kernel_free_shapely_hit": sum(r["kernel_free_shapely_hit"] for r in rs),
                })
    return rows


_ENCODED: dict[str, float] = {}


def encoded_optimum(name: str) -> float:
    """Length of the shortest path the m = 8 encoding can express (for the table's header)."""
    if name not in _ENCODED:
        from pymoo_hmobbpso.planners import shortest_encoded_path

        _ENCODED[name] = shortest_encoded_path(PathPlanning(Scenario.builtin(name))).length
    return _ENCODED[name]


def markdown(rows: list[dict], skipped: dict[str, str]) -> str:
    """The summary rows as a Markdown table (one block per map)."""
    out = []
    for m in dict.fromkeys(r["map"] for r in rows):
        mr = [r for r in rows if r["map"] == m]
        ref, enc = mr[0]["reference"], encoded_optimum(m)
        out.append(f"\n**{m}**: true shortest path {ref:.4f}; shortest path of the m = 8 "
                   f"encoding {enc:.4f} (gap {100 * (enc / ref - 1):.3f} %)\n")
        out.append("| contender | CPU s budget | solved | median gap | worst gap | median clearance"
                   " (shortest) | median best clearance | median CPU s |")
        out.append("|---|---|---|---|---|---|---|---|")
        for r in mr:
            def pct(x: float) -> str:
                return "—" if math.isnan(x) else f"{100 * x:.3f} %"

            def num(x: float) -> str:
                return "—" if math.isnan(x) else f"{x:.3f}"

            out.append(f"| {r['contender']} | {r['budget']:g} | {r['solved']}/{r['runs']} | "
                       f"{pct(r['gap_median'])} | {pct(r['gap_worst'])} | "
                       f"{num(r['clearance_median'])} | {num(r['max_clearance_median'])} | "
                       f"{r['cpu_median']:.2f} |")
    for m, why in skipped.items():
        out.append(f"\n**{m}**: skipped, {why}")
    conflicts = sum(r["kernel_free_shapely_hit"] for r in rows)
    out.append(f"\nPaths the kernel accepted but shapely found touching an obstacle: {conflicts}.")
    return "\n".join(out) + "\n"


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=Scenario.builtin_names())
    ap.add_argument("--contenders", nargs="+", default=list(CONTENDERS),
                    help=f"names ({', '.join(CONTENDERS)}) or package.module:function")
    ap.add_argument("--seeds", type=int, default=SEEDS, help=f"seeds 1..SEEDS ({SEEDS})")
    ap.add_argument("--budgets", type=float, nargs="+", default=list(BUDGETS),
                    help="CPU seconds per run")
    ap.add_argument("--quick", action="store_true", help="paper-exp1, 2 seeds, 0.5 s (smoke test)")
    ap.add_argument("--json", type=Path, default=RESULTS / "ompl_peer.json")
    ap.add_argument("--md", type=Path, default=RESULTS / "ompl_peer.md")
    ap.add_argument("--resume", action="store_true",
                    help="keep the runs stored in --json and only add missing ones")
    ap.add_argument("--merge", type=Path, nargs="*", default=[],
                    help="also take the runs stored in these result files (not rerun)")
    ap.add_argument("--table-only", action="store_true",
                    help="run nothing: only write the table of the stored runs")
    a = ap.parse_args(argv)
    if a.quick:
        a.maps, a.seeds, a.budgets = ["paper-exp1"], 2, [0.5]
        if a.json == RESULTS / "ompl_peer.json":
            a.json, a.md = RESULTS / "ompl_peer_quick.json", RESULTS / "ompl_peer_quick.md"
    contenders = [resolve(n) for n in a.contenders]
    budgets = sorted(float(b) for b in a.budgets)
    seeds = list(range(1, a.seeds + 1))

    done: dict[tuple, dict] = {}
    for f in ([a.json] if a.resume and a.json.exists() else []) + list(a.merge):
        for r in json.loads(f.read_text())["records"]:
            done.setdefault(_key(r), r)
    # warm up (imports, compiled kernels) so that no measured run pays for loading them
    sc0 = Scenario.builtin(a.maps[0])
    path_collisions_and_clearance(np.stack([sc0.start, sc0.target])[None], sc0.parts)
    for c in [] if a.table_only else contenders:
        if c.base is None:
            c.run(sc0, 1, [0.05]) if c.anytime else c.run(sc0, 1, 0.05)
        else:
            importlib.import_module("pymoo_hmobbpso.postprocess")

    skipped: dict[str, str] = {}
    a.json.parent.mkdir(parents=True, exist_ok=True)

    def save() -> None:
        recs = sorted(done.values(), key=_key)
        names = list(dict.fromkeys([c.name for c in contenders]
                                   + [r["contender"] for r in recs]))
        maps = [m for m in a.maps if m not in skipped] + sorted(
            {r["map"] for r in recs} - set(a.maps))
        rows = summarize(recs, maps, names, sorted({float(r["budget"]) for r in recs}))
        meta = {"budgets_cpu_s": budgets, "seeds": seeds, "touch_tol": TOUCH_TOL,
                "pop_size": POP, "clearance_weight": CLEARANCE_WEIGHT,
                "clearance_eps": CLEARANCE_EPS, "slice_wall_s": SLICE,
                "contenders": {n: CONTENDERS[n].description if n in CONTENDERS else n
                               for n in names},
                "python": sys.version.split()[0], "machine": platform.machine(),
                "cpus": os.cpu_count(), "skipped": skipped}
        a.json.write_text(json.dumps({"meta": meta, "summary": rows, "records": recs}) + "\n")
        table = markdown(rows, skipped)
        a.md.write_text(table)
        return table

    for m in a.maps:
        try:
            shortest_path(Scenario.builtin(m))
        except NoPathError:
            skipped[m] = "S and T are not connected (shortest_path raises NoPathError)"
            print(f"{m}: skipped, no path exists", flush=True)
            continue
        if not a.table_only:
            run_map(m, contenders, seeds, budgets, done, log=lambda s: print(s, flush=True))
            save()
    print(save())


if __name__ == "__main__":
    main()
