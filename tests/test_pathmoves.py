"""HMOBBPSO2's path-specific parts: free intervals, targeted moves, route classes, sampling."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from shapely import Point

from pymoo_hmobbpso import HMOBBPSO2, PathPlanning, Scenario
from pymoo_hmobbpso.swarm.pathclasses import ClassBests, classes_of
from pymoo_hmobbpso.swarm.pathmoves import (
    PathSampling,
    away_from_obstacles,
    balanced_descents,
    bottleneck_sides,
    clipped_turns,
    detours,
    ease_sharpest_turn,
    evened_turns,
    free_intervals,
    path_moves,
    random_paths,
    snap_to_free,
    toward_centres,
    toward_smooth_curve,
    unblocked,
)


@pytest.fixture(scope="module")
def clut():
    return PathPlanning(Scenario.builtin("cluttered"))


def _on_obstacle(problem, j, y):
    p = problem.to_global(np.array(problem.line_x[j]), np.array(y))
    return any(poly.intersects(Point(p)) for poly in problem.scenario.effective_polygons)


def test_free_intervals_are_free_and_the_gaps_between_them_are_not(clut):
    iv = free_intervals(clut)
    assert len(iv) == clut.n_lines and any(len(i) > 1 for i in iv)
    for j, I in enumerate(iv):
        assert np.all(I[:, 0] < I[:, 1]) and np.all(np.diff(I[:, 0]) > 0)
        assert I[0, 0] >= clut.xl[j] and I[-1, 1] <= clut.xu[j]
        for lo, hi in I:
            for y in np.linspace(lo, hi, 7):
                assert not _on_obstacle(clut, j, y)
        for (_, a), (b, _) in zip(I[:-1], I[1:], strict=True):  # between two intervals: an obstacle
            assert _on_obstacle(clut, j, 0.5 * (a + b))


def test_snapping_moves_only_waypoints_on_obstacles_and_puts_them_in_free_intervals(clut):
    rng = np.random.default_rng(0)
    iv = free_intervals(clut)
    Y = random_paths(clut, 300, rng)
    before = classes_of(Y, iv)
    S = snap_to_free(Y, iv, rng)
    after = classes_of(S, iv)
    assert (before == -1).any() and not (after == -1).any()
    assert np.array_equal(S[before >= 0], Y[before >= 0])


def test_detours_put_one_waypoint_in_a_free_interval_and_straight_lines_around_it(clut):
    rng = np.random.default_rng(1)
    iv = free_intervals(clut)
    X = np.zeros((200, clut.n_lines))  # the straight line S-T
    D = detours(X, iv, rng)
    free = classes_of(D, iv) >= 0
    Y = np.pad(D, ((0, 0), (1, 1)))
    for r in range(len(D)):  # 0 up to i, straight to the new waypoint j, straight to k, 0
        kinks = np.flatnonzero(np.abs(np.diff(Y[r], 2)) > 1e-9)
        assert len(kinks) <= 3
        peak = int(np.argmax(np.abs(D[r])))
        assert free[r, peak]


def test_easing_the_sharpest_turn_shortens_and_usually_smooths(clut):
    rng = np.random.default_rng(2)
    X = random_paths(clut, 400, rng)
    E = ease_sharpest_turn(X, rng)
    assert np.all(clut.length(E) <= clut.length(X) + 1e-9)
    assert np.mean(clut.smoothness(E) < clut.smoothness(X) - 1e-9) > 0.5


def test_moving_toward_interval_centres_never_reduces_room_on_the_lines(clut):
    rng = np.random.default_rng(3)
    iv = free_intervals(clut)
    X = random_paths(clut, 400, rng)
    C = toward_centres(X, iv, rng)
    k0, k1 = classes_of(X, iv), classes_of(C, iv)
    assert np.array_equal(k0, k1)  # a waypoint stays in its interval
    assert not np.array_equal(C, X)

    def room(Z, k):
        r = np.full(Z.shape, np.inf)
        for j, I in enumerate(iv):
            ok = k[:, j] >= 0
            lo, hi = I[k[ok, j], 0], I[k[ok, j], 1]
            r[ok, j] = np.minimum(Z[ok, j] - lo, hi - Z[ok, j])
        return r

    assert np.all(room(C, k1) >= room(X, k0) - 1e-9)


def _clearance(problem, X):
    """Shapely's distance from each path to the nearest obstacle (the oracle)."""
    from shapely import LineString, union_all

    blocked = union_all(problem.scenario.effective_polygons)
    return np.array([LineString(W).distance(blocked) for W in problem.waypoints(X)])


