"""Plots for users' own scripts: the map, paths coloured by an objective, the 3-D front.

Every function takes an optional matplotlib ``Axes`` and returns the one it drew on, so
plots compose::

    fig, ax = plt.subplots()
    plot_paths(problem, res.X, res.F, color_by="safety", ax=ax)

With ``ax=None`` a new figure is made with ``pyplot``; pass your own ``Axes`` (e.g. from
``matplotlib.figure.Figure``) to stay clear of pyplot's global state.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.patches import PathPatch, Rectangle
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.path import Path as MplPath

from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.problem import OBJECTIVES
from pymoo_hmobbpso.scenario import Scenario

if TYPE_CHECKING:  # pragma: no cover
    from pymoo_hmobbpso.problem import PathPlanning

__all__ = ["plot_scenario", "plot_paths", "plot_front", "plot_reference_paths",
           "reference_paths", "OBJECTIVE_LABELS", "objective_column", "REFERENCE_STYLES"]

#: Axis and colour-bar labels of the three path objectives.
OBJECTIVE_LABELS = {
    "length": "length",
    "smoothness": "smoothness (°)",
    "safety": "safety degree",
}

OBSTACLE_FACE = "#9a9a9a"
OBSTACLE_EDGE = "#4d4d4d"
INFLATED_EDGE = "#b05050"
START_COLOR = "#1a9850"
TARGET_COLOR = "#d73027"
HIGHLIGHT_COLOR = "#ff00aa"


def _ring_path(rings: list[np.ndarray]) -> MplPath:
    """One compound path of an outer ring and its holes (holes wound the other way, so
    matplotlib leaves them unfilled)."""
    verts, codes = [], []
    for k, r in enumerate(rings):
        r = np.asarray(r, dtype=float)
        signed = np.sum(r[:, 0] * np.roll(r[:, 1], -1) - np.roll(r[:, 0], -1) * r[:, 1])
        if (signed > 0) == (k > 0):  # outer ring counter-clockwise, holes clockwise
            r = r[::-1]
        verts.extend([*r, r[0]])
        codes.extend([MplPath.MOVETO] + [MplPath.LINETO] * (len(r) - 1) + [MplPath.CLOSEPOLY])
    return MplPath(np.asarray(verts), codes)


def objective_column(color_by: str | int) -> int:
    """The column of ``F`` for an objective name (``"length"``, ...) or a column index."""
    if isinstance(color_by, (int, np.integer)) and not isinstance(color_by, bool):
        return int(color_by)
    if color_by in OBJECTIVES:
        return OBJECTIVES.index(color_by)
    raise HMOBBPSOError(
        f"color_by must be one of {', '.join(OBJECTIVES)} or a column index, got {color_by!r}"
    )


def _new_axes(projection: str | None = None) -> Axes:
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(7, 6) if projection else (7, 6.5))
    return fig.add_subplot(projection=projection)


def plot_scenario(
    scenario: Scenario,
    ax: Axes | None = None,
    lines: bool = False,
    problem: PathPlanning | None = None,
    title: str | None = None,
) -> Axes:
    """Draw the workspace: bounds, obstacles, inflated outlines, S and T.

    Parameters
    ----------
    scenario
        The map to draw.
    ax
        Axes to draw on (a new figure when None).
    lines
        Also draw the segment ST and the encoding lines l_1..l_m perpendicular to it.
    problem
        The :class:`~pymoo_hmobbpso.PathPlanning` whose lines to draw; when None and
        ``lines`` is True, the default ``PathPlanning(scenario)`` (m = 8) is used.
    title
        Axes title; the scenario's name when None, no title when "".
    """
    if ax is None:
        ax = _new_axes()
    x0, y0, x1, y1 = scenario.bounds
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor="black", lw=1.0,
                           zorder=1))
    grid = getattr(scenario, "grid", None)
    if grid is not None:  # the occupancy grid under the polygons: white free, grey unknown
        ax.imshow(grid.image(), cmap="gray", vmin=0, vmax=255, extent=(
            grid.extent[0], grid.extent[2], grid.extent[1], grid.extent[3]), origin="upper",
            interpolation="nearest", alpha=0.55, zorder=0.5)
    holes = getattr(scenario, "holes", [[] for _ in scenario.obstacles])
    for k, (verts, hs) in enumerate(zip(scenario.obstacles, holes, strict=True)):
        kw = dict(facecolor=OBSTACLE_FACE, edgecolor=OBSTACLE_EDGE, lw=0.8, zorder=2,
                  alpha=0.8 if grid is not None else 1.0,
                  label="obstacle" if k == 0 else None)
        if hs:
            ax.add_patch(PathPatch(_ring_path([verts, *hs]), **kw))
        else:
            ax.add_patch(PolygonPatch(verts, closed=True, **kw))
    if scenario.robot_radius > 0:
        for k, poly in enumerate(scenario.effective_polygons):
            for j, ring in enumerate([poly.exterior, *poly.interiors]):
                xy = np.asarray(ring.coords)
                ax.plot(xy[:, 0], xy[:, 1], ls="--", lw=0.8, color=INFLATED_EDGE, zorder=2,
                        label=f"inflated by r = {scenario.robot_radius:g}"
                        if k == 0 and j == 0 else None)
    if lines:
        if problem is None:
            from pymoo_hmobbpso.problem import PathPlanning

            problem = PathPlanning(scenario)
        ends = problem.to_global(np.stack([problem.line_x, problem.line_x], axis=1),
                                 np.stack([problem.xl, problem.xu], axis=1))  # (m, 2, 2)
        ax.add_collection(LineCollection(ends, colors="#7f7f7f", linestyles=":", lw=0.8,
                                         zorder=1.5, label="encoding lines"))
        st = np.stack([scenario.start, scenario.target])
        ax.plot(st[:, 0], st[:, 1], ls="-.", lw=0.8, color="#7f7f7f", zorder=1.5)
    for label, p, color, marker in (("S", scenario.start, START_COLOR, "o"),
                                    ("T", scenario.target, TARGET_COLOR, "*")):
        ax.plot(*p, marker=marker, ms=11 if marker == "*" else 8, color=color,
                markeredgecolor="black", mew=0.8, ls="none", zorder=6)
        ax.annotate(label, p, xytext=(6, 6), textcoords="offset points", fontsize=11,
                    fontweight="bold", color=color, zorder=6)
    pad = 0.02 * max(x1 - x0, y1 - y0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if title is None:
        title = scenario.name or ""
    if title:
        ax.set_title(title)
    return ax


def plot_paths(
    problem: PathPlanning,
    X: np.ndarray | None,
    F: np.ndarray | None = None,
    color_by: str | int | None = "length",
    ax: Axes | None = None,
    highlight: int | None = None,
    cmap: str = "viridis",
    cax: Axes | None = None,
    lines: bool = False,
    title: str | None = None,
    clim: tuple[float, float] | None = None,
) -> Axes:
    """Draw the map and the paths encoded by ``X``, coloured by one objective.

    Parameters
    ----------
    problem
        The :class:`~pymoo_hmobbpso.PathPlanning` that decodes ``X`` into waypoints.
    X
        Decision vectors, shape (N, m) (or (m,) for one path); None or empty draws the map.
    F
        Their objectives, shape (N, 3); evaluated with ``problem`` when None.
    color_by
        ``"length"``, ``"smoothness"``, ``"safety"`` (or a column index) for a colour map
        with a colour bar, or None for one colour and no colour bar.
    highlight
        Index of a path drawn on top, thick and in a contrasting colour.
    cmap
        Colour map name.
    cax
        Axes for the colour bar (next to ``ax`` when None).
    lines
        Also draw the encoding lines (see :func:`plot_scenario`).
    title
        Axes title (the scenario's name when None).
    clim
        ``(low, high)`` of the colour scale (the paths' own range when None), to give
        several plots one scale.
    """
    ax = plot_scenario(problem.scenario, ax=ax, lines=lines, problem=problem, title=title)
    if X is None or np.size(X) == 0:
        return ax
    X = np.atleast_2d(np.asarray(X, dtype=float))
    W = problem.waypoints(X)  # (N, m+2, 2)
    if color_by is None:
        ax.add_collection(LineCollection(W, colors="#2c7fb8", lw=1.4, alpha=0.9, zorder=4))
    else:
        if F is None:
            F = problem.evaluate(X, return_values_of=["F"])
        _colored_paths(ax, W, np.atleast_2d(np.asarray(F, dtype=float)), color_by, cmap, cax,
                       clim)
    ax.plot(W[:, 1:-1, 0].ravel(), W[:, 1:-1, 1].ravel(), ls="none", marker=".", ms=3,
            color="black", alpha=0.5, zorder=4.5)
    if highlight is not None:
        _highlight_path(ax, W[int(highlight)], f"path {int(highlight)}")
    return ax


def _colored_paths(ax: Axes, W: np.ndarray, F: np.ndarray, color_by: str | int, cmap: str,
                   cax: Axes | None, clim: tuple[float, float] | None) -> None:
    """The paths ``W`` (N, k, 2) coloured by one objective of ``F``, with a colour bar."""
    values = F[:, objective_column(color_by)]
    lo, hi = (float(values.min()), float(values.max())) if clim is None else map(float, clim)
    if hi <= lo:  # one path or all equal: still a readable colour bar
        span = max(abs(lo) * 1e-3, 1e-9)
        lo, hi = lo - span, hi + span
    coll = LineCollection(W, array=values, cmap=cmap, norm=Normalize(lo, hi), lw=1.6,
                          alpha=0.95, zorder=4)
    ax.add_collection(coll)
    name = color_by if isinstance(color_by, str) else OBJECTIVES[objective_column(color_by)]
    cb = ax.figure.colorbar(coll, ax=None if cax is not None else ax, cax=cax,
                            shrink=0.8 if cax is None else 1.0, pad=0.02)
    cb.set_label(OBJECTIVE_LABELS.get(name, name))


def _highlight_path(ax: Axes, h: np.ndarray, label: str) -> None:
    """One path (k, 2) drawn on top: thick, in the highlight colour, on a white halo."""
    ax.plot(h[:, 0], h[:, 1], color="white", lw=5.0, zorder=5, solid_capstyle="round")
    ax.plot(h[:, 0], h[:, 1], color=HIGHLIGHT_COLOR, lw=2.6, marker="o", ms=4, zorder=5.5,
            label=label)


def plot_front(
    F: np.ndarray,
    picked: int | None = None,
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
    color_by: str | int | None = "length",
    cmap: str = "viridis",
    title: str | None = "Pareto front",
    stems: bool = True,
    **scatter_kwargs: Any,
) -> Axes:
    """Scatter a front: 3-D for three objectives (2-D for two), the picked point highlighted.

    Parameters
    ----------
    F
        Objective values, shape (N, 3) or (N, 2).
    picked
        Index of the solution to highlight.
    ax
        Axes to draw on; for three objectives it must be 3-D (``projection="3d"``).
        A new figure when None.
    labels
        Axis labels; the path objectives' names for three columns, ``f1``, ``f2`` otherwise.
    color_by
        Objective whose value colours the points (as in :func:`plot_paths`), or None.
    title
        Axes title.
    stems
        In 3-D, draw a thin line from each point down to the lowest safety value.
    scatter_kwargs
        Passed to ``ax.scatter`` (e.g. ``picker=5``).
    """
    F = np.atleast_2d(np.asarray(F, dtype=float))
    n_obj = F.shape[1]
    if n_obj not in (2, 3):
        raise HMOBBPSOError(f"plot_front draws 2 or 3 objectives, F has {n_obj} columns")
    if labels is None:
        labels = ([OBJECTIVE_LABELS[o] for o in OBJECTIVES] if n_obj == 3
                  else [f"f{k + 1}" for k in range(n_obj)])
    if ax is None:
        ax = _new_axes("3d" if n_obj == 3 else None)
    is3d = getattr(ax, "name", "") == "3d"
    if n_obj == 3 and not is3d:
        raise HMOBBPSOError("plot_front needs a 3-D Axes (projection='3d') for three objectives")
    style: dict[str, Any] = {"s": 36, "edgecolors": "black", "linewidths": 0.5, "zorder": 3}
    if color_by is not None and len(F) > 0 and n_obj == 3:
        style.update(c=F[:, objective_column(color_by)], cmap=cmap)
    else:
        style.update(color="#2c7fb8")
    style.update(scatter_kwargs)
    if is3d and stems and len(F) > 0:
        _stems(ax, F)
    _scatter(ax, F.T, is3d, **style)
    if picked is not None and len(F) > 0:
        _scatter(ax, F[int(picked)], is3d, s=180, facecolors="none",
                 edgecolors=HIGHLIGHT_COLOR, linewidths=2.2, zorder=4)
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    if is3d:
        ax.set_zlabel(labels[2])
    if title:
        ax.set_title(title)
    return ax


def _scatter(ax: Axes, cols: np.ndarray, is3d: bool, **style: Any) -> None:
    """``ax.scatter`` of the coordinate columns ``cols``; no depth shading in 3-D."""
    if is3d:
        ax.scatter(*cols, depthshade=False, **style)
    else:
        ax.scatter(*cols, **style)


def _stems(ax: Axes, F: np.ndarray) -> None:
    """Thin lines from each 3-D point down to the lowest safety value: depth made readable."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    floor = float(F[:, 2].min())
    segs = [[(f[0], f[1], floor), (f[0], f[1], f[2])] for f in F]
    ax.add_collection3d(Line3DCollection(segs, colors="#8c8c8c", linewidths=0.7, zorder=2))


#: How :func:`plot_reference_paths` draws each reference path: label, colour, line style.
REFERENCE_STYLES = {
    "shortest": ("shortest encoded path", "#e6550d", "--"),
    "safest": ("safest encoded path", "#3182bd", "--"),
    "true-shortest": ("true shortest path", "#000000", ":"),
}


def reference_paths(problem: PathPlanning,
                    which: Sequence[str] = ("shortest", "safest", "true-shortest"),
                    ) -> dict[str, Any]:
    """The exact reference paths of :mod:`pymoo_hmobbpso.planners` that exist, by name.

    ``"shortest"`` and ``"safest"`` are the best paths the encoding can express
    (:func:`~pymoo_hmobbpso.planners.shortest_encoded_path`,
    :func:`~pymoo_hmobbpso.planners.safest_encoded_path`); ``"true-shortest"`` is the
    shortest path with no encoding (:func:`~pymoo_hmobbpso.planners.shortest_path`).
    A planner that finds no path is left out.
    """
    from pymoo_hmobbpso import planners

    makers = {"shortest": lambda: planners.shortest_encoded_path(problem),
              "safest": lambda: planners.safest_encoded_path(problem),
              "true-shortest": lambda: planners.shortest_path(problem.scenario)}
    out: dict[str, Any] = {}
    for name in which:
        if name not in makers:
            raise HMOBBPSOError(f"unknown reference path {name!r}; known: {', '.join(makers)}")
        try:
            out[name] = makers[name]()
        except planners.NoPathError:
            continue
    return out


def plot_reference_paths(problem: PathPlanning, ax: Axes | None = None,
                         paths: dict[str, Any] | None = None,
                         which: Sequence[str] = ("shortest", "safest", "true-shortest"),
                         legend: bool = True) -> Axes:
    """Draw the exact reference paths (see :func:`reference_paths`) as dashed lines.

    ``paths`` are already computed ones (name -> ``PlannedPath``); computed when None.
    Draws on the map in ``ax`` (a new map when None).
    """
    if ax is None:
        ax = plot_scenario(problem.scenario)
    if paths is None:
        paths = reference_paths(problem, which)
    for name, planned in paths.items():
        label, color, style = REFERENCE_STYLES[name]
        W = np.asarray(planned.waypoints)
        ax.plot(W[:, 0], W[:, 1], ls=style, lw=1.8, color=color, zorder=4.8,
                label=f"{label} ({planned.length:.2f}, d = {planned.clearance:.2f})")
    if legend and paths:
        handles = [h for h in ax.get_legend_handles_labels()[0]
                   if h.get_label().startswith(tuple(s[0] for s in REFERENCE_STYLES.values()))]
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=1,
                  fontsize=8, frameon=False)
    return ax
