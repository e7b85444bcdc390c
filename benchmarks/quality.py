"""How far from the best possible path: every algorithm against the exact planners, per map.

For every built-in map the lower bounds first: the true shortest path (visibility graph,
touching allowed, so an infimum), the shortest path the encoding can express and the
largest clearance it can express (``pymoo_hmobbpso.planners``), with their wall times.
Then for HMOBBPSO (each DE variant), MOCPSO, MOLPSO, MOLTPSO, pymoo's NSGA2, MOPSO_CD and
CMOPSO (N = 50, 200 generations, seeds 1..30), and for HMOBBPSO and NSGA-II seeded by the
planners (``PlannerSampling``; HMOBBPSO also with a 50-member archive instead of the
paper's 10, the size of NSGA-II's final set):

- feasible: runs whose final set holds a collision-free path (re-evaluated here);
- length gap: best length of the run / encoded optimum - 1, median and worst over the
  feasible runs (0 % = the exact optimum of the encoding);
- safety gap: 1 - d_best / d* with d = -ln(safety) / alpha the clearance, so the same
  relative shortfall in clearance the safety degree exp(-alpha d) encodes; median, worst;
- HV: median hypervolume of the final feasible set; objectives normalised by the ideal and
  nadir of the union of all final fronts of the map (every algorithm and seed of this
  benchmark), reference point 1.1 per objective, 0 for a run with no feasible path (the
  study report's convention).

pymoo 0.6.2's MOPSO_CD and CMOPSO draw from unseeded generators inside, so their rows do
not repeat exactly from run to run; every other row does.

    python benchmarks/quality.py                               # everything (heavy)
    python benchmarks/quality.py --seeds 3 --maps paper-exp1   # a quick look
    python benchmarks/quality.py --jobs 2 --json quality.json
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from pymoo.core.algorithm import Algorithm
from pymoo.indicators.hv import HV
from pymoo.optimize import minimize

from pymoo_hmobbpso.planners import (
    DEFAULT_RESOLUTION,
    NoPathError,
    PlannerSampling,
    safest_encoded_path,
    shortest_encoded_path,
    shortest_path,
)
from pymoo_hmobbpso.problem import PathPlanning
from pymoo_hmobbpso.scenario import Scenario

REF = 1.1
POP = 50


def _swarm(cls_name: str, variant: str, planner: bool = False,
           archive_size: int | None = None) -> Callable[[], Algorithm]:
    def make() -> Algorithm:
        from pymoo_hmobbpso.swarm import algorithms

        kw: dict = {"sampling": PlannerSampling()} if planner else {}
        if archive_size is not None:
            kw["archive_size"] = archive_size
        return getattr(algorithms, cls_name)(pop_size=POP, variant=variant, **kw)
    return make


def _nsga2(planner: bool = False) -> Callable[[], Algorithm]:
    def make() -> Algorithm:
        from pymoo.algorithms.moo.nsga2 import NSGA2

        return NSGA2(pop_size=POP, sampling=PlannerSampling()) if planner else NSGA2(POP)
    return make


def _pymoo_pso(name: str) -> Callable[[], Algorithm]:
    def make() -> Algorithm:
        if name == "MOPSO_CD":
            from pymoo.algorithms.moo.mopso_cd import MOPSO_CD
            return MOPSO_CD(pop_size=POP)
        from pymoo.algorithms.moo.cmopso import CMOPSO
        return CMOPSO(pop_size=POP)
    return make


#: Row label -> factory of a fresh algorithm.
ALGORITHMS: dict[str, Callable[[], Algorithm]] = {
    "HMOBBPSO rand/1": _swarm("HMOBBPSO", "rand/1"),
    "HMOBBPSO rand/2": _swarm("HMOBBPSO", "rand/2"),
    "HMOBBPSO current-to-best/1": _swarm("HMOBBPSO", "current-to-best/1"),
    "MOCPSO": _swarm("MOCPSO", "rand/1"),
    "MOLPSO": _swarm("MOLPSO", "rand/1"),
    "MOLTPSO": _swarm("MOLTPSO", "rand/1"),
    "NSGA-II": _nsga2(),
    "MOPSO_CD": _pymoo_pso("MOPSO_CD"),
    "CMOPSO": _pymoo_pso("CMOPSO"),
    "HMOBBPSO rand/1 + planner": _swarm("HMOBBPSO", "rand/1", planner=True),
    "HMOBBPSO rand/1 + planner, archive 50": _swarm("HMOBBPSO", "rand/1", planner=True,
                                                    archive_size=50),
    "NSGA-II + planner": _nsga2(planner=True),
}


def lower_bounds(name: str) -> dict:
    """The exact planners on one map, with wall times (warm: kernels already compiled)."""
    sc = Scenario.builtin(name)
    problem = PathPlanning(sc)
    out: dict = {"map": name, "st": sc.distance_st}
    t = time.perf_counter()
    try:
        out["vg"] = shortest_path(sc).length
    except NoPathError:
        out["vg"] = None
    out["t_vg"] = time.perf_counter() - t
    t = time.perf_counter()
    try:
        out["shortest"] = shortest_encoded_path(problem).length
        out["t_shortest"] = time.perf_counter() - t
        t = time.perf_counter()
        out["clearance"] = safest_encoded_path(problem).clearance
        out["t_safest"] = time.perf_counter() - t
    except NoPathError:
        out.update(shortest=None, clearance=None, t_shortest=time.perf_counter() - t,
                   t_safest=None)
    return out


def run_one(task: tuple[str, str, int, int]) -> dict:
    """One run; the final set is re-evaluated and only collision-free members are kept."""
    name, label, seed, n_gen = task
    problem = PathPlanning(Scenario.builtin(name))
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, ALGORITHMS[label](), ("n_gen", n_gen), seed=seed)
    dt = time.perf_counter() - t
    F = np.empty((0, 3))
    if res.opt is not None and len(res.opt):
        X = np.atleast_2d(res.opt.get("X"))
        out = problem.evaluate(X, return_as_dictionary=True)
        F = out["F"][out["G"][:, 0] <= 0]
    return {"map": name, "algorithm": label, "seed": seed, "F": F.tolist(), "time": dt}


def _median(v: list[float]) -> float:
    return float(np.median(v)) if v else math.nan


def summarise(bounds: dict, runs: list[dict], alpha: float = 1.0) -> list[dict]:
    """Per algorithm on one map: feasible share, gaps (median, worst), median HV."""
    fronts = [np.asarray(r["F"], dtype=float).reshape(-1, 3) for r in runs]
    union = np.concatenate(fronts) if fronts else np.empty((0, 3))
    hv = None
    if len(union):
        ideal, nadir = union.min(axis=0), union.max(axis=0)
        nadir = np.where(nadir > ideal, nadir, ideal + 1.0)
        hv = HV(ref_point=np.full(3, REF), ideal=ideal, nadir=nadir, zero_to_one=True,
                norm_ref_point=False)
    rows = []
    for label in dict.fromkeys(r["algorithm"] for r in runs):
        mine = [(r, f) for r, f in zip(runs, fronts, strict=True) if r["algorithm"] == label]
        feas = [f for _, f in mine if len(f)]
        lgap, sgap = [], []
        for f in feas:
            if bounds["shortest"]:
                lgap.append(100.0 * (f[:, 0].min() / bounds["shortest"] - 1.0))
            if bounds["clearance"]:
                d_best = -math.log(max(f[:, 2].min(), 1e-300)) / alpha
                sgap.append(100.0 * (1.0 - d_best / bounds["clearance"]))
        hvs = [float(hv(f)) if (hv is not None and len(f)) else 0.0 for _, f in mine]
        below = [g for g in lgap + sgap if g < -1e-6]
        if below:  # an algorithm beat an exact bound: the planner would be wrong
            print(f"WARNING: {label} on {bounds['map']} beats the encoded optimum by "
                  f"{-min(below):.2e} %")
        rows.append({
            "map": bounds["map"], "algorithm": label, "runs": len(mine), "feasible": len(feas),
            "length_gap_median": _median(lgap), "length_gap_worst": max(lgap, default=math.nan),
            "safety_gap_median": _median(sgap), "safety_gap_worst": max(sgap, default=math.nan),
            "hv_median": _median(hvs), "time_median": _median([r["time"] for r, _ in mine]),
        })
    return rows


def _fmt(v: float | None, spec: str) -> str:
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def print_tables(all_bounds: list[dict], rows: list[dict], n_gen: int, seeds: int) -> None:
    """The lower bounds, then one Markdown table of every map and algorithm."""
    print(f"Lower bounds (encoded shortest at the default resolution K = {DEFAULT_RESOLUTION}; "
          "times in seconds, warm)\n")
    print("| map | \\|ST\\| | visibility graph | encoded shortest | encoded max clearance "
          "| t VG | t shortest | t safest |")
    print("|---|---|---|---|---|---|---|---|")
    for b in all_bounds:
        print(f"| {b['map']} | {b['st']:.3f} | {_fmt(b['vg'], '.4f')} | "
              f"{_fmt(b['shortest'], '.4f')} | {_fmt(b['clearance'], '.4f')} | "
              f"{b['t_vg']:.3f} | {_fmt(b['t_shortest'], '.3f')} | "
              f"{_fmt(b['t_safest'], '.3f')} |")
    print(f"\nN = {POP}, {n_gen} generations, seeds 1..{seeds}; gaps in %, HV normalised per "
          "map\n")
    print("| map | algorithm | feasible | length gap median | worst | safety gap median "
          "| worst | HV median | s/run |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['map']} | {r['algorithm']} | {r['feasible']}/{r['runs']} | "
              f"{_fmt(r['length_gap_median'], '.3f')} | {_fmt(r['length_gap_worst'], '.3f')} | "
              f"{_fmt(r['safety_gap_median'], '.2f')} | {_fmt(r['safety_gap_worst'], '.2f')} | "
              f"{_fmt(r['hv_median'], '.4f')} | {_fmt(r['time_median'], '.2f')} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=Scenario.builtin_names())
    ap.add_argument("--algorithms", nargs="+", default=list(ALGORITHMS),
                    choices=list(ALGORITHMS), metavar="LABEL")
    ap.add_argument("--seeds", type=int, default=30, help="seeds 1..SEEDS (default 30)")
    ap.add_argument("--gens", type=int, default=200)
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    ap.add_argument("--json", help="also write bounds and rows to this JSON file")
    args = ap.parse_args()

    shortest_encoded_path(PathPlanning(Scenario.builtin(args.maps[0])), 10)  # compile
    t_all = time.perf_counter()
    all_bounds = [lower_bounds(name) for name in args.maps]
    # seed-major order: a load change on the machine hits every algorithm alike
    tasks = [(name, label, seed, args.gens) for seed in range(1, args.seeds + 1)
             for name in args.maps for label in args.algorithms]
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            runs = list(pool.map(run_one, tasks, chunksize=1))
    else:
        runs = [run_one(t) for t in tasks]
    rows = []
    for b in all_bounds:
        rows += summarise(b, [r for r in runs if r["map"] == b["map"]])
    print_tables(all_bounds, rows, args.gens, args.seeds)
    print(f"\ntotal {time.perf_counter() - t_all:.0f} s on {os.cpu_count()} CPUs, "
          f"{args.jobs} job(s)")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"bounds": all_bounds, "rows": rows, "seeds": args.seeds,
                       "gens": args.gens, "pop_size": POP}, fh, indent=1)


if __name__ == "__main__":
    main()
