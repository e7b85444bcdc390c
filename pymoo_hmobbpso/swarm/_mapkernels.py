"""Compiled kernels of the path moves that read the map's geometry.

Kept apart from :mod:`pymoo_hmobbpso.swarm.pathmoves`, which imports this module only when
such a move runs, so that the swarm's import does not load the geometry (and shapely).
"""

from __future__ import annotations

import numpy as np

from pymoo_hmobbpso.compiled import cached_njit
from pymoo_hmobbpso.geometry import _fill_waypoints, _polyline_cv_dist
from pymoo_hmobbpso.swarm._arith import _atan, _ipow

__all__ = ["away", "balanced", "bottlenecks"]


@cached_njit(nogil=True, inline="always")
def _bottleneck(W, m, tie, h, normal, probe, d_side, verts, offsets, owner, bbox, tol, walls,
                use_walls, use_index, nbox, child, lo, hi, perm, nown, slack, stamp,
                sid):  # pragma: no cover - compiled
    """One path's bottleneck (W (m + 2, 2) its global waypoints): the first segment of
    least clearance, whether its free ends gain clearance shifted by +h along ``normal``
    rather than by -h (``tie`` < 0.5 decides a tie), and the next stamp id."""
    k = 0
    best = np.inf
    for s in range(m + 1):  # the bottleneck: the first segment of least clearance
        _, d = _polyline_cv_dist(W[s:s + 2], verts, offsets, owner, bbox, tol, walls,
                                 use_walls, True, use_index, nbox, child, lo, hi, perm,
                                 nown, slack, stamp, sid)
        sid += 1
        if s == 0 or d < best:
            k, best = s, d
    for side in range(2):  # the ends shifted by +h and by -h along the normal
        for e in range(2):
            ok = k >= 1 if e == 0 else k + 1 <= m
            he = h if ok else 0.0
            for c in range(2):
                v = he * normal[c]
                probe[e, c] = W[k + e, c] + v if side == 0 else W[k + e, c] - v
        _, d_side[side] = _polyline_cv_dist(probe, verts, offsets, owner, bbox, tol,
                                            walls, use_walls, True, use_index, nbox, child,
                                            lo, hi, perm, nown, slack, stamp, sid)
        sid += 1
    up = tie < 0.5 if d_side[0] == d_side[1] else d_side[0] > d_side[1]
    return k, up, sid


@cached_njit(nogil=True)
def bottlenecks(Y, xs, origin, target, u, normal, tie, h, verts, offsets, owner, bbox, tol,
                walls, use_walls, use_index, nbox, child, lo, hi, perm, nown, slack,
                n_obstacles):  # pragma: no cover - compiled
    """Each path's bottleneck segment (n,) and whether its free ends gain clearance moving
    up (+y') rather than down (n,), as :func:`away` finds them (the frame, ``tie``, ``h``
    and the obstacles as :func:`away` takes them)."""
    n, m = Y.shape
    stamp = np.full(max(n_obstacles, 1), -1, np.int64)
    sid = 0
    W = np.empty((m + 2, 2))
    probe = np.empty((2, 2))
    d_side = np.empty(2)
    seg = np.empty(n, np.int64)
    ups = np.empty(n, np.bool_)
    for r in range(n):
        _fill_waypoints(W, Y[r], xs, origin, target, u, normal)
        seg[r], ups[r], sid = _bottleneck(W, m, tie[r], h, normal, probe, d_side, verts,
                                          offsets, owner, bbox, tol, walls, use_walls,
                                          use_index, nbox, child, lo, hi, perm, nown, slack,
                                          stamp, sid)
    return seg, ups


@cached_njit(nogil=True, inline="always")
def _end_shifted(probe, W, s, e, v, normal):  # pragma: no cover - compiled
    """``probe`` (2, 2) = segment s of the waypoints W, its end e (0 or 1) shifted by v
    along ``normal``: what a clearance probe of one end measures."""
    for e2 in range(2):
        ve = v if e2 == e else 0.0
        for c in range(2):
            probe[e2, c] = W[s + e2, c] + ve * normal[c]


@cached_njit(nogil=True, inline="always")
def _room(y, k, start, ivlo, ivhi, up, h):  # pragma: no cover - compiled
    """The room a waypoint at ``y`` has up (or down) to the end of its free interval
    ``k`` (among the line's, from ``start``); ``h`` on an obstacle (k = -1)."""
    if k < 0:
        return h
    q = k + start
    return max(ivhi[q] - y if up else y - ivlo[q], 0.0)


