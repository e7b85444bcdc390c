"""The BVH kernel equals the scan kernel and shapely: holes, thousands of vertices, many
obstacles; and the relative tolerance makes verdicts independent of scale and position."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from _oracle import segment_geoms
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from pymoo_hmobbpso import PathPlanning, Scenario
from pymoo_hmobbpso.geometry import (
    convex_decomposition,
    path_collisions_and_clearance,
    touch_tolerance,
)


def _field(rng, n, holes=False):
    """n random hexagons (some with a hexagonal hole) in a 100 x 100 box."""
    polys = []
    for _ in range(n):
        c = rng.uniform(5, 95, 2)
        r = rng.uniform(0.5, 4) * (30 / np.sqrt(n))
        a = rng.uniform(0, np.pi) + np.arange(6) * np.pi / 3
        ring = c + r * np.c_[np.cos(a), np.sin(a)]
        if holes and rng.random() < 0.5:
            polys.append(Polygon(ring, [c + 0.5 * r * np.c_[np.cos(a), np.sin(a)]]))
        else:
            polys.append(Polygon(ring))
    return polys


def _oracle(W, polys, tol):
    """cv and clearance of polylines with shapely (STRtree for the candidates)."""
    tree = shapely.STRtree(polys)
    cvs, ds = [], []
    for w in W:
        segs = segment_geoms(w)
        cv, d = 0, np.inf
        for s in segs:
            near = tree.query(s, predicate="dwithin", distance=tol)
            cv += len(near)
            k = tree.query_nearest(s, return_distance=True)
            if len(k[1]):
                d = min(d, float(k[1].min()))
        cvs.append(cv)
        ds.append(0.0 if cv else d)
    return np.array(cvs), np.array(ds)


@pytest.mark.parametrize("n, holes", [(60, False), (300, True)])
def test_index_kernel_equals_scan_kernel_and_shapely(n, holes):
    rng = np.random.default_rng(n)
    polys = _field(rng, n, holes)
    parts = convex_decomposition(polys)
    assert parts.uses_index
    W = rng.uniform(0, 100, (300, 6, 2))
    V = parts.coords[rng.integers(0, len(parts.coords), (100, 6))]  # through vertices
    W = np.concatenate([W, V[:, :, None, :].repeat(1, 2)[:, :, 0, :]])
    cv_i, d_i = path_collisions_and_clearance(W, parts, index=True)
    cv_s, d_s = path_collisions_and_clearance(W, parts, index=False)
    assert np.array_equal(cv_i, cv_s) and np.array_equal(d_i, d_s)  # bit-identical
    cv_o, d_o = _oracle(W, polys, parts.tol)
    assert np.array_equal(cv_i, cv_o)
    assert np.allclose(d_i, d_o, atol=1e-9)


def test_thousands_of_vertices_with_holes_match_shapely():
    a = np.linspace(0, 2 * np.pi, 3000, endpoint=False)
    rng = np.random.default_rng(3)
    r = 30 + 10 * rng.random(3000)
    shell = np.c_[50 + r * np.cos(a), 50 + r * np.sin(a)]
    hole = np.c_[50 + 10 * np.cos(a[::10]), 50 + 10 * np.sin(a[::10])]
    sc = Scenario((50, 50), (2, 2), [{"vertices": shell, "holes": [hole]}])  # start in the hole
    assert sc.parts.uses_index
    poly = sc.effective_polygons[0]
    inside = np.stack([50 + rng.uniform(-5, 5, (50, 2)), 50 + rng.uniform(-9, 9, (50, 2))], 1)
    W = np.concatenate([rng.uniform(0, 100, (200, 2, 2)), inside])
    cv, d = path_collisions_and_clearance(W, sc.parts)
    cv2, d2 = path_collisions_and_clearance(W, sc.parts, index=False)
    assert np.array_equal(cv, cv2) and np.array_equal(d, d2)
    for k, w in enumerate(W):
        seg = segment_geoms(w)[0]
        dist = seg.distance(poly)
        assert cv[k] == int(dist <= sc.tol)
        assert d[k] == pytest.approx(0.0 if cv[k] else dist, abs=1e-9)


def test_a_segment_through_many_parts_of_one_obstacle_counts_once():
    comb = [(0, 0), (100, 0), (100, 10)] + [(x, 10 if i % 2 else 40) for i, x in
                                            enumerate(range(98, 0, -2))] + [(0, 10)]
    sc = Scenario((50, 60), (50, 90), [comb], bounds=(0, -10, 100, 100))
    assert sc.parts.n_parts > 20
    for index in (True, False):
        cv, _ = path_collisions_and_clearance(np.array([[[1, 20], [99, 20]]], float), sc.parts,
                                              index=index)
        assert cv[0] == 1


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scale=st.sampled_from([1e-3, 0.37, 1.0, 7.0, 1e3, 1e6]),
       shift=st.tuples(st.floats(-500, 500), st.floats(-500, 500)),
       seed=st.integers(0, 10_000))
def test_scaling_and_translating_a_map_changes_no_verdict(scale, shift, seed):
    base = Scenario.builtin("paper-exp1")
    rng = np.random.default_rng(seed)
    V = np.concatenate(base.obstacles)
    # paths that graze vertices: through obstacle corners, plus random ones
    W = np.concatenate([V[rng.integers(0, len(V), (40, 4))], rng.uniform(0, 100, (40, 4, 2))])
    off = np.asarray(shift) * scale

    def moved(p):
        return np.asarray(p) * scale + off

    sc = Scenario(moved(base.start), moved(base.target), [moved(o) for o in base.obstacles],
                  bounds=tuple(moved(base.bounds[:2])) + tuple(moved(base.bounds[2:])))
    assert sc.tol == pytest.approx(touch_tolerance(100 * scale))
    cv0, _ = path_collisions_and_clearance(W, base.parts)
    cv1, _ = path_collisions_and_clearance(moved(W), sc.parts)
    assert np.array_equal(cv0, cv1)


def test_builtin_tolerance_is_exactly_the_old_constant():
    for name in ("paper-exp1", "paper-exp2", "cluttered"):
        assert Scenario.builtin(name).parts.tol == 1e-9


def test_large_polygons_load_and_evaluate_in_linear_memory():
    n = 20_000
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    circle = np.c_[50 + 40 * np.cos(a), 50 + 40 * np.sin(a)]
    sc = Scenario((1, 1), (99, 1), [circle])
    assert sc.parts.n_verts.max() <= 128 and sc.parts.coords.shape[0] < 2 * n
    pb = PathPlanning(sc)
    out = pb.evaluate(np.random.default_rng(0).uniform(pb.xl, pb.xu, (200, pb.n_var)),
                      return_as_dictionary=True)
    assert out["G"].shape == (200, 1)
