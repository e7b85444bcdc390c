"""The built-in maps in ``problems/``: files, geometry and what makes each map useful.

Every feasible map carries, below, one explicit decision vector (n_lines = 8) per
corridor. The tests check that each is collision-free with a margin, that the corridors
are pairwise distinct routes (the closed loop "route A, then route B backwards" winds
around an obstacle), that the straight segment S-T is blocked, and that the special
features (traps, pocket, gap, enclosure) are what the documentation says.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon, box

from pymoo_hmobbpso import PathPlanning, Scenario

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"

PAPER_MAPS = ("paper-exp1", "paper-exp2")
FEASIBLE_MAPS = PAPER_MAPS + ("narrow-passage", "cluttered", "nonconvex")
ALL_MAPS = FEASIBLE_MAPS + ("walled-off",)

MIN_CLEARANCE = 0.5

#: One decision vector (y' of the waypoints on the 8 lines) per corridor and map.
CORRIDORS: dict[str, dict[str, list[float]]] = {
    "paper-exp1": {
        "upper": [5.06, 8.92, 8.86, 9.21, 9.55, 9.91, 9.35, 4.58],
        "lower": [-4.17, -8.17, -8.46, -7.55, -6.94, -6.3, -5.7, -3.46],
        "upper-lower": [5.06, 8.92, 4.95, -9.23, -8.07, -6.86, -5.7, -3.46],
        "lower-upper": [-4.58, -9.27, -5.11, 5.3, 7.05, 8.79, 9.57, 4.98],
        "top": [13.87, 27.88, 28.88, 29.88, 30.93, 26.67, 17.95, 8.99],
        "bottom": [-6.68, -13.62, -22.25, -31.02, -32.48, -30.88, -28.75, -21.53],
    },
    "paper-exp2": {
        "above-both": [5.95, 11.47, 12.32, 12.48, 11.98, 11.47, 11.31, 9.46],
        "below-both": [-5.61, -11.14, -12.86, -12.65, -13.15, -13.65, -14.15, -12.14],
        "above-below": [5.95, 11.47, 12.32, 12.48, 4.94, -13.15, -14.15, -12.14],
        "below-above": [-5.61, -11.14, -12.86, -13.15, -4.61, 10.47, 11.31, 9.46],
        "far-top": [14.99, 30.07, 34.1, 34.59, 34.59, 35.09, 35.14, 32.08],
        "far-bottom": [-17.17, -32.75, -37.88, -38.27, -38.78, -39.28, -39.88, -35.76],
    },
    "narrow-passage": {
        "gap": [0.85, 1.48, 2.1, 2.54, 2.61, 1.94, 1.05, 0.66],
        "top": [17.52, 30.77, 35.93, 41.44, 42.61, 37.29, 32.36, 27.43],
        "bottom": [-23.39, -32.36, -38.81, -42.91, -39.28, -19.27, -11.58, -5.9],
    },
    "cluttered": {
        "above-5-above-10": [7.21, 6.48, 5.94, 5.38, 4.84, 4.3, -2.31, -3.17],
        "below-5-below-10": [-12.88, -9.21, -8.51, -10.01, -11.46, -10.16, -6.85, -3.41],
        "above-5-below-10": [7.21, 6.48, 5.94, 4.5, -10.65, -11.3, -6.09, -3.17],
        "below-5-above-10": [-12.88, -8.48, -10.26, -8.38, 4.3, 4.3, -2.31, -3.17],
        "wide-top": [7.21, 7.94, 16.37, 25.91, 25.98, 12.4, 9.42, 9.17],
        "wide-bottom": [-12.88, -20.52, -23.74, -25.54, -39.05, -40.12, -35.23, -17.68],
    },
    "nonconvex": {
        "above": [6.74, 13.23, 20.21, 22.67, 23.2, 21.55, 14.44, 7.34],
        "below": [-6.84, -13.94, -21.04, -23.11, -22.1, -21.22, -15.24, -7.75],
        "over-the-L": [6.74, 13.73, 20.71, 27.7, 34.76, 41.67, 45.64, 43.74],
    },
}

#: A detour on the narrow-passage map that keeps well away from every obstacle.
NARROW_SAFE_DETOUR = [23.58, 35.31, 39.97, 44.37, 45.61, 42.34, 39.43, 36.52]

#: Obstacle indices of the pieces of each trap of paper-exp2 (arm, back wall, arm).
EXP2_TRAPS = {"trap 1": (0, 1, 2), "trap 2": (3, 4, 5)}


@pytest.fixture(scope="module")
def maps() -> dict[str, Scenario]:
    return {name: Scenario.builtin(name) for name in ALL_MAPS}


@pytest.fixture(scope="module")
def problems(maps) -> dict[str, PathPlanning]:
    return {name: PathPlanning(sc, n_lines=8) for name, sc in maps.items()}


def _evaluate(problem: PathPlanning, X) -> tuple[np.ndarray, np.ndarray]:
    out = problem.evaluate(np.atleast_2d(np.asarray(X, dtype=float)), return_as_dictionary=True)
    return out["F"], out["G"][:, 0]


def _winding_number(loop: np.ndarray, p: Point) -> int:
    """Winding number of the closed polyline ``loop`` (first point not repeated) around p."""
    d = loop - np.array([p.x, p.y])
    a = np.arctan2(d[:, 1], d[:, 0])
    turn = np.diff(np.append(a, a[0]))
    turn = (turn + np.pi) % (2 * np.pi) - np.pi
    return int(round(turn.sum() / (2 * np.pi)))


def _obstacles_between(problem: PathPlanning, xa, xb) -> list[int]:
    """Obstacles around which route A followed by route B reversed winds (non-zero)."""
    wa = problem.waypoints(np.asarray(xa, dtype=float))
    wb = problem.waypoints(np.asarray(xb, dtype=float))
    loop = np.vstack([wa, wb[::-1][1:-1]])  # S ... T (A), then back to S along B
    return [k for k, poly in enumerate(problem.scenario.polygons)
            if _winding_number(loop, poly.representative_point()) != 0]


def _pocket(u: Polygon) -> Polygon:
    """The largest part of convex hull minus the shape: the pocket of a U."""
    rest = u.convex_hull.difference(u)
    parts = list(getattr(rest, "geoms", [rest]))
    return max(parts, key=lambda g: g.area)


def _ray(p: Point, angle: float, length: float = 200.0) -> LineString:
    return LineString([(p.x, p.y), (p.x + length * math.cos(angle),
                                    p.y + length * math.sin(angle))])


def _fan_toward(p: Point, q: np.ndarray, n: int = 179) -> list[LineString]:
    """Rays from p in every direction within +-89 degrees of the direction p -> q."""
    base = math.atan2(q[1] - p.y, q[0] - p.x)
    return [_ray(p, base + math.radians(a)) for a in np.linspace(-89.0, 89.0, n)]


# ---------------------------------------------------------------------- files
def test_every_map_is_a_builtin():
    assert set(ALL_MAPS) <= set(Scenario.builtin_names())


@pytest.mark.parametrize("name", ALL_MAPS)
def test_file_is_the_documented_format_and_round_trips(name, maps, tmp_path):
    path = PROBLEMS / f"{name}.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data["format"] == "pymoo-hmobbpso-scenario"
    assert data["name"] == name
    assert data["bounds"] == [0.0, 0.0, 100.0, 100.0]
    assert data["robot_radius"] == 0.0
    assert data["description"]
    sc = Scenario.from_file(path)
    assert sc == maps[name]
    assert sc.to_dict() == data  # the file holds nothing the model drops or changes
    again = Scenario.from_file(sc.to_file(tmp_path / f"{name}.json"))
    assert again == sc
    assert json.loads((tmp_path / f"{name}.json").read_text(encoding="utf-8")) == data


@pytest.mark.parametrize("name", PAPER_MAPS)
def test_paper_maps_say_they_are_reconstructions(name, maps):
    assert "reconstruction" in maps[name].description


# ---------------------------------------------------------------------- paper maps
def test_paper_endpoints_are_the_published_ones(maps):
    e1, e2 = maps["paper-exp1"], maps["paper-exp2"]
    assert e1.start.tolist() == [10.311, 68.857] and e1.target.tolist() == [90.593, 29.846]
    assert e2.start.tolist() == [10.155, 59.883] and e2.target.tolist() == [90.437, 59.883]


@pytest.mark.parametrize("name", PAPER_MAPS)
def test_paper_maps_have_twelve_varied_convex_obstacles(name, maps):
    sc = maps[name]
    assert sc.n_obstacles == 12
    assert sc.parts.n_parts == 12  # every obstacle convex: no decomposition needed
    sizes = []
    for poly, verts in zip(sc.polygons, sc.obstacles, strict=True):
        assert 4 <= len(verts) <= 8
        assert poly.convex_hull.area == pytest.approx(poly.area, rel=1e-9)
        x0, y0, x1, y1 = poly.bounds
        sizes.append(max(x1 - x0, y1 - y0))
    assert 5.0 <= min(sizes) and max(sizes) <= 25.0
    assert len({len(v) for v in sc.obstacles}) >= 3  # not all the same kind of polygon
    # spread over the workspace: obstacles in every quadrant around the centre
    quadrants = {(p.centroid.x > 50, p.centroid.y > 50) for p in sc.polygons}
    assert len(quadrants) == 4


@pytest.mark.parametrize("trap", sorted(EXP2_TRAPS))
def test_exp2_traps_are_dead_ends_opening_toward_the_start(trap, maps):
    sc = maps["paper-exp2"]
    pieces = [sc.polygons[k] for k in EXP2_TRAPS[trap]]
    for a, b in zip(pieces, pieces[1:], strict=False):  # arm-wall and wall-arm overlap: no crack
        assert a.intersection(b).area > 1.0
    u = shapely.union_all(pieces)
    assert u.geom_type == "Polygon" and not u.interiors
    pocket = _pocket(u)
    assert pocket.area > 100.0  # a real pocket a path can run into
    st = LineString([sc.start, sc.target])
    assert st.intersection(pocket).length > 10.0  # on the direct route
    p = pocket.representative_point()
    # every straight move from inside the pocket toward T ends on the U ...
    assert all(ray.intersects(u) for ray in _fan_toward(p, sc.target))
    # ... while the way back toward S leaves through the opening
    assert not LineString([(p.x, p.y), sc.start]).intersects(u)


def test_exp2_direct_route_runs_into_the_first_trap(maps):
    sc = maps["paper-exp2"]
    st = LineString([sc.start, sc.target])
    entry = {k: min(st.project(Point(c)) for c in poly.intersection(st).coords)
             for k, poly in enumerate(sc.polygons) if poly.intersects(st)}
    assert min(entry, key=entry.get) == 1  # the back wall of trap 1, reached from its pocket
    assert set(entry) == {1, 4}  # the back walls of both traps, nothing else


# ---------------------------------------------------------------------- all maps
@pytest.mark.parametrize("name", ALL_MAPS)
def test_straight_segment_is_blocked(name, maps, problems):
    sc = maps[name]
    st = LineString([sc.start, sc.target])
    assert any(poly.intersects(st) for poly in sc.polygons)
    _, G = _evaluate(problems[name], np.zeros(8))  # the encoding's straight path
    assert G[0] > 0


@pytest.mark.parametrize("name", FEASIBLE_MAPS)
def test_corridor_vectors_are_collision_free_with_margin(name, problems):
    pb = problems[name]
    X = np.array(list(CORRIDORS[name].values()))
    assert np.all((pb.xl <= X) & (X <= pb.xu))
    F, G = _evaluate(pb, X)
    assert np.all(G == 0)
    assert np.all(F[:, 2] <= math.exp(-MIN_CLEARANCE))
    # independent check with shapely on the same waypoints
    obstacles = shapely.union_all(pb.scenario.polygons)
    for w in pb.waypoints(X):
        assert LineString(w).distance(obstacles) >= MIN_CLEARANCE


@pytest.mark.parametrize("name", FEASIBLE_MAPS)
def test_corridors_are_pairwise_distinct_routes(name, problems):
    routes = CORRIDORS[name]
    assert len(routes) >= 3
    keys = sorted(routes)
    for i, a in enumerate(keys):
        for b in keys[i + 1:]:
            assert _obstacles_between(problems[name], routes[a], routes[b]), (a, b)


def test_winding_check_sees_no_obstacle_between_a_route_and_itself(problems):
    pb = problems["paper-exp1"]
    x = np.array(CORRIDORS["paper-exp1"]["upper"])
    assert _obstacles_between(pb, x, x + 0.3) == []
    assert _obstacles_between(pb, x, CORRIDORS["paper-exp1"]["lower"]) == [0, 1, 2]


@pytest.mark.parametrize("name", ALL_MAPS)
def test_cheap_random_search(name, problems):
    pb = problems[name]
    rng = np.random.default_rng(20240)
    X = pb.xl + rng.random((20_000, pb.n_var)) * (pb.xu - pb.xl)
    _, G = _evaluate(pb, X)
    n_feasible = int((G == 0).sum())
    if name == "walled-off":
        assert n_feasible == 0
    else:
        assert 0 < n_feasible < 0.01 * len(X)  # solvable, but not by almost any path


# ---------------------------------------------------------------------- own maps
def test_narrow_passage_is_short_and_tight_the_detours_long_and_safe(maps, problems):
    sc, pb = maps["narrow-passage"], problems["narrow-passage"]
    gap = sc.polygons[0].distance(sc.polygons[1])
    assert 2.0 <= gap <= 3.0
    routes = CORRIDORS["narrow-passage"]
    F, G = _evaluate(pb, [routes["gap"], routes["top"], routes["bottom"], NARROW_SAFE_DETOUR])
    assert np.all(G == 0)
    length, clearance = F[:, 0], -np.log(F[:, 2])
    assert length[0] < 1.01 * sc.distance_st
    assert np.all(length[1:] > 1.4 * length[0])
    assert clearance[0] <= gap / 2  # through the gap nothing can be safer than this
    assert clearance[3] > 3.0 * gap / 2  # the detour can keep three times as far away


def test_cluttered_has_many_disjoint_obstacles(maps):
    sc = maps["cluttered"]
    assert sc.n_obstacles >= 15
    polys = sc.polygons
    gaps = [polys[i].distance(polys[j]) for i in range(len(polys)) for j in range(i)]
    assert min(gaps) > 2.0  # every pair leaves a corridor
    assert sum(LineString([sc.start, sc.target]).intersects(p) for p in polys) >= 3
    assert len(CORRIDORS["cluttered"]) >= 5


def test_nonconvex_pocket_faces_the_start_on_the_direct_route(maps):
    sc = maps["nonconvex"]
    u = sc.polygons[0]
    assert u.area < 0.8 * u.convex_hull.area  # really non-convex: a U
    assert len(sc.obstacles[0]) == 8  # given as one polygon ...
    assert int((sc.parts.owner == 0).sum()) >= 2  # ... split into convex parts internally
    assert sc.polygons[1].area < 0.8 * sc.polygons[1].convex_hull.area  # the L
    pocket = _pocket(u)
    assert pocket.area > 200.0
    assert LineString([sc.start, sc.target]).intersection(pocket).length > 10.0
    p = pocket.representative_point()
    assert all(ray.intersects(u) for ray in _fan_toward(p, sc.target))
    assert not LineString([(p.x, p.y), sc.start]).intersects(u)


def test_walled_off_target_is_enclosed(maps):
    sc = maps["walled-off"]
    free = box(*sc.bounds).difference(shapely.union_all(sc.polygons))
    components = list(getattr(free, "geoms", [free]))
    (s_comp,) = [c for c in components if c.contains(Point(sc.start))]
    (t_comp,) = [c for c in components if c.contains(Point(sc.target))]
    assert not s_comp.equals(t_comp)
    assert s_comp.distance(t_comp) > 0  # separated by obstacle area, not only touching
    assert sc.parts.n_parts == sc.n_obstacles  # the ring is made of convex pieces