@pytest.mark.parametrize("name", ["cluttered", "paper-exp2"])
def test_moving_the_bottleneck_away_from_its_obstacle_usually_adds_clearance(name):
    problem = PathPlanning(Scenario.builtin(name))
    rng = np.random.default_rng(8)
    iv = free_intervals(problem)
    X = random_paths(problem, 3000, rng)
    G = problem.evaluate(X, return_values_of=["G"])[:, 0]
    X = X[G <= 0][:60]  # collision-free paths, as the moves get them
    assert len(X) >= 30
    A = away_from_obstacles(X, problem, iv, rng)
    moved = np.abs(A - X) > 0
    assert np.all(moved.sum(axis=1) <= 2)  # the two ends of one segment at most
    assert moved.any(axis=1).mean() > 0.9
    rows, cols = np.nonzero(moved)  # the ends of one segment: neighbouring lines
    for r in np.unique(rows):
        c = cols[rows == r]
        assert len(c) == 1 or c[1] - c[0] == 1
    assert np.array_equal(classes_of(A, iv), classes_of(X, iv))  # within the free intervals
    d0, d1 = _clearance(problem, X), _clearance(problem, A)
    assert np.mean(d1 > d0 + 1e-9) > 0.7


def test_the_bottleneck_move_also_adds_clearance_when_the_walls_count():
    problem = PathPlanning(Scenario.builtin("cluttered"), wall_clearance=True)
    iv = free_intervals(problem)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        X = minimize(problem, HMOBBPSO2(), ("n_eval", 3000), seed=1).X  # real front paths
    rng = np.random.default_rng(12)
    A = away_from_obstacles(X, problem, iv, rng)
    F0 = problem.evaluate(X, return_values_of=["F"])
    F1, G1 = problem.evaluate(A, return_values_of=["F", "G"])
    assert np.mean((F1[:, 2] < F0[:, 2]) & (G1[:, 0] <= 0)) > 0.5


def test_unblocking_moves_one_end_of_a_colliding_segment_into_a_free_interval(clut):
    from shapely import LineString, union_all

    rng = np.random.default_rng(9)
    iv = free_intervals(clut)
    X = random_paths(clut, 300, rng)
    G = clut.evaluate(X, return_values_of=["G"])[:, 0]
    U, hit = unblocked(X, clut, iv, rng)
    assert np.array_equal(hit, G > 0)  # exactly the colliding paths are moved
    assert np.array_equal(U[~hit], X[~hit])
    moved = np.abs(U - X) > 0
    assert np.all(moved[hit].sum(axis=1) == 1)
    blocked = union_all(clut.scenario.effective_polygons)
    for r in np.flatnonzero(hit)[:40]:
        c = int(np.flatnonzero(moved[r])[0])
        W = clut.waypoints(X[r])  # the moved waypoint ends a segment that collided
        segs = [LineString(W[c:c + 2]), LineString(W[c + 1:c + 3])]
        assert any(s.intersects(blocked) for s in segs)
        assert classes_of(U[r:r + 1], iv)[0, c] >= 0  # it now stands in a free interval


def test_moves_toward_a_fitted_smooth_curve_keep_smooth_curves_and_smooth_rough_paths(clut):
    rng = np.random.default_rng(10)
    x = clut.line_x / clut.st_length
    a = rng.normal(size=(50, 2)) * 10  # curves of the first two modes: already smooth
    S = a @ np.sin(np.pi * np.arange(1, 3)[:, None] * x[None, :])
    assert np.allclose(toward_smooth_curve(S, clut, rng), S)
    R = S + rng.normal(scale=3.0, size=S.shape)  # rough paths
    T = toward_smooth_curve(R, clut, rng)
    d0, d1 = np.linalg.norm(R - S, axis=1), np.linalg.norm(T - S, axis=1)  # L2: a projection
    assert np.all(d1 <= d0 + 1e-9)  # a share of the way toward the fit, no further
    assert np.mean(clut.smoothness(T) < clut.smoothness(R)) > 0.8


def test_clipping_turns_flattens_the_sharpest_turn_and_keeps_the_bend(clut):
    rng = np.random.default_rng(11)
    X = random_paths(clut, 2000, rng)
    C = clipped_turns(X, clut, rng)
    s0, s1 = clut.smoothness(X), clut.smoothness(C)
    assert np.mean(s1 < s0) > 0.9 and np.median(s1 / s0) < 0.9  # the closure may undo a few
    # an arc with a kink: the kink is flattened, the arc stays on its side of ST
    y = np.repeat(20.0 * np.sin(np.pi * clut.line_x / clut.st_length)[None], 20, axis=0)
    y[:, 2] += 6.0
    k = clipped_turns(y, clut, rng)
    assert np.all(clut.smoothness(k) < clut.smoothness(y)) and np.all(k > 1.0)
    # headings summed back from S and the end put back on ST: a path along ST stays there
    assert np.allclose(clipped_turns(np.zeros((3, clut.n_lines)), clut, rng), 0.0)


