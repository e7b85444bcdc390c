"""Paths evaluated per second: the PathPlanning evaluator against shapely 2, same paths, same run.

Peers (all compute the collision degree and the minimum clearance of every path):
- "shapely pairwise": the straightforward evaluation, ``shapely.intersects`` and
  ``shapely.distance`` broadcast over all (segment, polygon) pairs;
- "shapely best": prepared polygons for ``intersects`` and one ``distance`` per path
  against a prepared MultiPolygon (the fastest shapely pipeline we know).
Length and smoothness are the same numpy code in every variant and are included.

    python benchmarks/evaluate.py [--maps paper-exp1 cluttered] [--sizes 50 10000]

Runs on one core (the kernel is serial). Prints best-of-k wall times.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import shapely

from pymoo_hmobbpso import PathPlanning, Scenario
from pymoo_hmobbpso.geometry import TOUCH_TOL


def ours(pb: PathPlanning, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    out = pb.evaluate(X, return_as_dictionary=True)
    return out["F"], out["G"][:, 0]


def _objectives_numpy(pb, X, d):
    return np.c_[pb.length(X), pb.smoothness(X), np.exp(-pb.alpha * d)]


def shapely_pairwise(pb: PathPlanning, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    W = pb.waypoints(X)
    n, m = W.shape[0], W.shape[1] - 1
    segs = shapely.linestrings(np.stack([W[:, :-1], W[:, 1:]], axis=2).reshape(-1, 2, 2))
    polys = np.array(pb.scenario.effective_polygons, dtype=object)
    dist = shapely.distance(segs[:, None], polys[None, :])
    hit = shapely.intersects(segs[:, None], polys[None, :]) | (dist <= TOUCH_TOL)
    cv = hit.reshape(n, m, -1).sum(axis=(1, 2))
    d = np.where(cv > 0, 0.0, dist.reshape(n, -1).min(axis=1))
    return _objectives_numpy(pb, X, d), cv


def shapely_best(pb: PathPlanning, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    W = pb.waypoints(X)
    n, m = W.shape[0], W.shape[1] - 1
    polys = np.array(pb.scenario.effective_polygons, dtype=object)
    shapely.prepare(polys)
    segs = shapely.linestrings(np.stack([W[:, :-1], W[:, 1:]], axis=2).reshape(-1, 2, 2))
    cv = shapely.intersects(polys[None, :], segs[:, None]).reshape(n, m, -1).sum(axis=(1, 2))
    multi = shapely.multipolygons(list(polys))
    shapely.prepare(multi)
    d = shapely.distance(shapely.linestrings(W), multi)
    return _objectives_numpy(pb, X, np.where(cv > 0, 0.0, d)), cv


def best_time(fn, *args, repeat: int, min_time: float = 0.2) -> float:
    best = np.inf
    for _ in range(repeat):
        k, t0 = 0, time.perf_counter()
        while True:
            fn(*args)
            k += 1
            el = time.perf_counter() - t0
            if el >= min_time:
                break
        best = min(best, el / k)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=["paper-exp1", "cluttered"])
    ap.add_argument("--sizes", nargs="+", type=int, default=[50, 10_000])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    pb0 = PathPlanning(Scenario.builtin(args.maps[0]))
    pb0.evaluate(np.zeros((1, pb0.n_var)))
    print(f"first evaluation (kernel load/compile): {time.perf_counter() - t0:.2f} s\n")

    head = (f"{'map':<14}{'N':>7} {'ours paths/s':>13} {'pairwise/s':>12} {'best/s':>10}"
            f" {'x pairwise':>11} {'x best':>8}")
    print(head)
    print("-" * len(head))
    for name in args.maps:
        pb = PathPlanning(Scenario.builtin(name))
        for n in args.sizes:
            rng = np.random.default_rng(n)
            X = rng.uniform(pb.xl, pb.xu, (n, pb.n_var))
            F1, cv1 = ours(pb, X)
            F2, cv2 = shapely_pairwise(pb, X)
            F3, cv3 = shapely_best(pb, X)
            assert np.array_equal(cv1, cv2) and np.array_equal(cv1, cv3), "collision mismatch"
            assert np.allclose(F1, F2, atol=1e-9) and np.allclose(F1, F3, atol=1e-9)
            rep = args.repeat if n <= 1000 else max(1, args.repeat // 2)
            t_ours = best_time(ours, pb, X, repeat=rep)
            t_pair = best_time(shapely_pairwise, pb, X, repeat=rep, min_time=0.0)
            t_best = best_time(shapely_best, pb, X, repeat=rep, min_time=0.0)
            print(f"{name:<14}{n:>7} {n / t_ours:>13,.0f} {n / t_pair:>12,.0f} "
                  f"{n / t_best:>10,.0f} {t_pair / t_ours:>10.1f}x {t_best / t_ours:>7.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
