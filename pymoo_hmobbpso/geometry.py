"""Vectorised geometry kernels: polylines against convex polygons.

This module knows nothing of pymoo. Obstacles arrive as convex parts packed into
arrays (:class:`ConvexParts`, from :func:`convex_decomposition`); paths arrive as
waypoint arrays of shape ``(N, M, 2)`` (N polylines of M points, M - 1 segments).

One compiled pass (numba, cached on disk) gives, per path, the collision degree (the
number of (segment, obstacle) pairs that touch or cross) and the minimum distance from
the path to any obstacle. A bounding-box lower bound prunes almost every exact
segment-polygon distance once a path's current minimum is known; measured against
shapely 2 in ``benchmarks/evaluate.py``.

Touching is a collision: a segment hits an obstacle when its exact distance to the
closed polygon is at most :data:`TOUCH_TOL`. A tolerance is needed because exactly
collinear contact is not decidable in floating point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from numba import njit
from shapely.geometry import Polygon

__all__ = [
    "TOUCH_TOL",
    "ConvexParts",
    "convex_decomposition",
    "evaluate_encoded",
    "path_collisions_and_clearance",
    "segment_collisions_and_clearance",
]

#: Distance (in workspace units) at or below which a segment counts as touching an obstacle.
TOUCH_TOL = 1e-9


@dataclass(frozen=True)
class ConvexParts:
    """Convex parts of a set of obstacles, packed for the kernels.

    Attributes
    ----------
    verts : (P, V, 2) float
        Counter-clockwise vertices of each part, padded with the last vertex.
    n_verts : (P,) int
        Number of real vertices of each part.
    owner : (P,) int
        Index of the obstacle each part belongs to (parts of one obstacle are contiguous).
    bbox : (P, 4) float
        ``(xmin, ymin, xmax, ymax)`` of each part.
    n_obstacles : int
        Number of obstacles (owners).
    """

    verts: np.ndarray
    n_verts: np.ndarray
    owner: np.ndarray
    bbox: np.ndarray
    n_obstacles: int

    @property
    def n_parts(self) -> int:
        return int(self.owner.shape[0])

    def polygons(self) -> list[Polygon]:
        """The parts as shapely polygons (for plots and checks)."""
        return [Polygon(self.verts[i, : self.n_verts[i]]) for i in range(self.n_parts)]


# ---------------------------------------------------------------------- decomposition
def _ccw(v: np.ndarray) -> np.ndarray:
    x, y = v[:, 0], v[:, 1]
    signed = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    return v if signed > 0 else v[::-1].copy()


def _turns(v: np.ndarray) -> np.ndarray:
    """Cross products at each vertex of a closed ring (positive = left turn)."""
    e = np.roll(v, -1, axis=0) - v
    ep = np.roll(e, 1, axis=0)
    return ep[:, 0] * e[:, 1] - ep[:, 1] * e[:, 0]


def _is_convex(v: np.ndarray) -> bool:
    scale = float(np.ptp(v, axis=0).max()) ** 2
    return bool(np.all(_turns(v) >= -1e-12 * scale))


def _ring(poly: Polygon) -> np.ndarray:
    v = np.asarray(poly.exterior.coords, dtype=float)[:-1]
    return _ccw(v)


def _hertel_mehlhorn(poly: Polygon) -> list[np.ndarray]:
    """Split a simple polygon into convex pieces (constrained triangulation, then merge).

    Triangles from the constrained Delaunay triangulation share the polygon's own
    vertices, so pieces are kept as rings of vertex keys and merged across a shared
    diagonal whenever both ends of the diagonal stay convex.
    """
    tris = shapely.constrained_delaunay_triangles(poly)
    pieces: dict[int, list[tuple[float, float]]] = {}
    for i, t in enumerate(shapely.get_parts(tris)):
        if t.area <= 0:
            continue
        pieces[i] = [tuple(p) for p in _ring(t).tolist()]

    def convex_at(ring: list, k: int) -> bool:
        a, b, c = np.array(ring[k - 1]), np.array(ring[k]), np.array(ring[(k + 1) % len(ring)])
        cr = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        scale = max(np.abs(c - a).max(), 1e-300) ** 2
        return cr >= -1e-12 * scale

    changed = True
    while changed:
        changed = False
        edges = {}
        for pid, ring in pieces.items():
            for k in range(len(ring)):
                edges[(ring[k], ring[(k + 1) % len(ring)])] = pid
        for (u, v), a in edges.items():
            b = edges.get((v, u))
            if b is None or b == a or a not in pieces or b not in pieces:
                continue
            ra, rb = pieces[a], pieces[b]
            ia = ra.index(v)
            a_rot = ra[ia:] + ra[:ia]  # starts at v, ends at u
            ib = rb.index(u)
            b_rot = rb[ib:] + rb[:ib]  # starts at u, ends at v
            merged = a_rot + b_rot[1:-1]
            ku, kv = len(a_rot) - 1, 0
            if convex_at(merged, ku) and convex_at(merged, kv):
                pieces[a] = merged
                del pieces[b]
                changed = True
                break
    return [np.array(r, dtype=float) for r in pieces.values()]


def convex_decomposition(polygons: list[Polygon]) -> ConvexParts:
    """Pack obstacles into convex parts: convex ones as given, others split exactly."""
    rings: list[np.ndarray] = []
    owners: list[int] = []
    for k, poly in enumerate(polygons):
        v = _ring(poly)
        pieces = [v] if _is_convex(v) else _hertel_mehlhorn(Polygon(v))
        for p in pieces:
            rings.append(p)
            owners.append(k)
    n_max = max((len(r) for r in rings), default=3)
    verts = np.zeros((len(rings), n_max, 2))
    n_verts = np.zeros(len(rings), dtype=np.int64)
    bbox = np.zeros((len(rings), 4))
    for i, r in enumerate(rings):
        verts[i, : len(r)] = r
        verts[i, len(r):] = r[-1]
        n_verts[i] = len(r)
        bbox[i] = (*r.min(axis=0), *r.max(axis=0))
    return ConvexParts(verts, n_verts, np.asarray(owners, dtype=np.int64), bbox, len(polygons))


# ---------------------------------------------------------------------- kernels
@njit(cache=True, nogil=True)
def _point_segment_sq(px, py, ax, ay, bx, by):  # pragma: no cover - compiled
    dx = bx - ax
    dy = by - ay
    den = dx * dx + dy * dy
    if den > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / den
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    else:
        t = 0.0
    ex = ax + t * dx - px
    ey = ay + t * dy - py
    return ex * ex + ey * ey


@njit(cache=True, nogil=True)
def _segment_polygon_distance(ax, ay, bx, by, verts, n, stop):  # pragma: no cover - compiled
    """Exact distance from segment ab to the closed convex CCW polygon verts[:n].

    Returns as soon as the distance is known to be <= ``stop`` (then the value returned
    is <= stop, exact or 0).
    """
    # is endpoint a inside (closed)? then the distance is 0
    inside = True
    for j in range(n):
        k = j + 1 if j + 1 < n else 0
        vx = verts[j, 0]
        vy = verts[j, 1]
        cr = (verts[k, 0] - vx) * (ay - vy) - (verts[k, 1] - vy) * (ax - vx)
        if cr < 0.0:
            inside = False
            break
    if inside:
        return 0.0
    best = np.inf
    sx = bx - ax
    sy = by - ay
    for j in range(n):
        k = j + 1 if j + 1 < n else 0
        px = verts[j, 0]
        py = verts[j, 1]
        qx = verts[k, 0]
        qy = verts[k, 1]
        # proper crossing of ab with edge pq
        o1 = sx * (py - ay) - sy * (px - ax)
        o2 = sx * (qy - ay) - sy * (qx - ax)
        ex = qx - px
        ey = qy - py
        o3 = ex * (ay - py) - ey * (ax - px)
        o4 = ex * (by - py) - ey * (bx - px)
        if o1 * o2 < 0.0 and o3 * o4 < 0.0:
            return 0.0
        d = _point_segment_sq(ax, ay, px, py, qx, qy)
        if d < best:
            best = d
        d = _point_segment_sq(bx, by, px, py, qx, qy)
        if d < best:
            best = d
        d = _point_segment_sq(px, py, ax, ay, bx, by)
        if d < best:
            best = d
        if best <= stop * stop:
            return np.sqrt(best)
    return np.sqrt(best)


@njit(cache=True, nogil=True)
def _path_cv_dist(Wi, verts, n_verts, owner, bbox, tol, walls, use_walls, want_dist):
    """Collision degree and clearance of one polyline Wi (M, 2)."""
    M = Wi.shape[0]
    P = owner.shape[0]
    best = np.inf
    count = 0
    for s in range(M - 1):
        ax = Wi[s, 0]
        ay = Wi[s, 1]
        bx = Wi[s + 1, 0]
        by = Wi[s + 1, 1]
        sx0 = min(ax, bx)
        sx1 = max(ax, bx)
        sy0 = min(ay, by)
        sy1 = max(ay, by)
        last_hit = -1
        for p in range(P):
            o = owner[p]
            if o == last_hit:
                continue
            gx = max(bbox[p, 0] - sx1, sx0 - bbox[p, 2], 0.0)
            gy = max(bbox[p, 1] - sy1, sy0 - bbox[p, 3], 0.0)
            lb = np.sqrt(gx * gx + gy * gy)
            if lb > tol and (lb >= best or not want_dist):
                continue
            d = _segment_polygon_distance(ax, ay, bx, by, verts[p], n_verts[p], tol)
            if d <= tol:
                count += 1
                last_hit = o
                best = 0.0
            elif d < best:
                best = d
    if use_walls and want_dist:
        for s in range(M):
            x = Wi[s, 0]
            y = Wi[s, 1]
            w = min(x - walls[0], walls[2] - x, y - walls[1], walls[3] - y)
            if w < 0.0:
                w = 0.0
            if w < best:
                best = w
    if count > 0:
        best = 0.0
    return count, best


@njit(cache=True, nogil=True)
def _paths_kernel(W, verts, n_verts, owner, bbox, tol, walls, use_walls, want_dist, cv, dmin):
    for i in range(W.shape[0]):
        c, d = _path_cv_dist(W[i], verts, n_verts, owner, bbox, tol, walls, use_walls, want_dist)
        cv[i] = c
        dmin[i] = d


@njit(cache=True, nogil=True)
def _encoded_kernel(X, xs, origin, target, u, nrm, alpha, verts, n_verts, owner, bbox, tol, walls,
                    use_walls, F, cv):
    """Whole evaluation of line-encoded paths: y' values X (N, m) on lines at xs (m+2,).

    Writes F (N, 3) = (length, smoothness in degrees, exp(-alpha d)) and cv (N,).
    """
    N = X.shape[0]
    m = X.shape[1]
    Wi = np.empty((m + 2, 2))
    deg = 180.0 / np.pi
    for i in range(N):
        length = 0.0
        smooth = 0.0
        pdx = 1.0
        pdy = 0.0  # the robot starts facing T: the x' axis
        for j in range(m + 2):
            y = 0.0 if (j == 0 or j == m + 1) else X[i, j - 1]
            Wi[j, 0] = origin[0] + xs[j] * u[0] + y * nrm[0]
            Wi[j, 1] = origin[1] + xs[j] * u[1] + y * nrm[1]
            if j > 0:
                yp = 0.0 if j == 1 else X[i, j - 2]
                dx = xs[j] - xs[j - 1]
                dy = y - yp
                length += np.sqrt(dx * dx + dy * dy)
                # j = 1: theta_0 against the x' axis; j >= 2: the turn at p_(j-1)
                a = np.arctan2(abs(pdx * dy - pdy * dx), pdx * dx + pdy * dy) * deg
                if a > smooth:
                    smooth = a
                pdx = dx
                pdy = dy
        Wi[0, 0] = origin[0]  # exact endpoints, no rounding from the transform
        Wi[0, 1] = origin[1]
        Wi[m + 1, 0] = target[0]
        Wi[m + 1, 1] = target[1]
        c, d = _path_cv_dist(Wi, verts, n_verts, owner, bbox, tol, walls, use_walls, True)
        F[i, 0] = length
        F[i, 1] = smooth
        F[i, 2] = np.exp(-alpha * d)
        cv[i] = c


def path_collisions_and_clearance(
    W: np.ndarray,
    parts: ConvexParts,
    walls: tuple[float, float, float, float] | None = None,
    tol: float = TOUCH_TOL,
    clearance: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Collision degree and clearance of N polylines.

    Parameters
    ----------
    W : (N, M, 2) array
        Waypoints of N polylines of M points each.
    parts : ConvexParts
        The obstacles.
    walls : (xmin, ymin, xmax, ymax), optional
        If given, the distance to the workspace boundary also counts in the clearance
        (not in the collision degree); points outside the box have clearance 0.
    clearance : bool
        If False only the collision degree is computed (the clearance is returned as inf
        for collision-free paths).

    Returns
    -------
    cv : (N,) int64
        Number of (segment, obstacle) pairs at distance <= ``tol``.
    d : (N,) float64
        Minimum distance from the path to any obstacle (0 when cv > 0; inf with no
        obstacles and no walls).
    """
    W = np.ascontiguousarray(W, dtype=np.float64)
    if W.ndim != 3 or W.shape[2] != 2 or W.shape[1] < 2:
        raise ValueError(f"waypoints must have shape (N, M>=2, 2), got {W.shape}")
    n = W.shape[0]
    cv = np.zeros(n, dtype=np.int64)
    d = np.empty(n, dtype=np.float64)
    wall_arr = np.asarray(walls if walls is not None else (0.0, 0.0, 0.0, 0.0), dtype=np.float64)
    _paths_kernel(W, parts.verts, parts.n_verts, parts.owner, parts.bbox, float(tol), wall_arr,
                  walls is not None, bool(clearance), cv, d)
    return cv, d