def _minimax_turn(problem, y0, L, H):
    """The smallest largest turn (degrees) of a path with L <= y <= H: SLSQP on the
    epigraph (t, y), every turn and the start heading at most t (an independent oracle)."""
    from scipy.optimize import minimize as scipy_minimize

    def turns(y):
        th = np.arctan2(np.diff(np.r_[0.0, y, 0.0]), np.diff(problem.all_x))
        return np.diff(th, prepend=0.0)

    z0 = np.r_[np.abs(turns(y0)).max(), y0]
    cons = [{"type": "ineq", "fun": lambda z: z[0] - turns(z[1:])},
            {"type": "ineq", "fun": lambda z: z[0] + turns(z[1:])}]
    res = scipy_minimize(lambda z: z[0], z0, method="SLSQP", constraints=cons,
                         bounds=[(0, None)] + list(zip(L, H, strict=True)),
                         options={"maxiter": 500, "ftol": 1e-12})
    return np.degrees(res.x[0])


def test_evened_turns_keep_their_free_intervals_and_never_roughen(clut):
    rng = np.random.default_rng(12)
    iv = free_intervals(clut)
    X = random_paths(clut, 400, rng)
    X = X[np.all(classes_of(X, iv) >= 0, axis=1)][:40]  # every waypoint in a free interval
    assert len(X) >= 20
    E = evened_turns(X, clut, iv, rng)
    # each waypoint stays in the free interval it stood in (so on its side of each obstacle)
    assert np.array_equal(classes_of(E, iv), classes_of(X, iv))
    s0, s1 = clut.smoothness(X), clut.smoothness(E)
    assert np.all(s1 <= s0 + 1e-9) and np.mean(s1 < 0.95 * s0) > 0.5


def _full_descent(problem, X, iv, steps, decay, power):
    """The compiled descent of every path of X with all ``steps`` steps of 0.02 * decay^i
    of the extent, no margin, no tube and the norm's ``power``."""
    from pymoo_hmobbpso.swarm.pathmoves import _evened_turns, _interval_index, _packed

    P = _packed(iv)
    n, span = len(X), float(np.max(problem.xu - problem.xl))
    return _evened_turns(X, _interval_index(X, P.lo, P.hi, P.start), P.lo, P.hi, P.start,
                         np.asarray(problem.xl, dtype=float),
                         np.asarray(problem.xu, dtype=float), np.diff(problem.all_x),
                         np.zeros(n), np.full(n, span), np.full(n, steps), 0.02 * span,
                         decay, np.full(n, power - 1), np.zeros(X.shape, dtype=np.int8))


def test_the_evened_turns_descent_reaches_slsqps_minimax_turn_in_the_same_boxes(clut):
    """The compiled descent itself, every path given all its steps, no margin, no tube and
    a slow decay: the largest turn of the best path in each path's boxes (its free
    intervals), against SLSQP on the epigraph; never below it, and nearly always at it."""
    rng = np.random.default_rng(12)
    iv = free_intervals(clut)
    X = random_paths(clut, 1000, rng)
    X = X[np.all(classes_of(X, iv) >= 0, axis=1)][:30]
    full = _full_descent(clut, X, iv, 2000, 0.998, 16)
    close = 0
    for y0, y1, key in zip(X, full, classes_of(X, iv), strict=True):
        L = np.array([iv[j][k, 0] for j, k in enumerate(key)])
        H = np.array([iv[j][k, 1] for j, k in enumerate(key)])
        best = _minimax_turn(clut, y0, L, H)
        got = float(clut.smoothness(y1[None])[0])
        assert got >= best - 1e-6
        close += got <= 1.03 * best + 0.05
    assert close >= 27


def test_evened_turns_refuse_a_norm_that_is_no_stand_in_for_the_largest_turn(clut):
    from pymoo_hmobbpso.errors import HMOBBPSOError

    iv = free_intervals(clut)
    with pytest.raises(HMOBBPSOError, match="power .* must be an integer >= 2"):
        evened_turns(np.zeros((2, clut.n_lines)), clut, iv, np.random.default_rng(0), power=1)
    with pytest.raises(HMOBBPSOError, match="steps must be an integer >= 1"):
        evened_turns(np.zeros((2, clut.n_lines)), clut, iv, np.random.default_rng(0), steps=0)


def test_path_moves_even_every_candidate_when_asked(clut):
    rng = np.random.default_rng(14)
    iv = free_intervals(clut)
    X = random_paths(clut, 400, rng)
    X = X[np.all(classes_of(X, iv) >= 0, axis=1)][:30]
    L, origin = path_moves(X, 0, clut.xl, clut.xu, rng, intervals=iv, problem=clut,
                           origin=np.arange(len(X)), even=1.0)
    assert np.array_equal(origin, np.arange(len(X)))
    assert np.array_equal(classes_of(L, iv), classes_of(X, iv))
    s0, s1 = clut.smoothness(X), clut.smoothness(L)
    assert np.all(s1 <= s0 + 1e-9) and np.mean(s1 < 0.95 * s0) > 0.5


def test_evened_turns_keep_a_straight_path_and_stay_in_the_bounds(clut):
    rng = np.random.default_rng(13)
    iv = free_intervals(clut)
    Z = np.zeros((5, clut.n_lines))  # S-T is straight: nothing to even (where it is free)
    E = evened_turns(Z, clut, iv, rng)
    assert np.allclose(E, 0.0)
    X = rng.uniform(clut.xl, clut.xu, size=(200, clut.n_lines))
    E = evened_turns(X, clut, iv, rng)
    assert np.all(E >= clut.xl - 1e-12) and np.all(E <= clut.xu + 1e-12)


