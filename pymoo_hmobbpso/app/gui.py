"""The interactive planner window (``hmobbpso gui``), built on matplotlib widgets.

The window shows the map with the front's paths, the front as a 3-D scatter, selectors
for the map, the algorithm and the DE variant, a generations box and a Run button.
Clicking a front point (or a path) highlights that path and shows its three objective
values; holding ``s`` or ``t`` and clicking the map moves the start or the target.

All logic lives in plain methods (:meth:`PlannerWindow.run`, :meth:`~PlannerWindow.pick`,
:meth:`~PlannerWindow.move_start`, :meth:`~PlannerWindow.move_target`, ...); the widget
and mouse callbacks only call them, so the window can be driven and rendered headless::

    from matplotlib.figure import Figure
    w = PlannerWindow("paper-exp1", n_gen=50, fig=Figure(figsize=PlannerWindow.FIGSIZE))
    w.run(); w.pick(0); w.fig.savefig("window.png")
"""

from __future__ import annotations

from typing import Any

import matplotlib
import numpy as np
from matplotlib.backend_bases import FigureCanvasBase
from matplotlib.figure import Figure
from matplotlib.widgets import Button, CheckButtons, RadioButtons, TextBox

from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.optimise import optimise
from pymoo_hmobbpso.plotting import (
    HIGHLIGHT_COLOR,
    plot_front,
    plot_paths,
    plot_reference_paths,
    plot_scenario,
    reference_paths,
)
from pymoo_hmobbpso.problem import PathPlanning
from pymoo_hmobbpso.registry import (
    ALGORITHMS,
    DISPLAY_NAMES,
    VARIANTS,
    check_algorithm,
    display_name,
    uses_variant,
)
from pymoo_hmobbpso.scenario import Scenario, ScenarioError

__all__ = ["PlannerWindow"]

HINT = ("click a front point or a path to see it;\n"
        "hold s or t and click the map to move S or T")


