"""HMOBBPSO against pymoo's NSGA-II on one map: a drop-in swap, compared by HV and C-metric.

    python examples/compare_nsga2.py [--map paper-exp1] [--n-gen 200] [--seeds 5]

Both algorithms run with the same seeds and budget. The hypervolume uses one normalisation
and one reference point for all runs (the ideal and nadir of every front found, r = 1.1 in
normalised units, as the study report does); the C-metric C(A, B) is the share of B's
points weakly dominated by A's. NSGA-II keeps its whole first front, HMOBBPSO at most
``--archive-size`` paths (the paper's N_a = 10), which bounds its hypervolume.
Writes ``compare.png`` (the best run of each).
"""

from __future__ import annotations

import argparse

import matplotlib.pyplot as plt
import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.indicators.hv import HV
from pymoo.optimize import minimize

from pymoo_hmobbpso import HMOBBPSO, Coverage, PathPlanning, Scenario
from pymoo_hmobbpso.plotting import plot_paths


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", default="paper-exp1", help="built-in map or JSON file")
    parser.add_argument("--n-gen", type=int, default=200, help="generations (default 200)")
    parser.add_argument("--seeds", type=int, default=5, help="runs per algorithm (default 5)")
    parser.add_argument("--archive-size", type=int, default=10,
                        help="HMOBBPSO's feasible archive N_a (default 10, the paper's)")
    args = parser.parse_args(argv)

    problem = PathPlanning(Scenario.load(args.map))
    # NSGA-II returns its whole first front (up to 50 paths), HMOBBPSO its feasible archive
    # (at most N_a paths): a larger archive covers more of the front and so more volume
    algorithms = {"HMOBBPSO": lambda: HMOBBPSO(archive_size=args.archive_size),
                  "NSGA-II": lambda: NSGA2(pop_size=50)}
    runs: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {name: [] for name in algorithms}
    for name, make in algorithms.items():
        for seed in range(1, args.seeds + 1):
            res = minimize(problem, make(), ("n_gen", args.n_gen), seed=seed)
            if res.F is None:  # no collision-free path in this run
                runs[name].append((np.empty((0, problem.n_var)), np.empty((0, 3))))
            else:
                runs[name].append((np.atleast_2d(res.X), np.atleast_2d(res.F)))

    union = np.concatenate([F for rs in runs.values() for _, F in rs])
    if len(union) == 0:
        print("no algorithm found a collision-free path; try more generations")
        return
    ideal, nadir = union.min(axis=0), union.max(axis=0)
    hv = HV(ref_point=np.full(3, 1.1), zero_to_one=True, ideal=ideal, nadir=nadir,
            norm_ref_point=False)

    print(f"{problem.scenario.name}: {args.seeds} runs of {args.n_gen} generations each")
    print(f"{'algorithm':10s} {'HV mean':>8s} {'HV std':>7s} {'HV best':>8s} {'paths':>6s}")
    best = {}
    for name, rs in runs.items():
        values = np.array([hv(F) if len(F) else 0.0 for _, F in rs])
        best[name] = rs[int(values.argmax())]
        sizes = np.mean([len(F) for _, F in rs])
        print(f"{name:10s} {values.mean():8.4f} {values.std(ddof=1) if len(values) > 1 else 0:7.4f}"
              f" {values.max():8.4f} {sizes:6.1f}")

    a, b = "HMOBBPSO", "NSGA-II"
    FA, FB = best[a][1], best[b][1]
    if len(FA) and len(FB):
        print(f"C({a}, {b}) = {Coverage(FB)(FA):.3f}   (best runs)")
        print(f"C({b}, {a}) = {Coverage(FA)(FB):.3f}")

    fig, axes = plt.subplots(1, 2, figsize=(13, 6))
    lengths = np.concatenate([F[:, 0] for _, F in best.values()])
    for ax, name in zip(axes, runs, strict=True):
        X, F = best[name]
        plot_paths(problem, X if len(X) else None, F, ax=ax, title=f"{name}: best run",
                   clim=(lengths.min(), lengths.max()))  # one colour scale for both
    fig.savefig("compare.png", dpi=100, bbox_inches="tight")
    print("wrote compare.png")


if __name__ == "__main__":
    main()
