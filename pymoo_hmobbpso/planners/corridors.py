"""Exact side tests: which side of each obstacle a path passes, per line (homotopy classes)."""

from __future__ import annotations

import weakref

import numpy as np

from pymoo_hmobbpso.model import PathModel


class _Corridors:
    """Per (stage, convex part) the checkpoints that decide a segment's side of the part.

    In the local frame a segment between lines x'_s and x'_{s+1} is a linear function of x';
    it misses a convex part iff it stays above the part's upper chain (or below its lower
    chain) on their x'-overlap. The chains are piecewise linear, so checking the part's
    vertices inside the overlap and the overlap's two ends is exact, and each check is
    linear in (y'_s, y'_{s+1}). Groups (one per overlapping (stage, part) pair) are stored
    stage by stage; checkpoints of a group are contiguous.
    """

    def __init__(self, problem: PathModel) -> None:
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


def _corridors(problem: PathModel) -> _Corridors:
    try:
        return _CORRIDORS[problem]
    except (KeyError, TypeError):
        cor = _Corridors(problem)
        try:
            _CORRIDORS[problem] = cor
        except TypeError:  # pragma: no cover - unhashable problem
            pass
        return cor
