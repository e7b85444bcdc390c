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

import numpy as np
from numba import njit
from pymoo.core.sampling import Sampling

__all__ = ["supports_path_moves", "path_moves", "shortcut", "pull", "random_paths",
           "PathSampling"]


def supports_path_moves(problem: object) -> bool:
    """True for a :class:`~pymoo_hmobbpso.PathPlanning` in the S-T frame (the moves assume
    lines perpendicular to S-T at ``line_x``); False for a route frame and other problems."""
    from pymoo_hmobbpso.problem import PathPlanning

    return isinstance(problem, PathPlanning) and getattr(problem, "line_x", None) is not None


def _padded(X: np.ndarray) -> np.ndarray:
    """y' of all waypoints, S and T (0) included: (n, m + 2)."""
    return np.pad(np.atleast_2d(np.asarray(X, dtype=float)), ((0, 0), (1, 1)))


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
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` candidates from the paths ``X`` (n_a, m): (candidates (n, m), origin (n,)).

    Each candidate starts from a row drawn uniformly. With probability ``splice`` it is a
    splice: the row's waypoints up to a random line, another random row's after it (two
    routes joined by one new segment). Otherwise, with equal chance, a shortcut between two
    random waypoints at least two apart, or a pull of a random window with a random share
    in (0, 1]. Results are clipped to the bounds. ``origin`` is the row each came from.
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    n_a, m = X.shape
    if n <= 0 or n_a == 0 or m == 0:
        return np.zeros((0, m)), np.zeros(0, dtype=int)
    origin = random_state.integers(n_a, size=n)
    kind = random_state.random(n) < 0.5
    # shortcut ends: i in [0, m - 1], j in [i + 2, m + 1]
    i = random_state.integers(0, m, size=n)
    j = np.minimum(i + 2 + np.floor(random_state.random(n) * (m - i)).astype(np.int64), m + 1)
    # pull window and share in (0, 1]
    a = random_state.integers(1, m + 1, size=n)
    b = random_state.integers(1, m + 1, size=n)
    t = 1.0 - random_state.random(n)
    out = _moves(X, origin, kind, i, j, np.minimum(a, b), np.maximum(a, b), t,
                 np.asarray(xl, dtype=float), np.asarray(xu, dtype=float))
    if splice > 0.0 and n_a > 1:
        sp = random_state.random(n) < splice
        partner = random_state.integers(n_a, size=n)
        cut = random_state.integers(1, m, size=n) if m > 1 else np.ones(n, dtype=int)
        after = np.arange(m)[None, :] >= cut[:, None]
        joined = np.where(after, X[partner], X[origin])
        out[sp] = joined[sp]
    return out, origin


@njit(cache=True, nogil=True)
def _moves(X, origin, kind, i, j, lo, hi, t, xl, xu):  # pragma: no cover - compiled
    """The candidates of :func:`path_moves` (the same arithmetic as shortcut / pull)."""
    n = origin.shape[0]
    m = X.shape[1]
    out = np.empty((n, m))
    y = np.zeros(m + 2)
    for r in range(n):
        for d in range(m):
            y[d + 1] = X[origin[r], d]
        for d in range(m):
            line = d + 1
            v = y[line]
            if kind[r]:
                if i[r] < line < j[r]:
                    v = y[i[r]] + (line - i[r]) / (j[r] - i[r]) * (y[j[r]] - y[i[r]])
            elif lo[r] <= line <= hi[r]:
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
    Y = a @ np.sin(np.pi * k[:, None] * x[None, :])
    return np.clip(scale * Y, xl, xu)


class PathSampling(Sampling):
    """Initial population of smooth random paths (:func:`random_paths`) on a ``PathPlanning``;
    uniform in the box (pymoo's ``FloatRandomSampling``) on any other problem.

    Unlike :class:`~pymoo_hmobbpso.planners.PlannerSampling` it knows nothing of the map:
    it only prefers paths that bend smoothly between S and T to uniformly drawn waypoints,
    of which on the built-in maps fewer than 1 in 500 is collision-free (1-7 % of the
    smooth ones are).
    """

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        if supports_path_moves(problem):
            return random_paths(problem, n_samples, random_state)
        from pymoo.operators.sampling.rnd import FloatRandomSampling

        return FloatRandomSampling()._do(problem, n_samples, random_state=random_state)
