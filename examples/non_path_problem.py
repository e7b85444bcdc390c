"""HMOBBPSO is a general constrained multi-objective optimiser: here on pymoo's BNH.

BNH (Binh and Korn) has two objectives, two variables and two inequality constraints; the
swarm's two archives and DE repair work on any pymoo problem, not only on paths.

    python examples/non_path_problem.py [--n-gen 100]

Prints the front's size and its hypervolume next to NSGA-II's, and writes ``bnh.png``.
"""

from __future__ import annotations

import argparse

import matplotlib.pyplot as plt
import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.indicators.hv import HV
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from pymoo_hmobbpso import HMOBBPSO
from pymoo_hmobbpso.plotting import plot_front


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-gen", type=int, default=100, help="generations (default 100)")
    args = parser.parse_args(argv)

    problem = get_problem("bnh")
    hv = HV(ref_point=np.array([140.0, 55.0]))  # beyond BNH's nadir (about 136, 50)
    fig, ax = plt.subplots(figsize=(6.5, 5))
    ax.scatter(*problem.pareto_front().T, s=4, color="lightgray", label="true front")
    # the swarm keeps a bounded feasible archive (the paper's N_a = 10); a larger one
    # shows the front's shape better
    for name, algorithm, color in (
        ("HMOBBPSO", HMOBBPSO(pop_size=50, archive_size=50), "#2c7fb8"),
        ("NSGA-II", NSGA2(pop_size=50), "#d95f02"),
    ):
        res = minimize(problem, algorithm, ("n_gen", args.n_gen), seed=1)
        F = np.atleast_2d(res.F)
        G = problem.evaluate(res.X, return_values_of=["G"])
        print(f"{name:9s} {len(F):3d} points on the front, HV = {hv(F):.1f}, "
              f"all feasible: {bool(np.all(G <= 0))}")
        plot_front(F, ax=ax, color_by=None, title="BNH", label=name, color=color, s=20)
    ax.legend()
    fig.savefig("bnh.png", dpi=110, bbox_inches="tight")
    print("wrote bnh.png")


if __name__ == "__main__":
    main()
