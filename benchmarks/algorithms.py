"""The four swarms against pymoo's NSGA2(pop_size=50): wall time, best length, hypervolume.

Same problem, same seeds (1..10), same budget, measured in the same process, interleaved
seed by seed so that a load change on the machine hits every algorithm alike:

- "equal generations" (the paper's setting): 200 generations each; the swarms' DE repair
  spends extra evaluations (shown as n_eval);
- "equal evaluations": each swarm stops at NSGA-II's 10 000 evaluations, the repair's
  evaluations counted.

Reported per algorithm: wall time (and CPU time) relative to NSGA-II's 200 generations,
median number of evaluations, median over the seeds of the best path length in the final
feasible set, and median hypervolume of the final feasible set. Hypervolume: objectives
normalised by the ideal and nadir of the union of all final fronts of the map (every
algorithm, seed and budget), reference point 1.1 in each objective; a run with no
feasible solution scores 0 and no length.

    python benchmarks/algorithms.py                      # paper-exp1, rand/1, 10 seeds
    python benchmarks/algorithms.py --maps paper-exp1 paper-exp2 --variant rand/2
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from pymoo.optimize import minimize

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's package
from pymoo_hmobbpso.indicators import normalised_hv  # noqa: E402
from pymoo_hmobbpso.problem import PathPlanning  # noqa: E402
from pymoo_hmobbpso.registry import DISPLAY_NAMES, SWARMS, VARIANTS, make_algorithm  # noqa: E402
from pymoo_hmobbpso.scenario import Scenario  # noqa: E402


def timed_run(problem, algorithm, termination, seed):
    """(final feasible F or None, n_eval, wall seconds, CPU seconds) of one run."""
    w0, c0 = time.perf_counter(), time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, algorithm, termination, seed=seed)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    F = None if res.F is None else np.atleast_2d(res.F)
    return F, res.algorithm.evaluator.n_eval, wall, cpu


def bench_map(name: str, variant: str, seeds: int, n_gen: int, pop_size: int) -> None:
    problem = PathPlanning(Scenario.builtin(name))
    # compile the kernels and warm caches before any timing
    timed_run(problem, make_algorithm("nsga2", pop_size=pop_size), ("n_gen", 3), 1)
    timed_run(problem, make_algorithm("hmobbpso", variant, pop_size=pop_size), ("n_gen", 3), 1)

    budget = pop_size * n_gen
    rows: dict[str, list] = {}
    for seed in range(1, seeds + 1):
        rows.setdefault(("NSGA-II", "gen"), []).append(
            timed_run(problem, make_algorithm("nsga2", pop_size=pop_size), ("n_gen", n_gen), seed)
        )
        for key in SWARMS:
            for setting, termination in (("gen", ("n_gen", n_gen)), ("eval", ("n_eval", budget))):
                algorithm = make_algorithm(key, variant, pop_size=pop_size)
                rows.setdefault((DISPLAY_NAMES[key], setting), []).append(
                    timed_run(problem, algorithm, termination, seed)
                )

    fronts = [F for runs in rows.values() for F, *_ in runs if F is not None]
    union = np.vstack(fronts)
    ideal, nadir = union.min(axis=0), union.max(axis=0)

    def hypervolume(F):
        return 0.0 if F is None else normalised_hv(F, ideal, nadir)

    base = rows[("NSGA-II", "gen")]
    base_wall = sum(r[2] for r in base)
    base_cpu = sum(r[3] for r in base)
    print(
        f"\n{name}: N={pop_size}, variant {variant}, seeds 1..{seeds}, NSGA-II {n_gen} generations"
    )
    print(
        f"{'algorithm':10} {'budget':18} {'wall/NSGA2':>10} {'cpu/NSGA2':>9} {'n_eval':>7} "
        f"{'feasible':>8} {'best length':>11} {'HV':>7}"
    )
    for (label, setting), runs in rows.items():
        lengths = [F[:, 0].min() for F, *_ in runs if F is not None]
        budget_text = f"{n_gen} generations" if setting == "gen" else f"{budget} evaluations"
        print(
            f"{label:10} {budget_text:18} {sum(r[2] for r in runs) / base_wall:10.2f} "
            f"{sum(r[3] for r in runs) / base_cpu:9.2f} {np.median([r[1] for r in runs]):7.0f} "
            f"{len(lengths):>4}/{len(runs):<3} "
            f"{np.median(lengths) if lengths else float('nan'):11.2f} "
            f"{np.median([hypervolume(r[0]) for r in runs]):7.3f}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=["paper-exp1"])
    ap.add_argument("--variant", default="rand/1", choices=list(VARIANTS))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--gens", type=int, default=200)
    ap.add_argument("--pop-size", type=int, default=50)
    args = ap.parse_args()
    for name in args.maps:
        bench_map(name, args.variant, args.seeds, args.gens, args.pop_size)


if __name__ == "__main__":
    main()
