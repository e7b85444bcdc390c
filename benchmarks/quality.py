"""How far from the best possible path: every algorithm against the exact planners, per map.

For every built-in map the lower bounds first: the true shortest path (visibility graph,
touching allowed, so an infimum), the shortest path the encoding can express and the
largest clearance it can express (``pymoo_hmobbpso.planners``), with their wall times.
Then for HMOBBPSO (each DE variant), MOCPSO, MOLPSO, MOLTPSO, pymoo's NSGA2, MOPSO_CD and
CMOPSO (N = 50, 10,000 evaluations each, the DE repair's included; seeds 1..30), and for
HMOBBPSO and NSGA-II seeded by the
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
- HV ratio and IGD+: median over the seeds of HV(front) / HV(exact front) and of IGD+ to the
  exact front of the encoding (``pareto_front_of``, the shipped reference), both in the
  reference's own normalisation (its ideal and nadir; HV reference point 1.1);
  ``pymoo_hmobbpso.indicators.front_quality``.
- eps: per map the largest additive epsilon I_eps+(reference, union of all runs) in the same
  normalisation: the most by which any run's path beats a reference point (<= 0: none does).

``--convergence`` instead prints the fronts' convergence table: points, time, HV (in the
finest front's normalisation) at each K of ``--ks`` (default 50, 100, 200) and the additive
epsilon between K and 2K.

pymoo 0.6.2's MOPSO_CD and CMOPSO draw from unseeded generators inside, so their rows do
not repeat exactly from run to run; every other row does.

    python benchmarks/quality.py --jobs 2      # everything (heavy), writes benchmarks/results/
    python benchmarks/quality.py --seeds 3 --maps paper-exp1   # a quick look
    python benchmarks/quality.py --convergence
    python benchmarks/quality.py --log runs.jsonl --from-log   # the tables of the logged runs
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from pymoo.core.algorithm import Algorithm
from pymoo.indicators.hv import HV
from pymoo.optimize import minimize

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's package
from pymoo_hmobbpso.indicators import additive_epsilon, front_quality  # noqa: E402
from pymoo_hmobbpso.planners import (  # noqa: E402
    DEFAULT_RESOLUTION,
    FRONT_RESOLUTION,
    NoPathError,
    PlannerSampling,
    pareto_front_of,
    safest_encoded_path,
    shortest_encoded_path,
    shortest_path,
)
from pymoo_hmobbpso.problem import PathPlanning  # noqa: E402
from pymoo_hmobbpso.scenario import Scenario  # noqa: E402

REF = 1.1
POP = 50
EVALS = 10_000
RESULTS = Path(__file__).with_name("results")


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


def _hmobbpso2(planner: bool = False) -> Callable[[], Algorithm]:
    def make() -> Algorithm:
        from pymoo_hmobbpso.swarm import HMOBBPSO2

        return HMOBBPSO2(pop_size=POP, sampling="planner") if planner else HMOBBPSO2(pop_size=POP)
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
    "HMOBBPSO2": _hmobbpso2(),
    "HMOBBPSO2 + planner": _hmobbpso2(planner=True),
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
    name, label, seed, n_eval = task
    problem = PathPlanning(Scenario.builtin(name))
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, ALGORITHMS[label](), ("n_eval", n_eval), seed=seed)
    dt = time.perf_counter() - t
    F = np.empty((0, 3))
    if res.opt is not None and len(res.opt):
        X = np.atleast_2d(res.opt.get("X"))
        out = problem.evaluate(X, return_as_dictionary=True)
        F = out["F"][out["G"][:, 0] <= 0]
    return {"map": name, "algorithm": label, "seed": seed, "evals": n_eval, "F": F.tolist(),
            "time": dt, "n_eval": int(res.algorithm.evaluator.n_eval)}


def _median(v: list[float]) -> float:
    return float(np.median(v)) if v else math.nan


def summarise(bounds: dict, runs: list[dict], alpha: float = 1.0,
              reference: np.ndarray | None = None) -> list[dict]:
    """Per algorithm on one map: feasible share, gaps (median, worst), median HV, HV ratio
    and IGD+ against the reference front, and each algorithm's largest epsilon."""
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
        quality = [front_quality(f, reference) for _, f in mine] if reference is not None \
            else []
        below = [g for g in lgap + sgap if g < -1e-6]
        if below:  # an algorithm beat an exact bound: the planner would be wrong
            print(f"WARNING: {label} on {bounds['map']} beats the encoded optimum by "
                  f"{-min(below):.2e} %")
        rows.append({
            "map": bounds["map"], "algorithm": label, "runs": len(mine), "feasible": len(feas),
            "length_gap_median": _median(lgap), "length_gap_worst": max(lgap, default=math.nan),
            "safety_gap_median": _median(sgap), "safety_gap_worst": max(sgap, default=math.nan),
            "hv_median": _median(hvs), "time_median": _median([r["time"] for r, _ in mine]),
            "hv_ratio_median": _median([q["hv_ratio"] for q in quality]),
            "igd_plus_median": _median([q["igd_plus"] for q in quality]),
            "epsilon_max": max((q["epsilon"] for q in quality), default=math.nan),
            "n_eval_median": _median([r.get("n_eval", math.nan) for r, _ in mine]),
        })
    return rows


