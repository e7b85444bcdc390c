"""The path-planning model of the paper (section III) as a vectorised pymoo Problem.

:class:`PathModel` is everything but the exact Pareto front: the planners (which compute that
front) build on it, and :class:`pymoo_hmobbpso.problem.PathPlanning` adds the front on top, so
the arrows between the model, the planners and the problem point one way.

Encoding (III.A, IV.A): a local frame with origin S, x' along S->T and y' = x' rotated by
+90 degrees; ``n_lines`` = m lines perpendicular to ST at x'_j = j |ST| / (m + 1); the
decision variable j is the y' of waypoint p_j on line j.

Objectives (all minimised): length (eq. 3), smoothness in degrees (eq. 5), safety degree
exp(-alpha d) (eq. 6). Constraint: the collision degree cv (eq. 2), the number of
(segment, obstacle) pairs that touch or cross; feasible iff cv = 0.

One evaluation: :meth:`PathModel._evaluate` -> :func:`pymoo_hmobbpso.geometry.evaluate_encoded`
(one compiled pass: waypoints, length, smoothness, collisions and clearance). The numpy
methods :meth:`length`, :meth:`smoothness` and :meth:`waypoints` compute the same values
and are kept for users and as a cross-check in the tests.
"""

from __future__ import annotations

import numpy as np
from pymoo.core.problem import Problem

from pymoo_hmobbpso.checks import check_float, check_int
from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.geometry import evaluate_encoded, path_collisions_and_clearance
from pymoo_hmobbpso.scenario import Scenario

__all__ = ["PathModel", "OBJECTIVES"]

#: Column names of ``F``, in order.
OBJECTIVES = ("length", "smoothness", "safety")


