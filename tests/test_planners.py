"""Exact reference planners: brute force, shapely checks, lower bounds, seeding."""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest
import shapely
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.operators.sampling.rnd import FloatRandomSampling
from pymoo.optimize import minimize
from shapely.geometry import LineString, box

from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.geometry import TOUCH_TOL
from pymoo_hmobbpso.planners import (
    NoPathError,
    PlannerSampling,
    PlannerSeedingWarning,
    resolve_sampling,
    safest_encoded_path,
    shortest_encoded_path,
    shortest_path,
    tradeoff_encoded_paths,
)
from pymoo_hmobbpso.problem import PathPlanning
from pymoo_hmobbpso.scenario import Scenario

BUILTIN = Scenario.builtin_names()


def small_map(robot_radius: float = 0.0) -> Scenario:
    """Three obstacles between S and T in a 20 x 10 box; two of them block the line ST."""
    return Scenario(
        (1.0, 5.0), (19.0, 5.2),
        [[(6, 2), (9, 2), (9, 7.5), (6, 7.5)],
         [(12, 4), (14, 1), (15.5, 8.5)],
         [(3, 8), (5, 8.5), (4, 9.6)]],
        bounds=(0, 0, 20, 10), robot_radius=robot_radius, name="small")


def walled() -> Scenario:
    """A wall across the whole box: no path at all."""
    return Scenario((2, 5), (18, 5), [[(9, -1), (11, -1), (11, 11), (9, 11)]],
                    bounds=(0, 0, 20, 10), name="wall")


def shapely_free(sc: Scenario, W: np.ndarray) -> bool:
    """Independent check: the polyline stays in the box and keeps off every obstacle."""
    line = LineString(W)
    dist = shapely.distance(line, np.asarray(sc.effective_polygons, dtype=object))
    return bool(np.all(dist > TOUCH_TOL) and box(*sc.bounds).buffer(1e-9).covers(line))


def grid_brute_force(problem: PathPlanning, K: int):
    """All K^m grid paths: (min feasible length, max feasible clearance)."""
    axes = [np.linspace(lo, hi, K) for lo, hi in zip(problem.xl, problem.xu, strict=True)]
    X = np.array(list(itertools.product(*axes)))
    cv, d = problem.collisions_and_clearance(X)
    ok = cv == 0
    return problem.length(X)[ok].min(), d[ok].max()


# ---------------------------------------------------------------- brute force on the grid
@pytest.mark.parametrize("m,K,radius,walls", [(2, 31, 0.0, False), (3, 11, 0.0, False),
                                              (3, 11, 0.4, False), (2, 25, 0.0, True)])
def test_grid_dp_matches_exhaustive_enumeration(m, K, radius, walls):
    problem = PathPlanning(small_map(radius), n_lines=m, wall_clearance=walls)
    best_len, best_clr = grid_brute_force(problem, K)
    short = shortest_encoded_path(problem, resolution=K, refine=False)
    safe = safest_encoded_path(problem, resolution=K, refine=False)
    assert short.length == pytest.approx(best_len, abs=1e-9)
    assert safe.clearance == pytest.approx(best_clr, abs=1e-9)
    # refinement can only improve on the grid
    assert shortest_encoded_path(problem, resolution=K).length <= short.length + 1e-12
    assert safest_encoded_path(problem, resolution=K).clearance >= safe.clearance - 1e-12


def test_refined_shortest_does_not_depend_on_the_grid():
    problem = PathPlanning(small_map(), n_lines=6)
    lengths = [shortest_encoded_path(problem, resolution=K).length for K in (40, 90, 250)]
    grid = [shortest_encoded_path(problem, resolution=K, refine=False).length
            for K in (40, 90, 250)]
    assert max(lengths) - min(lengths) < 1e-6
    assert min(grid) - lengths[0] > 1e-3  # the grid alone is visibly worse


def test_refined_shortest_on_a_builtin_map_does_not_depend_on_the_grid():
    problem = PathPlanning(Scenario.builtin("paper-exp2"))
    a, b = (shortest_encoded_path(problem, resolution=K) for K in (100, 400))
    assert a.grid_value - b.grid_value > 0.5  # the grids disagree ...
    assert abs(a.length - b.length) < 1e-6  # ... the refined optimum does not


def test_refined_safest_does_not_depend_on_the_grid():
    problem = PathPlanning(small_map(), n_lines=4, wall_clearance=True)
    clr = [safest_encoded_path(problem, resolution=K).clearance for K in (30, 60, 120)]
    assert max(clr) - min(clr) < 1e-6


