"""Vectorised geometry kernels: polylines against convex polygons.

This module knows nothing of pymoo. Obstacles arrive as convex parts packed into
arrays (:class:`ConvexParts`, from :func:`convex_decomposition`); paths arrive as
waypoint arrays of shape ``(N, M, 2)`` (N polylines of M points, M - 1 segments).

One compiled pass (numba, cached on disk) gives, per path, the collision degree (the
number of (segment, obstacle) pairs that touch or cross) and the minimum distance from
the path to any obstacle. Two kernels compute the same numbers:

- the *scan* kernel visits every convex part; a bounding-box lower bound prunes almost
  every exact segment-polygon distance once a path's current minimum is known. It is the
  fastest on small maps (the built-in ones).
- the *index* kernel walks a bounding-volume hierarchy (BVH) over the parts' boxes: a
  node is entered only if its box can touch the segment or can beat the path's current
  minimum distance (branch and bound, nearest child first), so the work per segment
  grows with the parts *near* it, not with the map. Used from :data:`INDEX_MIN_PARTS`
  parts on.

Both prune only with valid lower bounds and take the same exact distances, so F and G
are identical (the tests hold one against the other and both against shapely).

Touching is a collision: a segment hits an obstacle when its exact distance to the
closed polygon is at most the parts' tolerance ``tol`` (:data:`TOUCH_TOL` by default; a
:class:`~pymoo_hmobbpso.Scenario` scales it with the workspace, see
:func:`touch_tolerance`). A tolerance is needed because exactly collinear contact is not
decidable in floating point.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import Polygon

from pymoo_hmobbpso.compiled import cached_njit
from pymoo_hmobbpso.errors import HMOBBPSOError

__all__ = [
    "TOUCH_TOL",
    "INDEX_MIN_PARTS",
    "MAX_PART_VERTICES",
    "ConvexParts",
    "convex_decomposition",
    "evaluate_encoded",
    "path_collisions_and_clearance",
    "segment_collisions_and_clearance",
    "touch_tolerance",
]

#: Touch tolerance of a 100-unit workspace (and of parts built without a scenario).
TOUCH_TOL = 1e-9
#: From this many convex parts on, the kernels walk a spatial index (BVH) instead of
#: scanning every part (measured crossover in ``benchmarks/evaluate.py``).
INDEX_MIN_PARTS = 48
#: A convex part with more vertices is split by chords (each exact distance costs O(V)).
MAX_PART_VERTICES = 128
_LEAF_SIZE = 4


def touch_tolerance(extent: float) -> float:
    """The touch tolerance of a workspace ``extent`` units across: ``TOUCH_TOL * extent / 100``.

    Relative to the map's scale, so scaling a map changes no verdict; exactly
    :data:`TOUCH_TOL` on a 100-unit map.
    """
    return TOUCH_TOL * (float(extent) / 100.0)


@dataclass(frozen=True)
class ConvexParts:
    """Convex parts of a set of obstacles, packed for the kernels.

    Attributes
    ----------
    coords : (K, 2) float
        Counter-clockwise vertices of all parts, one after the other.
    offsets : (P + 1,) int
        Part ``p`` is ``coords[offsets[p]:offsets[p + 1]]``.
    owner : (P,) int
        Index of the obstacle each part belongs to (parts of one obstacle are contiguous).
    bbox : (P, 4) float
        ``(xmin, ymin, xmax, ymax)`` of each part.
    n_obstacles : int
        Number of obstacles (owners).
    tol : float
        Touch tolerance: a segment at distance <= tol from an obstacle hits it.
    """

    coords: np.ndarray
    offsets: np.ndarray
    owner: np.ndarray
    bbox: np.ndarray
    n_obstacles: int
    tol: float = TOUCH_TOL

    @property
    def n_parts(self) -> int:
        return int(self.owner.shape[0])

    @property
    def n_verts(self) -> np.ndarray:
        """(P,) number of vertices of each part."""
        return np.diff(self.offsets)

    @cached_property
    def verts(self) -> np.ndarray:
        """(P, V, 2) vertices of each part, padded with its last vertex (for plain loops)."""
        n = self.n_verts
        out = np.zeros((self.n_parts, int(n.max(initial=3)), 2))
        for p in range(self.n_parts):
            v = self.coords[self.offsets[p]:self.offsets[p + 1]]
            out[p, : len(v)] = v
            out[p, len(v):] = v[-1]
        return out

    @property
    def uses_index(self) -> bool:
        """Whether the kernels walk the BVH (many parts) or scan every part."""
        return self.n_parts >= INDEX_MIN_PARTS

    @cached_property
    def index(self) -> tuple[np.ndarray, ...]:
        """The BVH over the parts' boxes: (node boxes, first child, leaf start, leaf end,
        part order, slack of the line lower bound)."""
        if self.n_parts == 0:
            return (np.zeros((1, 4)), np.full(1, -1, np.int64), np.zeros(1, np.int64),
                    np.zeros(1, np.int64), np.zeros(0, np.int64), np.full(1, -1, np.int64),
                    0.0)
        nbox, child, lo, hi, perm = _build_bvh(self.bbox, _LEAF_SIZE)
        mag = float(np.abs(self.bbox).max())
        nown = _node_owners(child, lo, hi, perm, self.owner)
        return nbox, child, lo, hi, perm, nown, 1e-12 * mag + 1e-300

    def polygons(self) -> list[Polygon]:
        """The parts as shapely polygons (for plots and checks)."""
        return [Polygon(self.coords[self.offsets[i]:self.offsets[i + 1]])
                for i in range(self.n_parts)]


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


@cached_njit(nogil=True)
def _find(face, a):  # pragma: no cover - compiled
    while face[a] != a:
        face[a] = face[face[a]]
        a = face[a]
    return a


# long: a compiled kernel; its half-edge loops share a dozen arrays in one loop nest
@cached_njit(nogil=True)
def _merge_triangles(P, tri):  # pragma: no cover - compiled
    """Hertel-Mehlhorn: remove every inessential diagonal of a triangulation, one pass.

    ``P`` (V, 2) vertices, ``tri`` (T, 3) CCW vertex ids. Half-edge 3t + k runs from
    tri[t, k] to tri[t, (k+1) % 3]. A diagonal is removed when both of its ends stay
    convex (the test of the former quadratic merge). Returns the pieces as (ring vertex
    ids, offsets). Linear after the O(T log T) twin matching.
    """
    T = tri.shape[0]
    H = 3 * T
    org = np.empty(H, np.int64)
    dst = np.empty(H, np.int64)
    nxt = np.empty(H, np.int64)
    prv = np.empty(H, np.int64)
    for t in range(T):
        for k in range(3):
            h = 3 * t + k
            org[h] = tri[t, k]
            dst[h] = tri[t, (k + 1) % 3]
            nxt[h] = 3 * t + (k + 1) % 3
            prv[h] = 3 * t + (k + 2) % 3
    V = P.shape[0]
    key = org * V + dst
    order = np.argsort(key)
    skey = key[order]
    twin = np.full(H, -1, np.int64)
    for h in range(H):
        want = dst[h] * V + org[h]
        j = np.searchsorted(skey, want)
        if j < H and skey[j] == want:
            twin[h] = order[j]
    face = np.arange(T)  # union-find over triangles
    alive = np.ones(H, np.bool_)
    for h in range(H):
        t = twin[h]
        if t < h or not alive[h]:
            continue
        fa = _find(face, h // 3)
        fb = _find(face, t // 3)
        if fa == fb:
            continue
        u = org[h]
        v = dst[h]
        w = org[prv[h]]
        x = dst[nxt[t]]
        z = org[prv[t]]
        y = dst[nxt[h]]
        ok = True
        for a, b, c in ((w, u, x), (z, v, y)):
            ax, ay = P[a, 0], P[a, 1]
            bx, by = P[b, 0], P[b, 1]
            cx, cy = P[c, 0], P[c, 1]
            cr = (bx - ax) * (cy - by) - (by - ay) * (cx - bx)
            s = max(abs(cx - ax), abs(cy - ay), 1e-300)
            if cr < -1e-12 * s * s:
                ok = False
        if not ok:
            continue
        a1 = prv[h]
        b1 = nxt[t]
        a2 = prv[t]
        b2 = nxt[h]
        nxt[a1] = b1
        prv[b1] = a1
        nxt[a2] = b2
        prv[b2] = a2
        alive[h] = False
        alive[t] = False
        face[fb] = fa
    ring = np.empty(H, np.int64)
    offsets = np.zeros(H + 1, np.int64)
    seen = np.zeros(H, np.bool_)
    n_out = 0
    pos = 0
    for h in range(H):
        if not alive[h] or seen[h]:
            continue
        e = h
        while not seen[e]:
            seen[e] = True
            ring[pos] = org[e]
            pos += 1
            e = nxt[e]
        n_out += 1
        offsets[n_out] = pos
    return ring[:pos], offsets[: n_out + 1]


def _hertel_mehlhorn(poly: Polygon) -> list[np.ndarray]:
    """Split a polygon (holes allowed) into convex pieces: shapely's constrained Delaunay
    triangulation (O(n log n)), then one linear Hertel-Mehlhorn pass of merges."""
    tris = shapely.get_parts(shapely.constrained_delaunay_triangles(poly))
    if len(tris) == 0:
        return []
    xy = shapely.get_coordinates(tris).reshape(len(tris), 4, 2)[:, :3]
    a, b, c = xy[:, 0], xy[:, 1], xy[:, 2]
    area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    xy = xy[area2 != 0]
    flip = area2[area2 != 0] < 0
    xy[flip] = xy[flip][:, ::-1]
    flat = np.ascontiguousarray(xy.reshape(-1, 2))
    keys, first, ids = np.unique(flat.view(np.complex128).ravel(), return_index=True,
                                 return_inverse=True)
    P = flat[first]
    ring, offsets = _merge_triangles(P, ids.reshape(-1, 3).astype(np.int64))
    return [P[ring[offsets[i]:offsets[i + 1]]] for i in range(len(offsets) - 1)]


def _split_convex(v: np.ndarray, k: int = MAX_PART_VERTICES) -> list[np.ndarray]:
    """A convex CCW ring cut by chords into convex pieces of at most ``k`` vertices."""
    out, todo = [], [v]
    while todo:
        r = todo.pop()
        if len(r) <= k:
            out.append(r)
            continue
        j = len(r) // 2
        todo.append(r[: j + 1])
        todo.append(np.vstack([r[j:], r[:1]]))
    return out


def convex_decomposition(polygons: list[Polygon], tol: float = TOUCH_TOL) -> ConvexParts:
    """Pack obstacles into convex parts: convex ones as given, others split exactly.

    A polygon may have holes (it is then always split). Convex parts with more than
    :data:`MAX_PART_VERTICES` vertices are cut by chords. ``tol`` is the touch tolerance
    the kernels use with these parts.
    """
    rings: list[np.ndarray] = []
    owners: list[int] = []
    for k, poly in enumerate(polygons):
        v = _ring(poly)
        if len(poly.interiors) == 0 and _is_convex(v):
            pieces = _split_convex(v)
        else:
            pieces = []
            for piece in _hertel_mehlhorn(poly):
                pieces.extend(_split_convex(piece))
        rings.extend(pieces)
        owners.extend([k] * len(pieces))
    n_verts = np.fromiter((len(r) for r in rings), dtype=np.int64, count=len(rings))
    offsets = np.zeros(len(rings) + 1, dtype=np.int64)
    np.cumsum(n_verts, out=offsets[1:])
    coords = np.concatenate(rings) if rings else np.zeros((0, 2))
    coords = np.ascontiguousarray(coords, dtype=np.float64)
    if rings:
        lo = np.minimum.reduceat(coords, offsets[:-1], axis=0)
        hi = np.maximum.reduceat(coords, offsets[:-1], axis=0)
        bbox = np.hstack([lo, hi])
    else:
        bbox = np.zeros((0, 4))
    return ConvexParts(coords, offsets, np.asarray(owners, dtype=np.int64),
                       np.ascontiguousarray(bbox), len(polygons), float(tol))


# ---------------------------------------------------------------------- the index
# long: a compiled kernel; the median split and the node stack are one loop nest
@cached_njit(nogil=True)
def _build_bvh(bbox, leaf_size):  # pragma: no cover - compiled
    """Median-split BVH over boxes. Node i's children are child[i] and child[i] + 1
    (child[i] = -1 for a leaf holding perm[lo[i]:hi[i]])."""
    P = bbox.shape[0]
    cx = 0.5 * (bbox[:, 0] + bbox[:, 2])
    cy = 0.5 * (bbox[:, 1] + bbox[:, 3])
    perm = np.arange(P)
    maxn = 2 * P + 1
    nbox = np.empty((maxn, 4))
    child = np.full(maxn, -1, np.int64)
    lo = np.zeros(maxn, np.int64)
    hi = np.zeros(maxn, np.int64)
    stack = np.empty((maxn, 3), np.int64)
    top = 0
    stack[0, 0] = 0
    stack[0, 1] = 0
    stack[0, 2] = P
    top = 1
    n_nodes = 1
    while top > 0:
        top -= 1
        node = stack[top, 0]
        a = stack[top, 1]
        b = stack[top, 2]
        x0 = np.inf
        y0 = np.inf
        x1 = -np.inf
        y1 = -np.inf
        c0 = np.inf
        c1 = -np.inf
        d0 = np.inf
        d1 = -np.inf
        for i in range(a, b):
            p = perm[i]
            x0 = min(x0, bbox[p, 0])
            y0 = min(y0, bbox[p, 1])
            x1 = max(x1, bbox[p, 2])
            y1 = max(y1, bbox[p, 3])
            c0 = min(c0, cx[p])
            c1 = max(c1, cx[p])
            d0 = min(d0, cy[p])
            d1 = max(d1, cy[p])
        nbox[node, 0] = x0
        nbox[node, 1] = y0
        nbox[node, 2] = x1
        nbox[node, 3] = y1
        lo[node] = a
        hi[node] = b
        if b - a <= leaf_size:
            continue
        sub = perm[a:b].copy()
        if c1 - c0 >= d1 - d0:
            order = np.argsort(cx[sub])
        else:
            order = np.argsort(cy[sub])
        perm[a:b] = sub[order]
        mid = (a + b) // 2
        left = n_nodes
        n_nodes += 2
        child[node] = left
        stack[top, 0] = left
        stack[top, 1] = a
        stack[top, 2] = mid
        top += 1
        stack[top, 0] = left + 1
        stack[top, 1] = mid
        stack[top, 2] = b
        top += 1
    return nbox[:n_nodes].copy(), child[:n_nodes].copy(), lo[:n_nodes].copy(), \
        hi[:n_nodes].copy(), perm


@cached_njit(nogil=True)
def _node_owners(child, lo, hi, perm, owner):  # pragma: no cover - compiled
    """The one obstacle all parts under a node belong to, or -1 (lets a walk skip a node
    whose obstacle the segment already hit)."""
    out = np.empty(child.shape[0], np.int64)
    for node in range(child.shape[0]):
        o = owner[perm[lo[node]]]
        for i in range(lo[node], hi[node]):
            if owner[perm[i]] != o:
                o = -1
                break
        out[node] = o
    return out


# ---------------------------------------------------------------------- kernels
@cached_njit(nogil=True)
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


@cached_njit(nogil=True, inline="always")
def _crosses(ax, ay, bx, by, sx, sy, px, py, qx, qy):  # pragma: no cover - compiled
    """Do segments ab (direction s = b - a) and pq cross properly (each strictly separates
    the other's ends)?"""
    o1 = sx * (py - ay) - sy * (px - ax)
    o2 = sx * (qy - ay) - sy * (qx - ax)
    ex = qx - px
    ey = qy - py
    o3 = ex * (ay - py) - ey * (ax - px)
    o4 = ex * (by - py) - ey * (bx - px)
    return o1 * o2 < 0.0 and o3 * o4 < 0.0


@cached_njit(nogil=True)
def _segment_polygon_distance(ax, ay, bx, by, verts, s0, n, stop):  # pragma: no cover
    """Exact distance from segment ab to the closed convex CCW polygon verts[s0:s0+n].

    Returns as soon as the distance is known to be <= ``stop`` (then the value returned
    is <= stop, exact or 0).
    """
    # is endpoint a inside (closed)? then the distance is 0
    inside = True
    for j in range(n):
        k = j + 1 if j + 1 < n else 0
        vx = verts[s0 + j, 0]
        vy = verts[s0 + j, 1]
        cr = (verts[s0 + k, 0] - vx) * (ay - vy) - (verts[s0 + k, 1] - vy) * (ax - vx)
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
        px = verts[s0 + j, 0]
        py = verts[s0 + j, 1]
        qx = verts[s0 + k, 0]
        qy = verts[s0 + k, 1]
        if _crosses(ax, ay, bx, by, sx, sy, px, py, qx, qy):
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


@cached_njit(nogil=True)
def _segment_polygon_distance_xfirst(ax, ay, bx, by, verts, s0, n, stop):  # pragma: no cover
    """:func:`_segment_polygon_distance` with the cheap crossing tests first: the same
    value when the distance is > ``stop``, a value <= ``stop`` otherwise (the same
    verdict). Pays off where most tested parts are hit (the index kernel)."""
    sx = bx - ax
    sy = by - ay
    for j in range(n):
        k = j + 1 if j + 1 < n else 0
        px = verts[s0 + j, 0]
        py = verts[s0 + j, 1]
        qx = verts[s0 + k, 0]
        qy = verts[s0 + k, 1]
        if _crosses(ax, ay, bx, by, sx, sy, px, py, qx, qy):
            return 0.0
    return _segment_polygon_distance(ax, ay, bx, by, verts, s0, n, stop)


@cached_njit(nogil=True)
def _walls_min(Wi, walls, best):  # pragma: no cover - compiled
    for s in range(Wi.shape[0]):
        x = Wi[s, 0]
        y = Wi[s, 1]
        w = min(x - walls[0], walls[2] - x, y - walls[1], walls[3] - y)
        if w < 0.0:
            w = 0.0
        if w < best:
            best = w
    return best


@cached_njit(nogil=True)
def _path_cv_dist(Wi, verts, offsets, owner, bbox, tol, walls, use_walls, want_dist):
    """Collision degree and clearance of one polyline Wi (M, 2), scanning every part."""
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
            d = _segment_polygon_distance(ax, ay, bx, by, verts, offsets[p],
                                          offsets[p + 1] - offsets[p], tol)
            if d <= tol:
                count += 1
                last_hit = o
                best = 0.0
            elif d < best:
                best = d
    if use_walls and want_dist:
        best = _walls_min(Wi, walls, best)
    if count > 0:
        best = 0.0
    return count, best


@cached_njit(nogil=True)
def _box_lower_bound(ax, ay, bx, by, sx0, sy0, sx1, sy1, bx0, by0, bx1, by1, inv_len,
                     slack):  # pragma: no cover - compiled
    """A lower bound of the distance from segment ab to the box: the larger of the gap
    between the boxes and the distance from ab's line to the box (less ``slack``)."""
    gx = max(bx0 - sx1, sx0 - bx1, 0.0)
    gy = max(by0 - sy1, sy0 - by1, 0.0)
    lb = np.sqrt(gx * gx + gy * gy)
    if inv_len > 0.0:
        dx = bx - ax
        dy = by - ay
        c1 = dx * (by0 - ay) - dy * (bx0 - ax)
        c2 = dx * (by0 - ay) - dy * (bx1 - ax)
        c3 = dx * (by1 - ay) - dy * (bx0 - ax)
        c4 = dx * (by1 - ay) - dy * (bx1 - ax)
        if c1 > 0.0 and c2 > 0.0 and c3 > 0.0 and c4 > 0.0:
            ld = min(min(c1, c2), min(c3, c4)) * inv_len - slack
        elif c1 < 0.0 and c2 < 0.0 and c3 < 0.0 and c4 < 0.0:
            ld = -max(max(c1, c2), max(c3, c4)) * inv_len - slack
        else:
            ld = 0.0
        if ld > lb:
            lb = ld
    return lb


# long: a compiled hot-path kernel: BVH walk, hit stamps and clearance bound in one loop
@cached_njit(nogil=True)
def _path_cv_dist_index(Wi, verts, offsets, owner, bbox, tol, walls, use_walls, want_dist,
                        nbox, child, lo, hi, perm, nown, slack, stamp, seg0):  # pragma: no cover
    """As :func:`_path_cv_dist`, walking the BVH; ``stamp`` (n_obstacles,) marks the
    obstacles already hit by segment ``seg0 + s`` so that each counts once."""
    M = Wi.shape[0]
    best = np.inf
    count = 0
    stack = np.empty(128, np.int64)
    lbs = np.empty(128)
    for s in range(M - 1):
        ax = Wi[s, 0]
        ay = Wi[s, 1]
        bx = Wi[s + 1, 0]
        by = Wi[s + 1, 1]
        sx0 = min(ax, bx)
        sx1 = max(ax, bx)
        sy0 = min(ay, by)
        sy1 = max(ay, by)
        ln = np.sqrt((bx - ax) * (bx - ax) + (by - ay) * (by - ay))
        inv_len = 1.0 / ln if ln > 0.0 else 0.0
        sid = seg0 + s
        top = 1
        stack[0] = 0
        lbs[0] = _box_lower_bound(ax, ay, bx, by, sx0, sy0, sx1, sy1, nbox[0, 0], nbox[0, 1],
                                  nbox[0, 2], nbox[0, 3], inv_len, slack)
        while top > 0:
            top -= 1
            node = stack[top]
            lb = lbs[top]  # computed at push time; best may have dropped since
            if lb > tol and (lb >= best or not want_dist):
                continue
            if nown[node] >= 0 and stamp[nown[node]] == sid:
                continue  # its one obstacle is already counted for this segment
            c = child[node]
            if c >= 0:
                l0 = _box_lower_bound(ax, ay, bx, by, sx0, sy0, sx1, sy1, nbox[c, 0],
                                      nbox[c, 1], nbox[c, 2], nbox[c, 3], inv_len, slack)
                l1 = _box_lower_bound(ax, ay, bx, by, sx0, sy0, sx1, sy1, nbox[c + 1, 0],
                                      nbox[c + 1, 1], nbox[c + 1, 2], nbox[c + 1, 3], inv_len,
                                      slack)
                ok0 = l0 <= tol or (want_dist and l0 < best)
                ok1 = l1 <= tol or (want_dist and l1 < best)
                if ok0 and ok1:  # the nearer child is popped first
                    if l0 <= l1:
                        stack[top] = c + 1
                        lbs[top] = l1
                        stack[top + 1] = c
                        lbs[top + 1] = l0
                    else:
                        stack[top] = c
                        lbs[top] = l0
                        stack[top + 1] = c + 1
                        lbs[top + 1] = l1
                    top += 2
                elif ok0:
                    stack[top] = c
                    lbs[top] = l0
                    top += 1
                elif ok1:
                    stack[top] = c + 1
                    lbs[top] = l1
                    top += 1
                continue
            for i in range(lo[node], hi[node]):
                p = perm[i]
                o = owner[p]
                if stamp[o] == sid:
                    continue
                lbp = _box_lower_bound(ax, ay, bx, by, sx0, sy0, sx1, sy1, bbox[p, 0],
                                       bbox[p, 1], bbox[p, 2], bbox[p, 3], inv_len, slack)
                if lbp > tol and (lbp >= best or not want_dist):
                    continue
                d = _segment_polygon_distance_xfirst(ax, ay, bx, by, verts, offsets[p],
                                                     offsets[p + 1] - offsets[p], tol)
                if d <= tol:
                    count += 1
                    stamp[o] = sid
                    best = 0.0
                elif d < best:
                    best = d
    if use_walls and want_dist:
        best = _walls_min(Wi, walls, best)
    if count > 0:
        best = 0.0
    return count, best


@cached_njit(nogil=True)
def _polyline_cv_dist(Wi, verts, offsets, owner, bbox, tol, walls, use_walls, want_dist,
                     use_index, nbox, child, lo, hi, perm, nown, slack, stamp,
                     seg0):  # pragma: no cover - compiled
    """Collision degree and clearance of one polyline Wi (M, 2), by the BVH walk or the
    scan (the arguments as :func:`_kernel_args` gives them; ``stamp`` and the first
    segment's id ``seg0`` as :func:`_path_cv_dist_index` reads them). For compiled callers."""
    if use_index:
        return _path_cv_dist_index(Wi, verts, offsets, owner, bbox, tol, walls, use_walls,
                                   want_dist, nbox, child, lo, hi, perm, nown, slack, stamp,
                                   seg0)
    return _path_cv_dist(Wi, verts, offsets, owner, bbox, tol, walls, use_walls, want_dist)


@cached_njit(nogil=True)
def _fill_waypoints(Wi, y, xs, origin, target, u, nrm):  # pragma: no cover - compiled
    """Wi (m + 2, 2) = the global waypoints S, p_1..p_m, T of the y' values ``y`` (m,) on
    the lines at ``xs`` (m + 2,), as ``PathModel.waypoints`` places them."""
    m = y.shape[0]
    for j in range(m + 2):
        yj = 0.0 if (j == 0 or j == m + 1) else y[j - 1]
        Wi[j, 0] = origin[0] + xs[j] * u[0] + yj * nrm[0]
        Wi[j, 1] = origin[1] + xs[j] * u[1] + yj * nrm[1]
    Wi[0, 0] = origin[0]  # exact endpoints, no rounding from the transform
    Wi[0, 1] = origin[1]
    Wi[m + 1, 0] = target[0]
    Wi[m + 1, 1] = target[1]


@cached_njit(nogil=True)
def _paths_kernel(W, verts, offsets, owner, bbox, tol, walls, use_walls, want_dist, cv, dmin,
                  use_index, nbox, child, lo, hi, perm, nown, slack, n_obstacles):
    stamp = np.full(max(n_obstacles, 1), -1, np.int64)
    M = W.shape[1]
    for i in range(W.shape[0]):
        c, d = _polyline_cv_dist(W[i], verts, offsets, owner, bbox, tol, walls, use_walls,
                                want_dist, use_index, nbox, child, lo, hi, perm, nown, slack,
                                stamp, i * M)
        cv[i] = c
        dmin[i] = d


@cached_njit(nogil=True)
def _encoded_kernel(X, xs, origin, target, u, nrm, alpha, verts, offsets, owner, bbox, tol,
                    walls, use_walls, F, cv, use_index, nbox, child, lo, hi, perm, nown, slack,
                    n_obstacles):  # pragma: no cover - compiled
    """Whole evaluation of line-encoded paths: y' values X (N, m) on lines at xs (m+2,).

    Writes F (N, 3) = (length, smoothness in degrees, exp(-alpha d)) and cv (N,).
    """
    N = X.shape[0]
    m = X.shape[1]
    Wi = np.empty((m + 2, 2))
    deg = 180.0 / np.pi
    stamp = np.full(max(n_obstacles, 1), -1, np.int64)
    for i in range(N):
        length = 0.0
        smooth = 0.0
        pdx = 1.0
        pdy = 0.0  # the robot starts facing T: the x' axis
        for j in range(1, m + 2):
            y = 0.0 if j == m + 1 else X[i, j - 1]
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
        _fill_waypoints(Wi, X[i], xs, origin, target, u, nrm)
        c, d = _polyline_cv_dist(Wi, verts, offsets, owner, bbox, tol, walls, use_walls, True,
                                 use_index, nbox, child, lo, hi, perm, nown, slack, stamp,
                                 i * (m + 2))
        F[i, 0] = length
        F[i, 1] = smooth
        F[i, 2] = np.exp(-alpha * d)
        cv[i] = c


_NO_INDEX = (np.zeros((1, 4)), np.full(1, -1, np.int64), np.zeros(1, np.int64),
             np.zeros(1, np.int64), np.zeros(0, np.int64), np.full(1, -1, np.int64), 0.0)


def _kernel_args(parts: ConvexParts, tol: float | None, index: bool | None) -> tuple:
    """The obstacles' arrays for the compiled kernels: ((coords, offsets, owner, bbox, tol),
    (use_index, the BVH's arrays, n_obstacles))."""
    use = parts.uses_index if index is None else bool(index)
    idx = parts.index if use else _NO_INDEX
    t = parts.tol if tol is None else float(tol)
    return (parts.coords, parts.offsets, parts.owner, parts.bbox, t), (use, *idx,
                                                                     max(parts.n_obstacles, 1))


def _walls_arg(walls: tuple[float, float, float, float] | None) -> tuple[np.ndarray, bool]:
    """The walls as the compiled kernels take them: (the box as a float array, whether
    they count)."""
    box = walls if walls is not None else (0.0, 0.0, 0.0, 0.0)
    return np.asarray(box, dtype=np.float64), walls is not None


def path_collisions_and_clearance(
    W: np.ndarray,
    parts: ConvexParts,
    walls: tuple[float, float, float, float] | None = None,
    tol: float | None = None,
    clearance: bool = True,
    index: bool | None = None,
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
    tol : float, optional
        Touch tolerance; the parts' own (``parts.tol``) when None.
    clearance : bool
        If False only the collision degree is computed (the clearance is returned as inf
        for collision-free paths).
    index : bool, optional
        Force the BVH kernel (True) or the scan kernel (False); by default the BVH from
        :data:`INDEX_MIN_PARTS` parts on. Both give identical results.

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
        raise HMOBBPSOError(f"waypoints must have shape (N, M>=2, 2), got {W.shape}")
    n = W.shape[0]
    cv = np.zeros(n, dtype=np.int64)
    d = np.empty(n, dtype=np.float64)
    geo, idx = _kernel_args(parts, tol, index)
    _paths_kernel(W, *geo, *_walls_arg(walls), bool(clearance), cv, d, *idx)
    return cv, d


def _check_shape(a: np.ndarray, shape: tuple[int | None, ...], name: str) -> None:
    """An error unless ``a`` has ``shape`` (None: any length): the compiled kernels
    index their arrays without bounds checks."""
    ok = a.ndim == len(shape) and all(s is None or s == n for s, n in zip(shape, a.shape,
                                                                          strict=True))
    if not ok:
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + \
            ("," if len(shape) == 1 else "") + ")"
        raise HMOBBPSOError(f"{name} must have shape {want}, got {a.shape}")


def evaluate_encoded(
    X: np.ndarray, xs: np.ndarray, origin: np.ndarray, target: np.ndarray, u: np.ndarray,
    normal: np.ndarray, alpha: float, parts: ConvexParts,
    walls: tuple[float, float, float, float] | None = None, tol: float | None = None,
    index: bool | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Objectives and collision degree of paths given by their y' on lines at x' = ``xs``.

    ``X`` (N, m) holds the y' of the inner waypoints, ``xs`` (m+2,) the x' of all waypoints
    (0 and |ST| at the ends); ``origin`` + x' u + y' normal maps to global coordinates.
    Returns F (N, 3) = (length, smoothness in degrees, exp(-alpha d)) and cv (N,) int64.
    ``tol`` and ``index`` as in :func:`path_collisions_and_clearance`.
    """
    X = np.ascontiguousarray(X, dtype=np.float64)
    xs = np.ascontiguousarray(xs, dtype=np.float64)
    _check_shape(xs, (None,), "xs")
    _check_shape(X, (None, xs.shape[0] - 2), "X")
    for name, v in (("origin", origin), ("target", target), ("u", u), ("normal", normal)):
        _check_shape(np.asarray(v), (2,), name)
    n = X.shape[0]
    F = np.empty((n, 3))
    cv = np.zeros(n, dtype=np.int64)
    f64 = np.float64
    geo, idx = _kernel_args(parts, tol, index)
    _encoded_kernel(X, xs, np.asarray(origin, f64), np.asarray(target, f64),
                    np.asarray(u, f64), np.asarray(normal, f64), float(alpha), *geo,
                    *_walls_arg(walls), F, cv, *idx)
    return F, cv


def segment_collisions_and_clearance(
    A: np.ndarray, B: np.ndarray, parts: ConvexParts, tol: float | None = None,
    clearance: bool = True, index: bool | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-segment collision count (obstacles hit) and clearance, for segments A[i]-B[i].

    ``A`` and ``B`` have shape (S, 2); returns two (S,) arrays as
    :func:`path_collisions_and_clearance` does for one-segment paths.
    """
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    return path_collisions_and_clearance(np.stack([A, B], axis=1), parts, None, tol, clearance,
                                         index)