def evaluate_encoded(
    X: np.ndarray, xs: np.ndarray, origin: np.ndarray, target: np.ndarray, u: np.ndarray,
    normal: np.ndarray, alpha: float, parts: ConvexParts,
    walls: tuple[float, float, float, float] | None = None, tol: float = TOUCH_TOL,
) -> tuple[np.ndarray, np.ndarray]:
    """Objectives and collision degree of paths given by their y' on lines at x' = ``xs``.

    ``X`` (N, m) holds the y' of the inner waypoints, ``xs`` (m+2,) the x' of all waypoints
    (0 and |ST| at the ends); ``origin`` + x' u + y' normal maps to global coordinates.
    Returns F (N, 3) = (length, smoothness in degrees, exp(-alpha d)) and cv (N,) int64.
    """
    X = np.ascontiguousarray(X, dtype=np.float64)
    n = X.shape[0]
    F = np.empty((n, 3))
    cv = np.zeros(n, dtype=np.int64)
    wall_arr = np.asarray(walls if walls is not None else (0.0, 0.0, 0.0, 0.0), dtype=np.float64)
    f64 = np.float64
    _encoded_kernel(X, np.asarray(xs, f64), np.asarray(origin, f64), np.asarray(target, f64),
                    np.asarray(u, f64), np.asarray(normal, f64), float(alpha), parts.verts,
                    parts.n_verts, parts.owner, parts.bbox, float(tol), wall_arr,
                    walls is not None, F, cv)
    return F, cv


def segment_collisions_and_clearance(
    A: np.ndarray, B: np.ndarray, parts: ConvexParts, tol: float = TOUCH_TOL,
    clearance: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-segment collision count (obstacles hit) and clearance, for segments A[i]-B[i].

    ``A`` and ``B`` have shape (S, 2); returns two (S,) arrays as
    :func:`path_collisions_and_clearance` does for one-segment paths.
    """
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    return path_collisions_and_clearance(np.stack([A, B], axis=1), parts, None, tol, clearance)