def test_refined_shortest_is_a_local_optimum_and_beats_random_search():
    problem = PathPlanning(small_map(), n_lines=4)
    best = shortest_encoded_path(problem, resolution=120)
    rng = np.random.default_rng(3)
    X = best.x + rng.normal(0.0, 1e-3, (4000, 4))
    cv, _ = problem.collisions_and_clearance(X)
    assert (cv == 0).sum() > 100
    assert problem.length(X[cv == 0]).min() >= best.length - 1e-9
    R = problem.xl + (problem.xu - problem.xl) * rng.random((100_000, 4))
    cv, d = problem.collisions_and_clearance(R)
    assert problem.length(R[cv == 0]).min() > best.length
    assert d[cv == 0].max() <= safest_encoded_path(problem).clearance


def test_results_are_consistent_with_the_problem():
    problem = PathPlanning(small_map(0.3), n_lines=5)
    for res in (shortest_encoded_path(problem), safest_encoded_path(problem)):
        F = problem.evaluate(res.x[None], return_as_dictionary=True)
        assert F["G"][0, 0] == 0
        assert res.length == pytest.approx(F["F"][0, 0])
        assert res.safety(problem.alpha) == pytest.approx(F["F"][0, 2])
        np.testing.assert_allclose(res.waypoints, problem.waypoints(res.x))
        assert np.all(res.x >= problem.xl) and np.all(res.x <= problem.xu)
        assert shapely_free(problem.scenario, res.waypoints)


def test_walls_count_in_the_safest_path_only_when_asked():
    sc = small_map()
    free = safest_encoded_path(PathPlanning(sc, n_lines=4))
    walled_in = safest_encoded_path(PathPlanning(sc, n_lines=4, wall_clearance=True))
    # without walls the safest path may run along the border; with them it may not
    W = free.waypoints
    x0, y0, x1, y1 = sc.bounds
    wall_gap = np.min([W[:, 0] - x0, x1 - W[:, 0], W[:, 1] - y0, y1 - W[:, 1]])
    assert wall_gap < 1e-6
    assert walled_in.clearance < free.clearance
    _, d = PathPlanning(sc, n_lines=4, wall_clearance=True).collisions_and_clearance(
        walled_in.x[None])
    assert walled_in.clearance == pytest.approx(d[0])


def test_tradeoff_paths_run_from_short_to_safe():
    problem = PathPlanning(small_map(), n_lines=4)
    paths = tradeoff_encoded_paths(problem, n=6, resolution=60)
    L = np.array([p.length for p in paths])
    C = np.array([p.clearance for p in paths])
    assert len(paths) >= 3
    assert np.all(np.diff(L) >= -1e-9) and np.all(np.diff(C) >= -1e-9)
    assert all(shapely_free(problem.scenario, p.waypoints) for p in paths)


# ---------------------------------------------------------------- visibility graph
def test_shortest_path_around_one_square_is_analytic():
    sc = Scenario((0, 5), (10, 5), [[(4, 3), (6, 3), (6, 7), (4, 7)]], bounds=(0, 0, 10, 10))
    res = shortest_path(sc)
    assert res.length == pytest.approx(2 * np.hypot(4, 2) + 2, abs=1e-12)
    assert res.x is None and res.clearance == 0.0  # it touches the corners: an infimum
    clear = Scenario((0, 5), (10, 5), [[(4, 6), (6, 6), (6, 7), (4, 7)]], bounds=(0, 0, 10, 10))
    assert shortest_path(clear).length == pytest.approx(10.0)


def all_pairs_visibility_length(sc: Scenario) -> float:
    """Naive reference: every vertex pair tested with shapely, Floyd-Warshall."""
    from scipy.sparse.csgraph import shortest_path as sp

    polys = sc.effective_polygons
    pts = [sc.start, sc.target] + [np.asarray(p.exterior.coords)[:-1] for p in polys]
    P = np.vstack(pts)
    n = len(P)
    G = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1, n):
            seg = LineString([P[i], P[j]])
            if all(seg.relate_pattern(p, "F********") for p in polys) and \
                    box(*sc.bounds).covers(seg):
                G[i, j] = G[j, i] = seg.length
    return float(sp(G, directed=False)[0, 1])


@pytest.mark.parametrize("radius", [0.0, 0.5])
def test_shortest_path_matches_naive_visibility_graph(radius):
    sc = small_map(radius)
    res = shortest_path(sc)
    assert res.length == pytest.approx(all_pairs_visibility_length(sc), abs=1e-9)
    line = LineString(res.waypoints)
    assert all(line.relate_pattern(p, "F********") for p in sc.effective_polygons)


def test_shortest_path_is_a_lower_bound_for_the_encoding():
    sc = small_map()
    vg = shortest_path(sc).length
    for m in (2, 5, 9):
        assert shortest_encoded_path(PathPlanning(sc, n_lines=m)).length >= vg