class PathModel(Problem):
    """Tri-objective robot path planning on a :class:`~pymoo_hmobbpso.Scenario`.

    Parameters
    ----------
    scenario
        The workspace.
    n_lines
        m, the number of lines perpendicular to ST (the paper divides ST into nine
        segments, so m = 8).
    alpha
        The safety degree's parameter in exp(-alpha d).
    wall_clearance
        The paper measures the clearance d to obstacles only, so the safest paths hug
        the workspace border. With True the four walls also count in d (not in cv).
    """

    def __init__(self, scenario: Scenario, n_lines: int = 8, alpha: float = 1.0,
                 wall_clearance: bool = False, **kwargs) -> None:
        if not isinstance(scenario, Scenario):
            raise HMOBBPSOError(f"scenario must be a Scenario, got {type(scenario).__name__}")
        self.scenario = scenario
        self.n_lines = check_int(n_lines, "n_lines", 1)
        self.alpha = check_float(alpha, "alpha", 0.0, low_open=True)
        self.wall_clearance = bool(wall_clearance)

        st = scenario.target - scenario.start
        self.st_length = float(np.hypot(*st))
        self.u = st / self.st_length  # x' axis
        self.normal = np.array([-self.u[1], self.u[0]])  # y' axis
        #: x' of the m lines
        self.line_x = np.arange(1, self.n_lines + 1) * self.st_length / (self.n_lines + 1)
        #: x' of all m + 2 waypoints, S and T included
        self.all_x = np.concatenate([[0.0], self.line_x, [self.st_length]])
        xl, xu = self._line_bounds()
        super().__init__(n_var=self.n_lines, n_obj=3, n_ieq_constr=1, xl=xl, xu=xu,
                         vtype=float, **kwargs)

    # ------------------------------------------------------------------ encoding
    def _line_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The y' interval of each line inside the workspace rectangle."""
        x0, y0, x1, y1 = self.scenario.bounds
        base = self.scenario.start + self.line_x[:, None] * self.u  # (m, 2) points on ST
        lo = np.full(self.n_lines, -np.inf)
        hi = np.full(self.n_lines, np.inf)
        for axis, (a, b) in enumerate(((x0, x1), (y0, y1))):
            n = self.normal[axis]
            if abs(n) < 1e-15:
                continue
            t1 = (a - base[:, axis]) / n
            t2 = (b - base[:, axis]) / n
            lo = np.maximum(lo, np.minimum(t1, t2))
            hi = np.minimum(hi, np.maximum(t1, t2))
        return lo, hi

    def to_global(self, xp: np.ndarray, yp: np.ndarray) -> np.ndarray:
        """Local (x', y') to global (x, y); broadcasts, returns shape ``(..., 2)``."""
        xp = np.asarray(xp, dtype=float)
        yp = np.asarray(yp, dtype=float)
        return (self.scenario.start + xp[..., None] * self.u + yp[..., None] * self.normal)

    def to_local(self, P: np.ndarray) -> np.ndarray:
        """Global points ``(..., 2)`` to local ``(..., 2)`` as (x', y')."""
        d = np.asarray(P, dtype=float) - self.scenario.start
        return np.stack([d @ self.u, d @ self.normal], axis=-1)

    def _rows(self, X: np.ndarray) -> tuple[np.ndarray, bool]:
        """``X`` as rows (N, m) and whether it was one 1-D vector; an error for another width."""
        X = np.asarray(X, dtype=float)
        X2 = np.atleast_2d(X)
        if X2.ndim != 2 or X2.shape[1] != self.n_lines:
            raise HMOBBPSOError(f"X must have {self.n_lines} columns (one per line), "
                                f"got shape {X.shape}")
        return X2, X.ndim == 1

    def waypoints(self, X: np.ndarray) -> np.ndarray:
        """Global waypoints S, p_1..p_m, T: shape (N, m+2, 2), or (m+2, 2) for a 1-D X."""
        X2, single = self._rows(X)
        Y = np.zeros((X2.shape[0], self.n_lines + 2))
        Y[:, 1:-1] = X2
        W = self.to_global(np.broadcast_to(self.all_x, Y.shape), Y)
        W[:, 0] = self.scenario.start  # exact endpoints, no rounding from the transform
        W[:, -1] = self.scenario.target
        return W[0] if single else W

    def local_y(self, X: np.ndarray) -> np.ndarray:
        """y' of all m + 2 waypoints (0 at S and T): shape (N, m+2)."""
        X2 = np.atleast_2d(np.asarray(X, dtype=float))
        return np.pad(X2, ((0, 0), (1, 1)))

    # ------------------------------------------------------------------ objectives
    def length(self, X: np.ndarray) -> np.ndarray:
        """Path length (eq. 3/4), computed in the local frame: shape (N,)."""
        dy = np.diff(self.local_y(X), axis=1)
        dx = np.diff(self.all_x)
        return np.sqrt(dx * dx + dy * dy).sum(axis=1)

    def smoothness(self, X: np.ndarray) -> np.ndarray:
        """Maximum deviation angle in degrees (eq. 5): max(theta_0, 180 - theta_j), (N,).

        theta_0 is the angle between p_0 p_1 and the x' axis (the robot starts facing T);
        180 - theta_j is the turn at p_j, j = 1..m. Zero-length segments turn by 0.
        """
        dy = np.diff(self.local_y(X), axis=1)  # (N, m+1)
        dx = np.broadcast_to(np.diff(self.all_x), dy.shape)
        # angle between consecutive direction vectors: atan2(|cross|, dot)
        cross = dx[:, :-1] * dy[:, 1:] - dy[:, :-1] * dx[:, 1:]
        dot = dx[:, :-1] * dx[:, 1:] + dy[:, :-1] * dy[:, 1:]
        turns = np.degrees(np.arctan2(np.abs(cross), dot))
        theta0 = np.degrees(np.arctan2(np.abs(dy[:, 0]), dx[:, 0]))
        return np.maximum(theta0, turns.max(axis=1) if turns.shape[1] else 0.0)

    @property
    def walls(self) -> tuple[float, float, float, float] | None:
        """The workspace box when the walls count in the clearance (``wall_clearance``)."""
        return self.scenario.bounds if self.wall_clearance else None

    def collisions_and_clearance(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Collision degree cv (eq. 2) and minimum clearance d of each path: two (N,) arrays."""
        W = self.waypoints(np.atleast_2d(X))
        return path_collisions_and_clearance(W, self.scenario.parts, walls=self.walls)

    def segment_collisions_and_clearance(
        self, X: np.ndarray, clearance: bool = True,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Per segment (S-p_1, ..., p_m-T) of each path: obstacles hit and clearance, as
        :meth:`collisions_and_clearance` counts them for the whole path: two (N, m + 1)
        arrays (the clearance inf when ``clearance`` is False and the segment is free)."""
        W = self.waypoints(np.atleast_2d(X))
        n = W.shape[0]
        seg = np.stack([W[:, :-1], W[:, 1:]], axis=2).reshape(-1, 2, 2)
        cv, d = path_collisions_and_clearance(seg, self.scenario.parts, walls=self.walls,
                                              clearance=clearance)
        return cv.reshape(n, -1), d.reshape(n, -1)

    def check_X(self, X: np.ndarray) -> np.ndarray:
        """``X`` as a finite float array of shape (N, n_lines), else :class:`HMOBBPSOError`.

        Checked here, not only by pymoo's ``assert`` (gone under ``python -O``): the compiled
        kernel trusts the shape, and a non-finite y' must never come out feasible.
        """
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != self.n_lines:
            raise HMOBBPSOError(f"X must have shape (N, {self.n_lines}), one column per line, "
                                f"got {X.shape}")
        finite = np.isfinite(X)
        if not finite.all():
            row = int(np.flatnonzero(~finite.all(axis=1))[0])
            raise HMOBBPSOError(f"X must be finite; row {row} is {X[row].tolist()}")
        return X

    def _evaluate(self, x, out, *args, **kwargs):
        sc = self.scenario
        x = self.check_X(x)
        F, cv = evaluate_encoded(x, self.all_x, sc.start, sc.target, self.u, self.normal,
                                 self.alpha, sc.parts,
                                 walls=sc.bounds if self.wall_clearance else None)
        out["F"] = F
        out["G"] = cv[:, None].astype(float)

    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.scenario.name or 'scenario'!s}, "
                f"n_lines={self.n_lines}, alpha={self.alpha}, "
                f"wall_clearance={self.wall_clearance})")
