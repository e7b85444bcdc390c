"""Compiled kernels of the path moves that read the map's geometry.

Kept apart from :mod:`pymoo_hmobbpso.swarm.pathmoves`, which imports this module only when
such a move runs, so that the swarm's import does not load the geometry (and shapely).
"""

from __future__ import annotations

import numpy as np

from pymoo_hmobbpso.compiled import cached_njit
from pymoo_hmobbpso.geometry import _fill_waypoints, _polyline_cv_dist

__all__ = ["away", "bottlenecks"]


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
    up (+y') rather than down (n,), as :func:`away` finds them (same arguments)."""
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
                    for e2 in range(2):
                        v = sgn * h if e2 == e else 0.0
                        for c in range(2):
                            probe[e2, c] = W[k + e2, c] + v * normal[c]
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