def test_fitted_curve_moves_change_paths_on_few_lines_too():
    sc = Scenario.builtin("cluttered")
    rng = np.random.default_rng(11)
    for m in (1, 2, 3, 4):
        p = PathPlanning(sc, n_lines=m)
        X = rng.uniform(p.xl, p.xu, size=(40, m))
        T = toward_smooth_curve(X, p, rng)
        assert np.all(np.any(np.abs(T - X) > 1e-12, axis=1))  # never the path itself


def _slalom():
    walls = [[[30, 0], [34, 0], [34, 80], [30, 80]], [[50, 20], [54, 20], [54, 100], [50, 100]],
             [[70, 0], [74, 0], [74, 80], [70, 80]]]
    return PathPlanning(Scenario([10, 50], [90, 50], walls, name="slalom"))


def test_unblocking_moves_start_from_the_personal_best_they_are_credited_to(monkeypatch):
    """Each move of a colliding personal best changes one waypoint of that very path (the
    bookkeeping of the single path_moves call over all sources), and the moves read the
    free intervals even without route classes or centre moves."""
    from pymoo_hmobbpso.swarm import hmobbpso2 as mod

    seen = []
    inner = mod.HMOBBPSO2._propose_moves

    def check(self):
        P, cv = self._pbest.X.copy(), self._pbest.cv.copy()  # as the moves see them
        L, origin = inner(self)
        rows = np.flatnonzero(origin >= 0)
        changed = (np.abs(L[rows] - P[origin[rows]]) > 0).sum(axis=1)
        seen.append(changed[cv[origin[rows]] > 0])
        return L, origin

    monkeypatch.setattr(mod.HMOBBPSO2, "_propose_moves", check)
    algo = HMOBBPSO2(unblock_moves=1.0, class_moves=0.0, clear_moves=0.0, init_samples=1.0,
                     sampling="random")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(_slalom(), algo, ("n_eval", 1500), seed=3, copy_algorithm=False)
    changed = np.concatenate(seen)
    assert algo._free is not None and len(changed) > 50
    assert np.all(changed <= 1) and np.mean(changed == 1) > 0.9
    assert res.algorithm.evaluator.n_eval == 1500


def test_targeted_moves_are_drawn_only_when_asked_for(clut):
    X = random_paths(clut, 20, np.random.default_rng(4))
    iv = free_intervals(clut)
    args = (X, 50, clut.xl, clut.xu)
    a, _ = path_moves(*args, np.random.default_rng(5))
    b, _ = path_moves(*args, np.random.default_rng(5), 0.0, 0.0, iv, 0.0, 0.0)
    c, _ = path_moves(*args, np.random.default_rng(5), 0.0, 0.5, iv, 0.5, 0.5)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.all(c >= clut.xl) and np.all(c <= clut.xu)


def test_class_bests_keep_the_shortest_feasible_path_of_each_class(clut):
    iv = free_intervals(clut)
    rng = np.random.default_rng(6)
    X = snap_to_free(random_paths(clut, 3000, rng), iv, rng)
    F, G = clut.evaluate(X, return_values_of=["F", "G"])
    cb = ClassBests(iv, capacity=5)
    cb.offer(X[:1500], F[:1500, 0], G[:1500, 0])
    cb.offer(X[1500:], F[1500:, 0], G[1500:, 0])
    assert 0 < len(cb) <= 5
    keys = classes_of(X, iv)
    feas = G[:, 0] <= 0
    best = {}
    for k, L in zip(map(tuple, keys[feas]), F[feas, 0], strict=True):
        best[k] = min(best.get(k, np.inf), L)
    assert np.allclose(np.sort(cb.length), np.sort(list(best.values()))[: len(cb)])
    assert len({tuple(k) for k in cb.keys}) == len(cb)


def test_path_sampling_snap_and_the_new_moves_fall_back_to_nothing_off_maps():
    zdt = get_problem("zdt1")
    U = PathSampling(snap=1.0).do(zdt, 30, random_state=np.random.default_rng(7)).get("X")
    assert U.shape == (30, 30) and U.min() >= 0 and U.max() <= 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        kw = dict(smooth_moves=0.3, clear_moves=0.3, class_moves=0.3, detour=0.3)
        a = minimize(zdt, HMOBBPSO2(**kw), ("n_eval", 600), seed=1)
        b = minimize(zdt, HMOBBPSO2(), ("n_eval", 600), seed=1)
    assert np.array_equal(a.X, b.X) and a.algorithm.counts["local"] == 0


