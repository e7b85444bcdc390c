"""Exact reference planners: the best paths the encoding can express, and the true shortest path.

Three questions a user of a heuristic planner asks, answered exactly:

* :func:`shortest_encoded_path` -- the shortest collision-free path among all paths the
  :class:`~pymoo_hmobbpso.PathPlanning` encoding can express (same lines, same bounds, same
  collision rule). Dynamic programming over the m lines, each discretised into K values,
  is exact on the grid because the length is a sum of per-segment costs and feasibility is
  per segment; a convex refinement then removes the grid (see below).
* :func:`safest_encoded_path` -- the largest achievable minimum clearance (the best safety
  degree exp(-alpha d)), by a bottleneck (max-min) DP, refined on shrinking local grids
  and by a continuous max-min polish.
* :func:`tradeoff_encoded_paths` -- grid paths along the length-clearance trade-off.
* :func:`shortest_path` -- the shortest path with no encoding restriction: a visibility
  graph over the obstacle corners and Dijkstra. The physical lower bound on length.

:class:`PlannerSampling` seeds part of an initial population with these paths (a pymoo
``Sampling``, usable by every algorithm that takes ``sampling=``).

Touching. The evaluator counts a segment that comes within ``TOUCH_TOL`` of an obstacle as
a collision, so shortest paths are *infima*: they touch obstacle corners and are never
attained. :func:`shortest_path` treats obstacles as open sets (touching allowed), so its
length is a valid lower bound for every collision-free path. The encoded paths are
attained: the refinement keeps a small positive margin and every returned path is
verified collision-free by the evaluation kernel.
"""

from __future__ import annotations

import warnings
import weakref
from dataclasses import dataclass, field

import numpy as np
import shapely
from pymoo.core.sampling import Sampling
from pymoo.operators.sampling.rnd import FloatRandomSampling
from scipy.optimize import minimize
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import Polygon

from pymoo_hmobbpso.geometry import path_collisions_and_clearance
from pymoo_hmobbpso.problem import PathPlanning
from pymoo_hmobbpso.scenario import Scenario

__all__ = [
    "DEFAULT_RESOLUTION",
    "NoPathError",
    "PlannedPath",
    "PlannerSampling",
    "PlannerSeedingWarning",
    "resolve_sampling",
    "safest_encoded_path",
    "shortest_encoded_path",
    "shortest_path",
    "tradeoff_encoded_paths",
]

#: Default number K of grid values per line for the DP (the result is refined past the grid).
DEFAULT_RESOLUTION = 400


class NoPathError(ValueError):
    """No collision-free path exists (within the encoding, or at all)."""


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


