"""What refine_front does to the fronts of HMOBBPSO and NSGA-II on the built-in maps.

For every map with a path, algorithm and seed: run it on ``PathPlanning(scenario)`` for
``("n_eval", N)`` (default 10000), refine its final feasible set with
``refine_front(problem, res.X)`` and compare, before and after:

- best length gap to the true shortest path (``shortest_path``, visibility graph);
- smoothness of the shortest path of the set, and the set's best smoothness;
- hypervolume of the set, objectives normalised by the ideal and nadir of the union of both
  sets of the run, reference point 1.1 per objective;
- the median relative length saved per path, and refine_front's CPU seconds.

With ``--smooth R`` the refined paths are also filleted with radius R, and the median of
the largest curvature per set is reported.

    python benchmarks/refine.py                    # 5 maps, 5 seeds, both algorithms
    python benchmarks/refine.py --maps paper-exp1 --seeds 2
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.indicators.hv import HV
from pymoo.optimize import minimize

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's package
from pymoo_hmobbpso import HMOBBPSO, PathPlanning, Scenario  # noqa: E402
from pymoo_hmobbpso.planners import NoPathError, shortest_path  # noqa: E402
from pymoo_hmobbpso.postprocess import refine_front  # noqa: E402

ALGORITHMS = {"HMOBBPSO": lambda: HMOBBPSO(pop_size=50), "NSGA-II": lambda: NSGA2(pop_size=50)}
RESULTS = Path(__file__).resolve().parent / "results"


def one(name: str, alg: str, seed: int, n_eval: int, smooth: float | None) -> dict | None:
    sc = Scenario.builtin(name)
    pb = PathPlanning(sc)
    ref = shortest_path(sc).length
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(pb, ALGORITHMS[alg](), ("n_eval", n_eval), seed=seed)
    if res.X is None:
        return None
    X = np.atleast_2d(res.X)
    F0 = pb.evaluate(X, return_values_of=["F"])
    t0 = time.process_time()
    r = refine_front(pb, X)
    cpu = time.process_time() - t0
    both = np.vstack([F0, r.F])
    lo, hi = both.min(axis=0), both.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    hv = HV(ref_point=np.full(3, 1.1))
    i0, i1 = int(np.argmin(F0[:, 0])), int(np.argmin(r.F[:, 0]))
    saved = 1 - r.F[:, 0] / r.source_F[:, 0]
    out = {
        "map": name, "algorithm": alg, "seed": seed, "n_before": len(X), "n_after": len(r),
        "gap_before": F0[i0, 0] / ref - 1, "gap_after": r.F[i1, 0] / ref - 1,
        "smooth_of_shortest_before": F0[i0, 1], "smooth_of_shortest_after": r.F[i1, 1],
        "best_smooth_before": F0[:, 1].min(), "best_smooth_after": r.F[:, 1].min(),
        "hv_before": float(hv((F0 - lo) / span)), "hv_after": float(hv((r.F - lo) / span)),
        "median_length_saved": float(np.median(saved)), "refine_cpu": cpu,
        "max_vertices": max(len(p) for p in r.paths),
    }
    if smooth is not None:
        t0 = time.process_time()
        s = refine_front(pb, X, smooth=smooth)
        out["smooth_cpu"] = time.process_time() - t0
        out["max_curvature"] = float(np.max(s.curvature))
        out["gap_after_smooth"] = float(s.F[:, 0].min() / ref - 1)
        out["best_smooth_after_smooth"] = float(s.F[:, 1].min())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=Scenario.builtin_names())
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--n-eval", type=int, default=10000)
    ap.add_argument("--smooth", type=float, default=None, help="fillet radius")
    ap.add_argument("--json", type=Path, default=RESULTS / "refine.json")
    a = ap.parse_args()
    rows = []
    for name in a.maps:
        try:
            shortest_path(Scenario.builtin(name))
        except NoPathError:
            print(f"{name}: no path, skipped")
            continue
        for alg in ALGORITHMS:
            for seed in range(1, a.seeds + 1):
                r = one(name, alg, seed, a.n_eval, a.smooth)
                if r is None:
                    print(f"{name} {alg} seed {seed}: no feasible path")
                    continue
                rows.append(r)
                print(f"{name:15s} {alg:9s} {seed}: gap {100 * r['gap_before']:7.3f}% -> "
                      f"{100 * r['gap_after']:7.3f}%  HV {r['hv_before']:.3f} -> "
                      f"{r['hv_after']:.3f}  n {r['n_before']} -> {r['n_after']}  "
                      f"cpu {r['refine_cpu']:.2f}s", flush=True)
    a.json.parent.mkdir(parents=True, exist_ok=True)
    a.json.write_text(json.dumps({"n_eval": a.n_eval, "seeds": a.seeds, "smooth": a.smooth,
                                  "rows": rows}, indent=1) + "\n")
    print("\n| map | algorithm | runs | best length gap before → after | smoothness of the "
          "shortest before → after (°) | HV before → after | median length saved per path "
          "| refine CPU s |" + (" max curvature (fillet) |" if a.smooth else ""))
    print("|---|---|---|---|---|---|---|---|" + ("---|" if a.smooth else ""))
    for name in dict.fromkeys(r["map"] for r in rows):
        for alg in ALGORITHMS:
            rs = [r for r in rows if r["map"] == name and r["algorithm"] == alg]
            if not rs:
                continue

            def med(k: str, rs: list = rs) -> float:
                return float(np.median([r[k] for r in rs]))

            line = (f"| {name} | {alg} | {len(rs)} | {100 * med('gap_before'):.2f} % → "
                    f"{100 * med('gap_after'):.2f} % | {med('smooth_of_shortest_before'):.1f} → "
                    f"{med('smooth_of_shortest_after'):.1f} | {med('hv_before'):.3f} → "
                    f"{med('hv_after'):.3f} | {100 * med('median_length_saved'):.1f} % | "
                    f"{med('refine_cpu'):.2f} |")
            if a.smooth:
                line += f" {med('max_curvature'):.3f} |"
            print(line)


if __name__ == "__main__":
    main()
