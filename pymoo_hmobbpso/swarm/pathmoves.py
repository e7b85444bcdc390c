"""Path-aware local moves for :class:`~pymoo_hmobbpso.PathPlanning`: shortcuts and string pulling.

A path is encoded by the y' of its waypoints on m equally spaced lines, with S and T at
y' = 0 (see :mod:`pymoo_hmobbpso.problem`). Because the lines are equally spaced, the
straight segment between waypoints i and j (0 <= i < j <= m + 1, S = 0, T = m + 1) passes
the lines in between at the linear interpolation of y'_i and y'_j. Two moves use that:

- **shortcut**: replace the waypoints strictly between i and j by that interpolation
  (the path's length cannot grow: a straight segment replaces a polyline between the same
  two points);
- **pull**: move every waypoint of a window part of the way, ``t`` in (0, 1], toward the
  midpoint of its two neighbours (one Jacobi step of string pulling; it shortens and
  straightens the path, the length-optimal y'_j given its neighbours is their mean).

:func:`path_moves` proposes candidates from feasible members; the caller evaluates them
and offers them to the archive, whose non-domination filter keeps a candidate only if no
member dominates it, so a move can never replace a member by a worse or colliding path.
On a problem that is not a ``PathPlanning`` :func:`supports_path_moves` is False and the
algorithm proposes nothing.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from pymoo.core.sampling import Sampling

from pymoo_hmobbpso.checks import check_float, check_int, check_probability, int_range
from pymoo_hmobbpso.compiled import cached_njit
from pymoo_hmobbpso.swarm._arith import _atan, _ipow

__all__ = ["supports_path_moves", "path_moves", "shortcut", "pull", "random_paths",
           "free_intervals", "snap_to_free", "detours", "blends", "interval_index",
           "ease_sharpest_turn", "toward_centres", "away_from_obstacles", "unblocked",
           "toward_smooth_curve", "clipped_turns", "evened_turns", "bottleneck_sides",
           "balanced_descents",
           "FreeIntervals", "PathSampling"]


def supports_path_moves(problem: object) -> bool:
    """True for a :class:`~pymoo_hmobbpso.PathPlanning` (or its model, ``PathModel``) in the
    S-T frame (the moves assume lines perpendicular to S-T at ``line_x``); False for a route
    frame and other problems."""
    from pymoo_hmobbpso.model import PathModel

    return isinstance(problem, PathModel) and getattr(problem, "line_x", None) is not None


def _padded(X: np.ndarray) -> np.ndarray:
    """y' of all waypoints, S and T (0) included: (n, m + 2)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    Y = np.zeros((X.shape[0], X.shape[1] + 2))
    Y[:, 1:-1] = X
    return Y