def test_class_moves_count_every_evaluation_and_are_reproducible(clut):
    def run():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return minimize(clut, HMOBBPSO2(class_moves=0.5, smooth_moves=0.2,
                                            clear_moves=0.2), ("n_eval", 1234), seed=2)

    a, b = run(), run()
    assert a.algorithm.evaluator.n_eval == 1234 == sum(a.algorithm.counts.values())
    assert a.algorithm.counts["local"] > 0
    assert np.array_equal(a.X, b.X)
    assert len(a.algorithm._classes) > 0


def test_blends_lie_between_a_member_and_its_nearest_neighbour_in_objectives():
    from pymoo_hmobbpso.swarm.pathmoves import blends

    X = np.array([[0.0, 0.0], [1.0, 1.0], [10.0, -10.0]])
    F = np.array([[0.0, 1.0], [0.1, 0.9], [1.0, 0.0]])
    B = blends(X, F, 200, np.random.default_rng(8))
    # 0 and 1 are each other's nearest; 2's nearest is 1: every blend is on one of those
    on01 = np.isclose(B[:, 0], B[:, 1]) & (B[:, 0] >= 0) & (B[:, 0] <= 1)
    t = (B[:, 0] - 1.0) / 9.0
    on12 = np.isclose(B[:, 1], 1.0 + t * -11.0) & (t >= 0) & (t <= 1)
    assert np.all(on01 | on12) and on01.any() and on12.any()
    assert blends(X[:1], F[:1], 5, np.random.default_rng(8)).shape == (0, 2)


def test_move_counts_stay_the_same_whatever_the_sources(clut):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = minimize(clut, HMOBBPSO2(class_moves=0.5, blend_moves=0.3), ("n_gen", 12), seed=3)
        b = minimize(clut, HMOBBPSO2(), ("n_gen", 12), seed=3)
    # class moves and blends replace archive moves, they are not added to them
    assert a.algorithm.counts["local"] == b.algorithm.counts["local"] > 0
    assert a.algorithm.counts["swarm"] == b.algorithm.counts["swarm"]


def test_the_inlined_arctangent_matches_the_librarys_within_an_ulp():
    import math

    from numba import njit

    from pymoo_hmobbpso.swarm.pathmoves import _atan

    @njit
    def worst(xs):
        e = 0.0
        for x in xs:
            want = math.atan(x)
            e = max(e, abs(_atan(x) - want) / max(abs(want), 1e-300))
        return e

    rng = np.random.default_rng(3)
    xs = np.r_[rng.normal(size=20000) * 10, rng.normal(size=2000) * 1e-3,
               [0.0, -0.0, 1e-300, 0.66, np.nextafter(0.66, 1.0), 2.414213562373095,
                2.4142135623730954, 1e300, -1e300, np.inf, -np.inf]]
    assert worst(xs) <= 2.3e-16


def test_higher_powers_even_many_turns_nearer_to_the_minimax_path(clut):
    """The reason for even_power's pair. The 16-norm's optimum is not the minimax path,
    and no one power is best on every path: the compiled descent with all 1,500 steps, no
    margin and no tube; where the 16-norm's stops above SLSQP's minimax turn, the 64- or
    256-norm's ends nearer on most of them, and the best of the three is far nearer than
    the 16-norm alone."""
    rng = np.random.default_rng(12)
    iv = free_intervals(clut)
    X = random_paths(clut, 3000, rng)
    X = X[np.all(classes_of(X, iv) >= 0, axis=1)][:60]
    best = []
    for y0, key in zip(X, classes_of(X, iv), strict=True):
        L = np.array([iv[j][k, 0] for j, k in enumerate(key)])
        H = np.array([iv[j][k, 1] for j, k in enumerate(key)])
        best.append(_minimax_turn(clut, y0, L, H))
    gap = {}
    for power in (16, 64, 256):
        E = _full_descent(clut, X, iv, 1500, 0.995, power)
        gap[power] = clut.smoothness(E) - np.array(best)
        assert np.all(gap[power] >= -1e-6)
    short = gap[16] > 0.01
    assert short.sum() >= 6
    higher = np.minimum(gap[64], gap[256])[short]
    assert np.mean(higher < gap[16][short]) >= 0.5
    assert np.median(np.minimum(higher, gap[16][short])) < 0.5 * np.median(gap[16][short])


def _spy_on_the_descent(monkeypatch, arg: int) -> list:
    """The compiled evened descent's argument ``arg`` of every call, in a list that fills."""
    import pymoo_hmobbpso.swarm.pathmoves as module

    seen = []
    kernel = module._evened_turns

    def spy(*args):
        seen.append(np.array(args[arg]))
        return kernel(*args)

    monkeypatch.setattr(module, "_evened_turns", spy)
    return seen


