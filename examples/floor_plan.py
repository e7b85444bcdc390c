"""A real-map workflow: an occupancy grid floor plan, the true shortest path, a swarm run.

    python examples/floor_plan.py [--n-gen 100] [--out floor_plan]

Generates the office floor plan (``pymoo_hmobbpso.importers.floor_plan``: walls, 1 m doors,
furniture, an unmapped store room), writes it as a ROS map_server map
(``floor_plan.yaml`` + ``floor_plan.pgm``), imports it back as a Scenario (unknown cells
blocked, polygons simplified by half a cell on the blocked side), and plans from an office
in the top-left to one in the bottom-right:

- the true shortest path (visibility graph over the obstacle corners, holes included:
  the rooms are holes of the wall polygon), which goes through two doors and the corridor;
- HMOBBPSO on the paper's encoding (waypoints on lines perpendicular to start-target). That
  encoding cannot double back, so on a floor plan it often finds no collision-free path:
  the script says so rather than pretending.

Writes ``floor_plan.png`` (the grid under the polygons, both results).
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from pymoo.optimize import minimize

from pymoo_hmobbpso import HMOBBPSO, PathPlanning, Scenario
from pymoo_hmobbpso.importers import floor_plan, write_occupancy_grid
from pymoo_hmobbpso.planners import shortest_path
from pymoo_hmobbpso.plotting import plot_scenario

START, TARGET = (2.5, 17.0), (27.0, 3.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-gen", type=int, default=100)
    ap.add_argument("--out", default="floor_plan")
    args = ap.parse_args()

    yaml_path, pgm = write_occupancy_grid(floor_plan(), Path(f"{args.out}.yaml"))
    sc = Scenario.from_occupancy_grid(yaml_path, start=START, target=TARGET)
    n_holes = sum(len(h) for h in sc.holes)
    print(f"imported {yaml_path} ({pgm.name}): {sc.n_obstacles} obstacles with {n_holes} "
          f"holes, {sc.parts.n_parts} convex parts, bounds {sc.bounds}")

    best = shortest_path(sc)
    print(f"true shortest path: {best.length:.2f} m through {len(best.waypoints) - 2} corners")

    problem = PathPlanning(sc)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, HMOBBPSO(pop_size=50), ("n_gen", args.n_gen), seed=1)
    feasible = res.X is not None and res.G is not None and np.all(np.atleast_2d(res.G) <= 0)
    fig, ax = plt.subplots(figsize=(9, 6.5))
    plot_scenario(sc, ax=ax, lines=True, problem=problem)
    ax.plot(*best.waypoints.T, "k:", lw=2, label=f"true shortest ({best.length:.1f} m)")
    if feasible:
        X = np.atleast_2d(res.X)
        W = problem.waypoints(X)
        for w in W:
            ax.plot(*w.T, lw=1.2, color="#2c7fb8")
        print(f"HMOBBPSO, {args.n_gen} generations: {len(X)} collision-free paths, the "
              f"shortest {np.atleast_2d(res.F)[:, 0].min():.2f} m")
    else:
        print(f"HMOBBPSO, {args.n_gen} generations: no collision-free path in the paper's "
              f"encoding (its waypoints cannot double back between rooms)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=9)
    fig.savefig(f"{args.out}.png", dpi=110, bbox_inches="tight")
    print(f"wrote {args.out}.png")


if __name__ == "__main__":
    main()