# ---------------------------------------------------------------- built-in maps
@pytest.fixture(scope="module")
def builtin_results():
    out = {}
    for name in BUILTIN:
        sc = Scenario.builtin(name)
        problem = PathPlanning(sc)
        try:
            out[name] = (sc, shortest_path(sc), shortest_encoded_path(problem),
                         safest_encoded_path(problem))
        except NoPathError:
            out[name] = (sc, None, None, None)
    return out


def test_builtin_maps_exist():
    assert {"paper-exp1", "paper-exp2", "walled-off"} <= set(BUILTIN)


@pytest.mark.parametrize("name", BUILTIN)
def test_builtin_lower_bound_and_collision_free(builtin_results, name):
    sc, vg, short, safe = builtin_results[name]
    if name == "walled-off":
        assert vg is None
        return
    assert short.length >= vg.length >= sc.distance_st - 1e-9
    assert safe.clearance > short.clearance > 0
    assert shapely_free(sc, short.waypoints) and shapely_free(sc, safe.waypoints)


def test_no_path_raises_a_clear_value_error():
    problem = PathPlanning(walled(), n_lines=4)
    for fn in (shortest_encoded_path, safest_encoded_path, tradeoff_encoded_paths):
        with pytest.raises(NoPathError, match="no collision-free path"):
            fn(problem)
    with pytest.raises(ValueError, match="not connected"):
        shortest_path(walled())
    assert issubclass(NoPathError, ValueError)


def test_bad_arguments():
    with pytest.raises(HMOBBPSOError):
        shortest_encoded_path(small_map())
    with pytest.raises(ValueError, match="resolution"):
        shortest_encoded_path(PathPlanning(small_map()), resolution=1)
    with pytest.raises(ValueError, match="n_seeds"):
        PlannerSampling(n_seeds=1.5)


# ---------------------------------------------------------------- seeding
def test_planner_sampling_seeds_then_random_and_is_reproducible():
    problem = PathPlanning(small_map(), n_lines=4)
    sampling = PlannerSampling(n_seeds=6, resolution=100, tradeoff_resolution=50)
    X1 = sampling.do(problem, 20, random_state=np.random.default_rng(5)).get("X")
    X2 = sampling.do(problem, 20, random_state=np.random.default_rng(5)).get("X")
    X3 = sampling.do(problem, 20, random_state=np.random.default_rng(6)).get("X")
    assert X1.shape == (20, 4)
    np.testing.assert_array_equal(X1, X2)
    np.testing.assert_array_equal(X1[:6], X3[:6])
    assert not np.allclose(X1[6:], X3[6:])
    np.testing.assert_allclose(X1[0], shortest_encoded_path(problem, 100).x)
    np.testing.assert_allclose(X1[1], safest_encoded_path(problem, 50).x)
    cv, _ = problem.collisions_and_clearance(X1[:6])
    assert np.all(cv == 0)
    assert np.all(X1 >= problem.xl) and np.all(X1 <= problem.xu)
    # without seeds it is exactly pymoo's random sampling on the same generator
    X0 = PlannerSampling(n_seeds=0).do(problem, 7, random_state=np.random.default_rng(2))
    R = FloatRandomSampling().do(problem, 7, random_state=np.random.default_rng(2))
    np.testing.assert_array_equal(X0.get("X"), R.get("X"))


def test_planner_sampling_adds_lattice_front_paths_after_the_shortest_and_safest():
    from pymoo_hmobbpso.indicators import hv_ratio
    from pymoo_hmobbpso.planners.front import _lattice_front

    problem = PathPlanning(Scenario.builtin("paper-exp1"))
    new = PlannerSampling().seeds(problem, 8)
    old = PlannerSampling(front_resolution=0).seeds(problem, 8)
    assert new.shape == old.shape == (8, problem.n_lines)
    np.testing.assert_array_equal(new[:2], old[:2])  # shortest, safest
    assert len(np.unique(new, axis=0)) == 8
    cv, _ = problem.collisions_and_clearance(new)
    assert np.all(cv == 0)
    XL, _ = _lattice_front(problem, 60)
    on = [bool(np.any(np.all(XL == x, axis=1))) for x in new[2:]]
    assert on == [True] * 5 + [False]  # 3/4 of the 6 slots, then the ladder's
    np.testing.assert_array_equal(new[-1], PlannerSampling(front_resolution=0).seeds(
        problem, 3)[-1])  # the ladder's first trade-off after the shortest and safest
    # spread over the trade-offs of all three objectives, not only length and clearance
    R = problem.pareto_front()
    F_new, F_old = (problem.evaluate(x, return_values_of=["F"]) for x in (new, old))
    assert hv_ratio(F_new, R) > hv_ratio(F_old, R) + 0.02
    with pytest.raises(ValueError, match="front_share"):
        PlannerSampling(front_share=1.5)
    # the share is part of the cache key: all six slots from the lattice front
    only = PlannerSampling(front_share=1.0).seeds(problem, 8)
    assert all(np.any(np.all(XL == x, axis=1)) for x in only[2:])