def _turns(Y: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """The turns (radians, signed) of the padded paths ``Y`` (n, m + 2) whose lines are
    ``dx`` apart: (n, m + 1), the start heading against ST first."""
    return np.diff(np.arctan2(np.diff(Y, axis=1), dx), axis=1, prepend=0.0)


def shortcut(X: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Each row k of ``X`` (n, m) with its waypoints strictly between ``i[k]`` and ``j[k]`` on
    the straight segment between those two (indices into S = 0, lines 1..m, T = m + 1)."""
    Y = _padded(X)
    n, m2 = Y.shape
    idx = np.arange(m2)[None, :]
    i = np.asarray(i)[:, None]
    j = np.asarray(j)[:, None]
    yi = np.take_along_axis(Y, i, axis=1)
    yj = np.take_along_axis(Y, j, axis=1)
    t = (idx - i) / np.maximum(j - i, 1)
    inside = (idx > i) & (idx < j)
    Y = np.where(inside, yi + t * (yj - yi), Y)
    return Y[:, 1:-1]


def pull(X: np.ndarray, t: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Each row moves the waypoints on lines ``lo[k] <= line <= hi[k]`` (1-based) a share
    ``t[k]`` of the way toward the midpoint of their neighbours (one string-pulling step)."""
    Y = _padded(X)
    mid = 0.5 * (Y[:, :-2] + Y[:, 2:])
    lines = np.arange(1, Y.shape[1] - 1)[None, :]
    window = (lines >= np.asarray(lo)[:, None]) & (lines <= np.asarray(hi)[:, None])
    step = np.asarray(t, dtype=float)[:, None] * (mid - Y[:, 1:-1])
    return Y[:, 1:-1] + np.where(window, step, 0.0)


def path_moves(
    X: np.ndarray,
    n: int,
    xl: np.ndarray,
    xu: np.ndarray,
    random_state: np.random.Generator,
    splice: float = 0.0,
    jump: float = 0.0,
    intervals: list[np.ndarray] | None = None,
    smooth: float = 0.0,
    clear: float = 0.0,
    away: float = 0.0,
    problem=None,
    origin: np.ndarray | None = None,
    unblock: float = 0.0,
    fit: float = 0.0,
    clip: float = 0.0,
    even: float = 0.0,
    even_steps: int = 80,
    even_power: int | tuple[int, int] = 16,
    away_fine: float = 0.0,
    away_finest: float = 1e-3,
    even_guard: float = 0.0,
    away_tilt: float = 0.0,
    balance: float = 0.0,
    balance_steps: int = 20,
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` candidates from the paths ``X`` (n_a, m): (candidates (n, m), origin (n,)).

    Each candidate starts from a row drawn uniformly, or from the rows ``origin`` when
    given (then ``n`` is ignored: it is ``len(origin)``). With equal chance it is a
    shortcut between two random waypoints at least two apart, or a pull of a random window
    with a random share in (0, 1]. With probability ``splice`` it is instead a splice: the
    row's waypoints up to a random line, another random row's (of all of ``X``) after it.
    Then, each with its own probability and a later one replacing an earlier one: a detour
    (``jump``), an easing of the sharpest turn (``smooth``), a move toward the interval
    centres (``clear``), a bottleneck move (``away``), a move toward a fitted smooth curve
    (``fit``), turns clipped (``clip``), turns evened (``even``; ``even_steps``,
    ``even_power`` and ``even_guard`` are :func:`evened_turns`' ``steps``, ``power`` and
    ``guard``), a balanced descent (``balance``; ``balance_steps`` is
    :func:`balanced_descents`' ``steps``), and for a colliding source path an unblocking
    move (``unblock``);
    ``away_fine``, ``away_finest`` and ``away_tilt`` are :func:`away_from_obstacles`'
    ``fine``, ``finest`` and ``tilt``. The moves that read the map
    need ``intervals`` and ``problem``. Results are clipped to the bounds. ``origin`` is
    the row each came from.
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    n_a, m = X.shape
    if origin is not None:
        origin = np.asarray(origin, dtype=np.int64)
        n = len(origin)
    if n <= 0 or n_a == 0 or m == 0:
        return np.zeros((0, m)), np.zeros(0, dtype=int)
    if origin is None:
        origin = random_state.integers(n_a, size=n)
    kind = random_state.random(n)  # a shortcut below 0.5, else a pull
    # shortcut ends: i in [0, m - 1], j in [i + 2, m + 1] (from a uniform draw)
    i = random_state.integers(0, m, size=n)
    u = random_state.random(n)
    # pull window: lines a, b in either order, and share in (0, 1]
    a = random_state.integers(1, m + 1, size=n)
    b = random_state.integers(1, m + 1, size=n)
    t = 1.0 - random_state.random(n)
    out = _moves(X, origin, kind, i, u, a, b, t, np.asarray(xl, dtype=float),
                 np.asarray(xu, dtype=float))
    if splice > 0.0 and n_a > 1:
        sp = random_state.random(n) < splice
        partner = random_state.integers(n_a, size=n)
        cut = random_state.integers(1, m, size=n) if m > 1 else np.ones(n, dtype=int)
        after = np.arange(m)[None, :] >= cut[:, None]
        joined = np.where(after, X[partner], X[origin])
        out[sp] = joined[sp]
    reads_map = intervals is not None and problem is not None
    targeted = (  # (share, usable here, move); each later one replaces an earlier one
        (jump, intervals is not None, lambda S: detours(S, intervals, random_state)),
        (smooth, True, lambda S: ease_sharpest_turn(S, random_state)),
        (clear, intervals is not None, lambda S: toward_centres(S, intervals, random_state)),
        (away, reads_map,
         lambda S: away_from_obstacles(S, problem, intervals, random_state, fine=away_fine,
                                       finest=away_finest, tilt=away_tilt)),
        (fit, problem is not None, lambda S: toward_smooth_curve(S, problem, random_state)),
        (clip, problem is not None, lambda S: clipped_turns(S, problem, random_state)),
        (even, reads_map, lambda S: evened_turns(S, problem, intervals, random_state,
                                                 steps=even_steps, power=even_power,
                                                 guard=even_guard)),
        (balance, reads_map, lambda S: balanced_descents(S, problem, intervals, random_state,
                                                         steps=balance_steps)),
    )
    for share, usable, move in targeted:
        if share > 0.0 and usable:
            rows = random_state.random(n) < share
            if rows.any():
                out[rows] = move(X[origin[rows]])
    if unblock > 0.0 and reads_map:
        ub = random_state.random(n) < unblock
        if ub.any():
            moved, hit = unblocked(X[origin[ub]], problem, intervals, random_state)
            rows = np.flatnonzero(ub)[hit]
            out[rows] = moved[hit]
    return np.clip(out, xl, xu), origin


def unblocked(X: np.ndarray, problem, intervals: list[np.ndarray],
              random_state: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Each colliding path with one end of a random colliding segment (not S or T) moved
    to a random point of a random free interval of its line: (paths, which collided).

    The move for paths that are not yet collision-free: where walls stand between the
    lines (a slalom), every waypoint can be free while a segment crosses a wall, and only
    moving that segment's ends lets it pass through the gap. Reads the map's geometry (the
    compiled collision test of m + 1 segments per path), not the problem's evaluations."""
    Y = np.array(X, dtype=float)
    n, m = Y.shape
    cv, _ = problem.segment_collisions_and_clearance(Y, clearance=False)
    hits = cv > 0
    hit = hits.any(axis=1)
    for r in np.flatnonzero(hit):
        k = random_state.choice(np.flatnonzero(hits[r]))  # segment k: waypoints k, k + 1
        ends = [c for c in (k - 1, k) if 0 <= c < m]
        c = ends[random_state.integers(len(ends))]
        y = _free_point(intervals[c], random_state)
        Y[r, c] = random_state.uniform(problem.xl[c], problem.xu[c]) if y is None else y
    return Y, hit


def _free_point(iv: np.ndarray, random_state: np.random.Generator) -> float | None:
    """A point drawn uniformly in a uniformly drawn interval of ``iv`` (k, 2); None if k = 0."""
    if len(iv) == 0:
        return None
    lo, hi = iv[random_state.integers(len(iv))]
    return random_state.uniform(lo, hi)


def clipped_turns(X: np.ndarray, problem, random_state: np.random.Generator) -> np.ndarray:
    """Each path (n, m) with its turns (the start heading's included) clipped to a random
    share in [0.5, 1) of its sharpest, the headings summed back up from S (kept within
    +-80 degrees) and the miss at T taken out linearly along ST, which shifts every heading
    alike and so changes only the start turn.

    A move for the smoothness objective that keeps the direction of every turn it clips:
    an arc with a sharp kink comes out a flatter, even arc on the same side (on the maps it
    is what reaches the smooth and safe paths of a route class). A path whose turns cancel
    (a zigzag) may come out far from where it was, as the miss at T can be large."""
    Y = _padded(X)
    xs = problem.all_x  # S, the lines, T along ST
    dx = np.diff(xs)
    theta = _turns(Y, dx)
    cap = np.abs(theta).max(axis=1, keepdims=True) * random_state.uniform(0.5, 1.0, (len(Y), 1))
    phi = np.cumsum(np.clip(theta, -cap, cap), axis=1)
    phi = np.clip(phi, -1.4, 1.4)
    y = np.concatenate([np.zeros((len(Y), 1)), np.cumsum(np.tan(phi) * dx, axis=1)], axis=1)
    y -= y[:, -1:] * (xs / xs[-1])[None, :]
    return y[:, 1:-1]


def evened_turns(X: np.ndarray, problem, intervals: list[np.ndarray],
                 random_state: np.random.Generator, steps: int = 80, margin: float = 0.1,
                 tube: tuple[float, float] = (0.005, 0.3), step: float = 0.04,
                 decay: float = 0.94, power: int | tuple[int, int] = 16,
                 guard: float = 0.0) -> np.ndarray:
    """Each path (n, m) after a random number (1..``steps``) of descent steps on its
    largest turn (the start heading's included; the result is the descent's smoothest
    point, never rougher than the path), each waypoint kept in a box: the free
    interval of its line it stands in, shrunk by a random margin (up to ``margin`` of the
    lines' extent, at most 45 % of the interval's width), and a random tube (``tube``, as
    shares of that extent, log-uniform) around where it was.

    A move for the smoothness objective. The smoothest path of a route class has several
    turns equal to the largest (a minimax optimum), which no move of one waypoint or one
    turn reaches: each step moves all waypoints along the gradient of the ``power``-norm
    (a whole number) of the turns, a smooth stand-in for their maximum, so the sharpest
    turns even out together; a waypoint held by its box lets the others move on. Step i
    is ``step`` * ``decay``^i of the lines' extent. The box keeps each waypoint that stands
    in a free interval on its side of every obstacle on its line (one on an obstacle is
    held by the tube and the bounds only); the random margin and number of steps give paths
    from slightly to fully evened, from far from the obstacles to pressed against them.
    ``power`` given as a pair (lo, hi) is drawn for each path, log-uniformly, rounded: the
    higher the power, the closer its optimum is to the minimax path, and the slower its
    descent is to get there. With probability ``guard`` a path's bottleneck segment (see
    :func:`bottleneck_sides`) is guarded: its free ends may move only to the side on which
    that segment gains clearance, so the turns even out mostly without giving up the path's
    clearance (a loss is less likely, not impossible: another segment can become the
    bottleneck, and a large step can pass the probe's side)."""
    steps = check_int(steps, "steps", 1)
    guard = check_probability(guard, "guard (the share of guarded descents)")
    lo_p, hi_p = int_range(power, "power (of the norm of the turns)", 2, 2**16)
    Y = np.atleast_2d(np.asarray(X, dtype=float))
    n, m = Y.shape
    span = float(np.max(np.asarray(problem.xu) - np.asarray(problem.xl)))
    shrink = random_state.uniform(0.0, margin, n) * span
    width = np.exp(random_state.uniform(np.log(tube[0]), np.log(tube[1]), n)) * span
    k = random_state.integers(1, steps + 1, size=n)
    if lo_p < hi_p:
        drawn = np.exp2(random_state.uniform(np.log2(lo_p), np.log2(hi_p), n))
        exponent = np.round(drawn).astype(np.int64) - 1
    else:
        exponent = np.full(n, lo_p - 1, dtype=np.int64)
    P = _packed(intervals)
    idx = _interval_index(Y, P.lo, P.hi, P.start)
    side = np.zeros((n, m), dtype=np.int8)  # +1: may only rise, -1: only fall, 0: free
    if guard > 0.0:
        rows = np.flatnonzero(random_state.random(n) < guard)
        if len(rows):
            seg, up = bottleneck_sides(Y[rows], problem, random_state)
            sign = np.where(up, 1, -1).astype(np.int8)
            for end in (seg - 1, seg):  # the segment's ends; S (-1) and T (m) stay
                ok = (end >= 0) & (end < m)
                side[rows[ok], end[ok]] = sign[ok]
    return _evened_turns(Y, idx, P.lo, P.hi, P.start, np.asarray(problem.xl, dtype=float),
                         np.asarray(problem.xu, dtype=float), np.diff(problem.all_x),
                         shrink, width, k, step * span, decay, exponent, side)


# long: one compiled pass per path (its box, the descent, the smoothest point), kept whole
@cached_njit(nogil=True)
def _evened_turns(Y, idx, lo, hi, start, xl, xu, dx, margin, tube, k, step, decay,
                  power, side):  # pragma: no cover - compiled
    """The descent of :func:`evened_turns`: ``k[r]`` normalised gradient steps of length
    ``step`` * ``decay``^i on sum |turn / largest|^(power[r] + 1), projected on each
    waypoint's box (``power`` (n,) holds the exponents of the gradient's weights; a
    waypoint with ``side`` (n, m) +1 may only rise, with -1 only fall)."""
    n, m = Y.shape
    out = Y.copy()
    L = np.empty(m)
    H = np.empty(m)
    y = np.zeros(m + 2)
    th = np.empty(m + 1)
    w = np.empty(m + 1)
    gdy = np.empty(m + 1)
    g = np.empty(m)
    for r in range(n):
        for d in range(m):
            v = Y[r, d]
            a, b = xl[d], xu[d]
            q = idx[r, d]
            if q >= 0:
                q += start[d]
                mg = min(margin[r], 0.45 * (hi[q] - lo[q]))
                a, b = max(a, lo[q] + mg), min(b, hi[q] - mg)
            if side[r, d] > 0:
                a = v
            elif side[r, d] < 0:
                b = v
            L[d] = min(max(a, v - tube[r]), v)
            H[d] = max(min(b, v + tube[r]), v)
            y[d + 1] = v
        best = np.inf
        length = step  # step * decay ** it
        for it in range(k[r] + 1):
            for s in range(m + 1):
                th[s] = _atan((y[s + 1] - y[s]) / dx[s])  # dx > 0: the heading
            big = 1e-12
            for s in range(m + 1):
                tau = th[s] - (th[s - 1] if s > 0 else 0.0)
                w[s] = tau
                big = max(big, abs(tau))
            if big < best:  # the smoothest point of the descent so far is the result
                best = big
                for d in range(m):
                    out[r, d] = y[d + 1]
            if it == k[r]:
                break
            for s in range(m + 1):  # |u|^power sign(u), power a whole number
                u = w[s] / big
                acc = _ipow(abs(u), power[r])
                w[s] = acc if u >= 0 else -acc
            for s in range(m + 1):  # d/d(heading s), then d/d(rise of segment s)
                gth = w[s] - (w[s + 1] if s < m else 0.0)
                rise = y[s + 1] - y[s]
                gdy[s] = gth * dx[s] / (dx[s] * dx[s] + rise * rise)
            norm = 0.0
            for d in range(m):
                g[d] = gdy[d] - gdy[d + 1]
                if (g[d] > 0.0 and y[d + 1] <= L[d]) or (g[d] < 0.0 and y[d + 1] >= H[d]):
                    g[d] = 0.0  # held by its box: the others move on
                norm += g[d] * g[d]
            if norm <= 0.0:
                break
            h = length / np.sqrt(norm)
            length *= decay
            for d in range(m):
                y[d + 1] = min(max(y[d + 1] - h * g[d], L[d]), H[d])
    return out


def _sine_basis(x: np.ndarray, k: int) -> np.ndarray:
    """sin(j pi x) for j = 1..k at the line positions ``x`` (shares of |ST|): (len(x), k)."""
    return np.sin(np.pi * np.arange(1, k + 1)[None, :] * np.asarray(x)[:, None])


def toward_smooth_curve(X: np.ndarray, problem, random_state: np.random.Generator,
                        modes: tuple[int, ...] = (2, 3, 4)) -> np.ndarray:
    """Each path moved a random share of the way toward its least-squares fit by a smooth
    curve y'(x') = sum_k a_k sin(k pi x' / |ST|), k = 1..K, with K drawn from ``modes``
    (the curves of :func:`random_paths`, which start and end on ST). A move for the
    smoothness objective that keeps the path's broad shape: it spreads the turns over the
    whole path instead of easing one turn and sharpening its neighbours. K is at most
    m - 1 (with K = m the fit is the path itself); with one line that leaves no mode, and
    the move goes toward the straight segment S-T."""
    Y = np.atleast_2d(np.asarray(X, dtype=float))
    n, m = Y.shape
    x = np.asarray(problem.line_x, dtype=float) / problem.st_length
    K = np.asarray(modes)[random_state.integers(len(modes), size=n)]
    t = (1.0 - random_state.random(n))[:, None]
    fitted = np.empty_like(Y)
    at = tuple(x.tolist())
    for k in sorted(set(K.tolist())):
        # fewer modes than lines, or the fit is the path itself (m <= 4 lines)
        P = _fit_projection(at, max(min(k, m - 1), 0))
        rows = K == k
        fitted[rows] = Y[rows] @ P if P is not None else 0.0
    return Y + t * (fitted - Y)


@lru_cache(maxsize=64)
def _fit_projection(x: tuple[float, ...], k: int) -> np.ndarray | None:
    """The transposed least-squares projection onto the first ``k`` sine modes at the line
    positions ``x`` (computed once per map and k; None for k = 0), read-only."""
    B = _sine_basis(np.array(x), k)  # (m, k)
    if not B.shape[1]:
        return None
    P = (B @ np.linalg.pinv(B)).T
    P.flags.writeable = False
    return P


def away_from_obstacles(X: np.ndarray, problem, intervals: list[np.ndarray],
                        random_state: np.random.Generator, probe: float = 1e-3,
                        fine: float = 0.0, finest: float = 1e-3,
                        tilt: float = 0.0) -> np.ndarray:
    """Each path's bottleneck segment (the one nearest to an obstacle, the walls included
    when they count) moved away from it: its free ends (not S or T) shift together along
    their lines, to the side on which a small probe shift gives the segment more
    clearance, by a random share of half the room left in their free intervals. The move
    for the safety objective, whose value is that one segment's clearance: waypoints in
    the middle of their intervals can still have a segment that cuts an obstacle's corner
    between two lines. Reads the map's geometry (the clearance of m + 3 segments per path,
    m + 7 when tilted, as :meth:`~pymoo_hmobbpso.model.PathModel.segment_collisions_and_clearance`
    gives it),
    not the problem's evaluations; one compiled pass over the paths. With probability
    ``fine`` a path's share is log-uniform in [``finest``, 1) instead of uniform in
    [0, 1): mostly small steps, for the precision a converged front needs. With
    probability ``tilt`` a segment with two free ends instead moves them along the probed
    gradient of its clearance (each end probed alone, the larger component a full step):
    a segment squeezed between obstacles on either side, as in a narrow passage, turns
    toward the passage's centre line, which no shift of both ends together reaches."""
    from pymoo_hmobbpso.swarm._mapkernels import away

    Y = np.array(X, dtype=float)
    n, m = Y.shape
    h = probe * float(np.mean(problem.xu - problem.xl))
    fine = check_probability(fine, "fine (the probability of a fine step)")
    tilt = check_probability(tilt, "tilt (the probability of a tilted move)")
    tie, share = random_state.random(n), random_state.random(n)
    if fine > 0.0:
        finest = check_float(finest, "finest (the smallest fine share)", 0.0, 1.0,
                             low_open=True)
        small = random_state.random(n) < fine
        share = np.where(small, finest ** (1.0 - share), share)
    P = _packed(intervals)
    frame, geo = _map_args(problem)
    K = _interval_index(Y, P.lo, P.hi, P.start)
    tilted = random_state.random(n) < tilt if tilt > 0.0 else np.zeros(n, dtype=np.bool_)
    away(Y, *frame, tie, share, tilted, h, K, P.lo, P.hi, P.start, *geo)
    return Y


def _map_args(problem) -> tuple[tuple, tuple]:
    """The compiled map kernels' arguments: the problem's frame (where its waypoints lie)
    and its obstacles, walls and index (``geometry._kernel_args``)."""
    from pymoo_hmobbpso.geometry import _kernel_args, _walls_arg

    sc = problem.scenario
    frame = tuple(np.asarray(v, dtype=float) for v in (
        problem.all_x, sc.start, sc.target, problem.u, problem.normal))
    geo, idx = _kernel_args(sc.parts, None, None)
    return frame, (*geo, *_walls_arg(problem.walls), *idx)


def bottleneck_sides(X: np.ndarray, problem, random_state: np.random.Generator,
                     probe: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """Each path's bottleneck segment (the first of least clearance; segment s joins
    waypoints s - 1 and s, S = -1 and T = m) and whether its free ends gain clearance
    moving up (+y') rather than down, by a probe shift of ``probe`` of the lines' mean
    extent (a tie is drawn): ((n,) ints, (n,) bools), as :func:`away_from_obstacles`
    finds them."""
    from pymoo_hmobbpso.swarm._mapkernels import bottlenecks

    Y = problem.check_X(np.atleast_2d(np.asarray(X, dtype=float)))
    h = probe * float(np.mean(problem.xu - problem.xl))
    tie = random_state.random(len(Y))
    frame, geo = _map_args(problem)
    return bottlenecks(np.ascontiguousarray(Y), *frame, tie, h, *geo)


def balanced_descents(X: np.ndarray, problem, intervals: list[np.ndarray],
                      random_state: np.random.Generator, steps: int = 20, power: int = 256,
                      spread: float = 0.25, probe: float = 1e-5) -> np.ndarray:
    """Each path (n, m) after a random number (1..``steps``) of Gauss-Newton iterations on
    the ``power``-norm of its turns over T and of C over its segments' clearances, a smooth
    stand-in for the larger of its largest turn over T and C over its clearance; each
    waypoint kept in the free interval of its line it stands in (one on an obstacle within
    the bounds). C is the path's clearance and T its largest turn times e^u, u uniform in
    [-``spread``, ``spread``], so the descent moves to a nearby point of the front, both
    objectives better where it can. The result is the iterate whose larger ratio is least
    (the path itself when none is below its own); with ``spread`` 0 it is never rougher and
    never less clear than the path. A straight path (largest turn below 1e-9) is returned
    as it is: there is nothing to balance.

    The move for fronts where smoothness and safety are traded against each other: the
    smoothest path at a clearance turns as much at several waypoints and keeps that
    clearance at several segments at once, which neither the evened turns (boxes on the
    lines only) nor a bottleneck move (one segment) reaches. The clearance gradients are
    probed (an end shifted by ``probe`` of the lines' mean extent, one compiled distance
    per probe), the power grows from 16 as the iterations go (doubling every three), and
    each step is the weighted least-squares step cut back until the norm falls. Reads the
    map's geometry, not the problem's evaluations."""
    from pymoo_hmobbpso.swarm._mapkernels import balanced

    steps = check_int(steps, "steps", 1)
    power = check_int(power, "power (of the norm)", 16)
    spread = check_float(spread, "spread", 0.0, 5.0)
    probe = check_float(probe, "probe (the clearance probe's shift)", 0.0, 0.1, low_open=True)
    Y = np.ascontiguousarray(problem.check_X(np.atleast_2d(np.asarray(X, dtype=float))))
    n, m = Y.shape
    if n == 0:
        return Y.copy()
    P = _packed(intervals)
    idx = _interval_index(Y, P.lo, P.hi, P.start)
    xl, xu = np.asarray(problem.xl, dtype=float), np.asarray(problem.xu, dtype=float)
    L, H = np.tile(xl, (n, 1)), np.tile(xu, (n, 1))
    rows, cols = np.nonzero(idx >= 0)  # a waypoint in a free interval stays in it
    q = idx[rows, cols] + P.start[cols]
    L[rows, cols] = np.maximum(L[rows, cols], P.lo[q])
    H[rows, cols] = np.minimum(H[rows, cols], P.hi[q])
    L, H = np.minimum(L, Y), np.maximum(H, Y)
    dx = np.diff(problem.all_x)
    largest = np.abs(_turns(_padded(Y), dx)).max(axis=1)
    cv, clearance = problem.segment_collisions_and_clearance(Y)
    extent = float(np.mean(xu - xl))
    C = np.where(cv.sum(axis=1) > 0, 1e-3 * extent, np.maximum(clearance.min(axis=1), 1e-9))
    T = np.maximum(largest, 1e-6) * np.exp(random_state.uniform(-spread, spread, n))
    k = np.where(largest < 1e-9, 0, random_state.integers(1, steps + 1, size=n))
    frame, geo = _map_args(problem)
    return balanced(Y, L, H, dx, *frame, T, C, k, power, probe * extent, *geo)


def ease_sharpest_turn(X: np.ndarray, random_state: np.random.Generator) -> np.ndarray:
    """Each path's sharpest turn (the largest change of slope dy'/dx' between consecutive
    segments, S's heading along ST included) eased: that waypoint and, with a random
    half-width of 0-2 lines, its neighbours move a random share toward the midpoint of
    their neighbours. A move for the smoothness objective."""
    Y = _padded(X)
    n, m2 = Y.shape
    slope = np.diff(Y, axis=1)
    turn = np.abs(np.diff(np.pad(slope, ((0, 0), (1, 0))), axis=1))[:, :-1]  # at S, 1..m
    turn[:, 0] = 0.0  # S does not move
    c = np.argmax(turn, axis=1)  # waypoint 1..m with the sharpest turn
    c = np.clip(c, 1, m2 - 2)
    w = random_state.integers(0, 3, size=n)
    t = 1.0 - random_state.random(n)
    return pull(X, t, np.maximum(c - w, 1), np.minimum(c + w, m2 - 2))


class FreeIntervals(tuple):
    """The free intervals of each line (a sequence of (k, 2) arrays, as
    :func:`free_intervals` returns them), packed once into flat arrays for the compiled
    lookups: ``lo``, ``hi`` (all intervals, line after line) and ``start`` (line j's are
    ``start[j]:start[j+1]``). A tuple, so the packing cannot go stale."""

    def __new__(cls, intervals) -> FreeIntervals:
        return super().__new__(cls, intervals)

    def __init__(self, intervals) -> None:
        self.start = np.zeros(len(self) + 1, dtype=np.int64)
        self.start[1:] = np.cumsum([len(iv) for iv in self])
        packed = np.vstack([iv for iv in self if len(iv)] or [np.zeros((0, 2))])
        self.lo = np.ascontiguousarray(packed[:, 0])
        self.hi = np.ascontiguousarray(packed[:, 1])


def _packed(intervals: list[np.ndarray]) -> FreeIntervals:
    return intervals if isinstance(intervals, FreeIntervals) else FreeIntervals(intervals)


def interval_index(X: np.ndarray, intervals: list[np.ndarray]) -> np.ndarray:
    """Index of the free interval each waypoint of ``X`` (n, m) stands in, -1 on an
    obstacle or a line without intervals: (n, m) integers."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    P = _packed(intervals)
    return _interval_index(X, P.lo, P.hi, P.start)


@cached_njit(nogil=True)
def _interval_of(y, lo, hi, q0, q1):  # pragma: no cover - compiled
    """Index into lo, hi of the interval among q0:q1 (sorted) that holds y, else -1."""
    k = -1
    for q in range(q0, q1):  # the last interval with lo <= y
        if lo[q] <= y:
            k = q
        else:
            break
    return k if k >= 0 and y <= hi[k] else -1


@cached_njit(nogil=True)
def _interval_index(X, lo, hi, start):  # pragma: no cover - compiled
    n, m = X.shape
    out = np.full((n, m), -1, dtype=np.int64)
    for j in range(m):
        for r in range(n):
            k = _interval_of(X[r, j], lo, hi, start[j], start[j + 1])
            if k >= 0:
                out[r, j] = k - start[j]
    return out


def toward_centres(X: np.ndarray, intervals: list[np.ndarray],
                   random_state: np.random.Generator) -> np.ndarray:
    """Each path's waypoint nearest to an obstacle along its line (nearest to an end of the
    free interval it stands in) and, with a random half-width of 0-2 lines, its neighbours
    move a random share toward the centres of their free intervals: a move that trades
    length for clearance, the safety objective. Waypoints on an obstacle stay."""
    Y = np.array(X, dtype=float)
    n = len(Y)
    w = random_state.integers(0, 3, size=n)
    t = 1.0 - random_state.random(n)
    P = _packed(intervals)
    _toward_centres(Y, w, t, P.lo, P.hi, P.start)
    return Y


@cached_njit(nogil=True)
def _toward_centres(Y, w, t, lo, hi, start):  # pragma: no cover - compiled
    """The moves of :func:`toward_centres`, in place on Y (n, m), for the half-widths ``w``
    and shares ``t`` (n,)."""
    n, m = Y.shape
    q = np.empty(m, dtype=np.int64)
    for r in range(n):
        c = 0
        least = np.inf
        for j in range(m):  # the first waypoint with the least room to its interval's ends
            q[j] = _interval_of(Y[r, j], lo, hi, start[j], start[j + 1])
            room = min(Y[r, j] - lo[q[j]], hi[q[j]] - Y[r, j]) if q[j] >= 0 else np.inf
            if j == 0 or room < least:
                c, least = j, room
        for j in range(max(c - w[r], 0), min(c + w[r], m - 1) + 1):
            y = Y[r, j]
            centre = 0.5 * (lo[q[j]] + hi[q[j]]) if q[j] >= 0 else y
            Y[r, j] = y + t[r] * (centre - y)


def blends(X: np.ndarray, F: np.ndarray, n: int,
           random_state: np.random.Generator) -> np.ndarray:
    """``n`` points on the segments between archive members and their nearest neighbours on
    the front: a random member a, the member b nearest to it in objectives (normalised by the
    archive's ranges), x = a + t (b - a) with t uniform in (0, 1). Between two neighbouring
    members of the same route the blend is a path between them, a candidate for the gap of
    the front that separates them."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    F = np.atleast_2d(np.asarray(F, dtype=float))
    if len(X) < 2 or n <= 0:
        return np.zeros((0, X.shape[1]))
    span = np.ptp(F, axis=0)
    Fn = F / np.where(span > 0, span, 1.0)
    a = random_state.integers(len(X), size=n)
    d = ((Fn[a, None, :] - Fn[None, :, :]) ** 2).sum(axis=2)
    d[np.arange(n), a] = np.inf
    b = np.argmin(d, axis=1)
    t = random_state.random(n)[:, None]
    return X[a] + t * (X[b] - X[a])


def detours(X: np.ndarray, intervals: list[np.ndarray],
            random_state: np.random.Generator) -> np.ndarray:
    """Each path of ``X`` (n, m) re-routed through a random free point of one line: the
    waypoint of a random line j moves to a point drawn uniformly in a uniformly drawn free
    interval of that line (:func:`free_intervals`), and the waypoints strictly between i and
    j and between j and k (random i < j < k, S = 0, T = m + 1) go on the straight segments
    to and from it. Unlike shortcuts and pulls this can take the path to the other side of
    an obstacle (another homotopy class) in one move."""
    Y = _padded(X)
    n, m2 = Y.shape
    m = m2 - 2
    j = random_state.integers(1, m + 1, size=n)
    for r in range(n):
        y = _free_point(intervals[j[r] - 1], random_state)
        if y is not None:
            Y[r, j[r]] = y
    i = np.floor(random_state.random(n) * j).astype(np.int64)  # 0 .. j - 1
    k = j + 1 + np.floor(random_state.random(n) * (m + 1 - j)).astype(np.int64)  # j + 1 .. m + 1
    Y = _padded(shortcut(Y[:, 1:-1], i, j))
    return shortcut(Y[:, 1:-1], j, k)


@cached_njit(nogil=True)
def _moves(X, origin, kind, i, u, a, b, t, xl, xu):  # pragma: no cover - compiled
    """The candidates of :func:`path_moves` (the same arithmetic as shortcut / pull): row
    ``r`` is a shortcut from waypoint ``i[r]`` to ``j = min(i + 2 + floor(u (m - i)), m + 1)``
    when ``kind[r] < 0.5``, else a pull of lines ``min(a, b)..max(a, b)`` by ``t[r]``."""
    n = origin.shape[0]
    m = X.shape[1]
    out = np.empty((n, m))
    y = np.zeros(m + 2)
    for r in range(n):
        for d in range(m):
            y[d + 1] = X[origin[r], d]
        cut = kind[r] < 0.5
        ir = i[r]
        jr = min(ir + 2 + np.int64(np.floor(u[r] * (m - ir))), m + 1)
        lo, hi = min(a[r], b[r]), max(a[r], b[r])
        for d in range(m):
            line = d + 1
            v = y[line]
            if cut:
                if ir < line < jr:
                    v = y[ir] + (line - ir) / (jr - ir) * (y[jr] - y[ir])
            elif lo <= line <= hi:
                v = y[line] + t[r] * (0.5 * (y[line - 1] + y[line + 1]) - y[line])
            out[r, d] = min(max(v, xl[d]), xu[d])
    return out


def random_paths(problem, n: int, random_state: np.random.Generator,
                 n_modes: int = 4, smallest: float = 0.02) -> np.ndarray:
    """``n`` smooth random paths of a ``PathPlanning``: (n, m) decision vectors.

    y'(x') = s * sum_k a_k sin(k pi x' / |ST|), k = 1..``n_modes``, a_k ~ N(0, 1) / k, so
    the path starts and ends on ST and bends smoothly; the amplitude s is log-uniform
    between ``smallest`` and 1 times half the widest line's extent. The map is not read:
    these are random curves, not planned paths. Clipped to the bounds.
    """
    xl, xu = np.asarray(problem.xl, dtype=float), np.asarray(problem.xu, dtype=float)
    x = np.asarray(problem.line_x, dtype=float) / problem.st_length
    half = 0.5 * float(np.max(xu - xl))
    scale = half * np.exp(random_state.uniform(np.log(smallest), 0.0, size=(n, 1)))
    k = np.arange(1, n_modes + 1)
    a = random_state.normal(size=(n, n_modes)) / k
    Y = a @ _sine_basis(x, n_modes).T
    return np.clip(scale * Y, xl, xu)


def free_intervals(problem) -> FreeIntervals:
    """For each line of a ``PathPlanning``, its obstacle-free y' intervals: (k, 2) arrays of
    (lo, hi), sorted, each shrunk by 1e-6 of the line's extent so no end touches an obstacle.

    Read from the map's geometry (shapely), not from evaluations: where on a line a
    waypoint may stand, not whether a path between two waypoints collides.
    """
    from shapely import LineString, union_all

    blocked = union_all(problem.scenario.effective_polygons)
    out = []
    for j, x in enumerate(problem.line_x):
        lo, hi = float(problem.xl[j]), float(problem.xu[j])
        a, b = problem.to_global(np.array([x, x]), np.array([lo, hi]))
        free = LineString([a, b]).difference(blocked)
        pieces = getattr(free, "geoms", [free])
        iv = []
        for g in pieces:
            if g.is_empty or g.geom_type != "LineString":
                continue
            y = problem.to_local(np.asarray(g.coords))[:, 1]
            iv.append((float(y.min()), float(y.max())))
        iv = np.array(sorted(iv)).reshape(-1, 2)
        margin = 1e-6 * max(hi - lo, 1e-12)
        inner = iv + [margin, -margin]
        out.append(inner[inner[:, 1] > inner[:, 0]])
    return FreeIntervals(out)


def snap_to_free(Y: np.ndarray, intervals: list[np.ndarray], random_state: np.random.Generator,
                 p_near: float = 0.75) -> np.ndarray:
    """Each waypoint of the paths ``Y`` (n, m) that stands on an obstacle moves to a free
    interval of its line beside that obstacle: the nearer side with probability ``p_near``,
    a random depth into the interval (the square of a uniform share of half its width).
    Waypoints already free stay; a line with no free interval is left as it is."""
    Y = np.array(Y, dtype=float)
    n = len(Y)
    for j, iv in enumerate(intervals):
        if len(iv) == 0:
            continue
        y = Y[:, j]
        k = np.searchsorted(iv[:, 0], y, side="right") - 1  # last interval starting <= y
        inside = (k >= 0) & (y <= iv[np.maximum(k, 0), 1])
        below = np.where(k >= 0, k, -1)  # interval under y (ends below it) when not inside
        above = np.where(k + 1 < len(iv), k + 1, -1)
        d_below = np.where(below >= 0, y - iv[np.maximum(below, 0), 1], np.inf)
        d_above = np.where(above >= 0, iv[np.maximum(above, 0), 0] - y, np.inf)
        near_is_below = d_below <= d_above
        pick_near = random_state.random(n) < p_near
        go_below = np.where(pick_near, near_is_below, ~near_is_below)
        go_below = np.where(below < 0, False, np.where(above < 0, True, go_below))
        target = np.where(go_below, below, above)
        lo, hi = iv[target, 0], iv[target, 1]
        depth = random_state.random(n) ** 2 * 0.5 * (hi - lo)
        snapped = np.where(go_below, hi - depth, lo + depth)
        Y[:, j] = np.where(inside, y, snapped)
    return Y


class PathSampling(Sampling):
    """Initial population of smooth random paths (:func:`random_paths`) on a ``PathPlanning``;
    uniform in the box (pymoo's ``FloatRandomSampling``) on any other problem.

    Unlike :class:`~pymoo_hmobbpso.planners.PlannerSampling` it knows nothing of the map:
    it only prefers paths that bend smoothly between S and T to uniformly drawn waypoints,
    of which on the built-in maps fewer than 1 in 500 is collision-free (1-7 % of the
    smooth ones are). With ``snap`` > 0 that share of the paths has its waypoints that
    stand on an obstacle moved beside it (:func:`snap_to_free`, which reads the map's
    free intervals on the lines).
    """

    def __init__(self, snap: float = 0.0) -> None:
        super().__init__()
        self.snap = float(snap)

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        if supports_path_moves(problem):
            Y = random_paths(problem, n_samples, random_state)
            if self.snap > 0.0:
                rows = random_state.random(n_samples) < self.snap
                Y[rows] = np.clip(snap_to_free(Y[rows], free_intervals(problem), random_state),
                                  problem.xl, problem.xu)
            return Y
        from pymoo.operators.sampling.rnd import FloatRandomSampling

        return FloatRandomSampling()._do(problem, n_samples, random_state=random_state)