def _fmt(v: float | None, spec: str) -> str:
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def tables(all_bounds: list[dict], refs: list[dict], rows: list[dict], n_eval: int,
           seeds: int) -> str:
    """The lower bounds, the reference fronts, then one table of every map and algorithm."""
    out = [f"Lower bounds (encoded shortest at the default resolution K = {DEFAULT_RESOLUTION}; "
           "times in seconds, warm)\n",
           "| map | \\|ST\\| | visibility graph | encoded shortest | encoded max clearance "
           "| t VG | t shortest | t safest |", "|---|---|---|---|---|---|---|---|"]
    for b in all_bounds:
        out.append(f"| {b['map']} | {b['st']:.3f} | {_fmt(b['vg'], '.4f')} | "
                   f"{_fmt(b['shortest'], '.4f')} | {_fmt(b['clearance'], '.4f')} | "
                   f"{b['t_vg']:.3f} | {_fmt(b['t_shortest'], '.3f')} | "
                   f"{_fmt(b['t_safest'], '.3f')} |")
    out += [f"\nReference fronts (pareto_front_of, K = {FRONT_RESOLUTION}); eps = largest "
            "I_eps+(reference, union of all runs), normalised\n",
            "| map | points | lattice points | CPU s to compute | eps |", "|---|---|---|---|---|"]
    for r in refs:
        out.append(f"| {r['map']} | {r['points']} | {r['lattice_points']} | "
                   f"{r['seconds']:.1f} | {r['epsilon']:.5f} |")
    out += [f"\nN = {POP}, {n_eval} evaluations, seeds 1..{seeds}; gaps in %, HV normalised per "
            "map; HV ratio and IGD+ against the reference front\n",
            "| map | algorithm | feasible | length gap median | worst | safety gap median "
            "| worst | HV median | HV ratio | IGD+ | eps | s/run |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(
            f"| {r['map']} | {r['algorithm']} | {r['feasible']}/{r['runs']} | "
            f"{_fmt(r['length_gap_median'], '.3f')} | {_fmt(r['length_gap_worst'], '.3f')} | "
            f"{_fmt(r['safety_gap_median'], '.2f')} | {_fmt(r['safety_gap_worst'], '.2f')} | "
            f"{_fmt(r['hv_median'], '.4f')} | {_fmt(r['hv_ratio_median'], '.4f')} | "
            f"{_fmt(r['igd_plus_median'], '.4f')} | {_fmt(r['epsilon_max'], '.4f')} | "
            f"{_fmt(r['time_median'], '.2f')} |")
    return "\n".join(out)