class PlannerWindow:
    """The planner window; every user action is also a method.

    Parameters
    ----------
    scenario
        A :class:`~pymoo_hmobbpso.Scenario`, a built-in name or a file; the first of
        ``paper-exp1`` and the built-in maps when None.
    algorithm, variant
        Initial selections (registry names; the variant applies to the swarms).
    n_gen, pop_size, seed, n_lines, alpha
        Settings of each run.
    reference
        Start with the exact reference paths shown (see :meth:`set_reference`).
    fig
        The figure to build in (a pyplot figure when None); pass a
        ``matplotlib.figure.Figure`` to render without a display.
    """

    FIGSIZE = (14.0, 8.0)

    def __init__(self, scenario: Scenario | str | None = None, algorithm: str = "hmobbpso",
                 variant: str = "rand/1", n_gen: int = 100, pop_size: int = 50, seed: int = 1,
                 n_lines: int = 8, alpha: float = 1.0, reference: bool = False,
                 fig: Figure | None = None) -> None:
        algorithm = check_algorithm(algorithm)
        if variant not in VARIANTS:
            raise HMOBBPSOError(f"unknown DE variant {variant!r}; known: {', '.join(VARIANTS)}")
        self.algorithm = algorithm
        self.variant = variant
        self.n_gen = self._check_n_gen(n_gen)
        self.pop_size = int(pop_size)
        self.seed = int(seed)
        self.n_lines = int(n_lines)
        self.alpha = float(alpha)
        self.scenario = self._resolve(scenario)
        self.problem = PathPlanning(self.scenario, n_lines=self.n_lines, alpha=self.alpha)
        self.X: np.ndarray | None = None
        self.F: np.ndarray | None = None
        self.picked: int | None = None
        self.status = HINT
        self.run_title = ""
        self._held_key: str | None = None
        self._busy = False
        self._front_artist: Any = None
        self._paths_artist: Any = None
        self.show_reference = False
        self._references: dict[str, Any] | None = None

        if fig is None:
            import matplotlib.pyplot as plt

            fig = plt.figure(figsize=self.FIGSIZE)
        self.fig = fig
        self._build_layout()
        self._connect()
        if reference:
            self.set_reference(True)
        else:
            self.redraw()

    # ------------------------------------------------------------------ setup
    @staticmethod
    def _check_n_gen(n_gen: Any) -> int:
        try:
            n = int(n_gen)
        except (TypeError, ValueError):
            raise HMOBBPSOError(f"generations must be an integer >= 1, got {n_gen!r}") from None
        if n < 1 or n != float(n_gen):
            raise HMOBBPSOError(f"generations must be an integer >= 1, got {n_gen!r}")
        return n

    @staticmethod
    def _resolve(scenario: Scenario | str | None) -> Scenario:
        if isinstance(scenario, Scenario):
            return scenario
        if scenario is not None:
            return Scenario.load(scenario)
        names = Scenario.builtin_names()
        if not names:
            raise ScenarioError("no scenario given and no built-in maps installed")
        return Scenario.builtin("paper-exp1" if "paper-exp1" in names else names[0])

    def _map_labels(self) -> list[str]:
        names = Scenario.builtin_names()
        own = self.scenario.name or "custom"
        return names if own in names else [*names, own]

    def _build_layout(self) -> None:
        fig = self.fig
        self.ax_map = fig.add_axes((0.19, 0.07, 0.42, 0.86))
        self.cax = fig.add_axes((0.615, 0.17, 0.01, 0.66))
        self.ax_front = fig.add_axes((0.675, 0.31, 0.31, 0.66), projection="3d")
        self.ax_info = fig.add_axes((0.685, 0.02, 0.31, 0.28))
        self.ax_info.set_axis_off()

        self._custom: dict[str, Scenario] = {}
        labels = self._map_labels()
        if self.scenario.name not in Scenario.builtin_names():
            self._custom[labels[-1]] = self.scenario
        n = len(labels)
        h_maps = min(0.04 * n + 0.03, 0.34)
        top = 0.97
        ax = fig.add_axes((0.01, top - h_maps, 0.14, h_maps))
        ax.set_title("map", fontsize=9, loc="left")
        active = labels.index(self.scenario.name) if self.scenario.name in labels else 0
        self.map_selector = RadioButtons(ax, labels, active=active)
        top -= h_maps + 0.04
        ax = fig.add_axes((0.01, top - 0.2, 0.14, 0.2))
        ax.set_title("algorithm", fontsize=9, loc="left")
        self.algorithm_selector = RadioButtons(
            ax, [DISPLAY_NAMES.get(a, a) for a in ALGORITHMS], active=ALGORITHMS.index(
                self.algorithm))
        top -= 0.2 + 0.04
        ax = fig.add_axes((0.01, top - 0.13, 0.14, 0.13))
        ax.set_title("DE variant (swarms)", fontsize=9, loc="left")
        self.variant_selector = RadioButtons(ax, list(VARIANTS),
                                             active=VARIANTS.index(self.variant))
        self.reference_box = CheckButtons(fig.add_axes((0.01, top - 0.2, 0.14, 0.05)),
                                          ["exact reference paths"], [False])
        self.gen_box = TextBox(fig.add_axes((0.08, 0.12, 0.07, 0.05)), "generations ",
                               initial=str(self.n_gen))
        self.run_button = Button(fig.add_axes((0.01, 0.03, 0.14, 0.07)), "Run",
                                 color="#cfe8cf", hovercolor="#9fd39f")

    def _connect(self) -> None:
        self.map_selector.on_clicked(self._on_map)
        self.algorithm_selector.on_clicked(self._on_algorithm)
        self.variant_selector.on_clicked(self.set_variant)
        self.gen_box.on_submit(self._on_generations)
        self.reference_box.on_clicked(self._on_reference_box)
        self.run_button.on_clicked(lambda _event: self.run())
        canvas = self.fig.canvas
        canvas.mpl_connect("pick_event", self._on_pick)
        canvas.mpl_connect("button_press_event", self._on_click)
        canvas.mpl_connect("key_press_event", self._on_key_press)
        canvas.mpl_connect("key_release_event", self._on_key_release)

    # ------------------------------------------------------------------ actions
    def set_scenario(self, scenario: Scenario | str) -> None:
        """Switch the map (clears the result)."""
        if isinstance(scenario, str) and scenario in self._custom:
            scenario = self._custom[scenario]
        self.scenario = self._resolve(scenario)
        self._reset(f"map {self.scenario.name or 'custom'}; press Run")

    def set_algorithm(self, name: str) -> None:
        """Select the algorithm by registry name (``hmobbpso``, ..., ``nsga2``)."""
        name = check_algorithm(name)
        self.algorithm = name
        self._set_status(f"algorithm {DISPLAY_NAMES.get(name, name)}; press Run")

    def set_variant(self, variant: str) -> None:
        """Select the DE variant of the swarms."""
        if variant not in VARIANTS:
            raise HMOBBPSOError(f"unknown DE variant {variant!r}; known: {', '.join(VARIANTS)}")
        self.variant = variant
        self._set_status(f"DE variant {variant}; press Run")

    def set_reference(self, on: bool) -> None:
        """Show or hide the exact shortest and safest encoded paths and the true shortest."""
        if self.reference_box.get_status()[0] != bool(on):
            self.reference_box.set_active(0)  # ticks the box, which calls _on_reference_box
        else:
            self._on_reference_box()

    def set_generations(self, n_gen: int) -> None:
        """Set the number of generations of the next run."""
        self.n_gen = self._check_n_gen(n_gen)

    def run(self) -> int:
        """Optimise with the current selections; returns the number of front paths."""
        if self._busy:
            return 0 if self.X is None else len(self.X)
        self._busy = True
        variant = self.variant if uses_variant(self.algorithm) else None
        name = display_name(self.algorithm, variant)
        self._set_status(f"running {name}...")
        try:
            front = optimise(self.problem, self.algorithm, variant=variant,
                             pop_size=self.pop_size, termination=("n_gen", self.n_gen),
                             seed=self.seed, callback=self._progress)
        finally:
            self._busy = False
        X, F = (front.X, front.F) if len(front) else (None, None)
        self.X, self.F = X, F
        self.run_title = f"{name}, {self.n_gen} generations"
        if X is None:
            self.picked = None
            self.status = (f"{name}: no collision-free path in {self.n_gen} generations; "
                           "try more generations")
        else:
            self.picked = 0
            self.status = HINT
        self.redraw()
        return 0 if X is None else len(X)

    def pick(self, index: int) -> dict[str, float]:
        """Highlight path ``index`` of the front; returns its objective values."""
        if self.F is None:
            raise HMOBBPSOError("no front yet: press Run first")
        if not 0 <= int(index) < len(self.F):
            raise IndexError(f"path {index} does not exist; the front has {len(self.F)} paths")
        self.picked = int(index)
        self.redraw()
        return self.objectives(self.picked)

    def objectives(self, index: int) -> dict[str, float]:
        """The three objective values of front path ``index``."""
        assert self.F is not None
        f = self.F[int(index)]
        return {"length": float(f[0]), "smoothness": float(f[1]), "safety": float(f[2])}

    def move_start(self, xy: Any) -> bool:
        """Move S to ``xy``; False (and a message) when the point is not free."""
        return self._move(start=xy)

    def move_target(self, xy: Any) -> bool:
        """Move T to ``xy``; False (and a message) when the point is not free."""
        return self._move(target=xy)

    def _move(self, start: Any = None, target: Any = None) -> bool:
        try:
            scenario = self.scenario.with_endpoints(start=start, target=target)
        except ScenarioError as exc:
            self._set_status(f"cannot move there: {exc}")
            return False
        self.scenario = scenario
        which = "S" if start is not None else "T"
        p = scenario.start if start is not None else scenario.target
        self._reset(f"moved {which} to ({p[0]:.1f}, {p[1]:.1f}); press Run")
        return True

    def _reset(self, status: str) -> None:
        self.problem = PathPlanning(self.scenario, n_lines=self.n_lines, alpha=self.alpha)
        self._references = None
        self.X = self.F = None
        self.picked = None
        self.status = status
        self.redraw()

    # ------------------------------------------------------------------ drawing
    def redraw(self) -> None:
        """Redraw the map, the front and the info panel from the current state."""
        elev, azim = self.ax_front.elev, self.ax_front.azim
        for ax in (self.ax_map, self.cax, self.ax_front):
            ax.clear()
        self._front_artist = self._paths_artist = None
        title = self.scenario.name or "custom map"
        if self.X is None:
            plot_scenario(self.scenario, ax=self.ax_map, lines=True, problem=self.problem,
                          title=title)
            self.cax.set_visible(False)
            self.ax_front.text2D(0.5, 0.5, "no front yet\npress Run", ha="center",
                                 va="center", transform=self.ax_front.transAxes, color="gray")
            self.ax_front.set_title("Pareto front")
        else:
            self.cax.set_visible(True)
            n_before = len(self.ax_map.collections)
            plot_paths(self.problem, self.X, self.F, ax=self.ax_map, cax=self.cax,
                       highlight=self.picked, title=f"{title}: {self.run_title}")
            paths = [c for c in self.ax_map.collections[n_before:]
                     if c.get_array() is not None]
            if paths:
                self._paths_artist = paths[-1]
                self._paths_artist.set_picker(True)
                self._paths_artist.set_pickradius(4)
            plot_front(self.F, picked=self.picked, ax=self.ax_front, picker=True,
                       pickradius=6)
            self._front_artist = next(c for c in self.ax_front.collections if c.get_picker())
        if self.show_reference:
            if self._references is None:
                self._references = reference_paths(self.problem)
            plot_reference_paths(self.problem, ax=self.ax_map, paths=self._references,
                                 legend=False)
            handles = [ln for ln in self.ax_map.lines if ln.get_label().startswith(
                ("shortest", "safest", "true"))]
            if handles:
                self.ax_map.legend(handles=handles, loc="upper left", fontsize=7,
                                   framealpha=0.85)
        self.ax_front.view_init(elev=elev, azim=azim)
        self.ax_front.set_box_aspect(None, zoom=0.82)  # room for the tick and axis labels
        self._draw_info()
        self._request_draw()

    def _request_draw(self) -> None:
        # a window's canvas draws later, once; a headless canvas would draw right away,
        # so there the next savefig or canvas.draw() renders the current state instead
        canvas = self.fig.canvas
        if type(canvas).draw_idle is not FigureCanvasBase.draw_idle:
            canvas.draw_idle()

    def _draw_info(self) -> None:
        ax = self.ax_info
        ax.clear()
        ax.set_axis_off()
        lines = []
        if self.F is not None and self.picked is not None:
            o = self.objectives(self.picked)
            # measured: -ln(safety) / alpha is inf once the safety degree underflows to 0
            d = float(self.problem.collisions_and_clearance(self.X[self.picked])[1][0])
            lines = [f"path {self.picked} of {len(self.F)} (sorted by length)",
                     f"length       {o['length']:10.3f}",
                     f"smoothness   {o['smoothness']:10.2f} °",
                     f"safety       {o['safety']:10.3e}   (clearance {d:.3f})"]
            ax.text(0.0, 0.98, "\n".join(lines), va="top", ha="left", family="monospace",
                    fontsize=10, color="black", transform=ax.transAxes,
                    bbox={"boxstyle": "round", "fc": "#fff0fa", "ec": HIGHLIGHT_COLOR})
        ax.text(0.0, 0.0, self.status, va="bottom", ha="left", fontsize=8.5, wrap=True,
                color="#333333", transform=ax.transAxes)

    def _set_status(self, text: str) -> None:
        self.status = text
        self._draw_info()
        self._request_draw()

    def _progress(self, algorithm: Any) -> None:
        gen = int(algorithm.n_gen or 0)
        if gen % max(self.n_gen // 10, 1) == 0 or gen >= self.n_gen:
            self._set_status(f"running... generation {gen}/{self.n_gen}")
            self.fig.canvas.flush_events()

    # ------------------------------------------------------------------ events
    def _on_map(self, label: str) -> None:
        try:
            self.set_scenario(label)
        except ScenarioError as exc:
            self._set_status(str(exc))

    def _on_algorithm(self, label: str) -> None:
        by_display = {DISPLAY_NAMES.get(a, a): a for a in ALGORITHMS}
        self.set_algorithm(by_display.get(label, label))

    def _on_reference_box(self, _label: str | None = None) -> None:
        self.show_reference = bool(self.reference_box.get_status()[0])
        self.redraw()

    def _on_generations(self, text: str) -> None:
        try:
            self.set_generations(int(text.strip()))
            self._set_status(f"{self.n_gen} generations; press Run")
        except ValueError:
            self._set_status(f"generations must be an integer >= 1, got {text!r}")

    def _on_pick(self, event: Any) -> None:
        if self.F is None or len(getattr(event, "ind", [])) == 0:
            return
        if event.artist is self._front_artist:
            self.pick(int(event.ind[0]))
        elif event.artist is self._paths_artist:
            self.pick(self._nearest_path(event.ind, event.mouseevent))

    def _nearest_path(self, candidates: Any, mouse: Any) -> int:
        """Of the paths under the mouse, the one nearest to it."""
        candidates = [int(i) for i in candidates]
        if mouse is None or getattr(mouse, "xdata", None) is None or len(candidates) == 1:
            return candidates[0]
        import shapely

        W = self.problem.waypoints(self.X[candidates])
        point = shapely.Point(mouse.xdata, mouse.ydata)
        d = [shapely.LineString(w).distance(point) for w in W]
        return candidates[int(np.argmin(d))]

    def _on_key_press(self, event: Any) -> None:
        self._held_key = (event.key or "").lower() or None

    def _on_key_release(self, event: Any) -> None:
        self._held_key = None

    def _on_click(self, event: Any) -> None:
        if event.inaxes is not self.ax_map or event.xdata is None:
            return
        key = self._held_key or (event.key or "").lower()
        if key == "s":
            self.move_start((event.xdata, event.ydata))
        elif key == "t":
            self.move_target((event.xdata, event.ydata))

    def show(self) -> None:
        """Open the window (blocks until it is closed)."""
        import matplotlib.pyplot as plt

        # 's' moves the start here, so it must not also open the save dialog
        matplotlib.rcParams["keymap.save"] = [
            k for k in matplotlib.rcParams["keymap.save"] if k != "s"]
        plt.show()
