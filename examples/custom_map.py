"""Your own map: from polygons in code and from a JSON file, for a robot of radius 1.5.

    python examples/custom_map.py [--n-gen 150]

Builds a warehouse-like map from polygons (convex or not), saves it as a scenario file
(``warehouse.json``, the format of ``docs/scenario-format.md``), reads it back, and plans
on it with the obstacles inflated by the robot's radius. Writes ``custom_map.png``.
"""

from __future__ import annotations

import argparse

import matplotlib.pyplot as plt
import numpy as np
import shapely
from pymoo.optimize import minimize

from pymoo_hmobbpso import HMOBBPSO, PathPlanning, Scenario
from pymoo_hmobbpso.plotting import plot_paths, plot_scenario

SHELVES = [
    [(20, 10), (26, 10), (26, 45), (20, 45)],
    [(20, 55), (26, 55), (26, 90), (20, 90)],
    [(45, 25), (52, 25), (52, 75), (45, 75)],
    # an L-shaped (non-convex) counter
    [(70, 15), (88, 15), (88, 22), (77, 22), (77, 60), (70, 60)],
    [(68, 72), (82, 68), (86, 82), (72, 86)],
]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-gen", type=int, default=150, help="generations (default 150)")
    args = parser.parse_args(argv)

    # 1. from polygons: start, target, obstacles, bounds, robot radius
    warehouse = Scenario(start=(6, 50), target=(95, 45), obstacles=SHELVES,
                         bounds=(0, 0, 100, 100), robot_radius=1.5, name="warehouse")
    print(warehouse)

    # 2. to and from a JSON file
    path = warehouse.to_file("warehouse.json")
    loaded = Scenario.from_file(path)
    assert loaded == warehouse
    print(f"saved and re-read {path}")

    # 3. plan for the robot's centre: the problem sees the inflated obstacles
    problem = PathPlanning(loaded, n_lines=10)
    res = minimize(problem, HMOBBPSO(), ("n_gen", args.n_gen), seed=2)
    if res.F is None:
        print(f"no collision-free path in {args.n_gen} generations; try more")
        return
    # the robot's disc stays clear of the real shelves: clearance >= radius
    for x in res.X:
        line = shapely.LineString(problem.waypoints(x))
        real = min(line.distance(p) for p in loaded.polygons)
        assert real >= loaded.robot_radius - 1e-9
    best = int(np.argmin(res.F[:, 2]))
    print(f"{len(res.F)} paths; the safest keeps {-np.log(res.F[best, 2]):.2f} between the "
          f"robot's edge and the nearest shelf")

    fig, axes = plt.subplots(1, 2, figsize=(13, 6))
    plot_scenario(loaded, ax=axes[0], lines=True, problem=problem,
                  title="warehouse: inflated outlines and encoding lines")
    plot_paths(problem, res.X, res.F, color_by="safety", ax=axes[1], highlight=best,
               title="paths by safety degree, the safest highlighted")
    fig.savefig("custom_map.png", dpi=100, bbox_inches="tight")
    print("wrote custom_map.png")


if __name__ == "__main__":
    main()
