"""Paths evaluated per second: the PathPlanning evaluator against shapely 2, same paths, same run.

Peers (all compute the collision degree and the minimum clearance of every path):
- "shapely pairwise": the straightforward evaluation, ``shapely.intersects`` and
  ``shapely.distance`` broadcast over all (segment, polygon) pairs;
- "shapely best": prepared polygons for ``intersects`` and one ``distance`` per path
  against a prepared MultiPolygon (the fastest shapely pipeline we know).
Length and smoothness are the same numpy code in every variant and are included.

    python benchmarks/evaluate.py [--maps paper-exp1 cluttered] [--sizes 50 10000]
    python benchmarks/evaluate.py --fields 10 100 1000 10000 [--paths 5000]
    python benchmarks/evaluate.py --floor-plan
    python benchmarks/evaluate.py --large 100000

Runs on one core (the kernel is serial). Prints best-of-k wall times.

``--fields``: random hexagon fields of N obstacles in a 100 x 100 box, the same number of
random encoded paths on each; paths/s of the automatic kernel (the BVH from
``INDEX_MIN_PARTS`` parts on), of the scan kernel forced, and each rate as a fraction of
the rate at the smallest field (the goal: >= 1/5 at 1,000 obstacles, >= 1/20 at 10,000).
Results are checked identical between the two kernels.

``--floor-plan``: time to generate and import the 600 x 400 built-in floor plan and to
build its PathPlanning (convex parts included).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's package
from pymoo_hmobbpso import PathPlanning, Scenario  # noqa: E402
from pymoo_hmobbpso.geometry import TOUCH_TOL  # noqa: E402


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


def hexagon_field(n: int, seed: int = 0) -> Scenario:
    """n random hexagons (radius ~ 30 / sqrt(n)) in a 100 x 100 box, clear of S and T."""
    rng = np.random.default_rng(seed)
    start, target = np.array([1.0, 50.0]), np.array([99.0, 50.0])
    obstacles = []
    while len(obstacles) < n:
        c = rng.uniform(0, 100, 2)
        r = rng.uniform(0.3, 1.0) * 30 / np.sqrt(n)
        if min(np.hypot(*(c - start)), np.hypot(*(c - target))) <= r + 0.5:
            continue
        a = rng.uniform(0, np.pi) + np.arange(6) * np.pi / 3
        obstacles.append(c + r * np.c_[np.cos(a), np.sin(a)])
    return Scenario(start, target, obstacles, name=f"hexagons-{n}")


def _kernel(pb: PathPlanning, X: np.ndarray, index: bool | None):
    from pymoo_hmobbpso.geometry import evaluate_encoded

    sc = pb.scenario
    return evaluate_encoded(X, pb.all_x, sc.start, sc.target, pb.u, pb.normal, pb.alpha,
                            sc.parts, index=index)


def fields(sizes: list[int], n_paths: int, repeat: int) -> None:
    head = (f"{'obstacles':>9} {'parts':>7} {'kernel':>7} {'auto paths/s':>13} "
            f"{'scan paths/s':>13} {'auto/scan':>10} {'rate vs first':>14}")
    print(head)
    print("-" * len(head))
    first = None
    for n in sizes:
        pb = PathPlanning(hexagon_field(n))
        X = np.random.default_rng(n).uniform(pb.xl, pb.xu, (n_paths, pb.n_var))
        Fa, cva = _kernel(pb, X, None)
        Fs, cvs = _kernel(pb, X, False)
        assert np.array_equal(Fa, Fs) and np.array_equal(cva, cvs), "kernels disagree"
        t_auto = best_time(_kernel, pb, X, None, repeat=repeat)
        t_scan = best_time(_kernel, pb, X, False, repeat=max(1, repeat if n <= 1000 else 1),
                           min_time=0.0)
        rate = n_paths / t_auto
        first = rate if first is None else first
        parts = pb.scenario.parts
        print(f"{n:>9} {parts.n_parts:>7} {'bvh' if parts.uses_index else 'scan':>7} "
              f"{rate:>13,.0f} {n_paths / t_scan:>13,.0f} {t_scan / t_auto:>9.1f}x "
              f"{'1/%.1f' % (first / rate):>14}")


def floor_plan_import(repeat: int) -> None:
    from pymoo_hmobbpso.importers import floor_plan
    from pymoo_hmobbpso.importers.floorplan import FLOOR_PLAN_START, FLOOR_PLAN_TARGET

    def once():
        grid = floor_plan()
        sc = Scenario.from_occupancy_grid(grid, FLOOR_PLAN_START, FLOOR_PLAN_TARGET)
        pb = PathPlanning(sc)
        _ = pb.scenario.parts
        return grid, sc

    grid, sc = once()
    t = best_time(once, repeat=repeat, min_time=0.0)
    h, w = grid.shape
    n_v = sum(len(v) + sum(len(x) for x in hs) for v, hs in zip(sc.obstacles, sc.holes,
                                                              strict=True))
    print(f"floor plan {w} x {h} cells, {grid.occupied.mean():.1%} occupied, "
          f"{grid.unknown.mean():.1%} unknown -> {sc.n_obstacles} obstacles, {n_v} vertices, "
          f"{sc.parts.n_parts} convex parts: generate + import + PathPlanning {t:.3f} s "
          f"(best of {repeat})")


def large_polygons(n: int) -> None:
    """Load and evaluate one n-vertex polygon: a circle (convex) and a random star."""
    import tracemalloc

    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rng = np.random.default_rng(1)
    for kind, r in (("convex", np.full(n, 40.0)), ("random star", 30 + 15 * rng.random(n))):
        ring = np.c_[50 + r * np.cos(a), 50 + r * np.sin(a)]
        tracemalloc.start()
        t0 = time.perf_counter()
        sc = Scenario((1, 1), (99, 1), [ring])
        t1 = time.perf_counter()
        parts = sc.parts
        t2 = time.perf_counter()
        pb = PathPlanning(sc)
        X = np.random.default_rng(0).uniform(pb.xl, pb.xu, (1000, pb.n_var))
        pb.evaluate(X)
        t3 = time.perf_counter()
        pb.evaluate(X)
        t4 = time.perf_counter()
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
        print(f"{kind}, {n:,} vertices: validate {t1 - t0:.2f} s, convex parts {t2 - t1:.2f} s "
              f"({parts.n_parts:,} parts), 1,000 paths {t4 - t3:.2f} s (first call "
              f"{t3 - t2:.2f} s), peak traced memory {peak:.0f} MiB")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=["paper-exp1", "cluttered"])
    ap.add_argument("--sizes", nargs="+", type=int, default=[50, 10_000])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--fields", nargs="+", type=int, default=None, metavar="N",
                    help="random hexagon fields of N obstacles instead of the maps")
    ap.add_argument("--paths", type=int, default=5000, help="paths per field (default 5000)")
    ap.add_argument("--floor-plan", action="store_true",
                    help="time importing the built-in floor plan instead")
    ap.add_argument("--large", type=int, default=None, metavar="N",
                    help="time loading and evaluating one N-vertex polygon instead")
    args = ap.parse_args(argv)
    if args.large:
        large_polygons(args.large)
        return 0
    if args.fields:
        pb0 = PathPlanning(hexagon_field(args.fields[0]))
        _kernel(pb0, np.zeros((1, pb0.n_var)), None)
        _kernel(pb0, np.zeros((1, pb0.n_var)), False)
        fields(args.fields, args.paths, args.repeat)
        return 0
    if args.floor_plan:
        floor_plan_import(args.repeat)
        return 0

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
