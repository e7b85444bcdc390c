"""The exact Pareto front of the encoding: a lattice DP, then a continuous refinement.

:func:`pareto_front_of` returns the non-dominated set of (length, smoothness, safety), or of
two of them, over all collision-free encoded paths of a :class:`PathPlanning` problem, with
the decision vectors. ``PathPlanning.pareto_front()`` (pymoo's hook, so pymoo's ``IGD``,
``IGDPlus``, ``GD`` and ``HV`` work) and ``PathPlanning.pareto_set()`` return the
three-objective front of the default resolution. How it works is in ``docs/planners.md``.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
import warnings
import weakref
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit
from scipy.optimize import minimize

from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.geometry import path_collisions_and_clearance
from pymoo_hmobbpso.model import OBJECTIVES, PathModel
from pymoo_hmobbpso.planners.base import _check_problem, _check_resolution, _no_encoded_path
from pymoo_hmobbpso.planners.corridors import _corridors
from pymoo_hmobbpso.planners.lattice import _Lattice
from pymoo_hmobbpso.planners.refine import (
    _ClearanceModel,
    _encoded_length,
    _encoded_length_grad,
)

__all__ = ["FRONT_RESOLUTION", "ParetoFront", "front_cache_dir", "pareto_front_of"]

#: Default number K of lattice values per line of :func:`pareto_front_of`.
FRONT_RESOLUTION = 100

#: Version of the front algorithm; part of the cache key (bump it when the result changes).
FRONT_ALGORITHM = 5

#: Normalised step of :func:`_boundary`: the thinning of the pushed points and the largest
#: gap it leaves between neighbours of a two-objective projection of the front.
BOUNDARY_STEP = 0.003

#: Number of slices of the front by largest turn whose (length, safety) gaps
#: :func:`_boundary` bisects last.
BOUNDARY_SLICES = 64

#: Normalised step of the net (:func:`_net`): it splits a cell of (largest turn, safety)
#: bounds while the cell is wider than this and its shortest lengths differ by more.
NET_STEP = 0.008

#: Cells per side of the net's first grid.
NET_GRID = 16

#: Share of the front's points a homotopy class needs for the net to solve its requests.
NET_CLASS_SHARE = 0.02

#: Most refinements of the net: a bound on its time (about 10 ms each) for a front it
#: cannot cover; the built-in maps take 800-3,000.
NET_MOST = 10_000

#: Rounds of path moves from every point of the three-objective front (:func:`_polished`).
POLISH_ROUNDS = 6

#: Seed of the polish's random moves: the same front on every call.
POLISH_SEED = 20261224

#: Where the fronts of the built-in maps are shipped (inside the package, so in the wheel).
SHIPPED_DIR = Path(__file__).with_name("fronts")

_OBJ_INDEX = {name: k for k, name in enumerate(OBJECTIVES)}
_MEMO: dict[str, ParetoFront] = {}


@dataclass(frozen=True)
class ParetoFront:
    """A Pareto front of the encoding and its decision vectors.

    Attributes
    ----------
    F : (n, k) array
        The objectives named in ``objectives``, exactly as ``problem.evaluate`` returns them,
        sorted by length.
    X : (n, m) array
        The decision vectors (the pareto set): row i evaluates to ``F[i]``.
    objectives : tuple of str
        The columns of ``F``, a subset of ``("length", "smoothness", "safety")``.
    F_all : (n, 3) array
        All three objectives of each point.
    resolution : int
        K, the lattice values per line.
    lattice_points : int
        Non-dominated lattice paths before refinement.
    seconds : float
        CPU time (``time.process_time``) of the computation (of the original one, for a
        cached front).
    source : str
        ``"computed"``, ``"cache"`` (the user cache) or ``"shipped"`` (inside the package).
    """

    F: np.ndarray
    X: np.ndarray
    objectives: tuple[str, ...]
    F_all: np.ndarray = field(repr=False)
    resolution: int
    lattice_points: int
    seconds: float
    source: str = "computed"

    def __len__(self) -> int:
        return len(self.F)


# --------------------------------------------------------------------------- lattice DP
@njit(cache=True, nogil=True)
def _constrained_shortest(phi, phi_t, seglen, feas, clear, sizes, turn_max, clear_min,
                          D, pred, deque):  # pragma: no cover - compiled
    """Shortest lattice path with every turn (theta_0 included) < turn_max, clearance > clear_min.

    The state after stage s is the segment (node i of level s, node k of level s + 1), its
    cost ``D[s, k, i]``; the turn at node i is |phi(i, k) - phi(h, i)| for the previous node
    h. phi(h, i) decreases in h and phi(i, k) increases in k, so the admissible h of one
    (i, k) form a window that slides monotonically with k: a monotone deque gives the
    minimum in O(K^2) per stage. ``phi_t[s, k, i]`` is ``phi[s, i, k]`` (contiguous reads).
    Returns (length, last inner node) or (inf, -1).
    """
    n_stages = phi.shape[0]
    inf = np.inf
    for k in range(sizes[1]):
        ok = feas[0, 0, k] and clear[0, 0, k] > clear_min and abs(phi[0, 0, k]) < turn_max
        D[0, k, 0] = seglen[0, 0, k] if ok else inf
    for s in range(1, n_stages):
        n_prev, n_cur, n_next = sizes[s - 1], sizes[s], sizes[s + 1]
        for i in range(n_cur):
            head = 0
            tail = 0
            add = 0
            Din = D[s - 1, i]
            ph = phi_t[s - 1, i]
            for k in range(n_next - 1, -1, -1):
                D[s, k, i] = inf
                if not feas[s, i, k] or clear[s, i, k] <= clear_min:
                    continue
                pk = phi[s, i, k]
                # the same rounded |pk - phi_h| < turn_max as the path's smoothness below
                # (monotone in phi_h on either side of pk, so the window stays contiguous)
                while add < n_prev and (ph[add] >= pk or pk - ph[add] < turn_max):
                    v = Din[add]
                    if v < inf:
                        while tail > head and Din[deque[tail - 1]] >= v:
                            tail -= 1
                        deque[tail] = add
                        tail += 1
                    add += 1
                while tail > head and ph[deque[head]] > pk \
                        and ph[deque[head]] - pk >= turn_max:
                    head += 1
                if tail > head:
                    h = deque[head]
                    D[s, k, i] = Din[h] + seglen[s, i, k]
                    pred[s, i, k] = h
    last = n_stages - 1
    best = inf
    arg = -1
    for i in range(sizes[last]):
        if D[last, 0, i] < best:
            best = D[last, 0, i]
            arg = i
    return best, arg


@njit(cache=True, nogil=True)
def _sweep(phi, seglen, feas, clear, sizes, use_turn, use_clear):  # pragma: no cover
    """All non-dominated lattice paths by the epsilon-constraint method, exactly.

    Outer loop: clearance levels (segments must have clearance > the level; the first level
    admits every collision-free segment). Inner loop: the shortest path, then the shortest
    with every turn strictly below the last one's largest turn, until none exists. The next
    clearance level is the smallest clearance found at this level. Every non-dominated
    lattice path is weakly dominated by (so equals in F) one found path; the caller filters.
    Returns (node indices (n, levels), length, smoothness, clearance) of the found paths.
    """
    n_stages, K = phi.shape[0], phi.shape[1]
    D = np.empty((n_stages, K, K))
    phi_t = np.ascontiguousarray(phi.transpose(0, 2, 1))
    pred = np.zeros((n_stages, K, K), dtype=np.int64)
    deque = np.empty(K, dtype=np.int64)
    paths = []
    Ls = []
    Ss = []
    Cs = []
    clear_min = -1.0
    while True:
        turn_max = np.inf
        level_c = np.inf
        found = 0
        while True:
            L, last = _constrained_shortest(phi, phi_t, seglen, feas, clear, sizes,
                                            turn_max, clear_min, D, pred, deque)
            if last < 0:
                break
            idx = np.zeros(n_stages + 1, dtype=np.int64)
            idx[n_stages - 1] = last
            for s in range(n_stages - 1, 0, -1):
                idx[s - 1] = pred[s, idx[s], idx[s + 1]]
            S = abs(phi[0, 0, idx[1]])
            C = clear[0, 0, idx[1]]
            for s in range(1, n_stages):
                S = max(S, abs(phi[s, idx[s], idx[s + 1]] - phi[s - 1, idx[s - 1], idx[s]]))
                C = min(C, clear[s, idx[s], idx[s + 1]])
            paths.append(idx)
            Ls.append(L)
            Ss.append(S)
            Cs.append(C)
            found += 1
            level_c = min(level_c, C)
            if not use_turn or S <= 0.0:
                break
            turn_max = S
        if found == 0 or not use_clear:
            break
        clear_min = level_c
    n = len(paths)
    out = np.zeros((n, n_stages + 1), dtype=np.int64)
    for r in range(n):
        out[r] = paths[r]
    return out, np.array(Ls), np.array(Ss), np.array(Cs)


@dataclass(frozen=True)
class _StageTables:
    """Per stage s (level s to s + 1) padded (K, K) tables of the lattice's segments.

    ``heading`` is the segment's angle to the x' axis in degrees (the turn at a node is the
    difference of two headings), ``feasible`` the kernel's collision verdict, ``clearance``
    the segment's clearance (walls at its two waypoints when the problem counts them).
    """

    lattice: _Lattice
    heading: np.ndarray
    length: np.ndarray
    feasible: np.ndarray
    clearance: np.ndarray
    sizes: np.ndarray


def _stage_tables(L: _Lattice) -> _StageTables:
    n = L.n_stages
    sizes = np.array([len(y) for y in L.Y], dtype=np.int64)
    K = int(sizes.max())
    heading = np.zeros((n, K, K))
    length = np.zeros((n, K, K))
    feasible = np.zeros((n, K, K), dtype=np.bool_)
    clearance = np.zeros((n, K, K))
    ok = L.feasibility()
    for s in range(n):
        a, b = sizes[s], sizes[s + 1]
        dx = L.x[s + 1] - L.x[s]
        dy = L.Y[s + 1][None, :] - L.Y[s][:, None]
        heading[s, :a, :b] = np.degrees(np.arctan2(dy, dx))
        length[s, :a, :b] = np.sqrt(dx * dx + dy * dy)
        r, c = np.nonzero(ok[s])
        if len(r):
            W = np.stack([L.points(s)[r], L.points(s + 1)[c]], axis=1)
            cv, d = path_collisions_and_clearance(W, L.parts, walls=L.walls)
            feasible[s, r, c] = cv == 0
            clearance[s, r, c] = np.where(cv == 0, d, 0.0)
    return _StageTables(L, heading, length, feasible, clearance, sizes)


def _lattice_candidates(problem: PathModel, L: _Lattice, objectives: tuple[str, ...]):
    """Decision vectors of every path the lattice sweep finds (a superset of its front)."""
    T = _stage_tables(L)
    idx, *_ = _sweep(T.heading, T.length, T.feasible, T.clearance, T.sizes,
                     "smoothness" in objectives, "safety" in objectives)
    if not len(idx):
        return np.zeros((0, problem.n_lines))
    idx = np.unique(idx, axis=0)
    Y = np.stack([L.Y[s][idx[:, s]] for s in range(1, L.n_stages)], axis=1)
    return Y


# --------------------------------------------------------------------------- refinement
def _headings(y: np.ndarray, dx: np.ndarray):
    """Segment headings (radians) of the path with inner y' values ``y`` and d/dy of them."""
    dy = np.diff(np.concatenate(([0.0], y, [0.0])))
    phi = np.arctan2(dy, dx)
    g = dx / (dx * dx + dy * dy)  # d phi_s / d y_{s+1} = g, d phi_s / d y_s = -g
    return phi, g


