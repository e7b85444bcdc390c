"""Quick start: plan paths on the paper's first map with HMOBBPSO, print and plot the front.

    python examples/quickstart.py              # 200 generations, as in the paper
    python examples/quickstart.py --n-gen 50   # a quicker look

Writes ``quickstart.png`` (the paths coloured by length and the 3-D front) to the current
folder; add ``--show`` to open it in a window.
"""

from __future__ import annotations

import argparse

import matplotlib.pyplot as plt
from pymoo.optimize import minimize

from pymoo_hmobbpso import HMOBBPSO, PathPlanning, Scenario
from pymoo_hmobbpso.plotting import plot_front, plot_paths


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-gen", type=int, default=200, help="generations (default 200)")
    parser.add_argument("--show", action="store_true", help="open the figure in a window")
    args = parser.parse_args(argv)

    problem = PathPlanning(Scenario.builtin("paper-exp1"))
    res = minimize(problem, HMOBBPSO(), ("n_gen", args.n_gen), seed=1)
    if res.F is None:
        print(f"no collision-free path in {args.n_gen} generations; try more")
        return

    print(f"{len(res.F)} collision-free paths (length, smoothness in degrees, safety degree):")
    for f in res.F[res.F[:, 0].argsort()]:
        print(f"  {f[0]:8.3f}  {f[1]:7.2f}  {f[2]:.3e}")

    fig = plt.figure(figsize=(13, 6))
    plot_paths(problem, res.X, res.F, color_by="length", ax=fig.add_subplot(1, 2, 1))
    plot_front(res.F, ax=fig.add_subplot(1, 2, 2, projection="3d"))
    fig.savefig("quickstart.png", dpi=110, bbox_inches="tight")
    print("wrote quickstart.png")
    if args.show:
        plt.show()


if __name__ == "__main__":
    main()
