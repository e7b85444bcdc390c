"""Encodings that reach the limit: route frames (shapely oracle), n_lines="auto", the default
encoding untouched."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _oracle import collisions_and_clearance
from _oracle import length as oracle_length

from pymoo_hmobbpso import PathPlanning, Scenario
from pymoo_hmobbpso.encodings import (
    AUTO_LADDER,
    RouteFrame,
    RoutePlanning,
    auto_lines,
    clearance_routes,
    encoded_problem,
    route_frame,
)
from pymoo_hmobbpso.errors import HMOBBPSOError, NoPathError
from pymoo_hmobbpso.planners import shortest_encoded_path, shortest_path


def slalom() -> Scenario:
    """Four walls from alternate sides: the shortest path bends at every wall tip."""
    walls = []
    for k, x in enumerate((20, 40, 60, 80)):
        y0, y1 = (-5, 70) if k % 2 == 0 else (30, 105)  # sealed against the border
        walls.append([(x - 1, y0), (x + 1, y0), (x + 1, y1), (x - 1, y1)])
    return Scenario((5, 50), (95, 50), walls, name="slalom")


def chicane() -> Scenario:
    """Two thick walls from alternate sides: the paper's 8 lines miss the bends by > 1 %."""
    walls = [[(31, -5), (39, -5), (39, 70), (31, 70)], [(61, 30), (69, 30), (69, 105), (61, 105)]]
    return Scenario((5, 50), (95, 50), walls, name="chicane")


def room() -> Scenario:
    """S inside a room whose only door faces away from T: every path doubles back."""
    c = [(20, 38), (45, 38), (45, 62), (20, 62), (20, 60), (43, 60), (43, 40), (20, 40)]
    return Scenario((35, 50), (90, 50), [c], name="room")


def _angle(a, b) -> float:
    na, nb = np.linalg.norm(a), np.linalg.norm(b)
    return math.degrees(math.acos(np.clip(np.dot(a, b) / (na * nb), -1, 1)))


def _oracle(problem: RoutePlanning, W: np.ndarray):
    d = np.diff(W, axis=0)
    smooth = max([_angle(d[0], problem.u)] + [_angle(d[j], d[j + 1]) for j in range(len(d) - 1)])
    cv, clr = collisions_and_clearance(W, problem.scenario.effective_polygons,
                                       problem.scenario.bounds if problem.wall_clearance else None)
    return np.array([oracle_length(W), smooth, math.exp(-problem.alpha * clr)]), cv


@pytest.mark.parametrize("name", ["paper-exp2", "slalom", "room"])
def test_route_frame_evaluation_equals_the_shapely_oracle(name):
    sc = {"slalom": slalom, "room": room}.get(name, lambda: Scenario.builtin(name))()
    problem = RoutePlanning(sc, alpha=0.7, wall_clearance=name == "room")
    rng = np.random.default_rng(3)
    X = problem.xl + rng.random((40, problem.n_var)) * (problem.xu - problem.xl)
    frame = problem.frame
    routes = clearance_routes(sc, levels=3)
    X = np.vstack([X, [frame.project(W) for _, W in routes]])  # near-optimal ones too
    out = problem.evaluate(X, return_as_dictionary=True)
    W = problem.waypoints(X)
    n_free = 0
    for k in range(len(X)):
        F, cv = _oracle(problem, W[k])
        assert out["G"][k, 0] == cv
        np.testing.assert_allclose(out["F"][k], F, rtol=1e-9, atol=1e-9)
        n_free += cv == 0
    assert n_free >= len(routes)


def test_route_frame_lines_follow_the_route_and_never_cross():
    sc = slalom()
    frame = route_frame(sc)
    R = shortest_path(sc).waypoints
    assert isinstance(frame, RouteFrame)
    assert frame.corner.sum() == len(R) - 2
    # y' = 0 on every line is the route itself: the corners are line origins
    np.testing.assert_allclose(frame.origins[frame.corner], R[1:-1])
    assert np.all(np.diff(frame.arc) > 0)
    assert np.all(frame.lo < 0) and np.all(frame.hi > 0)
    for i in range(frame.n_lines):  # no two line pieces cross
        for j in range(i + 1, frame.n_lines):
            a0 = frame.origins[i] + frame.lo[i] * frame.normals[i]
            a1 = frame.origins[i] + frame.hi[i] * frame.normals[i]
            b0 = frame.origins[j] + frame.lo[j] * frame.normals[j]
            b1 = frame.origins[j] + frame.hi[j] * frame.normals[j]
            import shapely

            assert not shapely.LineString([a0, a1]).crosses(shapely.LineString([b0, b1]))
    np.testing.assert_allclose(frame.heading, (R[1] - R[0]) / np.linalg.norm(R[1] - R[0]))


def test_a_route_frame_expresses_what_the_st_lines_cannot():
    sc = room()
    true = shortest_path(sc).length
    with pytest.raises(NoPathError):  # every S-T line lies ahead of S, the door behind it
        shortest_encoded_path(PathPlanning(sc))
    problem = encoded_problem(sc, frame="route")
    assert isinstance(problem, RoutePlanning)
    _, W = clearance_routes(sc, levels=1)[0]
    out = problem.evaluate(problem.frame.project(W)[None], return_as_dictionary=True)
    assert out["G"][0, 0] == 0
    assert out["F"][0, 0] <= true * 1.005
    W = problem.waypoints(problem.frame.project(W))  # theta_0: against the route's direction
    assert _angle(W[1] - W[0], problem.u) < 1 and _angle(W[1] - W[0], sc.target - sc.start) > 90


def test_auto_lines_picks_the_first_m_within_tolerance():
    exp1 = auto_lines(Scenario.builtin("paper-exp1"), 0.005)
    sl = auto_lines(chicane(), 0.005)
    for res in (exp1, sl):
        assert res.reached and res.gap <= 0.005
        assert res.tried[-1] == (res.n_lines, res.gap)
        assert all(g > 0.005 for _, g in res.tried[:-1])  # every smaller rung misses it
        assert [m for m, _ in res.tried] == list(AUTO_LADDER[:len(res.tried)])
    assert exp1.n_lines <= 8 < sl.n_lines  # the paper's m suffices on exp1, not on a chicane
    problem = encoded_problem(chicane(), n_lines="auto")
    assert problem.n_lines == sl.n_lines and type(problem) is PathPlanning


def test_the_default_encoding_is_the_papers():
    sc = Scenario.builtin("paper-exp1")
    a, b = encoded_problem(sc), PathPlanning(sc)
    assert type(a) is PathPlanning and a.n_lines == 8
    X = b.xl + np.random.default_rng(0).random((20, 8)) * (b.xu - b.xl)
    for u, v in zip(a.evaluate(X), b.evaluate(X), strict=True):
        np.testing.assert_array_equal(u, v)


def test_bad_encoding_options_are_one_error():
    sc = Scenario.builtin("paper-exp1")
    for kwargs in ({"frame": "spiral"}, {"n_lines": "many"}, {"frame": "route", "n_lines": 0}):
        with pytest.raises(HMOBBPSOError):
            encoded_problem(sc, **kwargs)
    with pytest.raises(HMOBBPSOError):
        route_frame(sc, route=np.zeros((1, 2)))
    problem = RoutePlanning(sc)
    with pytest.raises(HMOBBPSOError):
        problem.waypoints(np.zeros((2, problem.n_var + 1)))