# ============================================================== exact side tests
class _Corridors:
    """Per (stage, convex part) the checkpoints that decide a segment's side of the part.

    In the local frame a segment between lines x'_s and x'_{s+1} is a linear function of x';
    it misses a convex part iff it stays above the part's upper chain (or below its lower
    chain) on their x'-overlap. The chains are piecewise linear, so checking the part's
    vertices inside the overlap and the overlap's two ends is exact, and each check is
    linear in (y'_s, y'_{s+1}). Groups (one per overlapping (stage, part) pair) are stored
    stage by stage; checkpoints of a group are contiguous.
    """

    def __init__(self, problem: PathPlanning) -> None:
        parts = problem.scenario.parts
        xs = problem.all_x
        local = [problem.to_local(parts.verts[p, : parts.n_verts[p]])
                 for p in range(parts.n_parts)]
        seg, grp, ts, lo, hi = [], [], [], [], []
        self.stage_groups: list[list[int]] = []
        g = 0
        for s in range(len(xs) - 1):
            a, b = xs[s], xs[s + 1]
            groups = []
            for V in local:
                pmin, pmax = V[:, 0].min(), V[:, 0].max()
                if pmax < a or pmin > b:
                    continue
                t = V[(V[:, 0] >= a) & (V[:, 0] <= b), 0]
                t = np.unique(np.concatenate([t, [c for c in (a, b) if pmin <= c <= pmax]]))
                lo_t, hi_t = _sections(V, np.roll(V, -1, axis=0), t)
                seg.append(np.full(len(t), s))
                grp.append(np.full(len(t), g))
                ts.append(t)
                lo.append(lo_t)
                hi.append(hi_t)
                groups.append(g)
                g += 1
            self.stage_groups.append(groups)
        self.n_groups = g
        self.m = problem.n_lines

        def cat(z, dt):
            return np.concatenate(z).astype(dt) if z else np.zeros(0, dtype=dt)

        self.seg = cat(seg, np.int64)
        self.grp = cat(grp, np.int64)
        self.t = cat(ts, float)
        self.lo = cat(lo, float)
        self.hi = cat(hi, float)
        a, b = xs[self.seg], xs[self.seg + 1]
        self.wb = (self.t - a) / (b - a)  # weight of y'_{s+1}
        self.wa = 1.0 - self.wb  # weight of y'_s
        bounds = np.flatnonzero(np.r_[True, self.grp[1:] != self.grp[:-1], True])
        self.starts, self.ends = bounds[:-1], bounds[1:]

    def feasible(self, s: int, y1: np.ndarray, y2: np.ndarray) -> np.ndarray:
        """Which segments of stage s from y'_s in y1 to y'_{s+1} in y2 miss every part.

        Returns an (len(y1), len(y2)) boolean matrix; O((n1 + n2) * checkpoints) work plus
        one n1 x n2 comparison per part, no Python loop over pairs.
        """
        ok = np.ones((len(y1), len(y2)), dtype=bool)
        Y1 = y1[:, None]
        for g in self.stage_groups[s]:
            sl = slice(self.starts[g], self.ends[g])
            wa, wb, lo, hi = self.wa[sl], self.wb[sl], self.lo[sl], self.hi[sl]
            z = wb > 0
            # above: wa*y1 + wb*y2 > hi at every checkpoint; below: < lo
            if z.any():
                up = ((hi[z] - wa[z] * Y1) / wb[z]).max(axis=1)
                dn = ((lo[z] - wa[z] * Y1) / wb[z]).min(axis=1)
            else:
                up = np.full(len(y1), -np.inf)
                dn = np.full(len(y1), np.inf)
            if (~z).any():  # checkpoints on the source line: y1 alone decides
                up = np.where((Y1 > hi[~z]).all(axis=1), up, np.inf)
                dn = np.where((Y1 < lo[~z]).all(axis=1), dn, -np.inf)
            ok &= (y2[None, :] > up[:, None]) | (y2[None, :] < dn[:, None])
        return ok

    def y_at(self, y_full: np.ndarray) -> np.ndarray:
        """y' of the path at every checkpoint; y_full has the m + 2 levels."""
        return self.wa * y_full[self.seg] + self.wb * y_full[self.seg + 1]

    def sides(self, y_full: np.ndarray) -> np.ndarray:
        """Per group +1 (path above the part), -1 (below) or 0 (touches or crosses)."""
        if not self.n_groups:
            return np.zeros(0, dtype=np.int64)
        yc = self.y_at(y_full)
        above = np.logical_and.reduceat(yc > self.hi, self.starts)
        below = np.logical_and.reduceat(yc < self.lo, self.starts)
        return above.astype(np.int64) - below.astype(np.int64)

    def linear_constraints(self, sides: np.ndarray,
                           margin: float) -> tuple[np.ndarray, np.ndarray]:
        """A, c with A @ y - c >= 0 for the m free y' (side fixed per group, gap >= margin)."""
        sg = sides[self.grp].astype(float)
        bound = np.where(sg > 0, self.hi, self.lo)
        A = np.zeros((len(self.t), self.m))
        rows = np.arange(len(self.t))
        # level s is decision variable s - 1; levels 0 and m + 1 are fixed at y' = 0
        for w, lev in ((self.wa, self.seg), (self.wb, self.seg + 1)):
            inner = (lev >= 1) & (lev <= self.m)
            A[rows[inner], lev[inner] - 1] += (sg * w)[inner]
        c = sg * bound + margin
        return A, c