@cached_njit(nogil=True)
def away(Y, xs, origin, target, u, normal, tie, share, tilt, h, K, ivlo, ivhi, ivstart, verts,
         offsets, owner, bbox, tol, walls, use_walls, use_index, nbox, child, lo, hi, perm, nown,
         slack, n_obstacles):  # pragma: no cover - compiled
    """The bottleneck moves of :func:`~pymoo_hmobbpso.swarm.pathmoves.away_from_obstacles`,
    in place on Y (n, m): ``xs``, ``origin``, ``target``, ``u``, ``normal`` the problem's
    frame (its waypoints as ``PathModel.waypoints`` places them), ``tie`` and ``share``
    (n,) the uniform draws that break probe ties and scale the steps, ``tilt`` (n,) the
    paths whose segment moves along its probed gradient when both its ends are free (each
    end probed alone, the larger component a full step), ``h`` the probe
    shift, ``K`` (n, m) the waypoints' free intervals (``pathmoves.interval_index``) among
    the packed ``ivlo``, ``ivhi``, ``ivstart``, the rest the obstacles
    (``geometry._kernel_args``) and walls."""
    n, m = Y.shape
    stamp = np.full(max(n_obstacles, 1), -1, np.int64)
    sid = 0
    W = np.empty((m + 2, 2))  # one path's global waypoints, S and T included
    probe = np.empty((2, 2))
    d_side = np.empty(2)
    grad = np.empty(2)
    for r in range(n):
        _fill_waypoints(W, Y[r], xs, origin, target, u, normal)
        k, up, sid = _bottleneck(W, m, tie[r], h, normal, probe, d_side, verts, offsets,
                                 owner, bbox, tol, walls, use_walls, use_index, nbox, child,
                                 lo, hi, perm, nown, slack, stamp, sid)
        if tilt[r] and k >= 1 and k + 1 <= m:  # both ends free: the probed gradient
            for e in range(2):
                grad[e] = 0.0
                for sgn in (1.0, -1.0):
                    _end_shifted(probe, W, k, e, sgn * h, normal)
                    _, d = _polyline_cv_dist(probe, verts, offsets, owner, bbox, tol, walls,
                                             use_walls, True, use_index, nbox, child, lo, hi,
                                             perm, nown, slack, stamp, sid)
                    sid += 1
                    grad[e] += sgn * d
            top = max(abs(grad[0]), abs(grad[1]))
            if top > 0.0:
                least = np.inf
                for e in range(2):
                    if grad[e] != 0.0:
                        least = min(least, _room(Y[r, k - 1 + e], K[r, k - 1 + e],
                                                 ivstart[k - 1 + e], ivlo, ivhi,
                                                 grad[e] > 0.0, h))
                for e in range(2):
                    Y[r, k - 1 + e] += share[r] * 0.5 * least * grad[e] / top
                continue
        sign = 1.0 if up else -1.0
        least = np.inf
        for col in (k - 1, k):  # the ends' columns (-1 or m: S or T, which stay)
            if 0 <= col < m:
                least = min(least, _room(Y[r, col], K[r, col], ivstart[col], ivlo, ivhi,
                                         up, h))
        step = sign * share[r] * 0.5 * least
        for col in (k - 1, k):
            if 0 <= col < m:
                Y[r, col] += step


@cached_njit(nogil=True)
def _headings_and_clearances(y, W, th, d, dx, xs, origin, target, u, normal, verts, offsets,
                             owner, bbox, tol, walls, use_walls, use_index, nbox, child, lo, hi,
                             perm, nown, slack, stamp, sid):  # pragma: no cover - compiled
    """The headings ``th`` (m + 1,) and the segments' clearances ``d`` (m + 1,; 1e-12 for a
    colliding one) of the path ``y`` (m + 2,; S and T included), W its global waypoints;
    the next stamp id."""
    m = y.shape[0] - 2
    for s in range(m + 1):
        th[s] = _atan((y[s + 1] - y[s]) / dx[s])
    _fill_waypoints(W, y[1:m + 1], xs, origin, target, u, normal)
    for s in range(m + 1):
        cv, dd = _polyline_cv_dist(W[s:s + 2], verts, offsets, owner, bbox, tol, walls,
                                   use_walls, True, use_index, nbox, child, lo, hi, perm, nown,
                                   slack, stamp, sid)
        sid += 1
        d[s] = 1e-12 if cv > 0 else max(dd, 1e-12)
    return sid