def _turn_constraints(y: np.ndarray, dx: np.ndarray, limit: float):
    """Values (>= 0 when met) and Jacobian of |theta_0| <= limit and |turn_j| <= limit."""
    m = len(y)
    phi, g = _headings(y, dx)
    J_phi = np.zeros((m + 1, m))  # d phi_s / d y (inner variables 0..m-1 = levels 1..m)
    for s in range(m + 1):
        if s >= 1:
            J_phi[s, s - 1] -= g[s]
        if s < m:
            J_phi[s, s] += g[s]
    # theta_0 (the first heading, the robot starts facing T) and the turns at p_1..p_m;
    # no turn is counted at T
    t = np.concatenate((phi[:1], phi[1:m + 1] - phi[:m]))
    Jt = np.vstack([J_phi[0], J_phi[1:m + 1] - J_phi[:m]])
    vals = np.concatenate((limit - t, limit + t))
    jac = np.vstack([-Jt, Jt])
    return vals, jac


def _last_call(fn):
    """``fn`` remembering its last argument and result (SLSQP asks for fun, then jac)."""
    memo: dict = {}

    def call(z):
        key = z.tobytes()
        if key not in memo:
            memo.clear()
            memo[key] = fn(z)
        return memo[key]
    return call


_MODELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _full_model(problem: PathModel) -> _ClearanceModel:
    """Every clearance piece of the problem, built once per problem."""
    if problem not in _MODELS:
        _MODELS[problem] = _ClearanceModel(problem, reach=np.inf)
    return _MODELS[problem]


_GOALS = ("length", "turn", "clearance")