def _sections(E0: np.ndarray, E1: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertical section [lo, hi] of a convex polygon (edges E0->E1, local frame) at each t."""
    x0, y0, x1, y1 = E0[:, 0], E0[:, 1], E1[:, 0], E1[:, 1]
    tt = t[:, None]
    inside = (tt >= np.minimum(x0, x1)) & (tt <= np.maximum(x0, x1))
    dx = x1 - x0
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(dx != 0, (tt - x0) / dx, 0.0)
    ya = np.where(dx != 0, y0 + u * (y1 - y0), y0)  # vertical edge: both ends
    yb = np.where(dx != 0, ya, y1)
    lo = np.min(np.where(inside, np.minimum(ya, yb), np.inf), axis=1)
    hi = np.max(np.where(inside, np.maximum(ya, yb), -np.inf), axis=1)
    return lo, hi


_CORRIDORS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _corridors(problem: PathPlanning) -> _Corridors:
    try:
        return _CORRIDORS[problem]
    except (KeyError, TypeError):
        cor = _Corridors(problem)
        try:
            _CORRIDORS[problem] = cor
        except TypeError:  # pragma: no cover - unhashable problem
            pass
        return cor


# ============================================================== lattice of the encoding
class _Lattice:
    """The encoding's levels (S, the m lines, T), each with a set of y' values.

    Level 0 is S and level m+1 is T (one value, y' = 0). Stage s joins level s to s+1.
    """

    def __init__(self, problem: PathPlanning, Y: list[np.ndarray]) -> None:
        self.problem = problem
        self.Y = Y  # m + 2 arrays of y'
        self.x = problem.all_x
        self.walls = problem.scenario.bounds if problem.wall_clearance else None
        self.parts = problem.scenario.parts
        self.cor = _corridors(problem)

    @classmethod
    def uniform(cls, problem: PathPlanning, K: int) -> _Lattice:
        """K evenly spaced values on each line, both ends of its range included."""
        Y = [np.zeros(1)]
        Y += [np.linspace(lo, hi, K) for lo, hi in zip(problem.xl, problem.xu, strict=True)]
        Y.append(np.zeros(1))
        return cls(problem, Y)

    @property
    def n_stages(self) -> int:
        return len(self.Y) - 1

    def points(self, s: int) -> np.ndarray:
        """Global points of level s: (n_s, 2)."""
        return self.problem.to_global(np.full(self.Y[s].shape, self.x[s]), self.Y[s])

    def lengths(self, s: int) -> np.ndarray:
        """Segment lengths of stage s: (n_s, n_{s+1})."""
        dx = self.x[s + 1] - self.x[s]
        dy = self.Y[s + 1][None, :] - self.Y[s][:, None]
        return np.sqrt(dx * dx + dy * dy)

    def feasibility(self) -> list[np.ndarray]:
        """Per stage the (n_s, n_{s+1}) mask of segments that miss every obstacle part."""
        return [self.cor.feasible(s, self.Y[s], self.Y[s + 1]) for s in range(self.n_stages)]

    def clearances(self, ok: list[np.ndarray] | None = None) -> list[np.ndarray]:
        """Per stage the (n_s, n_{s+1}) segment clearances (kernel; 0 where it collides).

        Only pairs in ``ok`` (default: the feasibility masks) are measured. The walls count
        (at the waypoints, as in the evaluator) when the problem's ``wall_clearance`` is set.
        """
        ok = self.feasibility() if ok is None else ok
        out = []
        for s in range(self.n_stages):
            r, c = np.nonzero(ok[s])
            M = np.zeros(ok[s].shape)
            if len(r):
                W = np.stack([self.points(s)[r], self.points(s + 1)[c]], axis=1)
                cv, d = path_collisions_and_clearance(W, self.parts, walls=self.walls)
                M[r, c] = np.where(cv == 0, d, 0.0)
            out.append(M)
        return out


def _segment_hits(problem: PathPlanning, y_full: np.ndarray) -> np.ndarray:
    """Kernel check of each segment of one path: (m + 1,) bool, True where it collides."""
    W = problem.waypoints(y_full[1:-1])
    cv, _ = path_collisions_and_clearance(np.stack([W[:-1], W[1:]], axis=1),
                                          problem.scenario.parts, clearance=False)
    return cv > 0


def _shortest_dp(L: _Lattice, ok: list[np.ndarray]):
    """Min-length DP on feasibility masks ``ok`` (one per stage).

    Returns forward costs, predecessors, backward costs and successors (lists per level).
    """
    n = L.n_stages
    fc = [np.zeros(1)]
    pred = [np.zeros(1, dtype=np.int64)]
    for s in range(n):
        C = np.where(ok[s], fc[s][:, None] + L.lengths(s), np.inf)
        j = np.argmin(C, axis=0)
        pred.append(j)
        fc.append(C[j, np.arange(C.shape[1])])
    bc = [None] * (n + 1)
    succ = [None] * (n + 1)
    bc[n] = np.zeros(1)
    succ[n] = np.zeros(1, dtype=np.int64)
    for s in range(n - 1, -1, -1):
        C = np.where(ok[s], L.lengths(s) + bc[s + 1][None, :], np.inf)
        k = np.argmin(C, axis=1)
        succ[s] = k
        bc[s] = C[np.arange(C.shape[0]), k]
    return fc, pred, bc, succ


def _verified_dp(L: _Lattice, ok: list[np.ndarray]):
    """Shortest DP whose optimal path is re-checked with the kernel (touching rule).

    The side test is strict but has no distance tolerance; a grid segment within
    ``TOUCH_TOL`` of a corner is removed and the DP repeated. Returns the DP tables and the
    optimal path's node indices, or None for the path when none exists.
    """
    for _ in range(100):
        tables = _shortest_dp(L, ok)
        if not np.isfinite(tables[0][-1][0]):
            return tables, None
        idx = _path_through(tables[1], tables[3], L.n_stages, 0)
        bad = np.flatnonzero(_segment_hits(L.problem, _y_of(L, idx)))
        if not len(bad):
            return tables, idx
        for s in bad:
            ok[s][idx[s], idx[s + 1]] = False
    raise RuntimeError("internal error: grid DP does not settle")  # pragma: no cover


def _path_through(pred, succ, s: int, k: int) -> np.ndarray:
    """Node indices (one per level) of the best path through node k of level s."""
    n = len(pred) - 1
    idx = np.zeros(n + 1, dtype=np.int64)
    idx[s] = k
    for t in range(s, 0, -1):
        idx[t - 1] = pred[t][idx[t]]
    for t in range(s, n):
        idx[t + 1] = succ[t][idx[t]]
    return idx


def _bottleneck_dp(L: _Lattice, C: list[np.ndarray]) -> float:
    """Largest achievable min segment value from S to T (0 if none is positive)."""
    v = np.full(1, np.inf)
    for s in range(L.n_stages):
        v = np.minimum(v[:, None], C[s]).max(axis=0)
    return float(v[0])


def _y_of(L: _Lattice, idx: np.ndarray) -> np.ndarray:
    return np.array([L.Y[s][k] for s, k in enumerate(idx)])


# ============================================================== homotopy refinement
def _encoded_length(y: np.ndarray, dx: np.ndarray) -> float:
    """Length of the encoded path with inner y' values ``y`` and x' steps ``dx``."""
    dy = np.diff(np.r_[0.0, y, 0.0])
    return float(np.sqrt(dx * dx + dy * dy).sum())


def _encoded_length_grad(y: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """Gradient of :func:`_encoded_length` with respect to ``y``."""
    dy = np.diff(np.r_[0.0, y, 0.0])
    r = dy / np.sqrt(dx * dx + dy * dy)
    return r[:-1] - r[1:]


def _refine_shortest(problem: PathPlanning, cor: _Corridors, y0: np.ndarray,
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


def _verified(problem: PathPlanning, y: np.ndarray, grid_value: float, K: int) -> PlannedPath:
    cv, d = problem.collisions_and_clearance(y[None, :])
    out = problem.evaluate(y[None, :], return_as_dictionary=True)
    # the evaluator's own verdict too: the path is feasible for every algorithm using it
    if cv[0] != 0 or out["G"][0, 0] > 0:  # pragma: no cover - callers pass verified points
        raise AssertionError("internal error: a planned path collides")
    F = out["F"][0]
    return PlannedPath(x=y.copy(), waypoints=problem.waypoints(y), length=float(F[0]),
                       clearance=float(d[0]), grid_value=float(grid_value), resolution=int(K),
                       F=F)


def _check_problem(problem: object) -> PathPlanning:
    if not isinstance(problem, PathPlanning):
        raise TypeError(f"problem must be a PathPlanning, got {type(problem).__name__}")
    return problem


def _check_resolution(resolution: int) -> int:
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) \
            or resolution < 2:
        raise ValueError(f"resolution must be an integer >= 2, got {resolution!r}")
    return int(resolution)


def _no_encoded_path(problem: PathPlanning, K: int) -> NoPathError:
    name = problem.scenario.name or "the scenario"
    return NoPathError(
        f"no collision-free path of the encoding ({problem.n_lines} lines, {K} values per "
        f"line) exists on {name}; the map may be walled off, or try more lines or a finer "
        f"resolution")


def _uniform_grid(problem: PathPlanning, resolution: int):
    """The checked problem and K, its uniform lattice, feasibility masks and clearances.

    The common start of the clearance planners (:func:`safest_encoded_path`,
    :func:`tradeoff_encoded_paths`): returns (problem, K, lattice, ok, C).
    """
    problem = _check_problem(problem)
    K = _check_resolution(resolution)
    L = _Lattice.uniform(problem, K)
    ok = L.feasibility()
    return problem, K, L, ok, L.clearances(ok)


# ============================================================== public: shortest encoded
def shortest_encoded_path(problem: PathPlanning, resolution: int = DEFAULT_RESOLUTION,
                          refine: bool = True, max_classes: int = 8,
                          window: float = 0.02) -> PlannedPath:
    """The shortest collision-free path the encoding can express.

    DP over the m lines, each discretised into ``resolution`` values (exact on that grid).
    With ``refine`` every distinct homotopy class (which side of each obstacle part each
    segment passes) among the grid paths within ``window`` (relative) of the grid optimum,
    at most ``max_classes`` of them, is solved as a convex program (min length subject to
    linear side constraints with a tiny margin, scipy SLSQP) and verified by the
    evaluation kernel; the shortest verified point wins. The result then does not depend
    on the grid, as long as the grid finds the optimal class.

    Raises :class:`NoPathError` when no grid path is collision-free.
    """
    problem = _check_problem(problem)
    K = _check_resolution(resolution)
    L = _Lattice.uniform(problem, K)
    (fc, pred, bc, succ), idx = _verified_dp(L, L.feasibility())
    if idx is None:
        raise _no_encoded_path(problem, K)
    best = float(fc[-1][0])
    y_grid = _y_of(L, idx)
    if not refine:
        return _verified(problem, y_grid[1:-1], best, K)

    # candidate classes: best grid paths through every node within the window
    cands = [y_grid]
    for s in range(1, L.n_stages):
        through = fc[s] + bc[s]
        for k in np.flatnonzero(through <= best * (1.0 + window)):
            cands.append(_y_of(L, _path_through(pred, succ, s, int(k))))
    cands.sort(key=lambda y: problem.length(y[None, 1:-1])[0])
    cor = L.cor
    seen: set[bytes] = set()
    best_y, best_len = y_grid[1:-1], best
    for y in cands:
        sides = cor.sides(y)
        key = sides.tobytes()
        if key in seen or (sides == 0).any():
            continue
        seen.add(key)
        yr = _refine_shortest(problem, cor, y, sides)
        if yr is not None:
            ln = float(problem.length(yr[None, :])[0])
            if ln < best_len:
                best_y, best_len = yr, ln
        if len(seen) >= max_classes:
            break
    return _verified(problem, best_y, best, K)


# ============================================================== public: safest encoded
def _lexi_bottleneck(L: _Lattice, C: list[np.ndarray], ok: list[np.ndarray] | None = None,
                     floor: float | None = None):
    """Max-min clearance path, shortest among those; or the shortest with clearance >= floor.

    When the best clearance is 0 (e.g. every path has a waypoint on a counted wall), the
    shortest collision-free path of the masks ``ok`` is returned instead.
    Returns (clearance value, y of the m + 2 levels) or (0, None) if no path exists.
    """
    c = _bottleneck_dp(L, C) if floor is None else floor
    if c <= 0:
        if ok is None:
            return 0.0, None
        _, idx = _verified_dp(L, [o.copy() for o in ok])
        return 0.0, (None if idx is None else _y_of(L, idx))
    fc, pred, bc, succ = _shortest_dp(L, [M >= c for M in C])
    if not np.isfinite(fc[-1][0]):
        return 0.0, None
    return c, _y_of(L, _path_through(pred, succ, L.n_stages, 0))


def _window_lattice(problem: PathPlanning, y: np.ndarray, w: np.ndarray, n: int) -> _Lattice:
    Y = [np.zeros(1)]
    for i in range(problem.n_lines):
        v = y[i + 1] + np.linspace(-w[i], w[i], n)
        v = np.unique(np.clip(np.r_[v, y[i + 1]], problem.xl[i], problem.xu[i]))
        Y.append(v)
    Y.append(np.zeros(1))
    return _Lattice(problem, Y)


def _bottleneck_tables(L: _Lattice, C: list[np.ndarray]):
    """Forward/backward max-min tables: per level the best bottleneck to and from each node."""
    n = L.n_stages
    fv, pred = [np.full(1, np.inf)], [np.zeros(1, dtype=np.int64)]
    for s in range(n):
        V = np.minimum(fv[s][:, None], C[s])
        j = np.argmax(V, axis=0)
        pred.append(j)
        fv.append(V[j, np.arange(V.shape[1])])
    bv, succ = [None] * (n + 1), [None] * (n + 1)
    bv[n], succ[n] = np.full(1, np.inf), np.zeros(1, dtype=np.int64)
    for s in range(n - 1, -1, -1):
        V = np.minimum(C[s], bv[s + 1][None, :])
        k = np.argmax(V, axis=1)
        succ[s] = k
        bv[s] = V[np.arange(V.shape[0]), k]
    return fv, pred, bv, succ


def _refine_safest(problem: PathPlanning, y: np.ndarray, c: float, w: np.ndarray,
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

    def __init__(self, problem: PathPlanning, reach: float,
                 y_ref: np.ndarray | None = None) -> None:
        parts = problem.scenario.parts
        self.x = problem.all_x
        self.m = problem.n_lines
        sv, vv, se, ee, e0, e1 = [], [], [], [], [], []
        for p in range(parts.n_parts):
            V = problem.to_local(parts.verts[p, : parts.n_verts[p]])
            lo, hi = V[:, 0].min(), V[:, 0].max()
            for s in range(self.m + 1):
                if max(lo - self.x[s + 1], self.x[s] - hi) >= reach:
                    continue
                sv.append(np.full(len(V), s))
                vv.append(V)
                for end in (0, 1):
                    se.append(np.full(len(V), s))
                    ee.append(np.full(len(V), end))
                    e0.append(V)
                    e1.append(np.roll(V, -1, axis=0))

        def cat(z, shape):
            return np.concatenate(z) if z else np.zeros(shape)

        self.sv, self.vv = cat(sv, 0).astype(np.int64), cat(vv, (0, 2))
        self.se, self.ee = cat(se, 0).astype(np.int64), cat(ee, 0).astype(np.int64)
        self.e0, self.e1 = cat(e0, (0, 2)), cat(e1, (0, 2))
        if y_ref is not None:
            self.wall_rows = None
            near = self.pieces(y_ref)[0] <= reach
            nv = len(self.sv)
            kv, ke = near[:nv], near[nv:]
            self.sv, self.vv = self.sv[kv], self.vv[kv]
            self.se, self.ee, self.e0, self.e1 = (self.se[ke], self.ee[ke], self.e0[ke],
                                                  self.e1[ke])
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

    def _ends(self, y_full: np.ndarray, s: np.ndarray):
        P0 = np.stack([self.x[s], y_full[s]], axis=-1)
        P1 = np.stack([self.x[s + 1], y_full[s + 1]], axis=-1)
        return P0, P1

    def pieces(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values of all pieces at the m y' and their Jacobian (pieces x m)."""
        m = self.m
        y_full = np.r_[0.0, y, 0.0]
        P0, P1 = self._ends(y_full, self.sv)
        dv, u, r = _point_segment(self.vv, P0, P1)
        dv_safe = np.maximum(dv, 1e-300)
        gv0 = -(1.0 - u) * r[:, 1] / dv_safe
        gv1 = -u * r[:, 1] / dv_safe
        Q0, Q1 = self._ends(y_full, self.se)
        E = np.where(self.ee[:, None] == 0, Q0, Q1)
        de, _, re = _point_segment(E, self.e0, self.e1)
        ge = re[:, 1] / np.maximum(de, 1e-300)
        g = np.r_[dv, de]
        s = np.r_[self.sv, self.se]
        J = np.zeros((len(g), m))
        rows = np.arange(len(g))
        for col, gr in ((s - 1, np.r_[gv0, np.where(self.ee == 0, ge, 0.0)]),
                        (s, np.r_[gv1, np.where(self.ee == 1, ge, 0.0)])):
            ok = (col >= 0) & (col < m)  # level s is variable s - 1; S and T are fixed
            J[rows[ok], col[ok]] += gr[ok]
        if self.wall_rows is not None:
            const, coef, var = self.wall_rows
            WJ = np.zeros((len(const), m))
            WJ[np.arange(len(const)), var] = coef
            g, J = np.r_[g, const + coef * y[var]], np.vstack([J, WJ])
        return g, J


def _fixed_wall_distance(problem: PathPlanning) -> float:
    """Wall clearance of S and T (they cannot move); inf when walls do not count."""
    if not problem.wall_clearance:
        return np.inf
    x0, y0, x1, y1 = problem.scenario.bounds
    return float(min(min(P[0] - x0, x1 - P[0], P[1] - y0, y1 - P[1])
                     for P in (problem.scenario.start, problem.scenario.target)))


def _polish_safest(problem: PathPlanning, y_full: np.ndarray, c: float) -> tuple[float, np.ndarray]:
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


def _shorten_keeping_clearance(problem: PathPlanning, y_full: np.ndarray,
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


def safest_encoded_path(problem: PathPlanning, resolution: int = 120, refine: bool = True,
                        max_classes: int = 4, refine_points: int = 11,
                        tol: float = 1e-3) -> PlannedPath:
    """The encoded path with the largest minimum clearance (best safety degree).

    A bottleneck DP over the m lines (``resolution`` values each) maximises the minimum
    segment clearance; among the paths that reach it, the shortest is returned. With
    ``refine``, the best grid paths of up to ``max_classes`` distinct homotopy classes whose
    bottleneck is within one grid spacing of the grid optimum (rounding a path to the grid
    costs at most half a spacing of clearance) are each improved: the same DP on local
    grids of ``refine_points`` values per line (the window halves whenever it brings no
    gain, down to ``tol`` times |ST|), then a continuous max-min polish (SLSQP on the
    smooth pieces of the clearance, the class kept by linear side constraints). The best
    clearance wins, and among the classes that reach it the path is shortened (SLSQP,
    clearance kept). The clearance is not concave in the path, so the polish is local: the
    result is a lower bound on the true maximum that matches it whenever the optimal
    class is among the candidates (in practice, when the grid resolves the map).

    The walls count in the clearance only if the problem's ``wall_clearance`` is True;
    otherwise the safest path typically runs along the workspace border.

    Raises :class:`NoPathError` when no grid path is collision-free.
    """
    problem, K, L, ok, C = _uniform_grid(problem, resolution)
    c, y = _lexi_bottleneck(L, C, ok)
    if y is None:
        raise _no_encoded_path(problem, K)
    grid_c = c
    if refine and c > 0:
        h = (problem.xu - problem.xl) / (K - 1)
        stop = tol * problem.st_length
        fv, pred, bv, succ = _bottleneck_tables(L, C)
        cands = [(c, y)]
        for s in range(1, L.n_stages):
            through = np.minimum(fv[s], bv[s])
            for k in np.flatnonzero(through >= c - h.max()):
                cands.append((float(through[k]), _y_of(L, _path_through(pred, succ, s, int(k)))))
        cands.sort(key=lambda cy: -cy[0])
        seen: set[bytes] = set()
        done: list[tuple[float, np.ndarray]] = []
        for cc, yc in cands:
            key = L.cor.sides(yc).tobytes()
            if key in seen:
                continue
            seen.add(key)
            cr, yr = _refine_safest(problem, yc, cc, 2.0 * h, refine_points, stop)
            done.append(_polish_safest(problem, yr, cr))
            if len(seen) >= max_classes:
                break
        c = max(cr for cr, _ in done)
        # the shortest of the classes that reach the best clearance
        tie = c - 1e-9 * max(1.0, problem.st_length)
        ys = [_shorten_keeping_clearance(problem, yr, min(cr, c)) for cr, yr in done if cr >= tie]
        y = min(ys, key=lambda yy: problem.length(yy[None, 1:-1])[0])
    return _verified(problem, y[1:-1], grid_c, K)


def tradeoff_encoded_paths(problem: PathPlanning, n: int = 8,
                           resolution: int = 120) -> list[PlannedPath]:
    """Grid paths along the length-clearance trade-off, from the shortest to the safest.

    For n clearance levels evenly spaced between the grid-shortest path's clearance and the
    grid-safest one, the shortest grid path whose every segment keeps that clearance: the
    exact (length, clearance) Pareto front of the grid, sampled. Duplicates are dropped.
    Raises :class:`NoPathError` when no grid path is collision-free.
    """
    problem, K, L, ok, C = _uniform_grid(problem, resolution)
    c_max = _bottleneck_dp(L, C)
    _, idx = _verified_dp(L, [o.copy() for o in ok])
    if idx is None:
        raise _no_encoded_path(problem, K)
    y0 = _y_of(L, idx)
    _, d0 = problem.collisions_and_clearance(y0[None, 1:-1])
    out: list[PlannedPath] = []
    seen: set[bytes] = set()
    for level in np.linspace(float(d0[0]), c_max, max(int(n), 1)):
        _, y = _lexi_bottleneck(L, C, ok, floor=min(level, c_max))
        if y is None or y.tobytes() in seen:
            continue
        seen.add(y.tobytes())
        out.append(_verified(problem, y[1:-1], level, K))
    return out


# ============================================================== public: visibility graph
def _corner_nodes(polys: list[Polygon], bounds) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Convex corners of the obstacle union inside the box: points, previous and next vertex.

    Rings are oriented with the obstacle on the left (exterior CCW, holes CW); a left turn
    is a convex corner of the obstacle, the only places a shortest path can bend.
    """
    P, Pp, Pn = [], [], []
    for poly in polys:
        poly = shapely.orient_polygons(poly, exterior_cw=False)
        for ring in [poly.exterior, *poly.interiors]:
            v = np.asarray(ring.coords)[:-1]
            prv, nxt = np.roll(v, 1, axis=0), np.roll(v, -1, axis=0)
            e1, e2 = v - prv, nxt - v
            convex = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] > 0
            x0, y0, x1, y1 = bounds
            inbox = (v[:, 0] >= x0) & (v[:, 0] <= x1) & (v[:, 1] >= y0) & (v[:, 1] <= y1)
            keep = convex & inbox
            P.append(v[keep])
            Pp.append(prv[keep])
            Pn.append(nxt[keep])
    if not P:
        z = np.zeros((0, 2))
        return z, z, z
    return np.concatenate(P), np.concatenate(Pp), np.concatenate(Pn)


def shortest_path(scenario: Scenario) -> PlannedPath:
    """The true shortest collision-free path from start to target (no encoding restriction).

    Reduced visibility graph: nodes are S, T and the convex corners of the union of the
    effective (radius-inflated) obstacles inside the workspace; edges are the segments
    tangent to the obstacles at both corner ends that do not enter any obstacle's interior
    (shapely's exact predicates); Dijkstra (scipy) on it. Touching is allowed here, so the
    length is the infimum of collision-free path lengths: a valid lower bound for every
    planner, attained by no path the evaluator accepts when the optimum touches a corner.
    ``x`` is None; ``clearance`` is measured on the returned polyline (usually 0). A
    :class:`PathPlanning` is accepted in place of its scenario.

    Raises :class:`NoPathError` when start and target are not connected.
    """
    if isinstance(scenario, PathPlanning):
        scenario = scenario.scenario
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    union = shapely.union_all(scenario.effective_polygons)
    polys = [g for g in shapely.get_parts(union) if isinstance(g, Polygon) and not g.is_empty]
    C, Cp, Cn = _corner_nodes(polys, scenario.bounds)
    pts = np.vstack([scenario.start, scenario.target, C])
    n = len(pts)
    i, j = np.triu_indices(n, k=1)
    d = pts[j] - pts[i]

    def tangent(at: np.ndarray, other: np.ndarray, sign: float) -> np.ndarray:
        ok = at < 2  # S and T: no condition
        c = at[~ok] - 2
        dd = sign * d[~ok]
        a = Cp[c] - C[c]
        b = Cn[c] - C[c]
        ca = dd[:, 0] * a[:, 1] - dd[:, 1] * a[:, 0]
        cb = dd[:, 0] * b[:, 1] - dd[:, 1] * b[:, 0]
        ok = ok.copy()
        ok[~ok] = ca * cb >= 0
        return ok

    keep = tangent(i, j, 1.0) & tangent(j, i, -1.0) & (np.hypot(d[:, 0], d[:, 1]) > 0)
    i, j = i[keep], j[keep]
    lines = shapely.linestrings(np.stack([pts[i], pts[j]], axis=1))
    if polys:
        tree = shapely.STRtree(polys)
        li, pi = tree.query(lines, predicate="intersects")
        enters = ~shapely.relate_pattern(lines[li], np.asarray(polys, dtype=object)[pi],
                                         "F********")
        blocked = np.zeros(len(lines), dtype=bool)
        blocked[li[enters]] = True
    else:
        blocked = np.zeros(len(lines), dtype=bool)
    i, j = i[~blocked], j[~blocked]
    w = np.hypot(*(pts[j] - pts[i]).T)
    G = coo_matrix((w, (i, j)), shape=(n, n)).tocsr()
    dist, pred = dijkstra(G, directed=False, indices=0, return_predecessors=True)
    if not np.isfinite(dist[1]):
        raise NoPathError(
            f"start and target of {scenario.name or 'the scenario'} are not connected: every "
            f"path is blocked by obstacles")
    order = [1]
    while order[-1] != 0:
        order.append(int(pred[order[-1]]))
    W = pts[order[::-1]]
    W[0], W[-1] = scenario.start, scenario.target
    _, clr = path_collisions_and_clearance(W[None], scenario.parts)
    return PlannedPath(x=None, waypoints=W, length=float(dist[1]), clearance=float(clr[0]),
                       grid_value=float(dist[1]), resolution=None)


# ============================================================== seeding
_SEED_CACHE: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}


class PlannerSampling(Sampling):
    """Initial population seeded with the exact planners' paths; the rest random.

    The first rows are the shortest encoded path, the safest encoded path and trade-off
    paths between them (the shortest grid path keeping each of a ladder of clearance
    levels, see :func:`tradeoff_encoded_paths`); together ``n_seeds`` rows (a count, or a
    fraction of the population when a float < 1). The remaining rows are uniform in the
    bounds, drawn from the ``random_state`` pymoo passes, so a seeded run is reproducible.
    Planner results are cached per (scenario, encoding, resolution). On a map where no
    encoded path is collision-free every row is random (with a
    :class:`PlannerSeedingWarning`).

    Works with any pymoo algorithm that takes ``sampling=`` (e.g. ``NSGA2``) and with the
    swarms of this package (``sampling="planner"``).
    """

    def __init__(self, n_seeds: int | float = 0.2, resolution: int = DEFAULT_RESOLUTION,
                 tradeoff_resolution: int = 120) -> None:
        super().__init__()
        if isinstance(n_seeds, bool) or not isinstance(n_seeds, (int, float, np.number)) \
                or not np.isfinite(n_seeds) or n_seeds < 0 \
                or (isinstance(n_seeds, (float, np.floating)) and n_seeds > 1):
            raise ValueError(
                f"n_seeds must be a count >= 0 or a fraction in [0, 1], got {n_seeds!r}")
        self.n_seeds = n_seeds
        self.resolution = _check_resolution(resolution)
        self.tradeoff_resolution = _check_resolution(tradeoff_resolution)

    def _count(self, n_samples: int) -> int:
        if isinstance(self.n_seeds, (float, np.floating)):
            return min(n_samples, int(round(self.n_seeds * n_samples)))
        return min(n_samples, int(self.n_seeds))

    def seeds(self, problem: PathPlanning, n: int) -> np.ndarray:
        """Up to n planner rows: shortest, safest, then trade-off paths. Shape (<= n, m)."""
        problem = _check_problem(problem)
        key = (repr(problem.scenario.to_dict()), problem.n_lines, problem.wall_clearance,
               self.resolution, self.tradeoff_resolution, n)
        if key not in _SEED_CACHE:
            rows = [shortest_encoded_path(problem, self.resolution).x,
                    safest_encoded_path(problem, self.tradeoff_resolution).x]
            if n > 2:
                rows += [p.x for p in tradeoff_encoded_paths(
                    problem, n, resolution=self.tradeoff_resolution)]
            X = np.unique(np.asarray(rows), axis=0)
            # shortest and safest first, trade-offs by length
            order = np.argsort(problem.length(X))
            X = X[order]
            first = [np.flatnonzero((X == r).all(axis=1))[0] for r in rows[:2]]
            rest = [k for k in range(len(X)) if k not in first]
            picked = list(dict.fromkeys(first))
            rest = np.asarray(rest, dtype=np.int64)
            if len(rest) > n - len(picked) > 0:  # spread the trade-offs evenly
                rest = rest[np.round(np.linspace(0, len(rest) - 1, n - len(picked))).astype(int)]
            X = X[picked + list(rest)][:n]
            if len(_SEED_CACHE) > 32:
                _SEED_CACHE.clear()
            _SEED_CACHE[key] = X
        return _SEED_CACHE[key].copy()

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        k = self._count(n_samples)
        S = np.zeros((0, problem.n_var))
        if k > 0:
            try:
                S = self.seeds(problem, k)
            except NoPathError as exc:
                warnings.warn(f"planner seeding skipped: {exc}", PlannerSeedingWarning,
                              stacklevel=2)
        R = FloatRandomSampling()._do(problem, n_samples - len(S), random_state=random_state)
        return np.vstack([S, R])


def resolve_sampling(value: object = None) -> Sampling:
    """Map a ``sampling=`` argument to a pymoo Sampling.

    ``None`` or ``"random"`` -> ``FloatRandomSampling()`` (the paper's initialisation);
    ``"planner"`` -> :class:`PlannerSampling` with its defaults; a ``Sampling`` instance is
    returned unchanged. Anything else raises ``ValueError``.
    """
    if value is None or (isinstance(value, str) and value == "random"):
        return FloatRandomSampling()
    if isinstance(value, str) and value == "planner":
        return PlannerSampling()
    if isinstance(value, Sampling):
        return value
    raise ValueError(
        f"sampling must be 'random', 'planner' or a pymoo Sampling instance, got {value!r}")