@cached_njit(nogil=True, inline="always")
def _balance(th, d, T, C, p):  # pragma: no cover - compiled
    """log ||(turns / T, C / clearances)||_p and the vector's largest entry."""
    m = th.shape[0] - 1
    big = 1e-300
    for s in range(m + 1):
        big = max(big, abs(th[s] - (th[s - 1] if s > 0 else 0.0)) / T, C / d[s])
    acc = 0.0
    for s in range(m + 1):
        acc += _ipow(abs(th[s] - (th[s - 1] if s > 0 else 0.0)) / T / big, p)
        acc += _ipow(C / d[s] / big, p)
    return np.log(big) + np.log(acc) / p, big


@cached_njit(nogil=True, inline="always")
def _add_term(g, A, res, ws, cols, vals, k, m):  # pragma: no cover - compiled
    """One residual's Gauss-Newton terms: ``g`` += ws res J, the band of ``A`` += ws J J^T,
    J the residual's derivatives ``vals`` on the waypoints ``cols`` (k of them)."""
    for a in range(k):
        ia = cols[a]
        if ia < 0 or ia >= m:
            continue
        g[ia] += ws * res * vals[a]
        for b in range(a + 1):
            ib = cols[b]
            if ib >= 0:
                A[ia, 2 - (ia - ib)] += ws * vals[a] * vals[b]


@cached_njit(nogil=True, inline="always")
def _banded_solve(A, x, m):  # pragma: no cover - compiled
    """x = A^-1 x for A symmetric positive definite of bandwidth 2 (its lower band, A[j,
    2 - o] = A[j, j - o], with A[0, 0:2] and A[1, 0] zero), by Cholesky in place."""
    for j in range(m):  # A[j, 0] = L[j, j - 2], A[j, 1] = L[j, j - 1], A[j, 2] = L[j, j]
        if j >= 2:
            A[j, 0] = A[j, 0] / A[j - 2, 2]
        if j >= 1:
            A[j, 1] = (A[j, 1] - A[j, 0] * A[j - 1, 1]) / A[j - 1, 2]
        A[j, 2] = np.sqrt(max(A[j, 2] - A[j, 1] * A[j, 1] - A[j, 0] * A[j, 0], 1e-300))
    for j in range(m):
        s = x[j]
        for o in (1, 2):
            if j - o >= 0:
                s -= A[j, 2 - o] * x[j - o]
        x[j] = s / A[j, 2]
    for j in range(m - 1, -1, -1):
        s = x[j]
        for o in (1, 2):
            if j + o < m:
                s -= A[j + o, 2 - o] * x[j + o]
        x[j] = s / A[j, 2]