def test_a_power_pair_is_drawn_per_path_and_a_degenerate_pair_is_the_int(clut, monkeypatch):
    iv = free_intervals(clut)
    X = random_paths(clut, 200, np.random.default_rng(4))
    X = X[np.all(classes_of(X, iv) >= 0, axis=1)][:40]
    exponents = _spy_on_the_descent(monkeypatch, -2)  # the exponents of the norm
    r1, r2, r3 = (np.random.default_rng(5) for _ in range(3))
    one = evened_turns(X, clut, iv, r1, power=16)
    pair = evened_turns(X, clut, iv, r2, power=(16, 16))
    assert np.array_equal(one, pair) and r1.random() == r2.random()
    evened_turns(X, clut, iv, r3, power=(16, 32))  # a drawn power: n draws more, no other
    r1.random(len(X) - 1)
    assert r1.random() == r3.random()  # so the int and (p, p) draw none
    mixed = evened_turns(X, clut, iv, np.random.default_rng(5), power=(16, 256))
    assert np.all(exponents[0] == 15) and np.all(exponents[1] == 15)
    drawn = exponents[-1] + 1  # the powers, one per path, log-uniform in 16..256
    assert len(X) >= 15 and len(np.unique(drawn)) > len(X) // 2
    assert drawn.min() >= 16 and drawn.max() <= 256
    assert np.mean(drawn < 64) > 0.3 and np.mean(drawn >= 64) > 0.3
    assert not np.array_equal(mixed, one)
    assert np.array_equal(classes_of(mixed, iv), classes_of(X, iv))
    assert np.all(clut.smoothness(mixed) <= clut.smoothness(X) + 1e-9)


def test_fine_bottleneck_moves_take_mostly_small_steps(clut):
    rng = np.random.default_rng(8)
    iv = free_intervals(clut)
    X = random_paths(clut, 3000, rng)
    G = clut.evaluate(X, return_values_of=["G"])[:, 0]
    X = X[G <= 0][:80]
    coarse = np.abs(away_from_obstacles(X, clut, iv, np.random.default_rng(1)) - X).max(axis=1)
    fine = np.abs(away_from_obstacles(X, clut, iv, np.random.default_rng(1), fine=1.0,
                                      finest=1e-3) - X).max(axis=1)
    moved = coarse > 0
    ratio = fine[moved] / coarse[moved]  # the same draws but the share: finest ** (1 - u)
    assert np.median(ratio) < 0.2
    assert np.all(fine[moved] > 0)


def test_fine_bottleneck_moves_refuse_bad_shares(clut):
    from pymoo_hmobbpso.errors import HMOBBPSOError

    iv = free_intervals(clut)
    X = np.zeros((2, clut.n_lines))
    with pytest.raises(HMOBBPSOError, match="fine .* must be a number in"):
        away_from_obstacles(X, clut, iv, np.random.default_rng(0), fine=1.5)
    with pytest.raises(HMOBBPSOError, match="finest .* must be a number in \\(0, 1\\]"):
        away_from_obstacles(X, clut, iv, np.random.default_rng(0), fine=0.5, finest=0.0)


def _segment_clearances(problem, X):
    """Shapely's distance from each segment of each path to the obstacles: (n, m + 1)."""
    from shapely import LineString, union_all

    blocked = union_all(problem.scenario.effective_polygons)
    return np.array([[LineString(W[s:s + 2]).distance(blocked) for s in range(len(W) - 1)]
                     for W in problem.waypoints(X)])


def _free_paths(problem, n, seed):
    """Up to ``n`` collision-free random paths with every waypoint in a free interval."""
    iv = free_intervals(problem)
    X = random_paths(problem, 3000, np.random.default_rng(seed))
    G = problem.evaluate(X, return_values_of=["G"])[:, 0]
    return X[(G <= 0) & np.all(classes_of(X, iv) >= 0, axis=1)][:n], iv


@pytest.mark.parametrize("name", ["cluttered", "narrow-passage"])
def test_the_bottleneck_and_its_clearance_side_agree_with_shapely(name):
    problem = PathPlanning(Scenario.builtin(name))
    X, _ = _free_paths(problem, 60, 3)
    assert len(X) >= 10
    seg, up = bottleneck_sides(X, problem, np.random.default_rng(4))
    D = _segment_clearances(problem, X)
    rows = np.arange(len(X))
    assert np.allclose(D[rows, seg], D.min(axis=1), rtol=1e-9, atol=1e-9)
    h = 1e-3 * float(np.mean(problem.xu - problem.xl))
    d = []
    for sign in (1.0, -1.0):  # the segment's free ends shifted up, then down
        Z = X.copy()
        for end in (seg - 1, seg):
            ok = (end >= 0) & (end < problem.n_lines)
            Z[rows[ok], end[ok]] += sign * h
        d.append(_segment_clearances(problem, Z)[rows, seg])
    decided = np.abs(d[0] - d[1]) > 1e-9
    assert decided.mean() > 0.8
    assert np.array_equal(up[decided], (d[0] > d[1])[decided])


