"""Where HMOBBPSO2's front falls short on a map: the route classes of the reference front.

A route class is the free interval of each line a path crosses
(:func:`pymoo_hmobbpso.swarm.pathclasses.classes_of`). For the map's exact front
(``PathPlanning.pareto_set``) it prints each class's share of the points, the HV ratio of
that class alone and its length range; then, per seed, a run's HV ratio, how many of its
final paths are in each of the reference's classes (and how many in none of them), and the
HV ratio of the run's paths of each of the three largest classes alone: next to the
class's own, how far the run got inside a route it found.

    python benchmarks/routeclasses.py cluttered --seeds 3
    python benchmarks/routeclasses.py cluttered --seeds 3 --kwargs '{"class_moves": 0.3}'
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from collections import Counter
from pathlib import Path

import numpy as np
from pymoo.optimize import minimize

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks.reference import Reference, map_problem  # noqa: E402
from pymoo_hmobbpso.swarm.hmobbpso2 import HMOBBPSO2  # noqa: E402
from pymoo_hmobbpso.swarm.pathclasses import classes_of  # noqa: E402
from pymoo_hmobbpso.swarm.pathmoves import free_intervals  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("map")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--n-eval", type=int, default=10000)
    ap.add_argument("--kwargs", default="{}", help="HMOBBPSO2 keyword arguments, JSON")
    args = ap.parse_args()
    problem = map_problem(args.map)
    iv = free_intervals(problem)
    ref = Reference(args.map, problem)
    PS, PF = problem.pareto_set(), problem.pareto_front()
    keys = [tuple(int(v) for v in k) for k in classes_of(PS, iv)]
    count = Counter(keys)
    print(f"{args.map}: {len(PF)} reference points in {len(count)} classes")
    for k, c in count.most_common():
        mask = np.array([x == k for x in keys])
        print(f"  {k}: {c} points, HV ratio alone {ref.hv_ratio(PF[mask]):.3f}, "
              f"length {PF[mask, 0].min():.1f}-{PF[mask, 0].max():.1f}")
    for seed in range(1, args.seeds + 1):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(problem, HMOBBPSO2(**json.loads(args.kwargs)),
                           ("n_eval", args.n_eval), seed=seed)
        run_keys = [tuple(int(v) for v in k) for k in classes_of(res.X, iv)]
        got = Counter(run_keys)
        shares = [got.get(k, 0) for k, _ in count.most_common()]
        other = sum(got.values()) - sum(shares)
        print(f"seed {seed}: HV ratio {ref.hv_ratio(res.F):.3f}; paths per reference class "
              f"{shares}, in no reference class {other}")
        alone = []
        for k, _ in count.most_common(3):
            mask = np.array([x == k for x in run_keys], dtype=bool)
            alone.append(f"{ref.hv_ratio(res.F[mask]):.3f}")
        print(f"  HV ratio of its paths of the 3 largest classes alone: {', '.join(alone)}")


if __name__ == "__main__":
    main()
