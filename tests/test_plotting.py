"""Plotting helpers: what they draw, on which Axes, and that the result renders."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402

from pymoo_hmobbpso.plotting import (  # noqa: E402
    HIGHLIGHT_COLOR,
    objective_column,
    plot_front,
    plot_paths,
    plot_reference_paths,
    plot_scenario,
    reference_paths,
)
from pymoo_hmobbpso.problem import PathPlanning  # noqa: E402
from pymoo_hmobbpso.scenario import Scenario  # noqa: E402

OBSTACLES = [[(40, 30), (60, 30), (60, 70), (40, 70)], [(20, 70), (30, 90), (10, 85)]]


@pytest.fixture()
def scenario() -> Scenario:
    return Scenario((10, 50), (90, 40), OBSTACLES, name="box")


@pytest.fixture()
def problem(scenario) -> PathPlanning:
    return PathPlanning(scenario, n_lines=5)


@pytest.fixture()
def X(problem) -> np.ndarray:
    rng = np.random.default_rng(0)
    return rng.uniform(problem.xl, problem.xu, size=(7, problem.n_var))


def rendered(fig: Figure) -> np.ndarray:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3]


def has_colour(img: np.ndarray, hex_colour: str, tol: int = 12) -> bool:
    rgb = np.array([int(hex_colour[k:k + 2], 16) for k in (1, 3, 5)])
    return bool(np.any(np.all(np.abs(img.astype(int) - rgb) <= tol, axis=-1)))


def test_plot_scenario_draws_obstacles_start_target(scenario):
    fig = Figure()
    ax = fig.add_subplot()
    assert plot_scenario(scenario, ax=ax) is ax
    polys = [p for p in ax.patches if isinstance(p, PolygonPatch)]
    assert len(polys) == scenario.n_obstacles
    for patch, verts in zip(polys, scenario.obstacles, strict=True):
        np.testing.assert_allclose(patch.get_xy()[:len(verts)], verts)
    markers = {tuple(np.round(ln.get_xydata()[0], 6)) for ln in ax.lines
               if ln.get_marker() not in ("None", "", None)}
    assert (10.0, 50.0) in markers and (90.0, 40.0) in markers
    assert [t.get_text() for t in ax.texts] == ["S", "T"]
    assert ax.get_title() == "box"
    assert not ax.collections  # no encoding lines unless asked
    assert not [ln for ln in ax.lines if ln.get_linestyle() == "--"]  # no inflated outline


def test_plot_scenario_inflated_outlines_and_lines(scenario):
    sc = scenario.with_radius(3.0)
    ax = plot_scenario(sc, ax=Figure().add_subplot(), lines=True,
                       problem=PathPlanning(sc, n_lines=4))
    dashed = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
    assert len(dashed) == sc.n_obstacles
    for ln, poly in zip(dashed, sc.effective_polygons, strict=True):
        np.testing.assert_allclose(ln.get_xydata(), np.asarray(poly.exterior.coords))
    (lines,) = ax.collections
    segs = lines.get_segments()
    assert len(segs) == 4
    # each encoding line is perpendicular to ST and spans the workspace
    st = sc.target - sc.start
    for seg in segs:
        d = seg[1] - seg[0]
        assert abs(np.dot(d, st)) < 1e-9 * np.linalg.norm(st) * np.linalg.norm(d)
        for p in seg:
            x0, y0, x1, y1 = sc.bounds
            on_border = np.isclose(p[0], [x0, x1]).any() or np.isclose(p[1], [y0, y1]).any()
            assert on_border


def test_plot_paths_colours_by_objective(problem, X):
    fig = Figure()
    ax = fig.add_subplot()
    F = problem.evaluate(X, return_values_of=["F"])
    assert plot_paths(problem, X, F, color_by="safety", ax=ax) is ax
    paths = [c for c in ax.collections if isinstance(c, LineCollection)
             and c.get_array() is not None]
    (coll,) = paths
    assert len(coll.get_segments()) == len(X)
    np.testing.assert_allclose(coll.get_array(), F[:, 2])
    np.testing.assert_allclose(coll.get_segments()[3], problem.waypoints(X[3]))
    assert len(fig.axes) == 2  # the map and its colour bar
    assert fig.axes[1].get_ylabel() == "safety degree"


def test_plot_paths_shared_colour_scale(problem, X):
    fig = Figure()
    plot_paths(problem, X, color_by="length", ax=fig.add_subplot(), clim=(50.0, 300.0))
    (coll,) = [c for c in fig.axes[0].collections if c.get_array() is not None]
    assert (coll.norm.vmin, coll.norm.vmax) == (50.0, 300.0)


def test_plot_paths_evaluates_when_f_is_missing(problem, X):
    ax = plot_paths(problem, X, color_by="smoothness", ax=Figure().add_subplot())
    (coll,) = [c for c in ax.collections if c.get_array() is not None]
    np.testing.assert_allclose(coll.get_array(), problem.smoothness(X))
    assert ax.figure.axes[1].get_ylabel() == "smoothness (°)"


def test_plot_paths_single_colour_highlight_and_empty(problem, X):
    fig = Figure()
    ax = plot_paths(problem, X, color_by=None, ax=fig.add_subplot(), highlight=2)
    assert len(fig.axes) == 1  # no colour bar
    hl = [ln for ln in ax.lines if ln.get_color() == HIGHLIGHT_COLOR]
    assert len(hl) == 1
    np.testing.assert_allclose(hl[0].get_xydata(), problem.waypoints(X[2]))
    ax2 = plot_paths(problem, None, ax=Figure().add_subplot())
    assert not ax2.collections
    with pytest.raises(ValueError, match="color_by"):
        plot_paths(problem, X, color_by="speed", ax=Figure().add_subplot())


def test_objective_column():
    assert [objective_column(k) for k in ("length", "smoothness", "safety", 1)] == [0, 1, 2, 1]
    with pytest.raises(ValueError):
        objective_column("cost")


def test_plot_front_3d_with_pick():
    F = np.array([[100.0, 30.0, 0.2], [110.0, 20.0, 0.1], [120.0, 10.0, 0.05]])
    fig = Figure()
    ax = fig.add_subplot(projection="3d")
    assert plot_front(F, picked=1, ax=ax) is ax
    points, ring = [c for c in ax.collections if hasattr(c, "_offsets3d")]
    np.testing.assert_allclose(np.array(points._offsets3d).T, F)
    np.testing.assert_allclose(np.array(ring._offsets3d).T, F[[1]])
    assert ax.get_xlabel() == "length" and ax.get_zlabel() == "safety degree"
    img = rendered(fig)
    assert has_colour(img, HIGHLIGHT_COLOR)


def test_plot_front_needs_3d_axes_and_accepts_two_objectives():
    F3 = np.ones((2, 3))
    with pytest.raises(ValueError, match="3-D"):
        plot_front(F3, ax=Figure().add_subplot())
    F2 = np.array([[1.0, 4.0], [2.0, 3.0], [3.0, 1.0]])
    ax = plot_front(F2, picked=0, ax=Figure().add_subplot())
    np.testing.assert_allclose(ax.collections[0].get_offsets(), F2)
    assert ax.get_xlabel() == "f1"
    with pytest.raises(ValueError, match="2 or 3"):
        plot_front(np.ones((2, 4)), ax=Figure().add_subplot())


def test_new_figure_when_no_axes(problem, X):
    import matplotlib.pyplot as plt

    try:
        ax = plot_scenario(problem.scenario)
        assert ax.figure in [plt.figure(n) for n in plt.get_fignums()]
        ax3 = plot_front(problem.evaluate(X, return_values_of=["F"]))
        assert ax3.name == "3d"
    finally:
        plt.close("all")


def test_paths_render_with_colours(problem, X):
    fig = Figure(figsize=(5, 5))
    plot_paths(problem, X, ax=fig.add_subplot(), highlight=0)
    img = rendered(fig)
    assert has_colour(img, HIGHLIGHT_COLOR)
    assert has_colour(img, "#9a9a9a")  # obstacle fill
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 100  # colour map, not a blank canvas


def test_reference_paths_are_drawn_as_computed(problem):
    refs = reference_paths(problem)
    assert set(refs) == {"shortest", "safest", "true-shortest"}
    assert refs["true-shortest"].length <= refs["shortest"].length + 1e-9
    fig = Figure()
    ax = plot_reference_paths(problem, ax=fig.add_subplot(), paths=refs)
    dashed = {ln.get_label().split(" (")[0]: ln for ln in ax.lines
              if ln.get_linestyle() in ("--", ":")}
    for name, label in (("shortest", "shortest encoded path"), ("safest", "safest encoded path"),
                        ("true-shortest", "true shortest path")):
        np.testing.assert_allclose(dashed[label].get_xydata(), refs[name].waypoints)
    assert len(ax.get_legend().get_texts()) == 3
    with pytest.raises(ValueError, match="unknown reference"):
        reference_paths(problem, which=("fastest",))


def test_no_reference_path_on_a_closed_map():
    problem = PathPlanning(Scenario.builtin("walled-off"))
    assert reference_paths(problem) == {}
    ax = plot_reference_paths(problem, ax=Figure().add_subplot(), paths={})
    assert ax.get_legend() is None
