"""Compiled kernels of the path moves that read the map's geometry.

Kept apart from :mod:`pymoo_hmobbpso.swarm.pathmoves`, which imports this module only when
such a move runs, so that the swarm's import does not load the geometry (and shapely).
"""

from __future__ import annotations

import numpy as np

from pymoo_hmobbpso.compiled import cached_njit
from pymoo_hmobbpso.geometry import _fill_waypoints, _polyline_cv_dist

__all__ = ["away"]


@cached_njit(nogil=True)
def away(Y, xs, origin, target, u, normal, tie, share, h, K, ivlo, ivhi, ivstart, verts,
         offsets, owner, bbox, tol, walls, use_walls, use_index, nbox, child, lo, hi, perm, nown,
         slack, n_obstacles):  # pragma: no cover - compiled
    """The bottleneck moves of :func:`~pymoo_hmobbpso.swarm.pathmoves.away_from_obstacles`,
    in place on Y (n, m): ``xs``, ``origin``, ``target``, ``u``, ``normal`` the problem's
    frame (its waypoints as ``PathModel.waypoints`` places them), ``tie`` and ``share``
    (n,) the uniform draws that break probe ties and scale the steps, ``h`` the probe
    shift, ``K`` (n, m) the waypoints' free intervals (``pathmoves.interval_index``) among
    the packed ``ivlo``, ``ivhi``, ``ivstart``, the rest the obstacles
    (``geometry._kernel_args``) and walls."""
    n, m = Y.shape
    stamp = np.full(max(n_obstacles, 1), -1, np.int64)
    sid = 0
    W = np.empty((m + 2, 2))  # one path's global waypoints, S and T included
    probe = np.empty((2, 2))
    for r in range(n):
        _fill_waypoints(W, Y[r], xs, origin, target, u, normal)
        k = 0
        best = np.inf
        for s in range(m + 1):  # the bottleneck: the first segment of least clearance
            _, d = _polyline_cv_dist(W[s:s + 2], verts, offsets, owner, bbox, tol, walls,
                                     use_walls, True, use_index, nbox, child, lo, hi, perm,
                                     nown, slack, stamp, sid)
            sid += 1
            if s == 0 or d < best:
                k, best = s, d
        d_side = np.empty(2)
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
        up = tie[r] < 0.5 if d_side[0] == d_side[1] else d_side[0] > d_side[1]
        sign = 1.0 if up else -1.0
        least = np.inf
        for col in (k - 1, k):  # the ends' columns (-1 or m: S or T, which stay)
            if 0 <= col < m:
                y = Y[r, col]
                q = K[r, col] + ivstart[col]
                if K[r, col] >= 0:
                    room = max(ivhi[q] - y if up else y - ivlo[q], 0.0)
                else:
                    room = h
                least = min(least, room)
        step = sign * share[r] * 0.5 * least
        for col in (k - 1, k):
            if 0 <= col < m:
                Y[r, col] += step
