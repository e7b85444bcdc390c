"""Scenario: validation messages, the file format, built-in maps, inflation."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pymoo_hmobbpso import Scenario, ScenarioError

SQUARE = [(40, 40), (60, 40), (60, 60), (40, 60)]


def make(**kw):
    args = dict(start=(10, 50), target=(90, 50), obstacles=[SQUARE])
    args.update(kw)
    return Scenario(**args)


def test_attributes_keep_the_input():
    sc = make(name="sq", robot_radius=0.0)
    assert sc.name == "sq"
    assert sc.bounds == (0.0, 0.0, 100.0, 100.0)
    assert np.array_equal(sc.start, [10, 50]) and np.array_equal(sc.target, [90, 50])
    assert len(sc.obstacles) == 1 and np.array_equal(sc.obstacles[0], np.array(SQUARE, float))
    # clockwise input and an explicit closing vertex are accepted and kept as given
    cw = [(40, 40), (40, 60), (60, 60), (60, 40), (40, 40)]
    sc2 = make(obstacles=[cw])
    assert np.array_equal(sc2.obstacles[0], np.array(cw[:-1], float))
    assert sc2.effective_polygons[0].equals(sc.effective_polygons[0])


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(obstacles=[[(0, 0), (1, 1)]]), r"obstacle 0 has 2 distinct vertices"),
        (dict(obstacles=[SQUARE, [(1, 1), (2, 2), (3, 3)]]), r"obstacle 1 has zero area"),
        (dict(obstacles=[[(20, 20), (30, 30), (30, 20), (20, 30)]]),
         r"obstacle 0 is not a simple polygon: self-intersecting"),
        (dict(obstacles=[[(20, 20), (float("nan"), 30), (30, 20)]]),
         r"obstacle 0 has a non-finite coordinate"),
        (dict(obstacles=[[(20, 20), (math.inf, 30), (30, 20)]]),
         r"obstacle 0 has a non-finite coordinate"),
        (dict(start=(float("nan"), 3)), r"start has a non-finite coordinate"),
        (dict(start=(-1, 50)), r"start \(-1.0, 50.0\) is outside the workspace bounds"),
        (dict(target=(90, 101)), r"target \(90.0, 101.0\) is outside the workspace bounds"),
        (dict(start=(50, 50)), r"start \(50.0, 50.0\) is inside obstacle 0"),
        (dict(target=(60, 50)), r"target \(60.0, 50.0\) is on the boundary of obstacle 0"),
        (dict(start=(30, 30), target=(30, 30)), r"start and target are the same point"),
        (dict(obstacles=[SQUARE, [(120, 120), (130, 120), (130, 130)]]),
         r"obstacle 1 lies entirely outside the workspace bounds"),
        (dict(obstacles=[SQUARE, [(100, 10), (110, 10), (110, 20), (100, 20)]]),
         r"obstacle 1 lies entirely outside the workspace bounds"),  # touches the edge only
        (dict(bounds=(0, 0, -1, 100)), r"xmin < xmax"),
        (dict(bounds=(0, 0, 100)), r"bounds must be \(xmin, ymin, xmax, ymax\)"),
        (dict(bounds=(0, 0, math.inf, 100)), r"bounds has a non-finite value"),
        (dict(robot_radius=-1), r"robot_radius must be finite and >= 0"),
        (dict(robot_radius=float("nan")), r"robot_radius must be finite and >= 0"),
        (dict(robot_radius=1e308), r"robot_radius 1e\+308 is not smaller than the workspace"),
        (dict(start=(1, 2, 3)), r"start must be a pair of numbers"),
        (dict(obstacles=[[1, 2, 3]]), r"obstacle 0 must be a list of \(x, y\) vertices"),
        (dict(obstacles="square"), r"obstacles must be a list of polygons"),
        (dict(start=(39, 50), robot_radius=2.0),
         r"start \(39.0, 50.0\) is inside obstacle 0 \(inflated by the robot radius\)"),
    ],
)
def test_bad_input_names_the_item(kwargs, message):
    with pytest.raises(ScenarioError, match=message):
        make(**kwargs)


def test_scenario_error_is_a_value_error():
    assert issubclass(ScenarioError, ValueError)


def test_round_trip_file(tmp_path):
    sc = make(name="rt", robot_radius=1.5,
              obstacles=[SQUARE, [(10, 10), (30, 10), (30, 30), (20, 15), (10, 30)]])
    p = sc.to_file(tmp_path / "rt.json")
    back = Scenario.from_file(p)
    assert back == sc
    assert back.to_file(tmp_path / "rt2.json").read_text() == p.read_text()


def test_file_name_defaults_to_stem(tmp_path):
    d = make().to_dict()
    d.pop("name", None)
    (tmp_path / "my-map.json").write_text(json.dumps(d))
    assert Scenario.from_file(tmp_path / "my-map.json").name == "my-map"


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.pop("start"), r"missing key 'start'"),
        (lambda d: d.pop("obstacles"), r"missing key 'obstacles'"),
        (lambda d: d.update(obstacles={"a": 1}), r"'obstacles' must be a list"),
        (lambda d: d.update(start="here"), r"'start' must be \[x, y\] numbers"),
        (lambda d: d.update(obstacles=[[[1, 2], [3, "x"], [5, 6]]]),
         r"obstacle 0 vertex 1 must be \[x, y\] numbers"),
        (lambda d: d.update(obstacles=[{"points": []}]), r"obstacle 0 has no 'vertices' key"),
        (lambda d: d.update(bounds=[0, 0, 100]), r"'bounds' must be \[xmin, ymin, xmax, ymax\]"),
        # strings and booleans were read as numbers ("100" -> 100.0, true -> 1.0)
        (lambda d: d.update(bounds=["0", "0", "100", "100"]),
         r"'bounds' must be \[xmin, ymin, xmax, ymax\] numbers, got \['0'"),
        (lambda d: d.update(bounds=[False, False, 100, True]), r"'bounds' must be \[xmin"),
        (lambda d: d.update(robot_radius="big"), r"'robot_radius' must be a number"),
        (lambda d: d.update(start=[50, 50]), r"start \(50.0, 50.0\) is inside obstacle 0"),
    ],
)
def test_malformed_files(tmp_path, mutate, message):
    d = make().to_dict()
    mutate(d)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d))
    with pytest.raises(ScenarioError, match=message) as exc:
        Scenario.from_file(p)
    assert "bad.json" in str(exc.value)  # the message names the file


def test_unreadable_and_invalid_json(tmp_path):
    with pytest.raises(ScenarioError, match=r"cannot read scenario file"):
        Scenario.from_file(tmp_path / "missing.json")
    p = tmp_path / "broken.json"
    p.write_text("{ not json")
    with pytest.raises(ScenarioError, match=r"not valid JSON"):
        Scenario.from_file(p)
    p.write_bytes(b'{"start": "\xff\xfe"}')
    with pytest.raises(ScenarioError, match=r"broken.json: not a UTF-8 text file"):
        Scenario.from_file(p)
    p.write_text("[1, 2]")
    with pytest.raises(ScenarioError, match=r"top level must be a JSON object"):
        Scenario.from_file(p)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
@pytest.mark.parametrize("suffix", [".json", ".geojson", ".yaml", ".wkt"])
def test_a_fifo_or_folder_as_map_is_refused_without_waiting(tmp_path, suffix):
    fifo = tmp_path / f"map{suffix}"
    os.mkfifo(fifo)  # opening it for reading would wait for a writer forever
    with pytest.raises(ScenarioError, match=r"map\..*: .* is not a regular file"):
        Scenario.load(fifo, start=(1, 1), target=(2, 2))
    folder = tmp_path / f"dir{suffix}"
    folder.mkdir()
    with pytest.raises(ScenarioError, match=r"dir\..*: .* is a folder"):
        Scenario.load(folder, start=(1, 1), target=(2, 2))


def test_obstacles_as_objects_in_files(tmp_path):
    d = make().to_dict()
    d["obstacles"] = [{"vertices": d["obstacles"][0], "label": "box"}]
    p = tmp_path / "obj.json"
    p.write_text(json.dumps(d))
    back = Scenario.from_file(p)
    assert np.array_equal(back.obstacles[0], make().obstacles[0])


def test_unknown_builtin_lists_known_names():
    names = Scenario.builtin_names()
    assert "paper-exp1" in names and "paper-exp2" in names
    with pytest.raises(ScenarioError,
                       match=r"unknown built-in scenario 'nope'; known: .*paper-exp1"):
        Scenario.builtin("nope")


@pytest.mark.parametrize("name", Scenario.builtin_names())
def test_every_builtin_loads(name):
    sc = Scenario.builtin(name)
    assert sc.name == name and sc.n_obstacles > 0


def test_paper_endpoints():
    e1, e2 = Scenario.builtin("paper-exp1"), Scenario.builtin("paper-exp2")
    assert e1.start.tolist() == [10.311, 68.857] and e1.target.tolist() == [90.593, 29.846]
    assert e2.start.tolist() == [10.155, 59.883] and e2.target.tolist() == [90.437, 59.883]
    assert e1.n_obstacles == 12 and e2.n_obstacles == 12
    assert e1.bounds == e2.bounds == (0.0, 0.0, 100.0, 100.0)


def test_robot_radius_inflates_obstacles():
    sc = make(robot_radius=2.0)
    poly = sc.effective_polygons[0]
    assert poly.area == pytest.approx(20 * 20 + 4 * 20 * 2 + math.pi * 4, rel=1e-3)
    assert sc.polygons[0].area == pytest.approx(400.0)


@pytest.mark.parametrize("radius", [7.5e-137, 1e-30, 1e-300])
def test_a_radius_below_the_maps_precision_keeps_every_obstacle(radius):
    # GEOS buffers by such a radius to an empty polygon; the obstacle must stay
    ring = shapely.Polygon([(20, 20), (80, 20), (80, 80), (20, 80)],
                           [[(40, 40), (60, 40), (60, 60), (40, 60)]])
    sc = make(start=(10, 10), target=(90, 10), robot_radius=radius,
              obstacles=[[(40, 40), (60, 40), (60, 60), (40, 60)], ring])
    for poly, eff in zip(sc.polygons, sc.effective_polygons, strict=True):
        assert not eff.is_empty and eff.area >= poly.area
    assert sc.parts.n_parts >= 2
    W = np.array([[[10.0, 50.0], [90.0, 50.0]]])  # through the ring and the square
    from pymoo_hmobbpso.geometry import path_collisions_and_clearance

    cv, _ = path_collisions_and_clearance(W, sc.parts)
    assert cv[0] > 0


def test_inflation_that_closes_a_pocket_fills_it():
    # a box with a 10x10 cavity whose 1-unit mouth closes when inflated by 1
    c = [(20, 20), (40, 20), (40, 29.5), (35, 29.5), (35, 25), (25, 25), (25, 35), (35, 35),
         (35, 30.5), (40, 30.5), (40, 40), (20, 40)]
    sc = make(start=(10, 80), target=(90, 80), obstacles=[c], robot_radius=1.0)
    assert len(sc.polygons[0].buffer(1.0).interiors) == 1  # shapely leaves a hole
    eff = sc.effective_polygons[0]
    assert len(eff.interiors) == 0 and eff.contains(shapely.Point(30, 30))
    assert shapely.union_all(sc.parts.polygons()).equals_exact(eff, 1e-6) or (
        shapely.union_all(sc.parts.polygons()).symmetric_difference(eff).area < 1e-6)


def test_load_accepts_names_and_paths(tmp_path):
    assert Scenario.load("paper-exp1").name == "paper-exp1"
    p = make(name="x").to_file(tmp_path / "x.json")
    assert Scenario.load(str(p)) == make(name="x")
    with pytest.raises(ScenarioError, match="neither a built-in scenario nor a file"):
        Scenario.load("no-such-map")


# ---------------------------------------------------------------------- holes, format 2
RING = [(20, 20), (80, 20), (80, 80), (20, 80)]
INNER = [(40, 40), (60, 40), (60, 60), (40, 60)]


def test_obstacle_with_a_hole_round_trips_and_the_hole_is_free(tmp_path):
    sc = make(start=(50, 50), target=(10, 10), obstacles=[{"vertices": RING, "holes": [INNER]}],
              name="h")
    assert len(sc.holes[0]) == 1 and sc.effective_polygons[0].interiors
    d = sc.to_dict()
    assert d["version"] == 2 and d["obstacles"][0]["holes"] == [[list(map(float, p))
                                                                   for p in INNER]]
    assert Scenario.from_file(sc.to_file(tmp_path / "h.json")) == sc
    # a shapely polygon with holes is accepted as an obstacle too
    assert make(start=(50, 50), target=(10, 10),
                obstacles=[shapely.Polygon(RING, [INNER])], name="h") == sc
    # inflation shrinks the hole; a robot wider than the hole cannot start in it
    with pytest.raises(ScenarioError, match=r"start \(50.0, 50.0\) is inside obstacle 0"):
        sc.with_radius(11.0)


def test_version_1_files_still_load(tmp_path):
    d = make().to_dict()
    d["version"] = 1
    p = tmp_path / "v1.json"
    p.write_text(json.dumps(d))
    assert Scenario.from_file(p) == make(name="v1")
    d["version"] = 99
    p.write_text(json.dumps(d))
    with pytest.raises(ScenarioError, match=r"format version 99 is newer"):
        Scenario.from_file(p)


@pytest.mark.parametrize("holes, message", [
    ([[(90, 90), (95, 90), (95, 95)]], r"obstacle 0 hole 0 is not inside the obstacle's outer"),
    ([[(10, 30), (30, 30), (30, 40)]], r"obstacle 0 hole 0 is not inside"),
    ([INNER, [(50, 50), (70, 50), (70, 70), (50, 70)]], r"not a valid polygon with holes"),
    ([[(30, 30), (30, 30), (31, 31)]], r"obstacle 0 hole 0 has 2 distinct vertices"),
    ([[(30, 30), (40, 40), (50, 50)]], r"obstacle 0 hole 0 has zero area"),
])
def test_bad_holes_name_the_item(holes, message):
    with pytest.raises(ScenarioError, match=message):
        make(start=(10, 10), target=(90, 10), obstacles=[{"vertices": RING, "holes": holes}])


# ---------------------------------------------------------------------- hardening
def test_numeric_extremes_are_scenario_errors(tmp_path):
    with pytest.raises(ScenarioError, match=r"within \+-1e\+09"):
        make(obstacles=[[(1e200, 0), (2e200, 0), (0, 1e200)]])
    with pytest.raises(ScenarioError, match=r"within \+-1e\+09"):
        make(start=(0, 0), target=(1, 1), obstacles=[], bounds=(0, 0, 1e160, 1e160))
    with pytest.raises(ScenarioError, match=r"a side must be at least"):
        make(start=(0, 0), target=(1e-7, 1e-7), obstacles=[], bounds=(0, 0, 1e-7, 1e-7))
    with pytest.raises(ScenarioError, match=r"a side must be at least"):
        make(start=(1e8, 0), target=(1e8 + 1, 1), obstacles=[], bounds=(1e8, 0, 1e8 + 2, 2))
    p = tmp_path / "big.json"
    d = make().to_dict()
    text = json.dumps(d).replace("[40.0, 40.0]", "[" + "9" * 330 + ", 40.0]", 1)
    p.write_text(text)
    with pytest.raises(ScenarioError, match=r"big.json"):
        Scenario.from_file(p)
    p.write_text("[" * 20_000 + "]" * 20_000)
    with pytest.raises(ScenarioError, match=r"big.json: not a usable JSON file"):
        Scenario.from_file(p)
    p.write_text('{"start": [1, 2], "x": ' + "1" * 5000 + "}")
    with pytest.raises(ScenarioError, match=r"big.json"):
        Scenario.from_file(p)


def test_same_point_message_prints_plain_numbers():
    with pytest.raises(ScenarioError) as exc:
        make(start=np.array([10.0, 10.0]), target=np.array([10.0, 10.0]))
    assert str(exc.value) == "start and target are the same point (10.0, 10.0)"


def test_oversized_file_is_refused(tmp_path, monkeypatch):
    from pymoo_hmobbpso import scenario as mod

    monkeypatch.setattr(mod, "MAX_FILE_BYTES", 1000)
    monkeypatch.setattr(mod.read_json, "__defaults__", (1000,))
    p = make().to_file(tmp_path / "s.json")
    p.write_text(p.read_text() + " " * 2000)
    with pytest.raises(ScenarioError, match=r"s.json: scenario file is .* over the limit"):
        Scenario.from_file(p)


def test_large_polygons_load_quickly_in_linear_memory():
    import time

    n = 100_000
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    t = time.perf_counter()
    sc = make(start=(1, 1), target=(99, 1),
              obstacles=[np.c_[50 + 40 * np.cos(a), 50 + 40 * np.sin(a)]])
    assert sc.parts.n_parts > 700
    assert time.perf_counter() - t < 30  # generous: minutes before (a 74.5 GiB array)


def _star(n, r0=10.0, r1=5.0):
    """A star of n vertices at alternating radii: GEOS's simplicity check of it grows with
    n² (100,000 vertices: 10-20 s)."""
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = np.where(np.arange(n) % 2 == 0, r0, r1)
    return np.c_[50 + r * np.cos(a), 50 + r * np.sin(a)]


def test_edge_pairs_counts_edges_whose_boxes_meet():
    from pymoo_hmobbpso.importers._common import edge_pairs

    square = np.array(SQUARE, float)
    assert edge_pairs([square]) == 4  # each edge meets its two neighbours
    assert edge_pairs([square, (square - 50) * 0.2 + 50]) == 8  # a hole apart from the shell
    assert edge_pairs([square], margin=9.0) == 4  # opposite edges 20 apart: not yet
    assert edge_pairs([square], margin=10.0) == 6  # grown by half their distance, they meet
    full = edge_pairs([_star(1000)])
    assert 40_000 < full < 50_000  # about n² / 22 (45,628 here)
    assert 100 < edge_pairs([_star(1000)], limit=100) < full  # stops once past the limit
    a = np.linspace(0, 2 * np.pi, 3000, endpoint=False)
    assert edge_pairs([np.c_[np.cos(a), np.sin(a)]]) < 3 * 3000


def test_an_obstacle_too_intricate_to_check_is_refused_before_geos_sees_it(tmp_path,
                                                                             monkeypatch):
    from pymoo_hmobbpso import scenario as mod
    from pymoo_hmobbpso.importers import _common

    monkeypatch.setattr(_common, "MAX_EDGE_PAIRS", 20_000)  # a star of 1,000 has 45,628

    def geos(*args, **kwargs):
        raise AssertionError("an obstacle over the limit reached GEOS")

    with monkeypatch.context() as m:
        m.setattr(mod, "LinearRing", geos)
        m.setattr(mod, "_polygon", geos)  # where every obstacle goes to GEOS
        with pytest.raises(ScenarioError, match=r"^obstacle 1 is too intricate to check: more "
                           r"than 20,000 pairs of its 1,000 edges have overlapping bounding "
                           r"boxes, over the limit of 20,000 \(MAX_EDGE_PAIRS"):
            make(obstacles=[SQUARE, _star(1000)])
    p = tmp_path / "star.json"
    p.write_text(json.dumps({"start": [1, 1], "target": [99, 99],
                             "obstacles": [{"vertices": SQUARE, "holes": [_star(1000, 1, 0.5)
                                                                           .tolist()]}]}))
    with pytest.raises(ScenarioError, match=r"star.json: obstacle 0 is too intricate"):
        Scenario.from_file(p)  # the holes count with the outer ring
    # a limit on the pairs, not on the vertices: 3,000 vertices of a circle have 6,000
    a = np.linspace(0, 2 * np.pi, 3000, endpoint=False)
    assert make(obstacles=[np.c_[50 + 5 * np.cos(a), 50 + 5 * np.sin(a)]]).n_obstacles == 1


def test_an_obstacle_too_intricate_to_inflate_is_refused_before_geos_inflates_it(
        monkeypatch):
    """Inflating a star whose spikes are narrower than the robot examines every pair of
    edges within twice the radius of each other (20,000 vertices: minutes): refused first, and
    named; the same star loads for a point robot."""
    from pymoo_hmobbpso.importers import _common

    monkeypatch.setattr(_common, "MAX_INFLATE_PAIRS", 20_000)  # the star: 7,152; grown: 24,540
    with pytest.raises(ScenarioError, match=r"^obstacle 1 is too intricate to inflate by the "
                       r"robot radius 2: more than 20,000 pairs of its 400 edges have "
                       r"bounding boxes within 4 \(twice the radius\) of each other"):
        make(obstacles=[SQUARE, _star(400)], robot_radius=2.0)
    assert make(obstacles=[SQUARE, _star(400)], robot_radius=0.1).n_obstacles == 2
    monkeypatch.setattr(_common, "MAX_INFLATE_PAIRS", 5_000)  # below even the star's own
    assert make(obstacles=[SQUARE, _star(400)]).n_obstacles == 2  # no radius: not counted


_number = st.one_of(st.integers(-10**400, 10**400), st.floats(allow_nan=True, allow_infinity=True),
                    st.just(1e308), st.booleans(), st.none(), st.text(max_size=3))
_json = st.recursive(st.one_of(_number, st.text(max_size=5)),
                     lambda c: st.one_of(st.lists(c, max_size=4),
                                         st.dictionaries(st.text(max_size=8), c, max_size=4)),
                     max_leaves=30)


@st.composite
def scenario_documents(draw):
    d = make().to_dict()
    d["obstacles"].append({"vertices": RING, "holes": [INNER]})
    d["start"], d["target"] = [10.0, 10.0], [90.0, 10.0]
    for _ in range(draw(st.integers(1, 3))):
        key = draw(st.sampled_from(["start", "target", "bounds", "obstacles", "robot_radius",
                                    "name", "version", "description"]))
        how = draw(st.sampled_from(["value", "drop", "deep", "number"]))
        if how == "drop":
            d.pop(key, None)
        elif how == "deep":
            d[key] = draw(_json)
        elif how == "number":
            d[key] = [draw(_number), draw(_number)] if key in ("start", "target") else \
                draw(_number)
        else:
            d[key] = draw(st.one_of(_json, st.lists(st.lists(_number, max_size=3),
                                                     max_size=4)))
    text = json.dumps(d, allow_nan=True, default=str)
    cut = draw(st.sampled_from(["none", "truncate", "bytes", "nest"]))
    if cut == "truncate":
        text = text[: draw(st.integers(0, len(text)))]
    elif cut == "bytes":
        text = text.encode("utf-8") + draw(st.binary(max_size=8))
        return text
    elif cut == "nest":
        k = draw(st.integers(1, 30_000))
        text = text[:-1] + ', "x": ' + "[" * k + "]" * k + "}"
    return text.encode("utf-8")


@settings(max_examples=200, deadline=2000, suppress_health_check=[HealthCheck.too_slow])
@given(blob=scenario_documents())
def test_fuzzed_files_give_a_scenario_error_or_a_scenario(tmp_path_factory, blob):
    p = tmp_path_factory.mktemp("fuzz") / "f.json"
    p.write_bytes(blob)
    try:
        sc = Scenario.from_file(p)
    except ScenarioError as exc:
        assert "f.json" in str(exc)
    else:
        assert isinstance(sc, Scenario) and sc.parts.n_parts >= 0