def convergence(names: list[str], Ks=(50, 100, 200)) -> str:
    """Points, time, HV and the additive epsilon between K and 2K of each map's front."""
    from pymoo.indicators.hv import HV

    out = ["| map | K | points | CPU s | HV | eps(K, 2K) |", "|---|---|---|---|---|---|"]
    for name in names:
        problem = PathPlanning(Scenario.builtin(name))
        fronts = {K: pareto_front_of(problem, resolution=K) for K in Ks}
        fine = fronts[max(Ks)].F
        ideal, nadir = fine.min(axis=0), fine.max(axis=0)
        hv = HV(ref_point=np.full(3, REF), ideal=ideal, nadir=nadir, zero_to_one=True,
                norm_ref_point=False)
        for K in Ks:
            f = fronts[K]
            eps = (f"{additive_epsilon(f.F, fronts[2 * K].F):.5f}" if 2 * K in fronts
                   else "–")
            out.append(f"| {name} | {K} | {len(f)} | {f.seconds:.1f} | {hv(f.F):.5f} | {eps} |")
        print(out[-1], flush=True)
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    with_path = [n for n in Scenario.builtin_names() if n != "walled-off"]
    ap.add_argument("--maps", nargs="+", default=with_path)
    ap.add_argument("--algorithms", nargs="+", default=list(ALGORITHMS),
                    choices=list(ALGORITHMS), metavar="LABEL")
    ap.add_argument("--seeds", type=int, default=30, help="seeds 1..SEEDS (default 30)")
    ap.add_argument("--evals", type=int, default=EVALS,
                    help=f"evaluations per run (default {EVALS})")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    ap.add_argument("--out", default=str(RESULTS),
                    help="folder of quality.json and quality.md (default benchmarks/results)")
    ap.add_argument("--log", help="append every finished run to this JSON-lines file and "
                    "skip the runs it already holds (resume)")
    ap.add_argument("--from-log", action="store_true",
                    help="score the runs --log holds and run nothing (rows may then have "
                    "fewer seeds; the feasible column counts them)")
    ap.add_argument("--convergence", action="store_true",
                    help="print the fronts' convergence table (see --ks) and stop")
    ap.add_argument("--ks", nargs="+", type=int, default=[50, 100, 200],
                    help="resolutions of the convergence table (default 50 100 200)")
    args = ap.parse_args()

    if args.convergence:
        print(convergence(args.maps, tuple(args.ks)))
        return
    shortest_encoded_path(PathPlanning(Scenario.builtin(args.maps[0])), 10)  # compile
    t_all = time.perf_counter()
    # seed-major order: a load change on the machine hits every algorithm alike
    tasks = [(name, label, seed, args.evals) for seed in range(1, args.seeds + 1)
             for name in args.maps for label in args.algorithms]
    runs = []
    if args.log and os.path.exists(args.log):  # resume: keep the runs already logged
        with open(args.log, encoding="utf-8") as fh:
            for line in fh:
                try:
                    runs.append(json.loads(line))
                except json.JSONDecodeError:
                    pass  # a line cut by an interruption
        wanted = set(tasks)
        runs = [r for r in runs if (r["map"], r["algorithm"], r["seed"], r.get("evals"))
                in wanted]
        done = {(r["map"], r["algorithm"], r["seed"], r["evals"]) for r in runs}
        tasks = [t for t in tasks if t not in done]
    if args.from_log:
        if not args.log:
            ap.error("--from-log needs --log")
        tasks = []
    log = open(args.log, "a", encoding="utf-8") if args.log else None
    try:
        if args.jobs > 1:
            with ProcessPoolExecutor(args.jobs) as pool:
                results = pool.map(run_one, tasks, chunksize=1)
                for r in results:
                    runs.append(r)
                    if log:
                        log.write(json.dumps(r) + "\n")
                        log.flush()
        else:
            for t in tasks:
                runs.append(run_one(t))
                if log:
                    log.write(json.dumps(runs[-1]) + "\n")
                    log.flush()
    finally:
        if log:
            log.close()
    t_runs = time.perf_counter() - t_all
    all_bounds = [lower_bounds(name) for name in args.maps]
    rows, refs = [], []
    for b in all_bounds:
        mine = [r for r in runs if r["map"] == b["map"]]
        try:
            ref = pareto_front_of(PathPlanning(Scenario.builtin(b["map"])))
        except NoPathError:
            ref = None
        rows += summarise(b, mine, reference=None if ref is None else ref.F)
        if ref is not None:
            union = np.concatenate([np.asarray(r["F"], float).reshape(-1, 3) for r in mine])
            refs.append({"map": b["map"], "points": len(ref), "source": ref.source,
                         "lattice_points": ref.lattice_points, "seconds": ref.seconds,
                         "epsilon": additive_epsilon(ref.F, union)})
    text = tables(all_bounds, refs, rows, args.evals, args.seeds)
    how = f"runs read from {Path(args.log).name}" if args.from_log else f"runs {t_runs:.0f} s"
    text += (f"\n\n{how}, total {time.perf_counter() - t_all:.0f} s on "
             f"{os.cpu_count()} CPUs, {args.jobs} job(s)")
    print(text)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "quality.md").write_text(text + "\n", encoding="utf-8")
    with open(out / "quality.json", "w", encoding="utf-8") as fh:
        json.dump({"bounds": all_bounds, "references": refs, "rows": rows,
                   "seeds": args.seeds, "n_eval": args.evals, "pop_size": POP}, fh, indent=1)


if __name__ == "__main__":
    main()
