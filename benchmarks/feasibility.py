"""Share of runs that end with a verified collision-free archive, per map, algorithm and variant.

Issue 3's target: on every built-in map where a collision-free path exists, HMOBBPSO with
each DE variant returns a non-empty, collision-free archive in at least 29 of 30 seeds
(N = 50, 200 generations). The baselines' rates are measured with the same rules and
reported, not tuned. On a map without any collision-free path (``walled-off``) every run
must end normally, with the "no collision-free solution" warning.

"Verified": every archived path is checked again with shapely (``intersects`` of each
segment with the obstacles the robot centre must avoid), independently of the kernels.

    python benchmarks/feasibility.py                       # 30 seeds, 200 gens, all maps
    python benchmarks/feasibility.py --seeds 5 --gens 50 --maps paper-exp1 walled-off
    python benchmarks/feasibility.py --algorithms hmobbpso --variants rand/1
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import shapely
from pymoo.optimize import minimize

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's package
from pymoo_hmobbpso.problem import PathPlanning  # noqa: E402
from pymoo_hmobbpso.registry import SWARMS, VARIANTS, make_algorithm  # noqa: E402
from pymoo_hmobbpso.scenario import Scenario  # noqa: E402
from pymoo_hmobbpso.swarm.engine import NoFeasibleSolutionWarning  # noqa: E402


def verified_collision_free(problem: PathPlanning, X: np.ndarray) -> bool:
    """True when every path in ``X`` (n, m) misses every obstacle, checked with shapely."""
    W = problem.waypoints(np.atleast_2d(X))
    segments = shapely.linestrings(np.stack([W[:, :-1], W[:, 1:]], axis=2).reshape(-1, 2, 2))
    obstacles = shapely.union_all(problem.scenario.effective_polygons)
    return not bool(np.any(shapely.intersects(segments, obstacles)))


def run_once(
    problem: PathPlanning, algo: str, variant: str, seed: int, n_gen: int, pop_size: int
) -> tuple[str, int]:
    """('ok' | 'empty' | 'bad', n_eval) of one run: verified archive, no archive, or a collision."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", NoFeasibleSolutionWarning)
        algorithm = make_algorithm(algo, variant, pop_size=pop_size)
        res = minimize(problem, algorithm, ("n_gen", n_gen), seed=seed)
    n_eval = res.algorithm.evaluator.n_eval
    if res.X is None:
        warned = any(issubclass(w.category, NoFeasibleSolutionWarning) for w in caught)
        return ("empty" if warned else "bad"), n_eval
    return ("ok" if verified_collision_free(problem, res.X) else "bad"), n_eval


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=Scenario.builtin_names())
    ap.add_argument("--algorithms", nargs="+", default=list(SWARMS), choices=list(SWARMS))
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--gens", type=int, default=200)
    ap.add_argument("--pop-size", type=int, default=50)
    args = ap.parse_args()

    print(
        f"N={args.pop_size}, {args.gens} generations, seeds 1..{args.seeds}; "
        "ok = verified collision-free archive, empty = none found (warned), bad = a collision"
    )
    head = ("map", "algorithm", "variant", "ok", "empty", "bad", "s/run")
    print("{:16} {:9} {:18} {:>7} {:>6} {:>4} {:>6}".format(*head))
    t_all = time.perf_counter()
    for name in args.maps:
        problem = PathPlanning(Scenario.builtin(name))
        for algo in args.algorithms:
            for variant in args.variants:
                counts = {"ok": 0, "empty": 0, "bad": 0}
                t0 = time.perf_counter()
                for seed in range(1, args.seeds + 1):
                    outcome, _ = run_once(
                        problem, algo, variant, seed, args.gens, args.pop_size
                    )
                    counts[outcome] += 1
                dt = (time.perf_counter() - t0) / args.seeds
                print(
                    f"{name:16} {algo:9} {variant:18} {counts['ok']:>3}/{args.seeds:<3} "
                    f"{counts['empty']:>6} {counts['bad']:>4} {dt:6.2f}",
                    flush=True,
                )
    print(f"total {time.perf_counter() - t_all:.0f} s")


if __name__ == "__main__":
    main()
