"""The kernels against shapely on random and degenerate segments and polygons."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from _oracle import collisions_and_clearance
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from pymoo_hmobbpso.geometry import (
    TOUCH_TOL,
    convex_decomposition,
    path_collisions_and_clearance,
    segment_collisions_and_clearance,
)

coord = st.integers(0, 40).map(float)  # a coarse integer grid makes exact contact common


@st.composite
def convex_polygon(draw):
    pts = draw(st.lists(st.tuples(coord, coord), min_size=3, max_size=9, unique=True))
    hull = shapely.MultiPoint(pts).convex_hull
    if hull.geom_type != "Polygon" or hull.area <= 0:
        return Polygon([(0, 0), (4, 0), (0, 3)])
    return hull


@st.composite
def star_polygon(draw):
    """A simple, often non-convex polygon: vertices at increasing angles around a centre."""
    n = draw(st.integers(4, 10))
    cx, cy = draw(coord), draw(coord)
    radii = draw(st.lists(st.integers(2, 15), min_size=n, max_size=n))
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = np.round(np.c_[cx + np.array(radii) * np.cos(ang), cy + np.array(radii) * np.sin(ang)])
    poly = Polygon(v)
    if not poly.is_valid or poly.area <= 0:
        return Polygon([(cx, cy), (cx + 5, cy), (cx + 5, cy + 1), (cx + 1, cy + 1),
                        (cx + 1, cy + 5), (cx, cy + 5)])  # an L
    return poly


@st.composite
def degenerate_segment(draw, poly):
    """Segments that touch the polygon's boundary in the hard ways, or lie anywhere."""
    v = np.asarray(poly.exterior.coords)[:-1]
    k = draw(st.integers(0, len(v) - 1))
    a, b = v[k], v[(k + 1) % len(v)]
    kind = draw(st.sampled_from(["random", "vertex-vertex", "along-edge", "collinear-out",
                                 "from-vertex", "zero-length", "on-edge-point"]))
    p = np.array([draw(coord), draw(coord)])
    if kind == "random":
        q = np.array([draw(coord), draw(coord)])
    elif kind == "vertex-vertex":
        p, q = a, v[draw(st.integers(0, len(v) - 1))]
    elif kind == "along-edge":
        t0, t1 = draw(st.floats(0, 1)), draw(st.floats(0, 1))
        p, q = a + t0 * (b - a), a + t1 * (b - a)
    elif kind == "collinear-out":
        t0, t1 = draw(st.floats(1.0, 3.0)), draw(st.floats(1.0, 3.0))
        p, q = a + t0 * (b - a), a + t1 * (b - a)
    elif kind == "from-vertex":
        q = a
    elif kind == "zero-length":
        q = p.copy()
    else:  # endpoint exactly at an edge midpoint (exact in binary for integer vertices)
        q = (a + b) / 2
    return np.asarray(p, float), np.asarray(q, float)


def _agree(A, B, polys):
    parts = convex_decomposition(polys)
    cv, d = segment_collisions_and_clearance(A, B, parts)
    for i in range(len(A)):
        W = np.array([A[i], B[i]])
        ocv, od = collisions_and_clearance(W, polys)
        assert cv[i] == ocv, (A[i], B[i])
        if ocv == 0:
            assert d[i] == pytest.approx(od, abs=1e-9)
        else:
            assert d[i] == 0.0


@pytest.mark.parametrize("polygons", [convex_polygon, star_polygon], ids=["convex", "nonconvex"])
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_segments_match_shapely(polygons, data):
    polys = data.draw(st.lists(polygons(), min_size=1, max_size=4))
    segs = [data.draw(degenerate_segment(polys[i % len(polys)])) for i in range(12)]
    A = np.array([s[0] for s in segs])
    B = np.array([s[1] for s in segs])
    _agree(A, B, polys)


@settings(max_examples=60, deadline=None)
@given(poly=star_polygon())
def test_decomposition_is_exact_and_convex(poly):
    parts = convex_decomposition([poly])
    pieces = parts.polygons()
    assert all(p.area > 0 for p in pieces)
    for p in pieces:  # every part is convex
        assert p.convex_hull.area == pytest.approx(p.area, rel=1e-9, abs=1e-9)
    union = shapely.union_all(pieces)
    assert union.symmetric_difference(poly).area == pytest.approx(0.0, abs=1e-9)
    assert sum(p.area for p in pieces) == pytest.approx(poly.area, rel=1e-9)  # no overlap
    assert set(parts.owner.tolist()) == {0}


@settings(max_examples=80, deadline=None)
@given(data=st.data())
def test_paths_count_each_obstacle_once_per_segment(data):
    """A segment crossing several convex parts of one obstacle still counts once."""
    polys = data.draw(st.lists(star_polygon(), min_size=1, max_size=3))
    pts = data.draw(st.lists(st.tuples(coord, coord), min_size=2, max_size=7))
    W = np.array(pts, dtype=float)
    cv, d = path_collisions_and_clearance(W[None], convex_decomposition(polys))
    ocv, od = collisions_and_clearance(W, polys)
    assert cv[0] == ocv
    assert d[0] == pytest.approx(od, abs=1e-9)


