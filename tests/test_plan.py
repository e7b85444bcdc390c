"""plan() and `hmobbpso plan`: only collision-free paths (shapely oracle), non-dominated, the
shortest within 0.5 % of the true shortest path; bad input is one line and exit code 2."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely

import pymoo_hmobbpso
from pymoo_hmobbpso import Scenario
from pymoo_hmobbpso.app.cli import main
from pymoo_hmobbpso.planners import shortest_path
from pymoo_hmobbpso.postprocess import path_objectives


@pytest.fixture(scope="module")
def exp1():
    return pymoo_hmobbpso.plan(Scenario.builtin("paper-exp1"), seed=1, n_eval=1000)


def test_plan_returns_only_collision_free_paths(exp1):
    sc = exp1.scenario
    union = shapely.union_all(sc.effective_polygons)
    assert len(exp1) >= 5
    for W, d in zip(exp1.paths, exp1.clearance, strict=True):
        assert np.array_equal(W[0], sc.start) and np.array_equal(W[-1], sc.target)
        line = shapely.LineString(W)
        assert not line.intersects(union)
        assert line.distance(union) == pytest.approx(d, rel=1e-9, abs=1e-12)


def test_plan_front_is_non_dominated_and_scored_as_the_paper_scores(exp1):
    F = exp1.F
    for i in range(len(F)):
        dominated = np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1)
        assert not dominated.any()
    F2, cv, d = path_objectives(exp1.problem(), exp1.paths)
    np.testing.assert_array_equal(F2, F)
    assert not cv.any()
    assert np.all(np.diff(F[:, 0]) >= 0)  # sorted by length


def test_plan_reaches_the_true_shortest_path(exp1):
    true = shortest_path(exp1.scenario).length
    assert exp1.shortest_length == true
    assert true <= exp1.best_length <= 1.005 * true
    assert exp1.gap < 1e-4  # in practice: the shortest class, moved off its corners
    assert exp1.encoding["st"]["n_lines"] >= 8 and exp1.encoding["route"]["n_lines"] >= 1
    assert exp1.n_eval >= 2 * 1000 and exp1.wall_time > 0 and exp1.cpu_time > 0
    assert exp1.algorithm


def test_plan_is_the_package_level_function_even_after_its_module_is_imported():
    import importlib

    module = importlib.import_module("pymoo_hmobbpso.planning")
    assert pymoo_hmobbpso.plan is module.plan
    assert module.plan.__name__ == "plan" and "plan" in pymoo_hmobbpso.__all__


def test_plan_command_writes_its_files(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["plan", "narrow-passage", "-o", str(out), "--seed", "2", "--time-limit", "1"])
    assert code == 0
    text = capsys.readouterr().out
    assert "true shortest path" in text
    for name in ("paths.png", "front.png", "front.json", "front.geojson"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0
    doc = json.loads((out / "front.json").read_text())
    assert doc["format"] == "pymoo-hmobbpso-front" and doc["paths"]
    assert doc["settings"]["command"] == "plan"
    geo = json.loads((out / "front.geojson").read_text())
    assert len(geo["features"]) == len(doc["paths"])


@pytest.mark.parametrize("argv", [
    ["plan", "paper-exp1", "--start", "50", "50"],  # inside an obstacle
    ["plan", "paper-exp1", "--target", "200", "50"],  # outside the workspace
    ["plan", "paper-exp1", "--bogus"],
    ["plan", "no-such-map"],
    ["plan", "paper-exp1", "--time-limit", "0"],
])
def test_plan_command_bad_input_is_one_line_and_exit_2(argv, tmp_path, capsys):
    try:
        code = main(argv + ["-o", str(tmp_path)])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "error" in err


def test_plan_on_a_walled_off_map_says_so(tmp_path, capsys):
    from pymoo_hmobbpso.errors import NoPathError

    with pytest.raises(NoPathError):
        pymoo_hmobbpso.plan(Scenario.builtin("walled-off"))
    assert main(["plan", "walled-off", "-o", str(tmp_path)]) == 3
    assert "not connected" in capsys.readouterr().err


def test_plan_where_the_way_out_is_behind_the_start():
    """No S-T-frame path exists (the room's door faces away from T): the routes still plan."""
    c = [(20, 38), (45, 38), (45, 62), (20, 62), (20, 60), (43, 60), (43, 40), (20, 40)]
    sc = Scenario((35, 50), (90, 50), [c], name="room")
    res = pymoo_hmobbpso.plan(sc, n_eval=200, pop_size=20, n_lines=8)  # no "auto" m up to 32
    assert res.encoding["st"]["n_lines"] == 8
    assert res.best_length <= 1.005 * shortest_path(sc).length
    union = shapely.union_all(sc.effective_polygons)
    assert not any(shapely.LineString(W).intersects(union) for W in res.paths)
