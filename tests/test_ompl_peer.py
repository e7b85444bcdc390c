"""benchmarks/ompl_peer.py: the one judge of every contender, the CPU-time stop, OMPL itself."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks import ompl_peer  # noqa: E402
from pymoo_hmobbpso import PathPlanning, Scenario  # noqa: E402
from pymoo_hmobbpso.planners import shortest_encoded_path, shortest_path  # noqa: E402


@pytest.fixture(scope="module")
def judge() -> ompl_peer.Judge:
    sc = Scenario.builtin("paper-exp1")
    return ompl_peer.Judge(sc, shortest_path(sc).length)


def test_judge_measures_a_free_path_like_shapely(judge):
    sc = judge.scenario
    W = shortest_encoded_path(PathPlanning(sc)).waypoints
    rec = judge.measure([W])
    assert rec["n_valid"] == 1 and rec["kernel_free_shapely_hit"] == 0
    length = LineString(W).length
    assert rec["length"] == pytest.approx(length, rel=1e-12)
    assert rec["gap"] == pytest.approx(length / judge.reference - 1.0, rel=1e-12)
    assert rec["gap"] > 0  # no collision-free path beats the visibility graph's infimum
    union = shapely.union_all(sc.effective_polygons)
    assert rec["clearance"] == pytest.approx(union.distance(LineString(W)), abs=1e-9)


def test_judge_rejects_collisions_wrong_ends_and_bad_shapes(judge):
    sc = judge.scenario
    free = shortest_encoded_path(PathPlanning(sc)).waypoints
    straight = np.array([sc.start, sc.target])  # through the obstacles of paper-exp1
    assert shapely.union_all(sc.effective_polygons).intersects(LineString(straight))
    short_end = free.copy()
    short_end[-1] = short_end[-1] + 1e-3
    bad = [np.array([[np.nan, 0.0], [1.0, 1.0]]), np.zeros((1, 2)), np.zeros((3, 3))]
    rec = judge.measure([straight, short_end, *bad])
    assert rec["n_paths"] == 5 and rec["n_valid"] == 0 and rec["bad_shape"] == 3
    assert "length" not in rec


def test_judge_takes_the_shortest_valid_path_and_the_largest_clearance(judge):
    problem = PathPlanning(judge.scenario)
    from pymoo_hmobbpso.planners import safest_encoded_path

    short = shortest_encoded_path(problem)
    safe = safest_encoded_path(problem)
    rec = judge.measure([safe.waypoints, short.waypoints])
    assert rec["n_valid"] == 2
    assert rec["length"] == pytest.approx(LineString(short.waypoints).length, rel=1e-12)
    assert rec["max_clearance"] > rec["clearance"]


def test_cpu_time_termination_stops_a_pymoo_run():
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    problem = PathPlanning(Scenario.builtin("paper-exp1"))
    t0 = time.process_time()
    res = minimize(problem, NSGA2(pop_size=20), ompl_peer.CPUTimeTermination(0.3), seed=1)
    used = time.process_time() - t0
    assert used >= 0.3
    assert res.algorithm.n_gen < 10_000  # it stopped on the budget, not on anything else


def test_an_ompl_planner_returns_paths_the_judge_accepts(judge):
    pytest.importorskip("ompl")
    run = ompl_peer.CONTENDERS["RRTstar"].run
    out = run(judge.scenario, 1, [0.3, 0.6])
    assert [len(p) for _, p in out] == [1, 1]  # an exact solution at each budget
    assert out[0][0] >= 0.3 - 1e-3 and out[1][0] >= 0.6 - 1e-3
    rec = judge.measure(out[-1][1])
    assert rec["n_valid"] == 1 and rec["kernel_free_shapely_hit"] == 0
    assert rec["gap"] > 0
