"""refine_front and fillet: collision-free (shapely oracle), never worse, non-dominated."""

from __future__ import annotations

import functools
import math
import warnings

import numpy as np
import pytest
from _oracle import collisions_and_clearance
from _oracle import length as oracle_length
from _oracle import smoothness as oracle_smoothness
from hypothesis import given, settings
from hypothesis import strategies as st
from pymoo.optimize import minimize

from pymoo_hmobbpso import HMOBBPSO, PathPlanning, Scenario
from pymoo_hmobbpso.planners import shortest_path
from pymoo_hmobbpso.postprocess import fillet, path_objectives, refine_front

MAPS = [n for n in Scenario.builtin_names() if n != "walled-off"]


def oracle_free(problem: PathPlanning, W: np.ndarray) -> bool:
    cv, _ = collisions_and_clearance(W, problem.scenario.effective_polygons)
    return cv == 0


def not_worse(F: np.ndarray, F0: np.ndarray) -> bool:
    return bool(np.all(F <= F0 + 1e-9 * np.maximum(np.abs(F0), 1e-300)))


def dominated(F: np.ndarray) -> bool:
    for i in range(len(F)):
        le = np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1)
        if np.any(le):
            return True
    return False


@pytest.fixture(scope="module")
def fronts():
    """A short HMOBBPSO run on every built-in map with a path (wall_clearance on one map)."""
    out = {}
    for name in MAPS:
        pb = PathPlanning(Scenario.builtin(name), wall_clearance=(name == "nonconvex"))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(pb, HMOBBPSO(), ("n_gen", 40), seed=3)
        if res.X is not None:
            out[name] = (pb, np.atleast_2d(res.X), np.atleast_2d(res.F))
    assert len(out) >= 4
    return out


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(MAPS), st.integers(0, 2**31 - 1), st.booleans(),
       st.floats(0.05, 3.0))
def test_objectives_agree_with_the_problem(name, seed, walls, alpha):
    pb = PathPlanning(Scenario.builtin(name), alpha=alpha, wall_clearance=walls)
    X = np.random.default_rng(seed).uniform(pb.xl, pb.xu, size=(20, pb.n_var))
    out = pb.evaluate(X, return_values_of=["F", "G"])
    F, cv, d = path_objectives(pb, list(pb.waypoints(X)))
    np.testing.assert_allclose(F[:, 0], out[0][:, 0], rtol=1e-12)
    np.testing.assert_allclose(F[:, 1], out[0][:, 1], rtol=1e-12, atol=1e-11)
    np.testing.assert_allclose(F[:, 2], out[0][:, 2], rtol=1e-15)  # exp: numpy vs numba
    np.testing.assert_array_equal(cv, out[1][:, 0])
    np.testing.assert_array_equal(d, pb.collisions_and_clearance(X)[1])


def test_objectives_of_an_arbitrary_polyline_match_the_oracle():
    pb = PathPlanning(Scenario.builtin("paper-exp2"), wall_clearance=True)
    sc = pb.scenario
    W = np.array([sc.start, [20, 90], [50, 95], [70, 80], sc.target])
    F, cv, d = path_objectives(pb, [W])
    c, dd = collisions_and_clearance(W, sc.effective_polygons, sc.bounds)
    assert cv[0] == c
    assert F[0, 0] == pytest.approx(oracle_length(W), rel=1e-12)
    assert F[0, 1] == pytest.approx(oracle_smoothness(W), abs=1e-9)
    assert d[0] == pytest.approx(dd, abs=1e-9)
    assert F[0, 2] == pytest.approx(math.exp(-dd), rel=1e-9)


def test_refined_fronts_are_free_never_worse_non_dominated_and_shorter(fronts):
    for name, (pb, X, F_res) in fronts.items():
        r = refine_front(pb, X)
        ref = shortest_path(pb.scenario).length
        assert len(r) >= 1 and r.F.shape == (len(r), 3) and r.clearance.shape == (len(r),)
        for W, f, f0, s in zip(r.paths, r.F, r.source_F, r.source, strict=True):
            assert np.array_equal(W[0], pb.scenario.start)
            assert np.array_equal(W[-1], pb.scenario.target)
            assert oracle_free(pb, W), name
            assert not_worse(f, f0) and not_worse(f, F_res[s]), name
            f_or = path_objectives(pb, [W])[0][0]
            np.testing.assert_array_equal(f, f_or)
        assert not dominated(r.F), name
        assert r.F[:, 0].min() - ref < F_res[:, 0].min() - ref, name


def test_refinement_of_given_paths_and_duplicate_vertices():
    pb = PathPlanning(Scenario.builtin("paper-exp1"))
    sc = pb.scenario
    W = np.array([sc.start, sc.start, [3, 3], [3, 3], [97, 3], [97, 29], sc.target])
    assert path_objectives(pb, [W[[0, 2, 4, 5, 6]]])[1][0] == 0
    r = refine_front(pb, paths=[W])
    f0 = path_objectives(pb, [W[[0, 2, 4, 5, 6]]])[0][0]
    assert len(r) == 1 and not_worse(r.F[0], f0) and r.F[0, 0] < f0[0] - 1.0
    assert oracle_free(pb, r.paths[0])