def _slack_turns(dx: np.ndarray, m: int, limit: float | None):
    """The turn constraints on z = (y, t): every turn <= ``limit``, or <= t when None."""
    def fun(z):
        vals, jac = _turn_constraints(z[:m], dx, z[m] if limit is None else limit)
        col = np.ones((len(vals), 1)) if limit is None else np.zeros((len(vals), 1))
        return vals, np.hstack([jac, col])
    return _last_call(fun)


def _point_program(problem: PathModel, y: np.ndarray, F3: np.ndarray, d: float,
                   objectives: tuple[str, ...], goal: str, A, b, pieces,
                   keep_length: bool = True):
    """Objective, start and constraints of one refinement on z = (y, t) (t a slack)."""
    m = problem.n_lines
    dx = np.diff(problem.all_x)
    scale = max(1.0, problem.st_length)
    zero = np.zeros((len(b), 1))
    cons = [{"type": "ineq", "fun": lambda z: A @ z[:m] - b,
             "jac": lambda z: np.hstack([A, zero])}] if len(b) else []
    S0 = np.radians(F3[1]) * (1.0 - 1e-9) - 1e-12
    if goal == "turn":
        turns = _slack_turns(dx, m, None)
    elif "smoothness" in objectives:
        turns = _slack_turns(dx, m, S0)
    else:
        turns = None
    if turns is not None:
        cons.append({"type": "ineq", "fun": lambda z: turns(z)[0],
                     "jac": lambda z: turns(z)[1]})
    if goal != "length" and keep_length:
        L0 = F3[0] * (1.0 - 1e-12)
        cons.append({"type": "ineq", "fun": lambda z: L0 - _encoded_length(z[:m], dx),
                     "jac": lambda z: np.r_[-_encoded_length_grad(z[:m], dx), 0.0]})
    if pieces is not None:
        floor = d + 1e-10 * scale  # a hair above: the kernel must confirm >= d
        t_col = -1.0 if goal == "clearance" else 0.0

        def gap(z):
            g, J = pieces(z[:m])
            return (g - (z[m] if goal == "clearance" else floor),
                    np.hstack([J, np.full((len(g), 1), t_col)]))
        cons.append({"type": "ineq", "fun": lambda z: gap(z)[0], "jac": lambda z: gap(z)[1]})
    e = np.zeros(m + 1)
    if goal == "length":
        def f(z):
            return _encoded_length(z[:m], dx)

        def g(z):
            return np.r_[_encoded_length_grad(z[:m], dx), 0.0]
    else:
        sign = 1.0 if goal == "turn" else -1.0
        e[m] = sign

        def f(z):
            return sign * z[m]

        def g(z):
            return e
    if goal == "length":  # no slack: the program on y alone
        for c in cons:
            c["fun"] = _on_y(c["fun"], m)
            c["jac"] = _on_y(c["jac"], m, jac=True)
        return _on_y(f, m), _on_y(g, m, jac=True), y.copy(), cons
    return f, g, np.r_[y, S0 if goal == "turn" else d], cons


def _on_y(fn, m: int, jac: bool = False):
    """``fn`` of z = (y, t) as a function of y (t = 0); a Jacobian loses t's column."""
    if jac:
        return lambda y: fn(np.r_[y, 0.0])[..., :m]
    return lambda y: fn(np.r_[y, 0.0])


def _refine_point(problem: PathModel, y: np.ndarray, F3: np.ndarray, d: float,
                  objectives: tuple[str, ...], goal: str = "length",
                  keep_length: bool = True) -> np.ndarray | None:
    """One objective of y improved within its homotopy class, the others kept (SLSQP).

    ``goal="length"``: the shortest path that keeps y's largest turn (theta_0 included,
    when smoothness is an objective) and clearance (when safety is one). ``"turn"``: the
    smallest largest turn that keeps its length and clearance. ``"clearance"``: the
    largest clearance that keeps its length and largest turn. The class's linear side
    constraints always hold, with small margins. Returns the new y' values when the
    evaluator confirms a feasible path that weakly dominates the old one in the objectives
    and is strictly better in the goal, else None.
    """
    cor = _corridors(problem)
    sides = cor.sides(np.r_[0.0, y, 0.0])
    if (sides == 0).any():
        return None
    m = problem.n_lines
    scale = max(1.0, problem.st_length)
    A, b = cor.linear_constraints(sides, 1e-9 * scale)
    bounds = list(zip(problem.xl, problem.xu, strict=True))
    if goal != "length":
        bounds.append((0.0, np.pi / 2) if goal == "turn" else (0.0, None))
    cols = [_OBJ_INDEX[o] for o in objectives]
    col = {"length": 0, "turn": 1, "clearance": 2}[goal]
    if not keep_length:
        cols = [c for c in cols if c != 0]
    full = _full_model(problem) \
        if "safety" in objectives and (d > 0 or goal == "clearance") else None
    # with the length free, a path made safer moves far: a wider first model saves retries
    reach = (2.0 if goal == "clearance" else 1.1) * d * (1.0 if keep_length else 4.0) \
        + 1e-3 * scale
    for _ in range(3 if keep_length else 1):  # a piece left out may come too close:
        # widen the model and retry
        pieces = None if full is None else _last_call(full.near(y, reach).pieces)
        f, g, z0, cons = _point_program(problem, y, F3, d, objectives, goal, A, b, pieces,
                                        keep_length)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(f, z0, jac=g, bounds=bounds, constraints=cons, method="SLSQP",
                           options={"maxiter": 60, "ftol": 1e-11})
        z = np.clip(res.x[:m], problem.xl, problem.xu)
        if not np.all(np.isfinite(z)):
            return None
        Fz, ok = _evaluate(problem, z[None, :])
        if ok[0] and np.all(Fz[0, cols] <= F3[cols]) and Fz[0, col] < F3[col]:
            return z
        if full is None:
            return None
        reach *= 4.0
    return None


# --------------------------------------------------------------------------- the front
def _check_objectives(objectives) -> tuple[str, ...]:
    if isinstance(objectives, str):
        objectives = (objectives,)
    obj = tuple(objectives)
    if "length" not in obj or len(obj) < 2 or len(set(obj)) != len(obj) \
            or any(o not in _OBJ_INDEX for o in obj):
        raise HMOBBPSOError("objectives must be ('length', 'smoothness', 'safety') or "
                         "('length', 'safety') or ('length', 'smoothness'), in any order, "
                         f"got {objectives!r}")
    return tuple(sorted(obj, key=_OBJ_INDEX.__getitem__))


