"""Post-processing of planned paths: shorter, never worse in any objective, verified.

:func:`refine_front` takes the final set of any algorithm on a :class:`PathPlanning` problem
(``refine_front(problem, res.X)``) or any collision-free polylines from S to T
(``paths=``) and improves each path without worsening any of its three objectives:

1. **shortcutting** — the shortest subsequence of the path's vertices whose segments are all
   collision-free, at least as far from every obstacle as the whole path was, and turn by no
   more than the path's smoothness (an exact dynamic programme over vertex pairs);
2. **subdivision and tightening** — long segments get extra vertices, and each vertex is pulled
   toward the midpoint of its neighbours (a move that cannot lengthen the path) as far as the
   same three conditions allow; then shortcutting again. Repeated at finer spacings, the path
   converges toward the shortest path of its homotopy class among the obstacles grown by the
   path's own clearance, and may gain vertices (it is no longer restricted to the m lines).

Every candidate is checked by the package's compiled kernel
(:func:`~pymoo_hmobbpso.geometry.path_collisions_and_clearance`) and every result is
re-evaluated by :func:`path_objectives`; a path whose re-evaluated objectives are not all at
most its source's (exactly, no tolerance) falls back to the last stage that passed, at worst
the source itself. The result is the non-dominated subset of the refined paths.

:func:`fillet` rounds the corners of a path with circular arcs (bounded curvature), under the
same never-worse rule; ``refine_front(..., smooth=radius)`` applies it to every refined path.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pymoo_hmobbpso.checks import check_float
from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.geometry import path_collisions_and_clearance
from pymoo_hmobbpso.problem import PathPlanning

__all__ = ["RefinedFront", "Fillet", "path_objectives", "refine_front", "fillet"]

_DEG = 180.0 / np.pi
#: Pull steps tried for each vertex, as fractions of the way to its neighbours' midpoint.
_STEPS = (1.0, 0.5, 0.25, 0.125)
#: Relative rounding allowed for filleted paths: an arc's first point lies on the first
#: segment only to rounding, which can move theta_0 by ~1e-14 degrees.
_ROUND = 1e-12
#: With ``smooth=r``, paths are tightened to keep this x r more clearance than their source,
#: so that fillet arcs (which cut inside the corners) have room.
SMOOTH_MARGIN = 0.1


@dataclass(frozen=True, eq=False)
class RefinedFront:
    """A verified, non-dominated set of refined paths.

    Attributes
    ----------
    F : (n, 3) array
        Length, smoothness (degrees), safety exp(-alpha d) of each path, by
        :func:`path_objectives`.
    paths : list of (k, 2) arrays
        Waypoints in world coordinates, start and target included.
    clearance : (n,) array
        d, the minimum distance of each path to the obstacles (and walls when the problem
        counts them).
    source : (n,) int array
        Index of each path's source in the input (row of ``X`` or item of ``paths``).
    source_F : (n, 3) array
        The objectives of each path's source, by the same function.
    curvature : (n,) array or None
        With ``smooth=``: the largest curvature 1/r of each path's fillet arcs (0 for a
        straight path, inf if some corner had to stay sharp); None without smoothing.
    """

    F: np.ndarray
    paths: list[np.ndarray]
    clearance: np.ndarray
    source: np.ndarray
    source_F: np.ndarray
    curvature: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.paths)


@dataclass(frozen=True, eq=False)
class Fillet:
    """A path with rounded corners: waypoints and the largest curvature of its arcs."""

    path: np.ndarray
    curvature: float


# ====================================================================== objectives
def _check_problem(problem: object) -> PathPlanning:
    if not isinstance(problem, PathPlanning):
        raise HMOBBPSOError(f"problem must be a PathPlanning, got {type(problem).__name__}")
    return problem


def _walls(problem: PathPlanning):
    return problem.scenario.bounds if problem.wall_clearance else None


def _pad(paths: Sequence[np.ndarray], extra: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Paths as one (n, K, 2) array padded by repeating each path's last point."""
    k = np.array([len(p) for p in paths], dtype=np.int64)
    K = int(k.max(initial=2)) + extra
    W = np.empty((len(paths), K, 2))
    for i, p in enumerate(paths):
        W[i, : len(p)] = p
        W[i, len(p):] = p[-1]
    return W, k


