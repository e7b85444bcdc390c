"""Continuous refinement past the lattice: shortest within a homotopy class, max-min clearance."""

from __future__ import annotations

import copy

import numpy as np
from scipy.optimize import minimize

from pymoo_hmobbpso.model import PathModel
from pymoo_hmobbpso.planners.corridors import _Corridors, _corridors
from pymoo_hmobbpso.planners.lattice import _lexi_bottleneck, _window_lattice


def _encoded_length(y: np.ndarray, dx: np.ndarray) -> float:
    """Length of the encoded path with inner y' values ``y`` and x' steps ``dx``."""
    dy = np.diff(np.concatenate(([0.0], y, [0.0])))
    return float(np.sqrt(dx * dx + dy * dy).sum())


def _encoded_length_grad(y: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """Gradient of :func:`_encoded_length` with respect to ``y``."""
    dy = np.diff(np.concatenate(([0.0], y, [0.0])))
    r = dy / np.sqrt(dx * dx + dy * dy)
    return r[:-1] - r[1:]


def _refine_shortest(problem: PathModel, cor: _Corridors, y0: np.ndarray,
                     sides: np.ndarray) -> np.ndarray | None:
    """Minimum length in the homotopy class ``sides`` (a convex program), verified.

    Returns the m y' values of the best collision-free point found, or None.
    """
    dx = np.diff(problem.all_x)
    scale = max(1.0, problem.st_length)

    def f(y):
        return _encoded_length(y, dx)

    def grad(y):
        return _encoded_length_grad(y, dx)

    bounds = list(zip(problem.xl, problem.xu, strict=True))
    for margin in (1e-9, 1e-8, 1e-7, 1e-6):
        A, c = cor.linear_constraints(sides, margin * scale)
        cons = [{"type": "ineq", "fun": lambda y, A=A, c=c: A @ y - c,
                 "jac": lambda y, A=A: A}] if len(c) else []
        res = minimize(f, y0[1:-1], jac=grad, bounds=bounds, constraints=cons,
                       method="SLSQP", options={"maxiter": 500, "ftol": 1e-13})
        y = np.clip(res.x, problem.xl, problem.xu)
        cv, _ = problem.collisions_and_clearance(y[None, :])
        if cv[0] == 0:
            return y
    return None



def _refine_safest(problem: PathModel, y: np.ndarray, c: float, w: np.ndarray,
                   points: int, stop: float) -> tuple[float, np.ndarray]:
    """Bottleneck DP on local grids around y; the window halves whenever it brings no gain.

    Stops when the window is below ``stop`` (or after a bounded number of passes).
    """
    for _ in range(200):
        if w.max() <= stop:
            break
        Lw = _window_lattice(problem, y, w, points)
        cw, yw = _lexi_bottleneck(Lw, Lw.clearances())
        gain = yw is not None and cw > c + stop
        if yw is not None and cw >= c:
            c, y = cw, yw
        if not gain:
            w = w * 0.5
    return c, y


def _point_segment(v: np.ndarray, P0: np.ndarray, P1: np.ndarray):
    """Distance from points v to segments P0P1 (broadcast over the leading axes).

    Returns the distance, the parameter u of the closest point and the vector r from the
    closest point to v (all with the broadcast leading shape; r with a trailing 2).
    """
    d = P1 - P0
    den = np.maximum((d * d).sum(-1), 1e-300)
    u = np.clip(((v - P0) * d).sum(-1) / den, 0.0, 1.0)
    r = v - (P0 + u[..., None] * d)
    return np.hypot(r[..., 0], r[..., 1]), u, r


class _ClearanceModel:
    """Smooth pieces of a path's clearance, for a local continuous optimisation.

    Two convex sets that do not meet are closest at a vertex of one of them, so the
    clearance of segment s to part p is the minimum of (vertex of p to segment s) and
    (endpoint of segment s to edge of p) distances. Each piece has an analytic gradient in
    the two y' of the segment. A piece of (s, p) can only fall below ``reach`` if the
    x'-ranges of s and p are closer than ``reach``; the others are left out (exactly).
    With ``y_ref``, only pieces whose value there is at most ``reach`` are kept (a local
    model: callers re-check every result with the kernel).
    """

    def __init__(self, problem: PathModel, reach: float,
                 y_ref: np.ndarray | None = None) -> None:
        parts = problem.scenario.parts
        self.x = problem.all_x
        self.m = problem.n_lines
        vertex_seg, vertex_xy, end_seg, end_which, edge_from, edge_to = [], [], [], [], [], []
        for p in range(parts.n_parts):
            V = problem.to_local(parts.verts[p, : parts.n_verts[p]])
            lo, hi = V[:, 0].min(), V[:, 0].max()
            for s in range(self.m + 1):
                if max(lo - self.x[s + 1], self.x[s] - hi) >= reach:
                    continue
                vertex_seg.append(np.full(len(V), s))
                vertex_xy.append(V)
                for end in (0, 1):
                    end_seg.append(np.full(len(V), s))
                    end_which.append(np.full(len(V), end))
                    edge_from.append(V)
                    edge_to.append(np.roll(V, -1, axis=0))

        def cat(z, shape):
            return np.concatenate(z) if z else np.zeros(shape)

        self.vertex_seg = cat(vertex_seg, 0).astype(np.int64)
        self.vertex_xy = cat(vertex_xy, (0, 2))
        self.end_seg = cat(end_seg, 0).astype(np.int64)
        self.end_which = cat(end_which, 0).astype(np.int64)
        self.edge_from, self.edge_to = cat(edge_from, (0, 2)), cat(edge_to, (0, 2))
        # walls: distance of waypoint i to each wall = const + coef * y'_i
        self.wall_rows = None
        if problem.wall_clearance:
            x0, y0, x1, y1 = problem.scenario.bounds
            base = problem.scenario.start + problem.line_x[:, None] * problem.u
            nx, ny = problem.normal
            const = np.stack([base[:, 0] - x0, x1 - base[:, 0], base[:, 1] - y0,
                              y1 - base[:, 1]], axis=1)
            coef = np.array([nx, -nx, ny, -ny])
            self.wall_rows = (const.ravel(), np.tile(coef, self.m),
                              np.repeat(np.arange(self.m), 4))
        if y_ref is not None:
            self.__dict__.update(self.near(y_ref, reach).__dict__)

    def near(self, y_ref: np.ndarray, reach: float) -> _ClearanceModel:
        """A copy that keeps only the pieces whose value at ``y_ref`` is at most ``reach``."""
        out = copy.copy(self)
        walls, out.wall_rows = out.wall_rows, None
        near = out.pieces(y_ref)[0] <= reach
        nv = len(out.vertex_seg)
        kv, ke = near[:nv], near[nv:]
        out.vertex_seg, out.vertex_xy = out.vertex_seg[kv], out.vertex_xy[kv]
        out.end_seg, out.end_which = out.end_seg[ke], out.end_which[ke]
        out.edge_from, out.edge_to = out.edge_from[ke], out.edge_to[ke]
        out.wall_rows = walls
        return out

    def _ends(self, y_full: np.ndarray, s: np.ndarray):
        P0 = np.stack([self.x[s], y_full[s]], axis=-1)
        P1 = np.stack([self.x[s + 1], y_full[s + 1]], axis=-1)
        return P0, P1

    def pieces(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values of all pieces at the m y' and their Jacobian (pieces x m)."""
        m = self.m
        y_full = np.concatenate(([0.0], y, [0.0]))
        P0, P1 = self._ends(y_full, self.vertex_seg)
        dv, u, r = _point_segment(self.vertex_xy, P0, P1)
        dv_safe = np.maximum(dv, 1e-300)
        gv0 = -(1.0 - u) * r[:, 1] / dv_safe
        gv1 = -u * r[:, 1] / dv_safe
        Q0, Q1 = self._ends(y_full, self.end_seg)
        E = np.where(self.end_which[:, None] == 0, Q0, Q1)
        de, _, re = _point_segment(E, self.edge_from, self.edge_to)
        ge = re[:, 1] / np.maximum(de, 1e-300)
        g = np.concatenate((dv, de))
        s = np.concatenate((self.vertex_seg, self.end_seg))
        J = np.zeros((len(g), m))
        rows = np.arange(len(g))
        for col, gr in ((s - 1, np.concatenate((gv0, np.where(self.end_which == 0, ge, 0.0)))),
                        (s, np.concatenate((gv1, np.where(self.end_which == 1, ge, 0.0))))):
            ok = (col >= 0) & (col < m)  # level s is variable s - 1; S and T are fixed
            J[rows[ok], col[ok]] += gr[ok]
        if self.wall_rows is not None:
            const, coef, var = self.wall_rows
            WJ = np.zeros((len(const), m))
            WJ[np.arange(len(const)), var] = coef
            g, J = np.r_[g, const + coef * y[var]], np.vstack([J, WJ])
        return g, J


def _fixed_wall_distance(problem: PathModel) -> float:
    """Wall clearance of S and T (they cannot move); inf when walls do not count."""
    if not problem.wall_clearance:
        return np.inf
    x0, y0, x1, y1 = problem.scenario.bounds
    return float(min(min(P[0] - x0, x1 - P[0], P[1] - y0, y1 - P[1])
                     for P in (problem.scenario.start, problem.scenario.target)))


def _polish_safest(problem: PathModel, y_full: np.ndarray, c: float) -> tuple[float, np.ndarray]:
    """Maximise the minimum clearance from a near-optimal path: SLSQP on (y', t).

    The path keeps its homotopy class (the linear side constraints of _Corridors); every
    accepted point is re-measured with the evaluation kernel. Returns (clearance, y_full).
    """
    cor = _corridors(problem)
    sides = cor.sides(y_full)
    if (sides == 0).any():
        return c, y_full
    m = problem.n_lines
    scale = max(1.0, problem.st_length)
    A, b = cor.linear_constraints(sides, 1e-9 * scale)
    A = np.hstack([A, np.zeros((len(b), 1))])
    bounds = [*zip(problem.xl, problem.xu, strict=True), (0.0, _fixed_wall_distance(problem))]
    model = _ClearanceModel(problem, reach=1.5 * c + 1e-3 * scale, y_ref=y_full[1:-1])

    def fun(z):
        g, J = model.pieces(z[:m])
        return g - z[m], np.hstack([J, -np.ones((len(g), 1))])

    cons = [{"type": "ineq", "fun": lambda z: fun(z)[0], "jac": lambda z: fun(z)[1]}]
    if len(b):
        cons.append({"type": "ineq", "fun": lambda z: A @ z - b, "jac": lambda z: A})
    res = minimize(lambda z: -z[m], np.r_[y_full[1:-1], c],
                   jac=lambda z: np.r_[np.zeros(m), -1.0], bounds=bounds, constraints=cons,
                   method="SLSQP", options={"maxiter": 300, "ftol": 1e-14})
    y = np.clip(res.x[:m], problem.xl, problem.xu)
    cv, d = problem.collisions_and_clearance(y[None, :])
    if cv[0] == 0 and d[0] > c:
        return float(d[0]), np.r_[0.0, y, 0.0]
    return c, y_full


def _shorten_keeping_clearance(problem: PathModel, y_full: np.ndarray,
                               c: float) -> np.ndarray:
    """The shortest path of y_full's homotopy class whose clearance stays >= c (SLSQP).

    Returns y_full itself unless the kernel confirms a shorter point with clearance >= c.
    """
    cor = _corridors(problem)
    sides = cor.sides(y_full)
    if (sides == 0).any():
        return y_full
    scale = max(1.0, problem.st_length)
    A, b = cor.linear_constraints(sides, 1e-9 * scale)
    model = _ClearanceModel(problem, reach=1.25 * c + 1e-3 * scale, y_ref=y_full[1:-1])
    floor = c + 1e-10 * scale  # a hair above: the kernel must confirm >= c
    dx = np.diff(problem.all_x)

    def f(y):
        return _encoded_length(y, dx)

    def grad(y):
        return _encoded_length_grad(y, dx)

    cons = [{"type": "ineq", "fun": lambda y: model.pieces(y)[0] - floor,
             "jac": lambda y: model.pieces(y)[1]}]
    if len(b):
        cons.append({"type": "ineq", "fun": lambda y: A @ y - b, "jac": lambda y: A})
    res = minimize(f, y_full[1:-1], jac=grad, bounds=list(zip(problem.xl, problem.xu,
                                                              strict=True)),
                   constraints=cons, method="SLSQP", options={"maxiter": 60, "ftol": 1e-10})
    y = np.clip(res.x, problem.xl, problem.xu)
    cv, d = problem.collisions_and_clearance(y[None, :])
    if cv[0] == 0 and d[0] >= c and f(y) < f(y_full[1:-1]):
        return np.r_[0.0, y, 0.0]
    return y_full
