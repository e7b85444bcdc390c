"""What every planner returns or raises: :class:`PlannedPath`, :class:`NoPathError`, checks."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pymoo_hmobbpso.errors import HMOBBPSOError, NoPathError
from pymoo_hmobbpso.model import PathModel

#: Default number K of grid values per line for the DP (the result is refined past the grid).
DEFAULT_RESOLUTION = 400



class PlannerSeedingWarning(UserWarning):
    """:class:`PlannerSampling` fell back to random initialisation."""


@dataclass(frozen=True)
class PlannedPath:
    """A planned path.

    Attributes
    ----------
    x : (m,) array or None
        The decision vector (y' on each line); None for paths outside the encoding.
    waypoints : (M, 2) array
        Global waypoints, start and target included.
    length : float
        Path length.
    clearance : float
        Minimum distance to the obstacles (and to the walls when the problem counts them);
        0 for a path that touches an obstacle.
    grid_value : float
        What the DP found on the grid before refinement (length or clearance), for reference.
    resolution : int or None
        K, the grid values per line of the DP (None for the visibility graph).
    F : (3,) array or None
        The problem's objectives (length, smoothness, safety) of ``x``; None without ``x``.
    """

    x: np.ndarray | None
    waypoints: np.ndarray
    length: float
    clearance: float
    grid_value: float = float("nan")
    resolution: int | None = None
    F: np.ndarray | None = field(default=None, repr=False)

    def safety(self, alpha: float = 1.0) -> float:
        """The safety degree exp(-alpha d) of the path."""
        return float(np.exp(-alpha * self.clearance))



def _verified(problem: PathModel, y: np.ndarray, grid_value: float, K: int) -> PlannedPath:
    cv, d = problem.collisions_and_clearance(y[None, :])
    out = problem.evaluate(y[None, :], return_as_dictionary=True)
    # the evaluator's own verdict too: the path is feasible for every algorithm using it
    if cv[0] != 0 or out["G"][0, 0] > 0:  # pragma: no cover - callers pass verified points
        raise AssertionError("internal error: a planned path collides")
    F = out["F"][0]
    return PlannedPath(x=y.copy(), waypoints=problem.waypoints(y), length=float(F[0]),
                       clearance=float(d[0]), grid_value=float(grid_value), resolution=int(K),
                       F=F)


def _check_problem(problem: object) -> PathModel:
    if not isinstance(problem, PathModel):
        raise HMOBBPSOError(f"problem must be a PathPlanning, got {type(problem).__name__}")
    return problem


def _check_resolution(resolution: int) -> int:
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) \
            or resolution < 2:
        raise HMOBBPSOError(f"resolution must be an integer >= 2, got {resolution!r}")
    return int(resolution)


def _no_encoded_path(problem: PathModel, K: int) -> NoPathError:
    name = problem.scenario.name or "the scenario"
    return NoPathError(
        f"no collision-free path of the encoding ({problem.n_lines} lines, {K} values per "
        f"line) exists on {name}; the map may be walled off, or try more lines or a finer "
        f"resolution")