def _angles(d0: np.ndarray, d1: np.ndarray) -> np.ndarray:
    """Angle in degrees between direction vectors (..., 2), atan2(|cross|, dot); 0 if one is 0."""
    cross = d0[..., 0] * d1[..., 1] - d0[..., 1] * d1[..., 0]
    dot = d0[..., 0] * d1[..., 0] + d0[..., 1] * d1[..., 1]
    return np.arctan2(np.abs(cross), dot) * _DEG


def _evaluate_padded(problem: PathPlanning, W: np.ndarray):
    D = np.diff(W, axis=1)  # padding adds zero-length segments: no length, no turn
    seg = np.sqrt(D[..., 0] * D[..., 0] + D[..., 1] * D[..., 1])
    length = np.cumsum(seg, axis=1)[:, -1]  # sequential, as the compiled evaluator sums
    prev = np.concatenate([np.broadcast_to(problem.u, (len(W), 1, 2)), D[:, :-1]], axis=1)
    smooth = _angles(prev, D).max(axis=1)  # theta_0 against S->T, then the turn at each p_j
    cv, d = path_collisions_and_clearance(W, problem.scenario.parts, walls=_walls(problem))
    F = np.column_stack([length, smooth, np.exp(-problem.alpha * d)])
    return F, cv, d


