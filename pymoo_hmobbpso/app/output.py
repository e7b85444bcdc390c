"""What a run writes: the front as a table, JSON, GeoJSON and figures."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from pymoo_hmobbpso.app.arguments import CLIError

__all__ = ["front_table", "reference_table", "front_json", "front_geojson", "paths_json",
           "paths_geojson", "draw_paths"]


def _clearance(problem: Any, X: np.ndarray) -> np.ndarray:
    """Each path's clearance d, measured (inverting the safety degree exp(-alpha d) gives inf
    once it underflows to 0); inf on a map without obstacles."""
    return problem.collisions_and_clearance(np.atleast_2d(X))[1]


def _json_number(x: float) -> float | None:
    """``x`` for JSON: a finite float, or None (``null``) for an infinite clearance."""
    return float(x) if np.isfinite(x) else None


def front_table(F: np.ndarray, alpha: float = 1.0, clearance: np.ndarray | None = None) -> str:
    """The front as a text table: one row per path, length, smoothness (°), safety, clearance.

    ``clearance`` is each path's measured d; when None it is -ln(safety) / alpha.
    """
    F = np.atleast_2d(F)
    if clearance is None:
        with np.errstate(divide="ignore"):
            clearance = -np.log(F[:, 2]) / alpha
    d = np.asarray(clearance, dtype=float)
    rows = [f"{'path':>4}  {'length':>9}  {'smoothness (°)':>14}  {'safety':>10}  "
            f"{'clearance':>9}"]
    for k, (f, dk) in enumerate(zip(F, d, strict=True)):
        rows.append(f"{k:>4}  {f[0]:>9.3f}  {f[1]:>14.2f}  {f[2]:>10.3e}  {dk:>9.3f}")
    return "\n".join(rows)


def reference_table(references: dict[str, Any], alpha: float = 1.0) -> str:
    """The exact reference paths as text rows, aligned with :func:`front_table`."""
    from pymoo_hmobbpso.plotting import REFERENCE_STYLES

    rows = []
    for name, planned in references.items():
        label = REFERENCE_STYLES[name][0]
        if planned.F is not None:
            f = planned.F
            rows.append(f"{'':>4}  {f[0]:>9.3f}  {f[1]:>14.2f}  {f[2]:>10.3e}  "
                        f"{planned.clearance:>9.3f}  {label}")
        else:
            rows.append(f"{'':>4}  {planned.length:>9.3f}  {'-':>14}  "
                        f"{planned.safety(alpha):>10.3e}  {planned.clearance:>9.3f}  {label} "
                        "(not in the encoding)")
    return "\n".join(rows)


def _reference_json(references: dict[str, Any], alpha: float) -> dict[str, Any]:
    from pymoo_hmobbpso.problem import OBJECTIVES

    out = {}
    for name, planned in references.items():
        entry: dict[str, Any] = {"waypoints": np.asarray(planned.waypoints).tolist(),
                                 "length": float(planned.length),
                                 "clearance": _json_number(planned.clearance)}
        if planned.x is not None:
            entry["x"] = [float(v) for v in planned.x]
        if planned.F is not None:
            entry["objectives"] = {o: float(planned.F[j]) for j, o in enumerate(OBJECTIVES)}
        else:
            entry["objectives"] = {"length": float(planned.length),
                                   "safety": planned.safety(alpha)}
        out[name] = entry
    return out


def front_json(problem: Any, X: np.ndarray, F: np.ndarray,
               settings: dict[str, Any] | None = None,
               references: dict[str, Any] | None = None) -> dict[str, Any]:
    """The front as a JSON-ready dict: scenario, settings and, per path, its waypoints and
    objectives (format ``pymoo-hmobbpso-front``, documented in ``docs/cli.md``)."""
    from pymoo_hmobbpso.problem import OBJECTIVES

    W = problem.waypoints(np.atleast_2d(X))
    d = _clearance(problem, X)
    doc = {
        "format": "pymoo-hmobbpso-front",
        "version": 1,
        "scenario": problem.scenario.to_dict(),
        "settings": {"n_lines": problem.n_lines, "alpha": problem.alpha, **(settings or {})},
        "objectives": list(OBJECTIVES),
        "paths": [
            {
                "index": k,
                "x": [float(v) for v in X[k]],
                "waypoints": W[k].tolist(),
                "objectives": {o: float(F[k, j]) for j, o in enumerate(OBJECTIVES)},
                "clearance": _json_number(d[k]),
            }
            for k in range(len(X))
        ],
    }
    if references:
        doc["reference"] = _reference_json(references, problem.alpha)
    return doc


def front_geojson(problem: Any, X: np.ndarray, F: np.ndarray,
                  properties: dict[str, Any] | None = None) -> dict[str, Any]:
    """The front as a GeoJSON FeatureCollection: one LineString per path (the workspace's
    x, y as coordinates) with its objectives as properties."""
    from pymoo_hmobbpso.problem import OBJECTIVES

    W = problem.waypoints(np.atleast_2d(X))
    d = _clearance(problem, X)
    features = []
    for k in range(len(X)):
        props = {"index": k, **{o: float(F[k, j]) for j, o in enumerate(OBJECTIVES)},
                 "clearance": _json_number(d[k]), **(properties or {})}
        features.append({
            "type": "Feature",
            "id": k,
            "geometry": {"type": "LineString", "coordinates": W[k].tolist()},
            "properties": props,
        })
    return {"type": "FeatureCollection", "features": features}


def _plural(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


_NUMBER_LIST = re.compile(r"\[\s*(-?[\d.eE+-]+(?:,\s*-?[\d.eE+-]+)*)\s*\]")


def _write_json(path: Path, data: dict[str, Any]) -> None:
    """Indented JSON with each list of numbers (a point, a decision vector) on one line."""
    text = json.dumps(data, indent=1, allow_nan=False)
    text = _NUMBER_LIST.sub(lambda m: "[" + ", ".join(m.group(1).split()).replace(",,", ",")
                            + "]", text)
    path.write_text(text + "\n", encoding="utf-8")


def _save(fig: Any, path: Path, dpi: int = 130) -> Path:
    """Save ``fig``; returns the file written (matplotlib adds '.png' to a name without an
    extension, so the caller reports the name that really exists)."""
    import matplotlib

    if not os.path.splitext(str(path))[1][1:]:
        path = Path(str(path).rstrip(".") + "." + matplotlib.rcParams["savefig.format"])
    try:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    except ValueError as exc:  # unknown extension
        raise CLIError(f"cannot write {str(path)!r}: {exc}") from None
    return path



def _write_outputs(problem: Any, X: np.ndarray, F: np.ndarray, out: Path, title: str,
                   settings: dict[str, Any], references: dict[str, Any] | None = None,
                   ) -> list[Path]:
    """paths.png, front.png, front.json and front.geojson of a front of decision vectors."""
    from pymoo_hmobbpso.plotting import plot_paths, plot_reference_paths

    def draw_map(ax: Any) -> None:
        plot_paths(problem, X, F, color_by="length", ax=ax,
                   title=f"{title}: {_plural(len(X), 'collision-free path')}")
        if references:
            plot_reference_paths(problem, ax=ax, paths=references)

    props = {"scenario": problem.scenario.name, "algorithm": settings.get("algorithm")}
    return _write_front_files(out, title, F, draw_map,
                              front_json(problem, X, F, settings, references),
                              front_geojson(problem, X, F, props))


def _write_front_files(out: Path, title: str, F: np.ndarray, draw_map: Any,
                       doc: dict[str, Any], geo: dict[str, Any]) -> list[Path]:
    """The four output files of a front: the map drawn by ``draw_map(ax)``, the 3-D front,
    and the two JSON documents; returns the paths written."""
    from matplotlib.figure import Figure

    from pymoo_hmobbpso.plotting import plot_front

    fig = Figure(figsize=(7.5, 6.5))
    draw_map(fig.add_subplot())
    written = [_save(fig, out / "paths.png")]
    fig = Figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(projection="3d")
    plot_front(F, ax=ax, title=f"{title}: Pareto front")
    ax.set_box_aspect(None, zoom=0.88)
    written.append(_save(fig, out / "front.png"))
    for name, data in (("front.json", doc), ("front.geojson", geo)):
        _write_json(out / name, data)
        written.append(out / name)
    return written


# ---------------------------------------------------------------- fronts given as polylines
def paths_json(scenario: Any, paths: list[np.ndarray], F: np.ndarray, clearance: np.ndarray,
               settings: dict[str, Any] | None = None) -> dict[str, Any]:
    """:func:`front_json` for paths given as polylines (any number of vertices, no decision
    vector): the same format, each path without ``x``."""
    from pymoo_hmobbpso.problem import OBJECTIVES

    return {
        "format": "pymoo-hmobbpso-front",
        "version": 1,
        "scenario": scenario.to_dict(),
        "settings": dict(settings or {}),
        "objectives": list(OBJECTIVES),
        "paths": [
            {
                "index": k,
                "waypoints": np.asarray(W).tolist(),
                "objectives": {o: float(F[k, j]) for j, o in enumerate(OBJECTIVES)},
                "clearance": _json_number(clearance[k]),
            }
            for k, W in enumerate(paths)
        ],
    }


def paths_geojson(paths: list[np.ndarray], F: np.ndarray, clearance: np.ndarray,
                  properties: dict[str, Any] | None = None) -> dict[str, Any]:
    """:func:`front_geojson` for paths given as polylines."""
    from pymoo_hmobbpso.problem import OBJECTIVES

    features = []
    for k, W in enumerate(paths):
        props = {"index": k, **{o: float(F[k, j]) for j, o in enumerate(OBJECTIVES)},
                 "clearance": _json_number(clearance[k]), **(properties or {})}
        features.append({"type": "Feature", "id": k,
                         "geometry": {"type": "LineString",
                                      "coordinates": np.asarray(W).tolist()},
                         "properties": props})
    return {"type": "FeatureCollection", "features": features}


def draw_paths(ax: Any, scenario: Any, paths: list[np.ndarray], F: np.ndarray,
               title: str | None = None) -> None:
    """The map and polylines of any vertex count, coloured by length (as ``paths.png``)."""
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize

    from pymoo_hmobbpso.plotting import OBJECTIVE_LABELS, plot_scenario

    plot_scenario(scenario, ax=ax, title=title)
    if not len(paths):
        return
    lo, hi = float(F[:, 0].min()), float(F[:, 0].max())
    if hi <= lo:
        lo, hi = lo - 1e-3 * abs(lo) - 1e-9, hi + 1e-3 * abs(hi) + 1e-9
    coll = LineCollection([np.asarray(W) for W in paths], array=F[:, 0], cmap="viridis",
                          norm=Normalize(lo, hi), lw=1.6, alpha=0.95, zorder=4)
    ax.add_collection(coll)
    cb = ax.figure.colorbar(coll, ax=ax, shrink=0.8, pad=0.02)
    cb.set_label(OBJECTIVE_LABELS.get("length", "length"))


def _write_path_outputs(scenario: Any, paths: list[np.ndarray], F: np.ndarray,
                        clearance: np.ndarray, out: Path, title: str,
                        settings: dict[str, Any]) -> list[Path]:
    """:func:`_write_outputs` for polylines: paths.png, front.png, front.json, front.geojson."""
    def draw_map(ax: Any) -> None:
        draw_paths(ax, scenario, paths, F,
                   title=f"{title}: {_plural(len(paths), 'collision-free path')}")

    props = {"scenario": scenario.name, "algorithm": settings.get("algorithm")}
    return _write_front_files(out, title, F, draw_map,
                              paths_json(scenario, paths, F, clearance, settings),
                              paths_geojson(paths, F, clearance, props))