def test_guarded_descents_keep_the_bottleneck_ends_on_their_clearance_side(monkeypatch):
    problem = PathPlanning(Scenario.builtin("narrow-passage"))
    X, iv = _free_paths(problem, 60, 21)
    assert len(X) >= 40
    sides = _spy_on_the_descent(monkeypatch, -1)  # the guarded waypoints' sides
    r1, r2 = np.random.default_rng(5), np.random.default_rng(5)
    evened_turns(X, problem, iv, r1, guard=0.0)
    assert not sides[0].any()
    evened_turns(X, problem, iv, r2, guard=1.0)  # the rows drawn, then one tie per row
    r1.random(2 * len(X))
    assert r1.random() == r2.random()  # so without the guard nothing more is drawn
    E = evened_turns(X, problem, iv, np.random.default_rng(6), guard=1.0)
    side = sides[-1]
    D = _segment_clearances(problem, X)
    for r in range(len(X)):  # the guarded waypoints: the free ends of a least-clear segment
        cols = np.flatnonzero(side[r])
        assert 1 <= len(cols) <= 2 and (len(cols) == 1 or cols[1] - cols[0] == 1)
        s = cols[-1] if len(cols) == 2 or cols[0] == 0 else cols[0] + 1
        assert np.isclose(D[r, s], D[r].min(), rtol=1e-9, atol=1e-9)
    assert np.all(((E - X) * side)[side != 0] >= 0.0)  # never toward the obstacle
    kept = _segment_clearances(problem, E).min(axis=1) >= D.min(axis=1) - 1e-9
    E0 = evened_turns(X, problem, iv, np.random.default_rng(6))
    kept0 = _segment_clearances(problem, E0).min(axis=1) >= D.min(axis=1) - 1e-9
    assert kept.mean() > 0.8 and kept.mean() > kept0.mean() + 0.3  # the path's clearance
    s0, s1 = problem.smoothness(X), problem.smoothness(E)
    assert np.all(s1 <= s0 + 1e-9) and np.mean(s1 < 0.95 * s0) > 0.5  # still evened


def test_a_tilted_bottleneck_move_turns_a_squeezed_segment_toward_the_gap():
    """A straight path in a corridor (walls 6 away) whose segment between lines 4 and 5
    passes a block above its left end and a block below its right end, both 1 away:
    shifting both ends together brings the segment nearer to one of them, tilting it gains
    clearance from both."""
    blocks = [[(45, 51), (47, 51), (47, 53), (45, 53)], [(53, 47), (55, 47), (55, 49), (53, 49)],
              [(0, 56), (100, 56), (100, 60), (0, 60)], [(0, 40), (100, 40), (100, 44), (0, 44)]]
    problem = PathPlanning(Scenario((0, 50), (100, 50), blocks, name="squeeze"))
    iv = free_intervals(problem)
    X = np.zeros((20, problem.n_lines))
    d0 = _segment_clearances(problem, X).min(axis=1)
    assert np.allclose(d0, 1.0)
    seg, _ = bottleneck_sides(X, problem, np.random.default_rng(0))
    assert np.all(seg == 4)  # waypoints 4 and 5 (columns 3 and 4)
    shifted = away_from_obstacles(X, problem, iv, np.random.default_rng(1), tilt=0.0)
    tilted = away_from_obstacles(X, problem, iv, np.random.default_rng(1), tilt=1.0)
    assert np.all(_segment_clearances(problem, shifted).min(axis=1) <= 1.0 + 1e-9)
    assert np.all(_segment_clearances(problem, tilted).min(axis=1) > 1.0 + 1e-6)
    assert np.allclose(shifted[:, 3], shifted[:, 4])  # a shift of both ends alike
    moved = tilted - X
    assert np.all(moved[:, 3] < 0) and np.all(moved[:, 4] > 0)  # left end down, right up
    assert np.all(np.delete(moved, [3, 4], axis=1) == 0)


def test_guard_and_tilt_refuse_shares_outside_zero_to_one(clut):
    from pymoo_hmobbpso.errors import HMOBBPSOError

    iv, X = free_intervals(clut), np.zeros((2, clut.n_lines))
    with pytest.raises(HMOBBPSOError, match="guard .* must be"):
        evened_turns(X, clut, iv, np.random.default_rng(0), guard=1.5)
    with pytest.raises(HMOBBPSOError, match="tilt .* must be"):
        away_from_obstacles(X, clut, iv, np.random.default_rng(0), tilt=-0.1)
    for kw in ({"even_guard": 2.0}, {"away_tilt": -1.0}):
        with pytest.raises(HMOBBPSOError, match=next(iter(kw))):
            HMOBBPSO2(**kw)


def _largest_turns(problem, X):
    """The largest turn of each path, the start heading's included (radians), by numpy."""
    heading = np.arctan2(np.diff(np.c_[np.zeros(len(X)), X, np.zeros(len(X))], axis=1),
                         np.diff(problem.all_x))
    return np.abs(np.diff(heading, axis=1, prepend=0.0)).max(axis=1)