def test_planner_fill_spreads_the_finer_lattice_front():
    from pymoo_hmobbpso.indicators import hv_ratio
    from pymoo_hmobbpso.planners.front import _lattice_front
    from pymoo_hmobbpso.planners.sampling import _SEED_CACHE

    problem = PathPlanning(Scenario.builtin("paper-exp1"))
    XL, FL = _lattice_front(problem, 120)
    assert len(XL) > 100
    fill = PlannerSampling().fill(problem, 100)
    assert fill.shape == (100, problem.n_lines) and len(np.unique(fill, axis=0)) == 100
    assert all(np.any(np.all(XL == x, axis=1)) for x in fill)  # rows of the lattice front
    cv, _ = problem.collisions_and_clearance(fill)
    assert np.all(cv == 0)
    _SEED_CACHE.clear()  # the same spread computed anew
    np.testing.assert_array_equal(PlannerSampling().fill(problem, 100), fill)
    # spread over the front: more of its hypervolume than the lattice's first 100 rows
    R = problem.pareto_front()
    F = problem.evaluate(fill, return_values_of=["F"])
    assert hv_ratio(F, R) > hv_ratio(FL[:100], R) + 0.01
    assert len(PlannerSampling().fill(problem, 10_000)) == len(XL)  # all when they fit
    assert PlannerSampling(fill_resolution=0).fill(problem, 100).shape == (0, problem.n_lines)
    # the cache tells problems apart by their safety parameter too
    steep = PathPlanning(Scenario.builtin("paper-exp1"), alpha=20.0)
    _SEED_CACHE.clear()
    fresh = PlannerSampling().fill(steep, 100)
    PlannerSampling().fill(problem, 100)
    np.testing.assert_array_equal(PlannerSampling().fill(steep, 100), fresh)
    assert not np.array_equal(fresh, fill)
    with pytest.raises(ValueError, match="resolution"):
        PlannerSampling(fill_resolution=1)


def test_greedy_hypervolume_picks_against_box_volumes():
    from pymoo_hmobbpso.planners.sampling import _greedy_hv

    rng = np.random.default_rng(3)
    F = rng.random((25, 3))
    N = (F - F.min(axis=0)) / np.ptp(F, axis=0)
    vol = np.prod(1.1 - N, axis=1)
    first, second = _greedy_hv(F, 2)
    assert first == int(np.argmax(vol))
    both = vol[first] + vol - np.prod(1.1 - np.maximum(N[first], N), axis=1)
    both[first] = -1
    assert second == int(np.argmax(both))
    assert _greedy_hv(F, 0) == [] and len(_greedy_hv(F, 40)) == 25


def test_planner_sampling_falls_back_to_random_without_a_path():
    problem = PathPlanning(walled(), n_lines=4)
    with pytest.warns(PlannerSeedingWarning):
        X = PlannerSampling().do(problem, 10, random_state=np.random.default_rng(0)).get("X")
    R = FloatRandomSampling().do(problem, 10, random_state=np.random.default_rng(0)).get("X")
    np.testing.assert_array_equal(X, R)


def test_planner_sampling_in_nsga2_and_in_the_swarm():
    from pymoo_hmobbpso.swarm.algorithms import HMOBBPSO

    problem = PathPlanning(small_map(), n_lines=4)
    opt = shortest_encoded_path(problem).length
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlannerSeedingWarning)
        runs = [minimize(problem, NSGA2(pop_size=20, sampling=PlannerSampling()),
                         ("n_gen", 5), seed=3) for _ in range(2)]
        swarm = minimize(problem, HMOBBPSO(pop_size=20, sampling=PlannerSampling()),
                         ("n_gen", 5), seed=3)
    np.testing.assert_array_equal(runs[0].F, runs[1].F)
    assert runs[0].F[:, 0].min() == pytest.approx(opt, abs=1e-9)
    assert swarm.F[:, 0].min() == pytest.approx(opt, abs=1e-9)
    assert isinstance(HMOBBPSO(sampling="planner").sampling, PlannerSampling)


def test_resolve_sampling():
    assert isinstance(resolve_sampling("planner"), PlannerSampling)
    assert type(resolve_sampling("random")) is FloatRandomSampling
    assert type(resolve_sampling(None)) is FloatRandomSampling
    s = PlannerSampling(n_seeds=3)
    assert resolve_sampling(s) is s
    with pytest.raises(ValueError, match="planner"):
        resolve_sampling("grid")