def test_hand_computed_square():
    sq = Polygon([(40, 40), (60, 40), (60, 60), (40, 60)])
    parts = convex_decomposition([sq])
    A = np.array([[0, 50], [0, 70], [40, 60], [0, 60], [50, 50], [61, 61], [45, 40]], float)
    B = np.array([[100, 50], [100, 70], [60, 60], [30, 60], [51, 51], [61, 61], [55, 40]], float)
    cv, d = segment_collisions_and_clearance(A, B, parts)
    # crossing, 10 above, along the top edge, collinear with the top edge 10 short,
    # inside, a point at distance sqrt(2) from the corner, along the bottom edge
    assert cv.tolist() == [1, 0, 1, 0, 1, 0, 1]
    assert d[1] == pytest.approx(10.0)
    assert d[3] == pytest.approx(10.0)
    assert d[5] == pytest.approx(math.sqrt(2.0))


def test_touch_tolerance_is_closed():
    sq = Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    parts = convex_decomposition([sq])
    eps = TOUCH_TOL / 2
    cv, _ = segment_collisions_and_clearance([[2, 1 + eps]], [[-1, 1 + eps]], parts)
    assert cv[0] == 1  # within the tolerance: a touch
    cv, d = segment_collisions_and_clearance([[2, 1 + 1e-6]], [[-1, 1 + 1e-6]], parts)
    assert cv[0] == 0 and d[0] == pytest.approx(1e-6, rel=1e-6)


def test_walls_count_in_clearance_only():
    sq = Polygon([(40, 40), (60, 40), (60, 60), (40, 60)])
    parts = convex_decomposition([sq])
    W = np.array([[[2.0, 10.0], [50.0, 10.0], [98.5, 10.0]]])
    cv, d = path_collisions_and_clearance(W, parts)
    assert cv[0] == 0 and d[0] == pytest.approx(30.0)
    cv, d = path_collisions_and_clearance(W, parts, walls=(0, 0, 100, 100))
    assert cv[0] == 0 and d[0] == pytest.approx(1.5)
    _, od = collisions_and_clearance(W[0], [sq], walls=(0, 0, 100, 100))
    assert d[0] == pytest.approx(od)


def test_no_obstacles_gives_infinite_clearance():
    parts = convex_decomposition([])
    cv, d = path_collisions_and_clearance(np.zeros((3, 2, 2)) + [[0, 0], [1, 1]], parts)
    assert cv.tolist() == [0, 0, 0] and np.all(np.isinf(d))


def test_bad_waypoint_shape():
    parts = convex_decomposition([Polygon([(0, 0), (1, 0), (0, 1)])])
    with pytest.raises(ValueError, match="shape"):
        path_collisions_and_clearance(np.zeros((3, 1, 2)), parts)


def test_kernels_work_when_no_cache_folder_is_writable():
    """A read-only package folder and HOME leave numba no cache locator: the kernels then
    compile in memory instead of failing at import (every command used to crash)."""
    import subprocess
    import sys

    code = ("import numba.core.caching as caching\n"
            "caching.CacheImpl._locator_classes = []\n"
            "import numpy as np\n"
            "from pymoo_hmobbpso import PathPlanning, Scenario\n"
            "from pymoo_hmobbpso.app.cli import main\n"
            "p = PathPlanning(Scenario.builtin('paper-exp1'))\n"
            "print(p.evaluate(np.zeros((2, 8)), return_values_of=['G']).ravel().tolist())\n"
            "try:\n    main(['--version'])\nexcept SystemExit as e:\n    print('exit', e.code)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "[6.0, 6.0]" in proc.stdout and "exit 0" in proc.stdout


@pytest.mark.parametrize("n_cols", [7, 9, 20])
def test_evaluate_encoded_checks_the_shape_the_kernel_trusts(n_cols):
    from pymoo_hmobbpso import PathPlanning, Scenario
    from pymoo_hmobbpso.errors import HMOBBPSOError
    from pymoo_hmobbpso.geometry import evaluate_encoded

    p = PathPlanning(Scenario.builtin("paper-exp1"))
    sc = p.scenario
    with pytest.raises(HMOBBPSOError, match=r"X must have shape \(N, 8\)"):
        evaluate_encoded(np.zeros((1, n_cols)), p.all_x, sc.start, sc.target, p.u, p.normal,
                         1.0, sc.parts)
    with pytest.raises(HMOBBPSOError, match=r"u must have shape \(2,\)"):
        evaluate_encoded(np.zeros((1, 8)), p.all_x, sc.start, sc.target, p.u[:1], p.normal,
                         1.0, sc.parts)
