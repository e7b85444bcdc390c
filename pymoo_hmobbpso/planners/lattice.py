"""The lattice of the encoding (K values per line) and the dynamic programmes over it."""

from __future__ import annotations

import numpy as np

from pymoo_hmobbpso.geometry import path_collisions_and_clearance
from pymoo_hmobbpso.model import PathModel
from pymoo_hmobbpso.planners.corridors import _corridors


class _Lattice:
    """The encoding's levels (S, the m lines, T), each with a set of y' values.

    Level 0 is S and level m+1 is T (one value, y' = 0). Stage s joins level s to s+1.
    """

    def __init__(self, problem: PathModel, Y: list[np.ndarray]) -> None:
        self.problem = problem
        self.Y = Y  # m + 2 arrays of y'
        self.x = problem.all_x
        self.walls = problem.scenario.bounds if problem.wall_clearance else None
        self.parts = problem.scenario.parts
        self.cor = _corridors(problem)

    @classmethod
    def uniform(cls, problem: PathModel, K: int) -> _Lattice:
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


def _segment_hits(problem: PathModel, y_full: np.ndarray) -> np.ndarray:
    """Kernel check of each segment of one path: (m + 1,) bool, True where it collides."""
    cv, _ = problem.segment_collisions_and_clearance(y_full[1:-1], clearance=False)
    return cv[0] > 0


def _shortest_dp(L: _Lattice, ok: list[np.ndarray]):
    """Min-length DP on feasibility masks ``ok`` (one per stage).

    Returns four lists with one array per level: ``cost_to`` (the shortest length from S to
    each node), ``pred_node`` (its predecessor on that path), ``cost_from`` (the shortest
    length from each node to T) and ``succ_node`` (its successor on that path).
    """
    n = L.n_stages
    cost_to = [np.zeros(1)]
    pred_node = [np.zeros(1, dtype=np.int64)]
    for s in range(n):
        C = np.where(ok[s], cost_to[s][:, None] + L.lengths(s), np.inf)
        j = np.argmin(C, axis=0)
        pred_node.append(j)
        cost_to.append(C[j, np.arange(C.shape[1])])
    cost_from = [None] * (n + 1)
    succ_node = [None] * (n + 1)
    cost_from[n] = np.zeros(1)
    succ_node[n] = np.zeros(1, dtype=np.int64)
    for s in range(n - 1, -1, -1):
        C = np.where(ok[s], L.lengths(s) + cost_from[s + 1][None, :], np.inf)
        k = np.argmin(C, axis=1)
        succ_node[s] = k
        cost_from[s] = C[np.arange(C.shape[0]), k]
    return cost_to, pred_node, cost_from, succ_node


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
    cost_to, pred_node, cost_from, succ_node = _shortest_dp(L, [M >= c for M in C])
    if not np.isfinite(cost_to[-1][0]):
        return 0.0, None
    return c, _y_of(L, _path_through(pred_node, succ_node, L.n_stages, 0))


def _window_lattice(problem: PathModel, y: np.ndarray, w: np.ndarray, n: int) -> _Lattice:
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
