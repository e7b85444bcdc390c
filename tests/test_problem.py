"""PathPlanning: the encoding, each objective by hand, and the whole evaluator vs shapely."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from _oracle import evaluate as oracle_evaluate
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pymoo_hmobbpso import PathPlanning, Scenario

SQUARE = [(40, 40), (60, 40), (60, 60), (40, 60)]


def square_problem(**kw):
    return PathPlanning(Scenario((10, 50), (90, 50), [SQUARE]), **kw)


def test_encoding_lines_and_bounds():
    pb = square_problem(n_lines=3)
    assert pb.n_var == 3 and pb.n_obj == 3 and pb.n_ieq_constr == 1
    assert np.allclose(pb.line_x, [20, 40, 60])
    assert np.allclose(pb.xl, -50) and np.allclose(pb.xu, 50)
    W = pb.waypoints(np.array([1.0, -2.0, 3.0]))
    assert W.shape == (5, 2)
    assert np.allclose(W, [[10, 50], [30, 51], [50, 48], [70, 53], [90, 50]])
    assert pb.waypoints(np.zeros((7, 3))).shape == (7, 5, 2)


def test_bounds_are_the_line_inside_the_box_for_a_tilted_st():
    pb = PathPlanning(Scenario.builtin("paper-exp1"))
    assert pb.n_var == 8
    for X in (pb.xl[None], pb.xu[None]):
        W = pb.waypoints(X)[0, 1:-1]
        on_edge = np.isclose(W, 0) | np.isclose(W, 100)
        assert np.all(on_edge.any(axis=1))  # each bound point lies on the box boundary
        assert np.all((W >= -1e-9) & (W <= 100 + 1e-9))
    # the frame: y' is x' rotated +90 degrees
    assert np.isclose(pb.u[0] * pb.normal[1] - pb.u[1] * pb.normal[0], 1.0)


def test_hand_computed_objectives():
    pb = square_problem(n_lines=1, alpha=0.5)
    # S(10,50) -> p1(50, 70) -> T(90,50): above the square, nearest to its corners
    # (40, 60) and (60, 60): |cross((40, 20), (30, 10))| / |(40, 20)| = 200 / sqrt(2000)
    F, G = pb.evaluate(np.array([[20.0]]), return_values_of=["F", "G"])
    assert F[0, 0] == pytest.approx(2 * math.hypot(40, 20))
    theta0 = math.degrees(math.atan2(20, 40))
    assert F[0, 1] == pytest.approx(max(theta0, 2 * theta0))
    assert F[0, 2] == pytest.approx(math.exp(-0.5 * 200 / math.hypot(40, 20)))
    assert G[0, 0] == 0
    # straight through the square: two segments, each hits it once
    F, G = pb.evaluate(np.array([[0.0]]), return_values_of=["F", "G"])
    assert F[0, 0] == pytest.approx(80.0) and F[0, 1] == pytest.approx(0.0)
    assert F[0, 2] == pytest.approx(1.0) and G[0, 0] == 2


def test_collision_counts_pairs_of_segment_and_obstacle():
    sc = Scenario((5, 50), (95, 50), [[(20, 45), (30, 45), (30, 55), (20, 55)],
                                      [(60, 45), (70, 45), (70, 55), (60, 55)]])
    pb = PathPlanning(sc, n_lines=2)  # lines at x = 35, 65
    _, G = pb.evaluate(np.array([[0.0, 0.0], [0.0, 20.0]]), return_values_of=["F", "G"])
    # straight: seg0 hits A, seg1 and seg2 both hit B; raised p2: only seg0 hits A
    assert G[:, 0].tolist() == [3, 1]


@pytest.mark.parametrize("walls", [False, True])
def test_per_segment_collisions_and_clearance_match_shapely_and_the_whole_path(walls):
    pb = PathPlanning(Scenario.builtin("cluttered"), wall_clearance=walls)
    X = np.random.default_rng(4).uniform(pb.xl, pb.xu, size=(25, pb.n_lines)) * 0.3
    cv, d = pb.segment_collisions_and_clearance(X)
    assert cv.shape == d.shape == (25, pb.n_lines + 1)
    cv_path, d_path = pb.collisions_and_clearance(X)
    assert np.array_equal(cv.sum(axis=1), cv_path) and np.allclose(d.min(axis=1), d_path)
    blocked = shapely.union_all(pb.scenario.effective_polygons)
    border = shapely.box(*pb.scenario.bounds).exterior
    for W, c_row, d_row in zip(pb.waypoints(X), cv, d, strict=True):
        for s in range(pb.n_lines + 1):
            seg = shapely.LineString(W[s:s + 2])
            assert (c_row[s] > 0) == seg.intersects(blocked)
            if c_row[s] == 0:
                oracle = min(seg.distance(blocked), seg.distance(border)) if walls else \
                    seg.distance(blocked)
                assert d_row[s] == pytest.approx(oracle, abs=1e-9)


def test_smoothness_is_the_max_deviation():
    pb = square_problem(n_lines=3)
    X = np.array([[20.0, 20.0, 20.0]])
    F = pb.evaluate(X, return_values_of=["F"])
    # turns: at p1 0, at p2 0, at p3 atan(20/20)=45; theta0 = atan(20/20) = 45
    assert F[0, 1] == pytest.approx(45.0)
    X = np.array([[0.0, 20.0, 0.0]])  # a tent: turns 45, 90, 45
    assert pb.evaluate(X, return_values_of=["F"])[0, 1] == pytest.approx(90.0)


def test_wall_clearance_option():
    X = np.array([[45.0, 45.0, 45.0]])  # near the top wall (y = 95)
    d_obst = square_problem(n_lines=3).evaluate(X, return_values_of=["F"])[0, 2]
    d_wall = square_problem(n_lines=3, wall_clearance=True).evaluate(
        X, return_values_of=["F"])[0, 2]
    line = shapely.LineString([(10, 50), (30, 95), (50, 95), (70, 95), (90, 50)])
    assert d_obst == pytest.approx(math.exp(-line.distance(shapely.Polygon(SQUARE))))
    assert d_wall == pytest.approx(math.exp(-5.0))


@pytest.mark.parametrize("bad", [0, -1, 2.5, True])
def test_bad_n_lines(bad):
    with pytest.raises(ValueError, match="n_lines"):
        square_problem(n_lines=bad)


@pytest.mark.parametrize("bad", [0, -1, float("nan")])
def test_bad_alpha(bad):
    with pytest.raises(ValueError, match="alpha"):
        square_problem(alpha=bad)


def test_wrong_number_of_columns():
    with pytest.raises(ValueError, match="8 columns"):
        PathPlanning(Scenario.builtin("paper-exp1")).waypoints(np.zeros((2, 3)))


def _check_against_oracle(pb, X):
    F, G = pb.evaluate(X, return_values_of=["F", "G"])
    oF, ocv = oracle_evaluate(pb, X)
    assert np.array_equal(G[:, 0].astype(int), ocv)
    assert np.allclose(F, oF, rtol=0, atol=1e-9)


def _degenerate_X(pb, rng, n):
    """Paths through obstacle vertices, along and collinear with edges, on the box edge."""
    out = [pb.xl, pb.xu]
    verts = np.concatenate([np.asarray(p.exterior.coords) for p in pb.scenario.effective_polygons])
    loc = pb.to_local(verts)
    for _ in range(n):
        x = rng.uniform(pb.xl, pb.xu)
        v = loc[rng.integers(len(loc))]
        j = int(np.argmin(np.abs(pb.line_x - v[0])))
        if abs(pb.line_x[j] - v[0]) < 1e-6:
            x[j] = v[1]  # waypoint exactly on a vertex
        else:
            # aim the segment from waypoint j-1 (or S) through the vertex
            x0 = pb.all_x[j]
            y0 = 0.0 if j == 0 else x[j - 1]
            t = (pb.line_x[j] - x0) / (v[0] - x0) if v[0] != x0 else 1.0
            x[j] = y0 + t * (v[1] - y0)
        out.append(np.clip(x, pb.xl, pb.xu))
    return np.array(out)


@pytest.mark.parametrize("name", Scenario.builtin_names())
@pytest.mark.parametrize("radius, walls", [(0.0, False), (0.0, True), (1.5, False)])
def test_builtin_maps_match_shapely(name, radius, walls):
    sc = Scenario.builtin(name)
    if radius:
        try:
            sc = sc.with_radius(radius)
        except ValueError:
            pytest.skip("start or target too close to an obstacle for this radius")
    pb = PathPlanning(sc, wall_clearance=walls, alpha=0.3)
    rng = np.random.default_rng(len(name))
    X = np.concatenate([rng.uniform(pb.xl, pb.xu, (150, pb.n_var)),
                        rng.normal(0.0, 5.0, (100, pb.n_var)).clip(pb.xl, pb.xu),
                        _degenerate_X(pb, rng, 100)])
    _check_against_oracle(pb, X)


@st.composite
def scenarios(draw):
    n = draw(st.integers(1, 6))
    polys = []
    for _ in range(n):
        cx, cy = draw(st.floats(15, 85)), draw(st.floats(15, 85))
        k = draw(st.integers(3, 8))
        r = np.array(draw(st.lists(st.floats(2, 12), min_size=k, max_size=k)))
        a = np.sort(np.array(draw(st.lists(st.floats(0, 2 * np.pi), min_size=k, max_size=k,
                                           unique=True))))
        v = np.c_[cx + r * np.cos(a), cy + r * np.sin(a)]
        poly = shapely.Polygon(v)
        if poly.is_valid and poly.area > 1.0:
            polys.append(v)
    if not polys:
        polys = [np.array(SQUARE, float)]
    S = np.array([draw(st.floats(1, 99)), draw(st.floats(1, 99))])
    T = np.array([draw(st.floats(1, 99)), draw(st.floats(1, 99))])
    radius = draw(st.sampled_from([0.0, 0.0, 1.0]))
    try:
        return Scenario(S, T, polys, robot_radius=radius)
    except ValueError:
        return Scenario((2, 2), (98, 97), [SQUARE], robot_radius=radius)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sc=scenarios(), m=st.integers(1, 10), walls=st.booleans(), seed=st.integers(0, 99))
def test_generated_maps_match_shapely(sc, m, walls, seed):
    pb = PathPlanning(sc, n_lines=m, wall_clearance=walls)
    rng = np.random.default_rng(seed)
    X = np.concatenate([rng.uniform(pb.xl, pb.xu, (30, m)), _degenerate_X(pb, rng, 30)])
    _check_against_oracle(pb, X)


def test_large_population_matches_small_batches():
    pb = PathPlanning(Scenario.builtin("paper-exp1"))
    X = np.random.default_rng(3).uniform(pb.xl, pb.xu, (2000, 8))
    whole = np.hstack(pb.evaluate(X))
    parts = np.concatenate([np.hstack(pb.evaluate(X[i:i + 7])) for i in range(0, 2000, 7)])
    assert np.array_equal(whole, parts)


def test_numpy_methods_match_the_compiled_pass():
    pb = PathPlanning(Scenario.builtin("cluttered"), wall_clearance=True)
    X = np.random.default_rng(5).uniform(pb.xl, pb.xu, (300, pb.n_var))
    F, G = pb.evaluate(X, return_values_of=["F", "G"])
    cv, d = pb.collisions_and_clearance(X)
    assert np.allclose(F[:, 0], pb.length(X), atol=1e-9)
    assert np.allclose(F[:, 1], pb.smoothness(X), atol=1e-9)
    assert np.allclose(F[:, 2], np.exp(-pb.alpha * d), atol=1e-12)
    assert np.array_equal(G[:, 0], cv)


@pytest.mark.parametrize("shape", [(1, 9), (1, 20), (1, 7), (8,), (2, 2, 8)])
def test_a_wrongly_shaped_X_is_an_error_even_under_python_O(shape):
    """pymoo's shape check is an ``assert``; the problem checks itself before the kernel."""
    from pymoo_hmobbpso.errors import HMOBBPSOError

    problem = PathPlanning(Scenario.builtin("paper-exp1"))
    out: dict = {}
    with pytest.raises(HMOBBPSOError, match=r"shape \(N, 8\)"):
        problem._evaluate(np.zeros(shape), out)
    assert not out


@pytest.mark.parametrize("value", [np.inf, -np.inf, np.nan])
def test_non_finite_decision_values_never_come_out_feasible(value):
    from pymoo_hmobbpso.errors import HMOBBPSOError

    problem = PathPlanning(Scenario.builtin("paper-exp1"))
    X = np.zeros((3, 8))
    X[1, 4] = value
    with pytest.raises(HMOBBPSOError, match="row 1"):
        problem.evaluate(X)


def test_python_O_still_rejects_a_wrong_shape():
    import subprocess
    import sys

    code = ("import numpy as np\nfrom pymoo_hmobbpso import PathPlanning, Scenario\n"
            "p = PathPlanning(Scenario.builtin('paper-exp1'))\n"
            "try:\n    p.evaluate(np.zeros((1, 9)))\n"
            "except ValueError as e:\n    print('refused', e)\n")
    proc = subprocess.run([sys.executable, "-O", "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("refused")