def path_objectives(problem: PathPlanning,
                    paths: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The problem's objectives, collision degree and clearance of arbitrary polylines.

    ``paths`` are (k, 2) waypoint arrays from S to T in world coordinates (any k >= 2; the
    line encoding is not assumed). Length is the sum of segment lengths; smoothness the
    largest of theta_0 (the first segment against S->T) and the turns at the inner vertices,
    in degrees; safety exp(-alpha d) with d from the package's kernel (walls counted iff the
    problem's ``wall_clearance``). For the paths of encoded decision vectors
    (``problem.waypoints(X)``) this agrees with ``problem.evaluate(X)`` to rounding (1e-12
    relative; the same clearance d bit for bit, and exp(-alpha d) to an ulp). Consecutive
    repeated vertices carry no direction and must be removed first (:func:`refine_front`
    does). Returns F (n, 3), cv (n,), d (n,).
    """
    problem = _check_problem(problem)
    if len(paths) == 0:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64), np.zeros(0)
    return _evaluate_padded(problem, _pad([np.asarray(p, dtype=float) for p in paths])[0])


# ====================================================================== input
def _as_paths(problem: PathPlanning, X, paths) -> list[np.ndarray]:
    sc = problem.scenario
    if (X is None) == (paths is None):
        raise HMOBBPSOError("give exactly one of X (decision vectors) and paths (waypoint arrays)")
    if X is not None:
        try:
            X2 = np.asarray(X, dtype=float)
        except (TypeError, ValueError) as exc:
            raise HMOBBPSOError(f"X must be a numeric array of shape (N, {problem.n_var})") from exc
        if X2.ndim == 1 and X2.size == problem.n_var:
            X2 = X2[None]
        if X2.ndim != 2 or X2.shape[1] != problem.n_var:
            raise HMOBBPSOError(f"X must have shape (N, {problem.n_var}), got {X2.shape}")
        if not np.all(np.isfinite(X2)):
            raise HMOBBPSOError("X has a non-finite value (NaN or inf)")
        return list(problem.waypoints(X2)) if len(X2) else []
    if isinstance(paths, np.ndarray) and paths.ndim == 2:
        raise HMOBBPSOError("paths must be a list of (k, 2) arrays (or an (N, k, 2) array), "
                         f"got one array of shape {paths.shape}")
    out = []
    for i, p in enumerate(paths):
        try:
            W = np.array(p, dtype=float)
        except (TypeError, ValueError) as exc:
            raise HMOBBPSOError(f"paths[{i}] must be a (k, 2) array of numbers") from exc
        if W.ndim != 2 or W.shape[1] != 2 or len(W) < 2:
            raise HMOBBPSOError(f"paths[{i}] must have shape (k >= 2, 2), got {W.shape}")
        if not np.all(np.isfinite(W)):
            raise HMOBBPSOError(f"paths[{i}] has a non-finite coordinate (NaN or inf)")
        scale = max(1.0, float(np.abs(sc.start).max()), float(np.abs(sc.target).max()))
        for end, want, what in ((W[0], sc.start, "start"), (W[-1], sc.target, "target")):
            if np.hypot(*(end - want)) > 1e-9 * scale:
                raise HMOBBPSOError(f"paths[{i}] must begin at the start and end at the target; "
                                 f"its {what} point is {tuple(end)}, not {tuple(want)}")
        W[0], W[-1] = sc.start, sc.target
        keep = np.ones(len(W), dtype=bool)
        keep[1:] = np.any(W[1:] != W[:-1], axis=1)
        keep[-1] = True
        W = W[keep]
        if len(W) > 2 and np.array_equal(W[-1], W[-2]):
            W = np.delete(W, -2, axis=0)
        out.append(W)
    return out


# ====================================================================== operators
def _shortcut(problem: PathPlanning, P: np.ndarray, dmin: float, smax: float) -> np.ndarray:
    """Shortest vertex subsequence with every segment valid and every turn <= smax (DP)."""
    k = len(P)
    if k <= 2:
        return P
    i, j = np.triu_indices(k, 1)
    cv, d = path_collisions_and_clearance(np.stack([P[i], P[j]], axis=1),
                                          problem.scenario.parts, walls=_walls(problem))
    E = np.zeros((k, k), dtype=bool)
    E[i, j] = (cv == 0) & (d >= dmin)
    E[np.arange(k - 1), np.arange(1, k)] = True  # the path's own segments are valid
    D = P[None, :, :] - P[:, None, :]  # D[a, b] = P[b] - P[a]
    L = np.hypot(D[..., 0], D[..., 1])
    cost = np.full((k, k), np.inf)  # cost[a, b]: best length ending with segment a -> b
    pred = np.full((k, k), -1, dtype=np.int64)
    first = E[0].copy()
    first[1:] &= _angles(problem.u, D[0, 1:]) <= smax
    cost[0, first] = L[0, first]
    for a in range(1, k - 1):
        h = np.flatnonzero(np.isfinite(cost[:a, a]))
        js = np.flatnonzero(E[a, a + 1:]) + a + 1
        if len(h) == 0 or len(js) == 0:
            continue
        ok = _angles(D[h, a][:, None, :], D[a, js][None, :, :]) <= smax  # (h, j)
        c = np.where(ok, cost[h, a][:, None], np.inf)
        best = np.argmin(c, axis=0)
        val = c[best, np.arange(len(js))] + L[a, js]
        better = val < cost[a, js]
        cost[a, js[better]] = val[better]
        pred[a, js[better]] = h[best[better]]
    a = int(np.argmin(cost[:, k - 1]))
    if not np.isfinite(cost[a, k - 1]):
        return P
    order = [k - 1, a]
    b = k - 1
    while a != 0:
        a, b = int(pred[a, b]), a
        order.append(a)
    return P[order[::-1]]


def _subdivide(P: np.ndarray, h: float) -> np.ndarray:
    """Insert equally spaced vertices into every segment longer than h."""
    seg = np.hypot(*np.diff(P, axis=0).T)
    n = np.maximum(1, np.ceil(seg / h).astype(np.int64))
    if np.all(n == 1):
        return P
    out = [P[:1]]
    for s in range(len(P) - 1):
        t = np.arange(1, n[s] + 1)[:, None] / n[s]
        pts = P[s] + t * (P[s + 1] - P[s])
        pts[-1] = P[s + 1]
        out.append(pts)
    return np.concatenate(out)


def _pull(problem: PathPlanning, paths: list[np.ndarray], dmin: np.ndarray, smax: np.ndarray,
          sweeps: int) -> list[np.ndarray]:
    """Move vertices toward their neighbours' midpoint while segments and turns stay valid.

    Vertices i = r (mod 3) move together: each affects only its two segments and the turns at
    i - 1, i, i + 1, which involve no other moving vertex. All paths at once, one kernel call
    per colour and sweep.
    """
    W, k = _pad(paths, extra=1)
    n, K, _ = W.shape
    idx = np.arange(K)
    inner = (idx[None, :] >= 1) & (idx[None, :] <= (k[:, None] - 2))
    u = problem.u
    parts = problem.scenario.parts
    walls = _walls(problem)
    ts = np.asarray(_STEPS)[:, None, None]
    scale = float(problem.st_length)
    for _ in range(sweeps):
        moved = 0.0
        for r in range(3):
            pn, pi = np.nonzero(inner & (idx[None, :] % 3 == r))
            if len(pn) == 0:
                continue
            a, p, b = W[pn, pi - 1], W[pn, pi], W[pn, pi + 1]
            c = W[pn, pi + 2]  # past T: T again (padding), so no turn counts at T
            da = np.where((pi - 1 == 0)[:, None], u, a - W[pn, np.maximum(pi - 2, 0)])
            db = c - b
            q = p + ts * (0.5 * (a + b) - p)  # (steps, M, 2)
            S = len(_STEPS)
            cand = np.stack([np.broadcast_to(a, q.shape), q, np.broadcast_to(b, q.shape)],
                            axis=2).reshape(-1, 3, 2)
            cv, d = path_collisions_and_clearance(cand, parts, walls=walls)
            cv, d = cv.reshape(S, -1), d.reshape(S, -1)
            d1, d2 = q - a, b - q
            short = np.minimum(np.hypot(d1[..., 0], d1[..., 1]), np.hypot(d2[..., 0], d2[..., 1]))
            turn = np.maximum(np.maximum(_angles(da, d1), _angles(d1, d2)), _angles(d2, db))
            ok = (cv == 0) & (d >= dmin[pn]) & (turn <= smax[pn]) & (short > 1e-9 * scale)
            pick = np.argmax(ok, axis=0)
            has = ok[pick, np.arange(len(pn))]
            if not np.any(has):
                continue
            new = q[pick[has], np.flatnonzero(has)]
            moved = max(moved, float(np.abs(new - p[has]).max()))
            W[pn[has], pi[has]] = new
        if moved <= 1e-7 * scale:
            break
    return [W[i, : k[i]].copy() for i in range(n)]


# ====================================================================== smoothing
def _fillet_corner(a, v, b, r):
    """Arc of radius r tangent to segments a-v and v-b, as points from the first tangent point."""
    e1 = (v - a) / np.hypot(*(v - a))
    e2 = (b - v) / np.hypot(*(b - v))
    phi = np.arctan2(abs(e1[0] * e2[1] - e1[1] * e2[0]), e1 @ e2)  # turning angle
    t = r * np.tan(phi / 2)
    p1, p2 = v - t * e1, v + t * e2
    side = np.sign(e1[0] * e2[1] - e1[1] * e2[0])  # +1 left turn
    nrm = side * np.array([-e1[1], e1[0]])
    centre = p1 + r * nrm
    return p1, p2, centre, phi, side


def _largest_free_arc(a, v, b, phi: float, rmax: float, arc_step: float, parts, walls,
                      need: float) -> tuple[np.ndarray | None, float]:
    """The fillet arc at corner ``v`` (between ``a`` and ``b``, turning by ``phi``) of the
    largest radius <= ``rmax`` (halving down to rmax / 1024) that keeps the corner
    collision-free with clearance >= ``need``; (None, 0) when none does."""
    r = rmax
    while r >= rmax / 1024:
        p1, p2, centre, _, side = _fillet_corner(a, v, b, r)
        n_arc = max(1, int(np.ceil(phi * _DEG / arc_step)))
        start = np.arctan2(*(p1 - centre)[::-1])
        ang = start + side * phi * np.arange(n_arc + 1) / n_arc
        arc = centre + r * np.column_stack([np.cos(ang), np.sin(ang)])
        arc[0], arc[-1] = p1, p2
        cv, d = path_collisions_and_clearance(np.vstack([a, arc, b])[None], parts, walls=walls)
        if cv[0] == 0 and d[0] >= need:
            return arc, r
        r /= 2
    return None, 0.0


def fillet(problem: PathPlanning, path: np.ndarray, radius: float,
           arc_step: float = 5.0, min_clearance: float | None = None) -> Fillet:
    """Round every inner corner of ``path`` with a circular arc of radius at most ``radius``.

    Each corner gets the largest radius <= ``radius`` whose tangent points stay within the
    half of both adjacent segments (so arcs never overlap) and whose arc keeps the path
    collision-free, at least ``min_clearance`` (default: the path's own clearance) from the
    obstacles and no worse in any objective than ``path``; if no radius down to radius / 1024
    qualifies the corner stays sharp. Never worse means here: to 1e-12 relative (an arc's
    tangent point lies on its segment only to rounding). An arc cuts inside its corner, so
    a path that touches its clearance at a corner can only keep it sharp there:
    ``refine_front(..., smooth=)`` therefore tightens with a margin first. Arcs are
    discretised with turns of at most ``arc_step`` degrees. The turn theta_0 at S (the robot's
    initial heading) is not a corner. Returns the new waypoints and the largest curvature
    1/r used (inf if a corner turning by more than ``arc_step`` stayed sharp).
    """
    problem = _check_problem(problem)
    radius = check_float(radius, "radius", 0.0, low_open=True)
    arc_step = check_float(arc_step, "arc_step (degrees)", 0.0, 90.0, low_open=True)
    P = _as_paths(problem, None, [path])[0]
    F0, cv0, d0 = path_objectives(problem, [P])
    if cv0[0] > 0:
        raise HMOBBPSOError("path must be collision-free")
    need = float(d0[0]) if min_clearance is None else float(min_clearance)
    parts, walls = problem.scenario.parts, _walls(problem)
    out = [P[0]]
    kmax = 0.0
    for i in range(1, len(P) - 1):
        a, v, b = out[-1], P[i], P[i + 1]
        la, lb = np.hypot(*(v - a)), np.hypot(*(b - P[i]))
        e1, e2 = (v - a) / la, (b - v) / lb
        phi = float(np.arctan2(abs(e1[0] * e2[1] - e1[1] * e2[0]), e1 @ e2))
        if phi * _DEG <= 1e-12:
            out.append(v)
            continue
        # tangent points stay in the near half of each segment (all of it next to S or T)
        room_in = la if i == 1 else np.hypot(*(v - P[i - 1])) / 2
        room_out = lb if i == len(P) - 2 else lb / 2
        rmax = min(radius, min(room_in, room_out) / np.tan(phi / 2))
        arc, r = _largest_free_arc(a, v, b, phi, rmax, arc_step, parts, walls, need)
        if arc is not None:
            out.extend(arc)
            kmax = max(kmax, 1.0 / r)
        else:
            out.append(v)
            if phi * _DEG > arc_step:
                kmax = np.inf
    out.append(P[-1])
    Q = np.asarray(out)
    keep = np.ones(len(Q), dtype=bool)
    keep[1:] = np.any(np.diff(Q, axis=0) != 0, axis=1)
    Q = Q[keep]
    F1, cv1, d1 = path_objectives(problem, [Q])
    lim = F0[0] + _ROUND * (np.abs(F0[0]) + 1.0)
    worse = np.any(F1[0, :2] > lim[:2]) or (min_clearance is None and F1[0, 2] > lim[2])
    if cv1[0] > 0 or d1[0] < need or worse:
        return Fillet(P, 0.0 if len(P) == 2 else np.inf)
    return Fillet(Q, float(kmax))


# ====================================================================== the front
def _non_dominated(F: np.ndarray) -> np.ndarray:
    """Indices of the rows of F that no other row dominates (first of equal rows kept)."""
    n = len(F)
    keep = np.ones(n, dtype=bool)
    for i in range(n):
        le = np.all(F <= F[i], axis=1)
        lt = np.any(F < F[i], axis=1)
        if np.any(le & lt):
            keep[i] = False
        elif np.any(le[:i] & ~lt[:i] & keep[:i]):
            keep[i] = False  # a duplicate of a kept row
    return np.flatnonzero(keep)


def _refine_all(problem: PathPlanning, srcs: list[np.ndarray], F0: np.ndarray, d0: np.ndarray,
                dreq: np.ndarray, smax: np.ndarray, spacings: Sequence[float], sweeps: int):
    """Shortcut, then subdivide-tighten-shortcut per spacing; keep each path's last stage whose
    re-evaluated objectives are all at most its source's F0 (exactly)."""
    best = list(srcs)
    bestF, bestd = F0.copy(), d0.copy()

    def accept(cand: list[np.ndarray]) -> None:
        F, cv, d = path_objectives(problem, cand)
        good = (cv == 0) & np.all(F <= F0, axis=1)
        for i in np.flatnonzero(good):
            best[i], bestF[i], bestd[i] = cand[i], F[i], d[i]

    cur = [_shortcut(problem, p, dreq[i], smax[i]) for i, p in enumerate(srcs)]
    accept(cur)
    for s in spacings:
        h = s * problem.st_length
        cur = _pull(problem, [_subdivide(p, h) for p in cur], dreq, smax, sweeps)
        cur = [_shortcut(problem, p, dreq[i], smax[i]) for i, p in enumerate(cur)]
        accept(cur)
    return best, bestF, bestd


def refine_front(problem: PathPlanning, X: np.ndarray | None = None,
                 paths: Sequence[np.ndarray] | None = None, *, spacings: Sequence[float] = (
                     1 / 8, 1 / 16, 1 / 32), sweeps: int = 40,
                 smooth: float | None = None, arc_step: float = 5.0) -> RefinedFront:
    """Shorten every path of a front without worsening any objective; a verified front.

    Parameters
    ----------
    problem
        The :class:`PathPlanning` problem (its scenario, alpha and wall_clearance).
    X
        Decision vectors (N, m), e.g. ``res.X``; or
    paths
        collision-free polylines from S to T, (k, 2) arrays in world coordinates.
    spacings
        Subdivision rounds: before each, segments longer than spacing x |ST| are split.
    sweeps
        Maximum tightening sweeps per round.
    smooth
        If given, a fillet radius: every path is tightened keeping ``SMOOTH_MARGIN`` x smooth
        more clearance than its source, then its corners are rounded by :func:`fillet`
        (arcs of radius <= smooth), and ``curvature`` is reported. Smoothed paths are never
        worse than their source to 1e-12 relative; a path whose fillet fails keeps its
        unsmoothed refinement (curvature inf).
    arc_step
        Largest turn, in degrees, between two points of a discretised fillet arc.

    Returns the non-dominated subset of the refined paths; paths of the input that collide
    with an obstacle are dropped. Each refined path's objectives are at most its source's.
    """
    problem = _check_problem(problem)
    src = _as_paths(problem, X, paths)
    if isinstance(sweeps, bool) or not isinstance(sweeps, (int, np.integer)) or sweeps < 0:
        raise HMOBBPSOError(f"sweeps must be an integer >= 0, got {sweeps!r}")
    try:
        sp = [float(s) for s in spacings]
    except (TypeError, ValueError) as exc:
        raise HMOBBPSOError(f"spacings must be a sequence of numbers, got {spacings!r}") from exc
    if any(not np.isfinite(s) or s <= 0 for s in sp):
        raise HMOBBPSOError(f"spacings must be finite numbers > 0, got {spacings!r}")
    if smooth is not None and not (np.isfinite(float(smooth)) and float(smooth) > 0):
        raise HMOBBPSOError(f"smooth must be None or a fillet radius > 0, got {smooth!r}")
    empty = RefinedFront(np.zeros((0, 3)), [], np.zeros(0), np.zeros(0, dtype=np.int64),
                         np.zeros((0, 3)), None if smooth is None else np.zeros(0))
    if not src:
        return empty
    F0, cv0, d0 = path_objectives(problem, src)
    ok = np.flatnonzero(cv0 == 0)
    if len(ok) == 0:
        return empty
    F0, d0 = F0[ok], d0[ok]
    smax = F0[:, 1].copy()
    srcs = [src[i] for i in ok]
    best, bestF, bestd = _refine_all(problem, srcs, F0, d0, d0, smax, sp, sweeps)
    curv = None
    if smooth is not None:
        # tighten with a margin so that the arcs have room inside the corners, then fillet
        margin = SMOOTH_MARGIN * float(smooth)
        loose, _, _ = _refine_all(problem, srcs, F0, d0, d0 + margin, smax, sp, sweeps)
        fl = [fillet(problem, p, smooth, arc_step, min_clearance=d0[i])
              for i, p in enumerate(loose)]
        F, cv, d = path_objectives(problem, [f.path for f in fl])
        good = (cv == 0) & np.all(F <= F0 + _ROUND * (np.abs(F0) + 1.0), axis=1)
        curv = np.full(len(srcs), np.inf)
        for i in range(len(srcs)):
            if good[i]:
                best[i], bestF[i], bestd[i], curv[i] = fl[i].path, F[i], d[i], fl[i].curvature
            elif len(best[i]) == 2:
                curv[i] = 0.0
    keep = _non_dominated(bestF)
    return RefinedFront(
        F=bestF[keep], paths=[best[i] for i in keep], clearance=bestd[keep],
        source=ok[keep].astype(np.int64), source_F=F0[keep],
        curvature=None if curv is None else curv[keep])