# long: one compiled pass per path (the Gauss-Newton iterations on both kinds of terms)
@cached_njit(nogil=True)
def balanced(Y, L, H, dx, xs, origin, target, u, normal, T, C, k, power, h, verts, offsets,
             owner, bbox, tol, walls, use_walls, use_index, nbox, child, lo, hi, perm, nown,
             slack, n_obstacles):  # pragma: no cover - compiled
    """The descents of :func:`~pymoo_hmobbpso.swarm.pathmoves.balanced_descents`: each path
    of Y (n, m) after ``k[r]`` projected Gauss-Newton iterations on the p-norm of (turns /
    T[r], C[r] / clearances of the segments), p doubling every 3 iterations from 16 up to
    ``power``, waypoint j in [L[r, j], H[r, j]]; each segment's clearance gradient probed
    by shifting an end by ``h`` along ``normal``. The result is the iterate whose largest
    entry is least (the path itself if none is less than its own)."""
    n, m = Y.shape
    stamp = np.full(max(n_obstacles, 1), -1, np.int64)
    sid = 0
    out = Y.copy()
    W = np.empty((m + 2, 2))
    probe = np.empty((2, 2))
    y = np.zeros(m + 2)
    z = np.zeros(m + 2)
    th, d = np.empty(m + 1), np.empty(m + 1)
    thz, dz = np.empty(m + 1), np.empty(m + 1)
    c = np.empty(m + 2)
    g, step = np.empty(m), np.empty(m)
    A = np.zeros((m, 3))
    vals = np.empty(3)
    cols = np.empty(3, dtype=np.int64)
    for r in range(n):
        for j in range(m):
            y[j + 1] = Y[r, j]
        sid = _headings_and_clearances(y, W, th, d, dx, xs, origin, target, u, normal, verts,
                                       offsets, owner, bbox, tol, walls, use_walls, use_index,
                                       nbox, child, lo, hi, perm, nown, slack, stamp, sid)
        best = _balance(th, d, T[r], C[r], 2)[1]
        scale = 1.0
        for it in range(k[r]):
            p = int(round(min(float(power), 16.0 * 2.0 ** (it / 3.0))))
            f, big = _balance(th, d, T[r], C[r], p)
            cut = max(0.3, 1e-6 ** (1.0 / (p - 2)))  # weights below 1e-6 left out
            _fill_waypoints(W, y[1:m + 1], xs, origin, target, u, normal)
            c[0] = 0.0  # d heading s / d rise of segment s (c[s + 1])
            for s in range(m + 1):
                rise = y[s + 1] - y[s]
                c[s + 1] = dx[s] / (dx[s] * dx[s] + rise * rise)
            g[:] = 0.0
            A[:] = 0.0
            for s in range(m + 1):
                # the turn at s, on waypoints s - 2, s - 1, s (columns), over T
                res = (th[s] - (th[s - 1] if s > 0 else 0.0)) / T[r]
                cols[0], cols[1], cols[2] = s - 2, s - 1, s
                vals[0] = c[s] / T[r]
                vals[1] = -(c[s] + c[s + 1]) / T[r]
                vals[2] = c[s + 1] / T[r]
                _add_term(g, A, res, _ipow(abs(res) / big, p - 2), cols, vals, 3, m)
                # C over the clearance of segment s (waypoints s - 1, s), where it counts
                res = C[r] / d[s]
                if res < cut * big:
                    continue
                cols[0], cols[1] = s - 1, s
                for e in range(2):
                    vals[e] = 0.0
                    if 0 <= s - 1 + e < m:  # a forward difference: d, then the end shifted
                        _end_shifted(probe, W, s, e, h, normal)
                        cv, dd = _polyline_cv_dist(probe, verts, offsets, owner, bbox, tol,
                                                   walls, use_walls, True, use_index, nbox,
                                                   child, lo, hi, perm, nown, slack, stamp,
                                                   sid)
                        sid += 1
                        vals[e] = -res / d[s] * ((0.0 if cv > 0 else dd) - d[s]) / h
                _add_term(g, A, res, _ipow(res / big, p - 2), cols, vals, 2, m)
            # held: at a bound with the gradient pushing out; the others solve (A + mu) x = -g
            mu = 0.0
            for j in range(m):
                mu += A[j, 2]
            mu = 1e-9 * mu / m + 1e-300
            for j in range(m):
                held = (g[j] > 0.0 and y[j + 1] <= L[r, j]) or (g[j] < 0.0 and y[j + 1] >= H[r, j])
                step[j] = 0.0 if held else -g[j]
                if held:
                    A[j, 0] = A[j, 1] = 0.0
                    A[j, 2] = 1.0
                    if j + 1 < m:
                        A[j + 1, 1] = 0.0
                    if j + 2 < m:
                        A[j + 2, 0] = 0.0
                else:
                    A[j, 2] += mu
            _banded_solve(A, step, m)
            # the weighted least-squares step, scaled back until the p-norm falls
            alpha = min(2.0 * scale, 1.0)
            accepted = False
            bz = big
            for _ in range(30):
                for j in range(m):
                    z[j + 1] = min(max(y[j + 1] + alpha * step[j], L[r, j]), H[r, j])
                sid = _headings_and_clearances(z, W, thz, dz, dx, xs, origin, target, u,
                                               normal, verts, offsets, owner, bbox, tol,
                                               walls, use_walls, use_index, nbox, child, lo,
                                               hi, perm, nown, slack, stamp, sid)
                fz, bz = _balance(thz, dz, T[r], C[r], p)
                if fz < f:
                    accepted = True
                    break
                alpha *= 0.5
            if not accepted:
                break
            scale = alpha
            y[:] = z
            th[:] = thz
            d[:] = dz
            if bz < best:
                best = bz
                for j in range(m):
                    out[r, j] = y[j + 1]
    return out