def test_colliding_inputs_are_dropped():
    pb = PathPlanning(Scenario.builtin("paper-exp1"))
    sc = pb.scenario
    straight = np.array([sc.start, sc.target])  # crosses obstacles
    assert path_objectives(pb, [straight])[1][0] > 0
    r = refine_front(pb, paths=[straight])
    assert len(r) == 0 and r.F.shape == (0, 3)
    detour = np.array([sc.start, [3, 3], [97, 3], [97, 29], sc.target])
    r = refine_front(pb, paths=[straight, detour])
    assert list(r.source) == [1]


@functools.cache
def _offset_path(name: str, radius: float) -> np.ndarray:
    """The shortest path around the obstacles grown by radius: free, with clearance ~radius."""
    return shortest_path(Scenario.builtin(name).with_radius(radius)).waypoints


@settings(max_examples=10, deadline=None)
@given(st.sampled_from(MAPS), st.sampled_from([0.5, 1.0, 2.0]), st.integers(0, 2**31 - 1),
       st.booleans())
def test_random_free_polylines_are_refined_safely(name, radius, seed, walls):
    """Wiggly free paths: an offset shortest path, subdivided, its points jittered."""
    pb = PathPlanning(Scenario.builtin(name), wall_clearance=walls)
    rng = np.random.default_rng(seed)
    base = _offset_path(name, radius)
    t = np.sort(rng.uniform(0, 1, rng.integers(1, 6)))
    pts = [base[0]]
    for a, b in zip(base[:-1], base[1:], strict=True):
        pts.extend(a + t[:, None] * (b - a) + rng.uniform(-radius, radius, (len(t), 2)) * 0.6)
        pts.append(b)
    W = np.array(pts)
    F0, cv0, _ = path_objectives(pb, [W])
    assert cv0[0] == 0  # jitter < radius / sqrt(2) keeps every segment off the obstacles
    r = refine_front(pb, paths=[W], spacings=(1 / 8,), sweeps=20)
    assert len(r) == 1
    assert not_worse(r.F[0], F0[0]) and oracle_free(pb, r.paths[0])
    assert r.F[0, 0] < F0[0, 0]  # the jitter always leaves something to shorten


def test_fillet_bounds_curvature_and_keeps_the_path_valid(fronts):
    pb, X, _ = fronts["paper-exp1"]
    r = refine_front(pb, X, spacings=(1 / 8, 1 / 16), smooth=5.0)
    assert r.curvature is not None and r.curvature.shape == (len(r),)
    for W, f, f0, k in zip(r.paths, r.F, r.source_F, r.curvature, strict=True):
        assert oracle_free(pb, W) and not_worse(f, f0)
        assert k == 0 or k >= 1 / 5.0 - 1e-12
    assert np.any(np.isfinite(r.curvature))
    # one corner, plenty of room: the arc has the radius asked for
    sc = pb.scenario
    W = np.array([sc.start, [10, 99], [99, 99], [99, 30], sc.target])
    f = fillet(pb, W, 4.0, arc_step=2.0)
    assert f.curvature == pytest.approx(1 / 4.0)
    F, cv, _ = path_objectives(pb, [f.path])
    F0 = path_objectives(pb, [W])[0][0]
    assert cv[0] == 0 and not_worse(F[0], F0) and F[0, 0] < F0[0]
    assert oracle_free(pb, f.path)


@pytest.mark.parametrize("kwargs,word", [
    ({"problem": "paper-exp1"}, "problem"),
    ({"X": np.zeros((3, 5))}, "X"),
    ({"X": np.full((2, 8), np.nan)}, "X"),
    ({"paths": [np.zeros((4, 3))]}, "paths[0]"),
    ({"paths": [np.array([[0.0, 0.0], [1.0, 1.0]])]}, "paths[0]"),
    ({"X": np.zeros((1, 8)), "paths": []}, "exactly one"),
    ({}, "exactly one"),
    ({"X": np.zeros((1, 8)), "sweeps": -1}, "sweeps"),
    ({"X": np.zeros((1, 8)), "spacings": (0.1, -1)}, "spacings"),
    ({"X": np.zeros((1, 8)), "smooth": 0.0}, "smooth"),
])
def test_bad_input_names_the_argument(kwargs, word):
    pb = PathPlanning(Scenario.builtin("paper-exp1"))
    kwargs = dict(kwargs)
    problem = kwargs.pop("problem", pb)
    with pytest.raises(ValueError, match=word.replace("[", r"\[").replace("]", r"\]")):
        refine_front(problem, **kwargs)


def test_fillet_rejects_bad_radius():
    pb = PathPlanning(Scenario.builtin("paper-exp1"))
    W = pb.waypoints(np.zeros(8))
    with pytest.raises(ValueError, match="radius"):
        fillet(pb, W, -1.0)