@njit(cache=True, nogil=True)
def _first_non_dominated(F):  # pragma: no cover - compiled
    """Mask of the rows of the lexicographically sorted, distinct F that no earlier row
    weakly dominates (a later row cannot dominate an earlier one)."""
    n, k = F.shape
    keep = np.zeros(n, dtype=np.bool_)
    kept = np.empty(n, dtype=np.int64)
    nk = 0
    for i in range(n):
        dominated = False
        for jj in range(nk):
            j = kept[jj]
            le = True
            for c in range(k):
                if F[j, c] > F[i, c]:
                    le = False
                    break
            if le:
                dominated = True
                break
        if not dominated:
            keep[i] = True
            kept[nk] = i
            nk += 1
    return keep


def _non_dominated(F: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of F (minimisation), one per distinct F value."""
    F, first = np.unique(F, axis=0, return_index=True)  # sorted lexicographically
    return first[_first_non_dominated(np.ascontiguousarray(F, dtype=float))]


def _merged(F: np.ndarray, Fn: np.ndarray) -> np.ndarray:
    """``_non_dominated(vstack([F, Fn]))`` (the same rows, in the same order) when F is an
    output of :func:`_non_dominated`: a large front offered a few new points."""
    from pymoo_hmobbpso.swarm.domination import offer_front

    keep = offer_front(F, Fn)
    return keep[np.lexsort(np.vstack([F, Fn])[keep].T[::-1])]


def _with_points(X: np.ndarray, F: np.ndarray, Xn: np.ndarray,
                 Fn: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The front (X, F; an output of :func:`_non_dominated`) with the points (Xn, Fn)
    merged in by :func:`_merged`."""
    keep = _merged(F, Fn)
    return np.vstack([X, Xn])[keep], np.vstack([F, Fn])[keep]


def _evaluate(problem: PathModel, X: np.ndarray):
    out = problem.evaluate(X, return_as_dictionary=True)
    return out["F"], out["G"][:, 0] <= 0


def _banded_lattice(problem: PathModel, K: int, band: int) -> _Lattice:
    """The uniform lattice plus a fine band around the refined shortest encoded path.

    A corridor narrower than the lattice spacing h holds no uniform lattice value, so its
    trade-off paths would be missing (the shortest path through it is found at K = 400 and
    refined). The band adds 2 * band + 1 values per line at spacing h / band, from one
    spacing below to one above the shortest path's y'.
    """
    from pymoo_hmobbpso.errors import NoPathError
    from pymoo_hmobbpso.planners.encoded import shortest_encoded_path

    L = _Lattice.uniform(problem, K)
    try:
        x = shortest_encoded_path(problem).x
    except NoPathError:
        return L
    h = (problem.xu - problem.xl) / (K - 1)
    Y = [L.Y[0]]
    for j in range(problem.n_lines):
        extra = np.clip(x[j] + h[j] * np.linspace(-1.0, 1.0, 2 * band + 1),
                        problem.xl[j], problem.xu[j])
        Y.append(np.unique(np.concatenate([L.Y[j + 1], extra])))
    Y.append(L.Y[-1])
    return _Lattice(problem, Y)


def _lattice_front(problem: PathModel, K: int) -> tuple[np.ndarray, np.ndarray]:
    """(X, F) of the three-objective front of the collision-free paths of a uniform lattice
    of ``K`` points per line, unrefined: the first step of :func:`_compute`, and the
    planners' seeds of every route class (``PlannerSampling``)."""
    X = _lattice_candidates(problem, _Lattice.uniform(problem, K), OBJECTIVES)
    if not len(X):
        return X.reshape(0, problem.n_lines), np.zeros((0, 3))
    F, ok = _evaluate(problem, X)
    X, F = X[ok], F[ok]
    keep = _non_dominated(F)
    return X[keep], F[keep]


def _refined(problem: PathModel, X: np.ndarray, F: np.ndarray,
             objectives: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The lattice front and its refinements, every one verified (a superset of the result).

    Each lattice point is shortened keeping its bottleneck values in ``objectives`` (kept
    only when the evaluator confirms it is feasible, weakly better in those objectives and
    shorter). With three objectives, the points on the lattice's (length, safety) front are
    also shortened keeping only their clearance, those on its (length, smoothness) front
    keeping only their largest turn, and the refined shortest and safest encoded paths are
    added: all of them are candidates of the three-objective front too.
    """
    from pymoo_hmobbpso.planners.encoded import safest_encoded_path, shortest_encoded_path

    cols = [_OBJ_INDEX[o] for o in objectives]
    _, d = problem.collisions_and_clearance(X)
    jobs = [(k, objectives) for k in range(len(X))]
    if len(objectives) == 3:
        for pair in (("length", "safety"), ("length", "smoothness")):
            pc = [_OBJ_INDEX[o] for o in pair]
            jobs += [(int(k), pair) for k in _non_dominated(F[:, pc])]
    Xr, origin, own = [], [], []
    for k, keep in jobs:
        z = _refine_point(problem, X[k], F[k], float(d[k]), keep)
        if z is not None:
            Xr.append(z)
            origin.append(k)
            own.append(keep == objectives)
    if len(objectives) == 3 or "safety" in objectives:
        Xr.append(safest_encoded_path(problem).x)
        origin.append(-1)
        own.append(False)
    Xr.append(shortest_encoded_path(problem).x)
    origin.append(-1)
    own.append(False)
    Xr = np.asarray(Xr)
    origin = np.asarray(origin)
    Fr, ok = _evaluate(problem, Xr)
    # a point refined under its own bottleneck values must improve on its lattice point
    own = np.asarray(own)
    better = np.ones(len(Xr), dtype=bool)
    better[own] = np.all(Fr[own][:, cols] <= F[origin[own]][:, cols], axis=1) \
        & (Fr[own, 0] < F[origin[own], 0])
    take = ok & better
    return np.vstack([X, Xr[take]]), np.vstack([F, Fr[take]])


def _classes(problem: PathModel, X: np.ndarray) -> np.ndarray:
    """A label per row of X: its homotopy class (the sides of every part, per line)."""
    cor = _corridors(problem)
    S = np.array([cor.sides(np.r_[0.0, x, 0.0]) for x in X])
    return np.unique(S, axis=0, return_inverse=True)[1].ravel()


def _extended(problem: PathModel, X: np.ndarray, F: np.ndarray, levels: int = 100):
    """The front's bottleneck extremes per homotopy class (three objectives).

    The lattice's turns come in steps of its headings, so below the smallest largest turn
    of each clearance the lattice front has no point. The front's safety range is cut into
    ``levels`` equal bands; per (class, band) its smoothest member is turned as little as
    possible keeping its clearance (length free). Likewise per (class, band of the
    smoothness range) its safest member gets the largest clearance keeping its largest
    turn. Returns the verified new points (X, F).
    """
    _, d = problem.collisions_and_clearance(X)
    cls = _classes(problem, X)
    out = []
    for goal, col, other in (("turn", 1, 2), ("clearance", 2, 1)):
        lo, hi = F[:, other].min(), F[:, other].max()
        level = np.floor((F[:, other] - lo) / max(hi - lo, 1e-300) * levels)
        best: dict = {}
        for k in range(len(X)):
            key = (cls[k], level[k])
            if key not in best or F[k, col] < F[best[key], col]:
                best[key] = k
        for k in best.values():
            z = _refine_point(problem, X[k], F[k], float(d[k]), OBJECTIVES, goal,
                              keep_length=False)
            if z is not None:
                out.append(z)
    if not out:
        return np.zeros((0, X.shape[1])), np.zeros((0, 3))
    Xe = np.asarray(out)
    Fe, ok = _evaluate(problem, Xe)
    return Xe[ok], Fe[ok]


#: The two-objective projections (column pairs) of the three-objective front, with the
#: objectives a refinement on each keeps.
_PAIRS = {(1, 2): OBJECTIVES, (0, 2): ("length", "safety"), (0, 1): ("length", "smoothness")}
_GOAL = ("length", "turn", "clearance")


def _projection(F: np.ndarray, pair: tuple[int, int], lo: np.ndarray, span: np.ndarray):
    """The rows of the two-objective front of ``F[:, pair]``, by the first objective, and
    their normalised values."""
    nd = _non_dominated(F[:, list(pair)])
    nd = nd[np.argsort(F[nd, pair[0]], kind="stable")]
    return nd, (F[nd][:, list(pair)] - lo[list(pair)]) / span[list(pair)]


def _push_jobs(F: np.ndarray, d: np.ndarray, lo: np.ndarray, span: np.ndarray, tau: float):
    """Refinements that push the (smoothness, safety) projection outward: each of its points,
    thinned to steps of ``tau``, turned as little as possible keeping its clearance and made
    as safe as possible keeping its largest turn, length free."""
    nd, A = _projection(F, (1, 2), lo, span)
    jobs, last = [], None
    for k, a in zip(nd, A, strict=True):
        if last is None or max(a[0] - last[0], last[1] - a[1]) >= tau:
            jobs += [(k, F[k], d[k], OBJECTIVES, goal, False) for goal in ("turn", "clearance")]
            last = a
    return jobs


def _gap_jobs(problem: PathModel, F: np.ndarray, d: np.ndarray, pair: tuple[int, int],
              lo: np.ndarray, span: np.ndarray, tau: float):
    """Refinements that bisect the gaps of one two-objective projection of the front.

    Between neighbours a (better in the first objective) and b, a point at their corner
    would be covered only within min(step in either objective); where that is above ``tau``,
    a is improved in the second objective with the first relaxed to the midpoint, and b in
    the first with the second relaxed to the midpoint (both start feasible).
    """
    nd, A = _projection(F, pair, lo, span)
    gap = np.minimum(np.diff(A[:, 0]), -np.diff(A[:, 1]))
    i, j = pair
    keeps = _PAIRS[pair]
    jobs = []
    for g in np.flatnonzero(gap > tau):
        a, b = nd[g], nd[g + 1]
        dm = 0.5 * (d[a] + d[b])
        Fa, Fb = F[a].copy(), F[b].copy()
        Fa[i] = 0.5 * (F[a, i] + F[b, i])
        if j == 2:
            Fb[2] = np.exp(-problem.alpha * dm)
        else:
            Fb[j] = 0.5 * (F[a, j] + F[b, j])
        free = pair == (1, 2)  # length is no objective of this projection
        jobs.append((a, Fa, d[a], keeps, _GOAL[j], not free))
        jobs.append((b, Fb, dm if j == 2 else d[b], keeps, _GOAL[i], not free))
    return jobs


def _slice_jobs(problem: PathModel, F: np.ndarray, d: np.ndarray, lo: np.ndarray,
                span: np.ndarray, tau: float, levels: int = BOUNDARY_SLICES):
    """Bisections of the (length, safety) gaps of the front's points turning by at most s,
    for ``levels`` quantiles s of the largest turn, each kept under the turn s: the
    interior of the front, where a class trades length for clearance at one turn."""
    jobs = []
    for s in np.quantile(F[:, 1], np.linspace(0.0, 1.0, levels + 2)[1:-1]):
        rows = np.flatnonzero(F[:, 1] <= s)
        for k, F3, dk, _, goal, kl in _gap_jobs(problem, F[rows], d[rows], (0, 2), lo, span,
                                                tau):
            F3 = F3.copy()
            F3[1] = s
            jobs.append((rows[k], F3, dk, OBJECTIVES, goal, kl))
    return jobs


def _with_refined(problem: PathModel, X: np.ndarray, F: np.ndarray, jobs: list):
    """The front with the refinements ``jobs`` (rows of :func:`_gap_jobs`) added where the
    evaluator confirms them: (X, F, how many refinements succeeded)."""
    new = [_refine_point(problem, X[k], F3, float(dk), keep, goal, keep_length=kl)
           for k, F3, dk, keep, goal, kl in jobs]
    new = [z for z in new if z is not None]
    if not new:
        return X, F, 0
    Xn = np.asarray(new)
    Fn, ok = _evaluate(problem, Xn)
    return (*_with_points(X, F, Xn[ok], Fn[ok]), len(new))


def _boundary(problem: PathModel, X: np.ndarray, F: np.ndarray, tau: float = BOUNDARY_STEP,
              rounds: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """The front (three objectives) with its boundary pushed out and its gaps bisected.

    The (smoothness, safety) projection of the lattice front lies inside the true one where
    the largest clearance rises steeply with the allowed turn: one push per step ``tau``
    (:func:`_push_jobs`). Then up to ``rounds`` bisections of the gaps of the three
    two-objective projections (:func:`_gap_jobs`), and one of the (length, safety) gaps of
    slices of the front by largest turn (:func:`_slice_jobs`). Every new point is verified
    by the evaluator; returns the non-dominated union.
    """
    span = np.ptp(F, axis=0)
    lo, span = F.min(axis=0), np.where(span > 0, span, 1.0)
    _, d = problem.collisions_and_clearance(X)
    X, F, n = _with_refined(problem, X, F, _push_jobs(F, d, lo, span, tau))
    for _ in range(rounds if n else 0):
        _, d = problem.collisions_and_clearance(X)
        X, F, n = _with_refined(problem, X, F, [
            job for pair in _PAIRS for job in _gap_jobs(problem, F, d, pair, lo, span, tau)])
        if not n:
            break
    _, d = problem.collisions_and_clearance(X)
    X, F, _ = _with_refined(problem, X, F, _slice_jobs(problem, F, d, lo, span, tau))
    return X, F


def _interpolated(problem: PathModel, X: np.ndarray, F: np.ndarray, cols: list[int],
                  delta: float = 0.003, neighbours: int = 8, most: int = 12):
    """Convex combinations of neighbouring front points of one homotopy class.

    A class is a convex polytope of y' (its side constraints are linear) and the length
    is convex, so a combination of two members is a member no longer than the combined
    lengths, with bottlenecks between theirs when the two are close. Each point is joined
    to its ``neighbours`` nearest points of its class (Chebyshev distance in the front's
    normalised objectives) by up to ``most`` combinations, one per ``delta`` of distance.
    Returns the verified candidates (X, F).
    """
    from scipy.spatial import cKDTree

    G = F[:, cols]
    lo, hi = G.min(axis=0), G.max(axis=0)
    N = (G - lo) / np.where(hi > lo, hi - lo, 1.0)
    cls = _classes(problem, X)
    out = []
    for c in np.unique(cls):
        idx = np.flatnonzero(cls == c)
        if len(idx) < 2:
            continue
        dist, nb = cKDTree(N[idx]).query(N[idx], k=min(neighbours + 1, len(idx)), p=np.inf)
        for a, b in zip(*np.nonzero(dist[:, 1:] > delta), strict=True):
            n = int(min(most, np.ceil(dist[a, b + 1] / delta) - 1))
            t = np.arange(1, n + 1)[:, None] / (n + 1)
            out.append((1.0 - t) * X[idx[a]] + t * X[idx[nb[a, b + 1]]])
    if not out:
        return np.zeros((0, X.shape[1])), np.zeros((0, 3))
    Xc = np.concatenate(out)
    Fc, ok = _evaluate(problem, Xc)
    return Xc[ok], Fc[ok]


class _Pool:
    """The net's points: X, F, homotopy class and the (turn, safety) bounds under which
    each is taken as the shortest of its class (-inf: none), growing in place. A point is
    taken so for the bounds that produced it, or for which SLSQP found nothing shorter
    from it: a heuristic, as SLSQP finds local optima."""

    def __init__(self, X: np.ndarray, F: np.ndarray, cls: np.ndarray) -> None:
        self.n = len(X)
        self.X, self.F, self.cls = X.copy(), F.copy(), cls.copy()
        self.bounds = np.full((self.n, 2), -np.inf)

    def add(self, x: np.ndarray, f: np.ndarray, label: int, bounds: tuple[float, float]):
        if self.n == len(self.X):
            grow = max(1024, self.n)
            self.X = np.vstack([self.X, np.zeros((grow, self.X.shape[1]))])
            self.F = np.vstack([self.F, np.zeros((grow, 3))])
            self.cls = np.r_[self.cls, np.zeros(grow, dtype=self.cls.dtype)]
            self.bounds = np.vstack([self.bounds, np.full((grow, 2), -np.inf)])
        k = self.n
        self.X[k], self.F[k], self.cls[k], self.bounds[k] = x, f, label, bounds
        self.n += 1

    def within(self, s: float, c: float) -> np.ndarray:
        """Which points turn by at most s and have safety at most c."""
        F = self.F[:self.n]
        return (F[:, 1] <= s) & (F[:, 2] <= c)

    def shortest(self, s: float, c: float) -> float:
        """The least length of a point within the bounds (inf when there is none)."""
        m = self.within(s, c)
        return float(self.F[:self.n][m, 0].min()) if m.any() else np.inf


class _Requests:
    """The net's requests: ``ask(s, c)`` refines, per large homotopy class, the class's
    shortest point turning by at most s with safety at most c into the shortest path
    under those bounds, and adds it to the pool when the evaluator confirms it; at most
    ``most`` refinements in all."""

    def __init__(self, problem: PathModel, pool: _Pool, large: np.ndarray, most: int):
        self.problem, self.pool, self.large, self.budget = problem, pool, large, most
        self.floor = 1e-9 * max(1.0, problem.st_length)
        self.asked: set = set()

    def ask(self, s: float, c: float) -> None:
        pool = self.pool
        if (s, c) in self.asked or c <= 0.0:
            return
        self.asked.add((s, c))
        d = max(-np.log(c) / self.problem.alpha, self.floor)
        inside = pool.within(s, c)  # the points before this request's
        for label in self.large:
            m = np.flatnonzero(inside & (pool.cls[:len(inside)] == label))
            if not len(m) or self.budget <= 0:
                continue
            k = m[np.argmin(pool.F[m, 0])]
            if pool.bounds[k, 0] >= s and pool.bounds[k, 1] >= c:
                continue  # already the shortest under looser bounds
            self.budget -= 1
            z = _refine_point(self.problem, pool.X[k].copy(),
                              np.array([pool.F[k, 0], s, c]), d, OBJECTIVES)
            if z is None:  # no shorter path from k: k is the answer for these bounds too
                if np.all(pool.bounds[k] <= (s, c)):
                    pool.bounds[k] = (s, c)
                continue
            Fz, ok = _evaluate(self.problem, z[None, :])
            if ok[0]:
                pool.add(z, Fz[0], label, (s, c))


def _net(problem: PathModel, X: np.ndarray, F: np.ndarray, h: float = NET_STEP,
         grid: int = NET_GRID, most: int = NET_MOST) -> tuple[np.ndarray, np.ndarray]:
    """The front (three objectives) with an adaptive net of shortest paths under bounds.

    A request (s, c) asks, per large homotopy class, for the shortest path turning by at
    most s with safety at most c, refined from the class's shortest point within those
    bounds (:class:`_Requests`). Requests start on a ``grid`` x ``grid`` grid of the
    front's (turn, safety) range; a cell is split in its wider side while it is wider than
    ``h`` (normalised) and the shortest length within its loosest corner's bounds is more
    than ``h`` below that of its tightest corner, the new corners requested. Were each
    request solved to its class's optimum, a path of a large class whose (turn, safety)
    lies in a finished cell that has a front point within its loosest bounds would be
    within ``h`` of a front point in every normalised objective; classes under
    :data:`NET_CLASS_SHARE`, cells with no point within their bounds and SLSQP's local
    optima are outside that. Every new point is verified by the evaluator. A front with
    no range in turn or safety is returned as it is.
    """
    lo = F.min(axis=0)
    span = np.ptp(F, axis=0)
    if not (span[1] > 0 and span[2] > 0):
        return X, F
    span = np.where(span > 0, span, 1.0)
    cls = _classes(problem, X)
    labels, counts = np.unique(cls, return_counts=True)
    pool = _Pool(X, F, cls)
    req = _Requests(problem, pool, labels[counts >= NET_CLASS_SHARE * len(X)], most)
    ts = lo[1] + np.linspace(0.0, 1.0, grid + 1) * span[1]
    cs = lo[2] + np.linspace(0.0, 1.0, grid + 1) * span[2]
    for s in ts:
        for c in cs:
            req.ask(float(s), float(c))
    cells = [(ts[i], ts[i + 1], cs[j], cs[j + 1]) for i in range(grid) for j in range(grid)]
    hs, hc, hl = h * span[1], h * span[2], h * span[0]
    while cells and req.budget > 0:
        s0, s1, c0, c1 = cells.pop()
        if s1 - s0 <= hs and c1 - c0 <= hc:
            continue
        loose = pool.shortest(s1, c1)
        if loose == np.inf or pool.shortest(s0, c0) - loose <= hl:
            continue
        if (s1 - s0) / hs >= (c1 - c0) / hc:
            sm = 0.5 * (s0 + s1)
            req.ask(float(sm), float(c0))
            req.ask(float(sm), float(c1))
            cells += [(s0, sm, c0, c1), (sm, s1, c0, c1)]
        else:
            cm = 0.5 * (c0 + c1)
            req.ask(float(s0), float(cm))
            req.ask(float(s1), float(cm))
            cells += [(s0, s1, c0, cm), (s0, s1, cm, c1)]
    new = np.arange(len(X), pool.n)
    if not len(new):
        return X, F
    return _with_points(X, F, pool.X[new], pool.F[new])


def _polished(problem: PathModel, X: np.ndarray, F: np.ndarray,
              rounds: int = POLISH_ROUNDS) -> tuple[np.ndarray, np.ndarray]:
    """The front (three objectives) after ``rounds`` rounds of local path moves, one from
    each of its points per round, the improved paths merged in.

    The moves are HMOBBPSO2's with its default shares (``swarm.pathmoves.path_moves``:
    shortcuts and pulls, moves toward interval centres, bottleneck moves, fitted curves,
    clipped and evened turns, balanced descents), seeded by :data:`POLISH_SEED`. They reach
    points that every refinement above misses: smoothest paths at a clearance that turn
    as much at several waypoints and keep that clearance at several segments (a minimax
    optimum SLSQP's smooth stand-ins only near). A move kept must be collision-free and
    not weakly dominated by its own start; the merge is :func:`_with_points`. Nothing is done
    where the moves do not apply (a problem without lines perpendicular to S-T).
    """
    from pymoo_hmobbpso.swarm.pathmoves import free_intervals, path_moves, supports_path_moves

    if not supports_path_moves(problem) or not len(X):
        return X, F
    intervals = free_intervals(problem)
    rng = np.random.default_rng(POLISH_SEED)
    for _ in range(rounds):
        Y, _ = path_moves(X, 0, problem.xl, problem.xu, rng, intervals=intervals,
                          problem=problem, origin=np.arange(len(X)), clear=0.2, away=0.2,
                          fit=0.2, clip=0.2, even=0.4, even_steps=250,
                          even_power=(16, 256), away_fine=1.0, balance=0.1)
        Fy, ok = _evaluate(problem, Y)
        ok &= ~np.all(F <= Fy, axis=1)  # weakly dominated by its start: no gain
        X, F = _with_points(X, F, Y[ok], Fy[ok])
    return X, F


def _compute(problem: PathModel, objectives: tuple[str, ...], K: int,
             refine: bool, extra: ParetoFront | None = None, band: int = 0) -> ParetoFront:
    """The front; ``extra`` (the refined three-objective front, for a two-objective one) adds
    candidates: refinement works per homotopy class, so a point refined under both
    bottlenecks may be shorter than the two-objective sweep's point of its level."""
    t0 = time.process_time()
    cols = [_OBJ_INDEX[o] for o in objectives]
    L = _banded_lattice(problem, K, band) if refine and band else _Lattice.uniform(problem, K)
    X = _lattice_candidates(problem, L, objectives)
    if len(X):
        F, ok = _evaluate(problem, X)
        X, F = X[ok], F[ok]
    if not len(X):
        raise _no_encoded_path(problem, K)
    keep = _non_dominated(F[:, cols])
    X, F = X[keep], F[keep]
    n_lattice = len(X)
    if refine:
        X, F = _refined(problem, X, F, objectives)
        if extra is not None:
            X, F = np.vstack([X, extra.X]), np.vstack([F, extra.F_all])
        keep = _non_dominated(F[:, cols])
        X, F = X[keep], F[keep]
        if len(objectives) == 3:
            X, F = _with_points(X, F, *_extended(problem, X, F))
        Xi, Fi = _interpolated(problem, X, F, cols)
        keep = _non_dominated(np.vstack([F, Fi])[:, cols])
        X, F = np.vstack([X, Xi])[keep], np.vstack([F, Fi])[keep]
        if len(objectives) == 3:
            X, F = _boundary(problem, X, F)
            X, F = _net(problem, X, F)
            X, F = _polished(problem, X, F)
    order = np.lexsort(F[:, cols][:, ::-1].T)
    X, F = X[order], F[order]
    return ParetoFront(F=F[:, cols].copy(), X=X.copy(), objectives=objectives, F_all=F.copy(),
                       resolution=K, lattice_points=n_lattice,
                       seconds=time.process_time() - t0)


# --------------------------------------------------------------------------- caching
def front_cache_dir() -> Path | None:
    """The user cache folder of the fronts, or None when none is writable.

    ``$XDG_CACHE_HOME/pymoo-hmobbpso/fronts`` (default ``~/.cache/pymoo-hmobbpso/fronts``);
    ``PYMOO_HMOBBPSO_CACHE=off`` (or ``0``, ``no``) disables it.
    """
    if os.environ.get("PYMOO_HMOBBPSO_CACHE", "").strip().lower() in ("off", "0", "no"):
        return None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = Path(base) / "pymoo-hmobbpso" / "fronts"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if not os.access(folder, os.W_OK):
            return None
    except OSError:
        return None
    return folder


def _cache_key(problem: PathModel, objectives: tuple[str, ...], K: int,
               refine: bool, band: int = 0) -> str:
    from pymoo_hmobbpso import __version__

    content = {
        "scenario": problem.scenario.to_dict(), "n_lines": problem.n_lines,
        "alpha": problem.alpha, "wall_clearance": problem.wall_clearance,
        "objectives": list(objectives), "resolution": K, "refine": bool(refine),
        "algorithm": FRONT_ALGORITHM, "version": __version__,
    }
    if band:
        content["band"] = int(band)
    text = json.dumps(content, sort_keys=True, default=float)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _load(path: Path, problem: PathModel, objectives: tuple[str, ...],
          source: str) -> ParetoFront | None:
    """A stored front, re-evaluated: None unless every point is collision-free and
    evaluates to its stored F (to 1e-9 relative, for another CPU's last bits); the F
    returned is this machine's evaluation."""
    try:
        with np.load(path, allow_pickle=False) as z:
            X, F_all = np.array(z["X"], dtype=float), np.array(z["F"], dtype=float)
            meta = json.loads(str(z["meta"]))
    except Exception:  # noqa: BLE001 - an unreadable cache file is recomputed
        return None
    if X.ndim != 2 or X.shape[1] != problem.n_lines or F_all.shape != (len(X), 3) \
            or not len(X):
        return None
    F, ok = _evaluate(problem, X)
    if not ok.all() or not np.allclose(F, F_all, rtol=1e-9, atol=1e-12):
        return None
    cols = [_OBJ_INDEX[o] for o in objectives]
    return ParetoFront(F=F[:, cols].copy(), X=X, objectives=objectives, F_all=F,
                       resolution=int(meta["resolution"]),
                       lattice_points=int(meta["lattice_points"]),
                       seconds=float(meta["seconds"]), source=source)


def _save(path: Path, front: ParetoFront) -> None:
    meta = json.dumps({"resolution": front.resolution, "lattice_points": front.lattice_points,
                       "seconds": front.seconds, "objectives": list(front.objectives)})
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz.tmp")
        with os.fdopen(fd, "wb") as fh:
            np.savez_compressed(fh, X=front.X, F=front.F_all, meta=np.array(meta))
        os.replace(tmp, path)
    except OSError:
        try:
            os.unlink(tmp)
        except (OSError, UnboundLocalError):
            pass


def pareto_front_of(problem: PathModel, objectives=OBJECTIVES,
                    resolution: int = FRONT_RESOLUTION, refine: bool = True,
                    cache: bool = True, band: int = 0) -> ParetoFront:
    """The Pareto front of the encoding of ``problem``, with its decision vectors.

    Parameters
    ----------
    problem
        The :class:`PathPlanning` problem (its lines, bounds, robot radius, alpha and
        wall rule all count).
    objectives
        ``("length", "smoothness", "safety")`` (default), ``("length", "safety")`` or
        ``("length", "smoothness")``; the columns of ``F`` come in this canonical order.
    resolution
        K, the values per line of the lattice on which the front is exact.
    refine
        Shorten every lattice point within its homotopy class while keeping its largest
        turn and its clearance (SLSQP), keep the result when the evaluator confirms it,
        and add the refined shortest and safest encoded paths; with three objectives also
        each homotopy class's bottleneck extremes (:func:`_extended`); then convex
        combinations of neighbouring members of a class (:func:`_interpolated`); with
        three objectives then the (smoothness, safety) boundary pushed out and the gaps of
        the two-objective projections bisected (:func:`_boundary`), the shortest paths of
        the large homotopy classes under an adaptive net of (largest turn, safety) bounds
        (:func:`_net`), and last six rounds of HMOBBPSO2's path moves from every point
        (:func:`_polished`).
        ``refine=False`` gives the exact front of the uniform lattice.
    band
        With ``refine``, also put 2 * band + 1 lattice values per line at spacing h / band
        around the refined shortest encoded path (h the lattice spacing), for corridors
        narrower than h; 0 (default) for none. Part of the cache key.
    cache
        Look the front up in memory, in the fronts shipped with the package and in the user
        cache (:func:`front_cache_dir`), and store a computed one there.

    Returns a :class:`ParetoFront`; every row of ``X`` is collision-free and evaluates
    (``problem.evaluate``) exactly to its row of ``F``. Raises :class:`NoPathError` when no
    lattice path is collision-free.
    """
    problem = _check_problem(problem)
    objectives = _check_objectives(objectives)
    K = _check_resolution(resolution)
    band = int(band)
    if band < 0:
        raise HMOBBPSOError(f"band must be an integer >= 0, got {band!r}")
    extra = None
    if refine and len(objectives) == 2:
        extra = pareto_front_of(problem, OBJECTIVES, K, refine=True, cache=cache, band=band)
    if not cache:
        return _compute(problem, objectives, K, bool(refine), extra, band)
    key = _cache_key(problem, objectives, K, bool(refine), band)
    if key in _MEMO:
        return _MEMO[key]
    front = _load(SHIPPED_DIR / f"{key}.npz", problem, objectives, "shipped") \
        if (SHIPPED_DIR / f"{key}.npz").is_file() else None
    folder = front_cache_dir() if front is None else None
    if front is None and folder is not None and (folder / f"{key}.npz").is_file():
        front = _load(folder / f"{key}.npz", problem, objectives, "cache")
    if front is None:
        front = _compute(problem, objectives, K, bool(refine), extra, band)
        if folder is not None:
            _save(folder / f"{key}.npz", front)
    if len(_MEMO) > 64:
        _MEMO.clear()
    _MEMO[key] = front
    return front


def _ship(names: list[str] | None = None, keep_existing: bool = False) -> None:
    """Compute the built-in maps' fronts of the default problem and store them in the package.

    ``python -m pymoo_hmobbpso.planners.front`` (after a change of the algorithm or of the
    package version, which are part of the key): prints one line per front with its time.
    ``--keep`` reuses the shipped fronts that still load (and verify).
    """
    from pymoo_hmobbpso.errors import NoPathError
    from pymoo_hmobbpso.scenario import Scenario

    SHIPPED_DIR.mkdir(exist_ok=True)
    index = {}
    for name in names or Scenario.builtin_names():
        problem = PathModel(Scenario.builtin(name))
        three = None
        for objectives in (OBJECTIVES, ("length", "safety"), ("length", "smoothness")):
            key = _cache_key(problem, objectives, FRONT_RESOLUTION, True)
            path = SHIPPED_DIR / f"{key}.npz"
            front = _load(path, problem, objectives, "shipped") if keep_existing \
                and path.is_file() else None
            try:
                if front is None:
                    front = _compute(problem, objectives, FRONT_RESOLUTION, True, three)
                    _save(path, front)
            except NoPathError:
                print(f"{name}: no path")
                break
            three = front if three is None else three
            index[key] = {"map": name, "objectives": list(objectives),
                          "resolution": FRONT_RESOLUTION, "points": len(front),
                          "lattice_points": front.lattice_points,
                          "seconds": round(front.seconds, 2)}
            print(f"{name} {'/'.join(objectives)}: {len(front)} points "
                  f"({front.lattice_points} on the lattice), {front.seconds:.1f} s", flush=True)
    for stale in SHIPPED_DIR.glob("*.npz"):
        if stale.stem not in index:
            stale.unlink()
    (SHIPPED_DIR / "index.json").write_text(json.dumps(index, indent=1) + "\n",
                                            encoding="utf-8")


if __name__ == "__main__":  # pragma: no cover - maintenance command
    import sys

    args = [a for a in sys.argv[1:] if a != "--keep"]
    _ship(args or None, keep_existing="--keep" in sys.argv[1:])