@pytest.mark.parametrize("name", ["cluttered", "narrow-passage", "paper-exp2"])
def test_balanced_descents_never_give_up_either_objective_and_mostly_gain_both(name):
    """With no spread (T the path's own largest turn, C its clearance) the result's larger
    ratio is at most 1: no rougher and no nearer to an obstacle (shapely's distance), in
    the same free intervals, and nearly always better in both."""
    problem = PathPlanning(Scenario.builtin(name))
    X, iv = _free_paths(problem, 40, 21)
    assert len(X) >= 8
    E = balanced_descents(X, problem, iv, np.random.default_rng(1), spread=0.0)
    t0, t1 = _largest_turns(problem, X), _largest_turns(problem, E)
    d0, d1 = _clearance(problem, X), _clearance(problem, E)
    assert np.all(t1 <= t0 * (1 + 1e-9)) and np.all(d1 >= d0 * (1 - 1e-6))
    assert np.mean((t1 < 0.99 * t0) & (d1 > 1.01 * d0)) > 0.8
    assert np.array_equal(classes_of(E, iv), classes_of(X, iv))
    assert np.all(problem.evaluate(E, return_values_of=["G"])[:, 0] <= 0)


def test_a_straight_free_path_has_nothing_to_balance():
    """S-T free of the one block beside it: the straight path is the smoothest, and the
    descent returns it as it is (a turn of 1e-7 would buy clearance, and roughen it)."""
    problem = PathPlanning(Scenario((0, 50), (100, 50), [[(40, 53), (60, 53), (60, 60),
                                                          (40, 60)]], name="beside"))
    X = np.zeros((3, problem.n_lines))
    E = balanced_descents(X, problem, free_intervals(problem), np.random.default_rng(0),
                          spread=0.0)
    assert np.array_equal(E, X)


def test_path_moves_balance_every_candidate_when_asked(monkeypatch):
    import pymoo_hmobbpso.swarm.pathmoves as module

    problem = PathPlanning(Scenario.builtin("narrow-passage"))
    X, iv = _free_paths(problem, 30, 23)
    rows = []
    real = module.balanced_descents

    def spy(S, *args, **kwargs):
        rows.append((len(S), kwargs["steps"]))
        return real(S, *args, **kwargs)

    monkeypatch.setattr(module, "balanced_descents", spy)
    B, origin = path_moves(X, 0, problem.xl, problem.xu, np.random.default_rng(2),
                           intervals=iv, problem=problem, origin=np.arange(len(X)),
                           balance=1.0, balance_steps=7)
    assert rows == [(len(X), 7)] and np.array_equal(origin, np.arange(len(X)))
    assert np.mean(np.any(B != X, axis=1)) > 0.9


def test_longer_balanced_descents_end_nearer_the_balance():
    """More iterations: a smaller larger ratio max(turn / T, C / clearance) on most paths
    (the descent converges; one iteration is far from it)."""
    problem = PathPlanning(Scenario.builtin("narrow-passage"))
    X, iv = _free_paths(problem, 40, 22)
    t0, d0 = _largest_turns(problem, X), _clearance(problem, X)
    ratio = {}
    for steps in (1, 20):  # every path gets exactly `steps` iterations when steps == 1
        E = balanced_descents(X, problem, iv, np.random.default_rng(3), steps=steps,
                              spread=0.0)
        ratio[steps] = np.maximum(_largest_turns(problem, E) / t0,
                                  d0 / _clearance(problem, E))
    assert np.all(ratio[1] <= 1 + 1e-6) and np.all(ratio[20] <= 1 + 1e-6)
    assert np.median(ratio[20]) < np.median(ratio[1]) - 0.05


def test_balanced_descents_refuse_bad_settings(clut):
    from pymoo_hmobbpso.errors import HMOBBPSOError

    iv = free_intervals(clut)
    X = np.zeros((2, clut.n_lines))
    rng = np.random.default_rng(0)
    assert balanced_descents(X[:0], clut, iv, rng).shape == (0, clut.n_lines)  # no paths
    with pytest.raises(HMOBBPSOError, match="steps must be an integer >= 1"):
        balanced_descents(X, clut, iv, rng, steps=0)
    with pytest.raises(HMOBBPSOError, match="power .* must be an integer >= 16"):
        balanced_descents(X, clut, iv, rng, power=8)
    for spread in (-0.1, 6.0):  # e^spread must stay a number
        with pytest.raises(HMOBBPSOError, match="spread must be"):
            balanced_descents(X, clut, iv, rng, spread=spread)
    for probe in (0.0, float("nan")):
        with pytest.raises(HMOBBPSOError, match="probe .* must be"):
            balanced_descents(X, clut, iv, rng, probe=probe)
    for move in (balanced_descents, bottleneck_sides):  # one column per line
        with pytest.raises(HMOBBPSOError, match="X must have shape"):
            move(np.zeros((2, clut.n_lines + 1)), clut, *((iv,) if move is balanced_descents
                                                       else ()), rng)
    for kw, what in (({"balance_moves": 1.5}, "balance_moves"),
                     ({"balance_steps": 0}, "balance_steps"),
                     ({"balance_steps": 10**5}, "balance_steps must be at most")):
        with pytest.raises(HMOBBPSOError, match=what):
            HMOBBPSO2(**kw)
