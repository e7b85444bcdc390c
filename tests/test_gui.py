"""The planner window driven headless (Agg): run, pick, move S/T, selectors, rendering."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.backend_bases import KeyEvent, MouseEvent  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from mpl_toolkits.mplot3d import proj3d  # noqa: E402

from pymoo_hmobbpso.app.gui import PlannerWindow  # noqa: E402
from pymoo_hmobbpso.plotting import HIGHLIGHT_COLOR  # noqa: E402
from pymoo_hmobbpso.scenario import Scenario  # noqa: E402

BOX = Scenario((10, 50), (90, 40), [[(40, 30), (60, 30), (60, 70), (40, 70)]], name="box")


@pytest.fixture()
def window() -> PlannerWindow:
    fig = Figure(figsize=PlannerWindow.FIGSIZE, dpi=60)
    FigureCanvasAgg(fig)
    return PlannerWindow(BOX, n_gen=10, pop_size=16, fig=fig)


def image(w: PlannerWindow) -> np.ndarray:
    w.fig.canvas.draw()
    return np.array(w.fig.canvas.buffer_rgba())[..., :3]


def highlight_pixels(img: np.ndarray, ax) -> int:
    rgb = np.array([int(HIGHLIGHT_COLOR[k:k + 2], 16) for k in (1, 3, 5)])
    h = img.shape[0]
    x0, y0, x1, y1 = (np.array(ax.get_window_extent().extents)).astype(int)
    crop = img[h - y1:h - y0, x0:x1].astype(int)
    return int(np.sum(np.all(np.abs(crop - rgb) <= 12, axis=-1)))


def test_initial_state_lists_maps_and_custom(window):
    labels = [t.get_text() for t in window.map_selector.labels]
    assert labels[:-1] == Scenario.builtin_names() and labels[-1] == "box"
    assert window.map_selector.value_selected == "box"
    assert window.X is None and window.picked is None
    with pytest.raises(ValueError, match="Run first"):
        window.pick(0)


def test_run_then_pick_shows_path_and_objectives(window):
    n = window.run()
    assert n == len(window.X) == len(window.F) >= 2
    assert window.picked == 0
    assert np.all(np.diff(window.F[:, 0]) >= 0)  # sorted by length
    _, G = window.problem.evaluate(window.X, return_values_of=["F", "G"])
    assert np.all(G <= 0)

    values = window.pick(1)
    assert values == pytest.approx(dict(zip(("length", "smoothness", "safety"), window.F[1],
                                            strict=True)))
    info = "\n".join(t.get_text() for t in window.ax_info.texts)
    assert f"{values['length']:.3f}" in info and f"{values['smoothness']:.2f}" in info
    assert f"{values['safety']:.3e}" in info
    hl = [ln for ln in window.ax_map.lines if ln.get_color() == HIGHLIGHT_COLOR]
    np.testing.assert_allclose(hl[0].get_xydata(), window.problem.waypoints(window.X[1]))
    # the front scatter has the picked point ringed
    ring = [c for c in window.ax_front.collections if hasattr(c, "_offsets3d")][-1]
    np.testing.assert_allclose(np.array(ring._offsets3d).T, window.F[[1]])
    with pytest.raises(IndexError):
        window.pick(n)


def click(window: PlannerWindow, ax, xy) -> None:
    """A left click at data point ``xy`` of ``ax`` (3-D points are projected)."""
    window.fig.canvas.draw()  # as a window would have drawn before the user clicks
    if ax.name == "3d":
        x, y, _ = proj3d.proj_transform(*xy, ax.get_proj())
        xy = (x, y)
    px, py = ax.transData.transform(xy)
    MouseEvent("button_press_event", window.fig.canvas, px, py, button=1)._process()


def test_clicking_a_front_point_or_a_path_picks_it(window):
    window.run()
    last = len(window.F) - 1
    click(window, window.ax_front, window.F[last])
    assert window.picked == last
    info = "\n".join(t.get_text() for t in window.ax_info.texts)
    assert f"path {last} of {len(window.F)}" in info
    W = window.problem.waypoints(window.X[1])
    click(window, window.ax_map, (W[4] + W[5]) / 2)  # mid-segment of path 1
    assert window.picked == 1
    click(window, window.ax_map, (95.0, 95.0))  # empty corner: no change
    assert window.picked == 1
    window._on_pick(SimpleNamespace(artist=object(), ind=np.array([0])))
    assert window.picked == 1


def test_move_start_and_target(window):
    window.run()
    assert window.move_start((15, 20)) is True
    np.testing.assert_allclose(window.scenario.start, (15, 20))
    assert window.X is None  # the old front no longer applies
    assert window.problem.scenario is window.scenario
    assert window.move_target((50, 50)) is False  # inside the block
    assert "inside obstacle 0" in window.status
    np.testing.assert_allclose(window.scenario.target, (90, 40))
    assert window.move_target((85, 80)) is True
    assert window.run() >= 1
    np.testing.assert_allclose(window.problem.waypoints(window.X)[:, -1], [[85, 80]] * len(
        window.X))


def test_click_with_held_key_moves_endpoints(window):
    canvas = window.fig.canvas
    px, py = window.ax_map.transData.transform((80.0, 15.0))
    KeyEvent("key_press_event", canvas, "t", px, py)._process()
    MouseEvent("button_press_event", canvas, px, py, button=1)._process()
    KeyEvent("key_release_event", canvas, "t", px, py)._process()
    np.testing.assert_allclose(window.scenario.target, (80, 15), atol=0.5)
    px, py = window.ax_map.transData.transform((20.0, 80.0))
    KeyEvent("key_press_event", canvas, "s", px, py)._process()
    MouseEvent("button_press_event", canvas, px, py, button=1)._process()
    KeyEvent("key_release_event", canvas, "s", px, py)._process()
    np.testing.assert_allclose(window.scenario.start, (20, 80), atol=0.5)
    # without a key held a click moves nothing
    px, py = window.ax_map.transData.transform((30.0, 10.0))
    MouseEvent("button_press_event", canvas, px, py, button=1)._process()
    np.testing.assert_allclose(window.scenario.start, (20, 80), atol=0.5)


def test_selectors_and_generations_box(window):
    window.algorithm_selector.set_active(4)
    assert window.algorithm == "nsga2"
    window.variant_selector.set_active(2)
    assert window.variant == "current-to-best/1"
    window.gen_box.set_val("25")
    assert window.n_gen == 25
    window.gen_box.set_val("many")
    assert window.n_gen == 25 and "integer" in window.status
    assert window.run() >= 1  # NSGA-II ignores the variant
    assert "NSGA-II, 25 generations" in window.ax_map.get_title()
    k = Scenario.builtin_names().index("paper-exp2")
    window.map_selector.set_active(k)
    assert window.scenario.name == "paper-exp2" and window.X is None
    window.map_selector.set_active(len(Scenario.builtin_names()))
    assert window.scenario == BOX


def test_no_path_is_reported(window):
    window.set_scenario("walled-off")
    window.set_generations(2)
    assert window.run() == 0
    assert window.X is None and "no collision-free path" in window.status


def test_render_is_not_blank_and_shows_the_highlight(window):
    before = image(window)
    window.run()
    window.pick(1)
    after = image(window)
    white = np.all(after >= 250, axis=-1).mean()
    assert white < 0.9
    assert len(np.unique(after.reshape(-1, 3), axis=0)) > 200
    assert highlight_pixels(after, window.ax_map) > 50
    assert highlight_pixels(after, window.ax_front) > 5
    assert highlight_pixels(before, window.ax_map) == 0
    assert not np.array_equal(before, after)


def test_reference_paths_toggle(window):
    def dashed() -> int:
        return len([ln for ln in window.ax_map.lines if ln.get_linestyle() in ("--", ":")
                    and ln.get_label().startswith(("shortest", "safest", "true"))])

    assert dashed() == 0
    window.set_reference(True)
    assert window.show_reference and window.reference_box.get_status() == [True]
    assert dashed() == 3
    window.run()  # still drawn with a front
    assert dashed() == 3
    window.reference_box.set_active(0)  # a click on the box
    assert not window.show_reference and dashed() == 0
    window.set_reference(True)
    window.move_target((85, 80))  # recomputed for the new endpoints
    ends = [ln.get_xydata()[-1] for ln in window.ax_map.lines
            if ln.get_label().startswith("shortest")]
    np.testing.assert_allclose(ends[0], (85, 80))


def test_info_panel_measures_the_clearance():
    # alpha = 1e4: the safety degree underflows to 0, -ln(safety) would read "inf"
    fig = Figure(figsize=PlannerWindow.FIGSIZE, dpi=60)
    FigureCanvasAgg(fig)
    w = PlannerWindow(BOX, n_gen=10, pop_size=16, alpha=1e4, fig=fig)
    assert w.run() >= 1
    _, d = w.problem.collisions_and_clearance(w.X)
    k = int(np.argmax(d))
    assert w.pick(k)["safety"] == 0.0 < d[k]
    info = "\n".join(t.get_text() for t in w.ax_info.texts)
    assert f"(clearance {d[k]:.3f})" in info and "inf" not in info
