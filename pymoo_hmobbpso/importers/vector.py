"""GeoJSON and WKT in: Polygon and MultiPolygon geometries (holes kept) as obstacles.

Only x, y are read: a GeoJSON position's z and a WKT vertex's z and m are dropped.

Projection rule: coordinates are taken as planar x, y in the workspace's units. GeoJSON
(RFC 7946) normally holds longitude/latitude in degrees, which a path planner cannot use
as metres, so data that looks like it is refused with a :class:`ScenarioError`:

- a ``crs`` member naming a geographic system (EPSG:4326, OGC CRS84, EPSG:4269, EPSG:4258), or
- no ``crs`` and every coordinate inside [-180, 180] x [-90, 90] with the data less than
  one unit across (a building in degrees).

Project such data to a metric system first (e.g. ``ogr2ogr -t_srs EPSG:32633``), or pass
``coordinates="planar"`` if the numbers already are planar. A ``crs`` naming any other
system is accepted as planar. Files written by :meth:`Scenario.to_geojson` say
``"coordinates": "planar"`` in their ``properties``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from shapely.errors import GEOSException
from shapely.geometry import GeometryCollection, MultiPolygon, Polygon

from pymoo_hmobbpso.errors import ScenarioError
from pymoo_hmobbpso.importers._common import (
    check_obstacle_count,
    finite_number,
    read_json,
    read_text,
)

__all__ = ["scenario_args_from_geojson", "scenario_args_from_wkt", "GEOGRAPHIC_CRS"]

#: ``crs`` names read as longitude/latitude.
GEOGRAPHIC_CRS = ("4326", "crs84", "4269", "4258", "wgs84", "wgs 84")


def _position(pos: Any, what: str) -> list[float]:
    """``[x, y]`` of a GeoJSON position ``[x, y]`` or ``[x, y, z]`` of finite numbers."""
    if not (isinstance(pos, list) and 2 <= len(pos) <= 3
            and all(finite_number(c) for c in pos)):
        raise ScenarioError(f"{what} must be [x, y] finite numbers, got {str(pos)[:60]}")
    return [pos[0], pos[1]]


def _ring(value: Any, what: str) -> list[list[float]]:
    if not isinstance(value, list) or len(value) < 4:
        raise ScenarioError(f"{what} must be a closed ring of at least 4 positions")
    return [_position(pos, f"{what} position {j}") for j, pos in enumerate(value)]


def _polygon(coords: Any, what: str) -> dict[str, Any]:
    if not isinstance(coords, list) or not coords:
        raise ScenarioError(f"{what} must be a list of rings (outer ring first)")
    rings = [_ring(r, f"{what} ring {k}") for k, r in enumerate(coords)]
    return {"vertices": rings[0], "holes": rings[1:]}


def _geometry(g: Any, what: str, obstacles: list, points: dict, role: Any, depth: int = 0
              ) -> None:
    if not isinstance(g, dict) or "type" not in g:
        raise ScenarioError(f"{what} is not a GeoJSON geometry")
    kind = g["type"]
    if kind == "Polygon":
        obstacles.append(_polygon(g.get("coordinates"), what))
    elif kind == "MultiPolygon":
        cs = g.get("coordinates")
        if not isinstance(cs, list):
            raise ScenarioError(f"{what}: MultiPolygon coordinates must be a list of polygons")
        for k, c in enumerate(cs):
            obstacles.append(_polygon(c, f"{what} polygon {k}"))
    elif kind == "GeometryCollection" and depth < 8:
        gs = g.get("geometries")
        if not isinstance(gs, list):
            raise ScenarioError(f"{what}: 'geometries' must be a list")
        for k, sub in enumerate(gs):
            _geometry(sub, f"{what} geometry {k}", obstacles, points, None, depth + 1)
    elif kind == "Point" and role in ("start", "target"):
        points[role] = _position(g.get("coordinates"), f"{what}: a Point's coordinates")
    else:
        raise ScenarioError(
            f"{what}: geometry type {str(kind)[:40]!r} is not supported (Polygon, "
            f"MultiPolygon, GeometryCollection; Point features with role start/target)")


def _count_polygons(g: Any, depth: int = 0) -> int:
    """The obstacles :func:`_geometry` would make of ``g``, counted without reading a
    position (what is malformed is reported by ``_geometry``)."""
    if not isinstance(g, dict):
        return 0
    kind = g.get("type")
    if kind == "Polygon":
        return 1
    if kind == "MultiPolygon":
        cs = g.get("coordinates")
        return len(cs) if isinstance(cs, list) else 0
    if kind == "GeometryCollection" and depth < 8 and isinstance(g.get("geometries"), list):
        return sum(_count_polygons(sub, depth + 1) for sub in g["geometries"])
    return 0


def _crs_name(data: dict) -> str | None:
    crs = data.get("crs")
    if isinstance(crs, dict):
        props = crs.get("properties")
        if isinstance(props, dict) and isinstance(props.get("name"), str):
            return props["name"]
    if isinstance(crs, str):
        return crs
    return None


def _check_projection(data: dict, xy: np.ndarray, coordinates: str, source: str) -> None:
    if coordinates == "planar":
        return
    if coordinates != "auto":
        raise ScenarioError(f"coordinates must be 'auto' or 'planar', got {coordinates!r}")
    props = data.get("properties")
    if isinstance(props, dict) and props.get("coordinates") == "planar":
        return
    name = _crs_name(data)
    hint = ("project it to a metric coordinate system first (e.g. ogr2ogr -t_srs EPSG:<UTM "
            "zone>), or pass coordinates='planar' (hmobbpso import --planar) if the numbers "
            "are planar already")
    if name is not None:
        low = name.lower().replace("::", ":")
        if any(low.endswith(g) or f":{g}" in low for g in GEOGRAPHIC_CRS):
            raise ScenarioError(f"{source}: the data is in longitude/latitude (crs {name!r}); "
                                f"{hint}")
        return
    if len(xy) and np.all(np.abs(xy[:, 0]) <= 180) and np.all(np.abs(xy[:, 1]) <= 90):
        span = np.ptp(xy, axis=0)
        if span.max() < 1.0:
            raise ScenarioError(
                f"{source}: the coordinates look like longitude/latitude (all within "
                f"[-180, 180] x [-90, 90], {span.max():.3g} units across); {hint}")


def _bounds(obstacles: list, points: list, pad: float = 0.05) -> tuple[float, ...]:
    xy = np.array([p for o in obstacles for p in o["vertices"]] + list(points), dtype=float)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    m = max(float((hi - lo).max()) * pad, 1e-6)
    return (lo[0] - m, lo[1] - m, hi[0] + m, hi[1] + m)


def _build(obstacles: list, start: Any, target: Any, bounds: Any, robot_radius: float,
           name: str | None, source: str, description: str | None = None
           ) -> tuple[dict[str, Any], str]:
    for key, v in (("start", start), ("target", target)):
        if v is None:
            raise ScenarioError(f"{source}: no {key} given (and no Point feature with role "
                                f"{key!r})")
    if bounds is None:
        try:
            bounds = _bounds(obstacles, [list(start), list(target)])
        except (TypeError, ValueError, OverflowError):
            bounds = None  # the Scenario reports the bad endpoint
    return dict(start=start, target=target, obstacles=obstacles,
                bounds=bounds if bounds is not None else (0.0, 0.0, 100.0, 100.0),
                robot_radius=robot_radius, name=name, description=description), source


def scenario_args_from_geojson(path_or_data: str | Path | dict,
                               start: Sequence[float] | None = None,
                               target: Sequence[float] | None = None,
                               bounds: Sequence[float] | None = None,
                               robot_radius: float | None = None, coordinates: str = "auto",
                               name: str | None = None, source: str | None = None
                               ) -> tuple[dict[str, Any], str]:
    """The Scenario arguments of a GeoJSON FeatureCollection, Feature or geometry, and the
    source's name (what :meth:`Scenario.from_geojson` builds from).

    Every Polygon (and each polygon of a MultiPolygon) is one obstacle, inner rings its
    holes. Point features with ``properties.role`` ``"start"``/``"target"`` give the
    endpoints when ``start``/``target`` are not passed; ``bounds`` defaults to the
    collection's ``bbox``, else the data's box with a 5 % margin. See the module docstring
    for the projection rule.
    """
    if isinstance(path_or_data, dict):
        data, src = path_or_data, source or "GeoJSON"
        stem = None
    else:
        p = Path(path_or_data)
        data, src, stem = read_json(p, "GeoJSON file"), source or str(p), p.stem
    if not isinstance(data, dict) or "type" not in data:
        raise ScenarioError(f"{src}: not a GeoJSON object (no 'type')")
    obstacles: list = []
    points: dict = {}
    if data["type"] == "FeatureCollection":
        feats = data.get("features")
        if not isinstance(feats, list):
            raise ScenarioError(f"{src}: 'features' must be a list")
    elif data["type"] == "Feature":
        feats = [data]
    else:
        feats = [{"type": "Feature", "geometry": data, "properties": {}}]
    check_obstacle_count(sum(_count_polygons(f.get("geometry")) for f in feats
                             if isinstance(f, dict)), src)
    for k, f in enumerate(feats):
        if not isinstance(f, dict) or f.get("type") != "Feature":
            raise ScenarioError(f"{src}: feature {k} is not a GeoJSON Feature")
        props = f.get("properties") if isinstance(f.get("properties"), dict) else {}
        if f.get("geometry") is None:
            raise ScenarioError(f"{src}: feature {k} has no geometry")
        _geometry(f["geometry"], f"{src}: feature {k}", obstacles, points, props.get("role"))
    xy = np.array([p for o in obstacles for r in [o["vertices"], *o["holes"]] for p in r]
                  + list(points.values()), dtype=float).reshape(-1, 2)
    _check_projection(data, xy, coordinates, src)
    props = data.get("properties") if isinstance(data.get("properties"), dict) else {}
    if bounds is None and isinstance(data.get("bbox"), list) and len(data["bbox"]) == 4:
        bounds = data["bbox"]
        if not all(finite_number(c) for c in bounds):
            raise ScenarioError(f"{src}: 'bbox' must be 4 finite numbers, got "
                                f"{str(bounds)[:80]}")
    r = robot_radius if robot_radius is not None else props.get("robot_radius", 0.0)
    if robot_radius is None and r is not None and not finite_number(r):
        raise ScenarioError(f"{src}: properties.robot_radius must be a number, got "
                            f"{str(r)[:60]!r}")
    nm = name if name is not None else (props.get("name") if isinstance(props.get("name"), str)
                                         else stem)
    return _build(obstacles, start if start is not None else points.get("start"),
                  target if target is not None else points.get("target"), bounds,
                  r if r is not None else 0.0, nm, src)


def _wkt_count(g: Any) -> int:
    """The polygons :func:`_wkt_obstacles` would list, counted by GEOS (no Python loop per
    polygon)."""
    if isinstance(g, Polygon):
        return 1
    if isinstance(g, MultiPolygon):
        return int(shapely.get_num_geometries(g))
    if isinstance(g, GeometryCollection):
        parts = shapely.get_parts(g)
        kind = shapely.get_type_id(parts)
        return (int(np.count_nonzero(kind == 3))
                + int(shapely.get_num_geometries(parts[kind == 6]).sum())
                + sum(_wkt_count(sub) for sub in parts[kind == 7]))
    return 0


def _wkt_obstacles(g: Any, source: str) -> list:
    if isinstance(g, Polygon):
        return [g]
    if isinstance(g, (MultiPolygon, GeometryCollection)):
        out = []
        for k, sub in enumerate(g.geoms):
            if not isinstance(sub, (Polygon, MultiPolygon)):
                raise ScenarioError(f"{source}: geometry {k} is a {sub.geom_type}; only "
                                    f"polygons can be obstacles")
            out.extend(_wkt_obstacles(sub, source))
        return out
    raise ScenarioError(f"{source}: a {g.geom_type} is not an obstacle (Polygon, "
                        f"MultiPolygon or a GeometryCollection of them)")


#: Deepest parenthesis nesting accepted in WKT (a polygon needs 2, a collection 1 more);
#: GEOS parses nesting recursively and overflows the C stack on 50,000 levels.
MAX_WKT_DEPTH = 32


def _wkt_depth(text: str) -> int:
    """The deepest nesting of parentheses in ``text`` (O(n), no Python loop per byte)."""
    b = np.frombuffer(text.encode("utf-8", "replace"), dtype=np.uint8)
    where = np.flatnonzero((b == ord("(")) | (b == ord(")")))
    if not len(where):
        return 0
    step = np.where(b[where] == ord("("), 1, -1).astype(np.int64)
    return int(np.cumsum(step).max())


def scenario_args_from_wkt(text_or_path: str | Path, start: Sequence[float],
                           target: Sequence[float], bounds: Sequence[float] | None = None,
                           robot_radius: float = 0.0, name: str | None = None
                           ) -> tuple[dict[str, Any], str]:
    """The Scenario arguments of WKT text or a ``.wkt`` file (Polygon, MultiPolygon or a
    GeometryCollection of them; holes kept; planar coordinates), and the source's name.

    Geometries with z and/or m values (``POLYGON Z``, ``MULTIPOLYGON M``, ``POLYGON ZM``, or
    three numbers per vertex) are read as their x, y: the extra values are dropped, as the
    GeoJSON reader drops a position's z."""
    s = str(text_or_path)
    if isinstance(text_or_path, Path) or s.lower().endswith(".wkt") or (
            "(" not in s and Path(s).exists()):
        p = Path(s)
        text, src, stem = read_text(p, "WKT file"), str(p), p.stem
    else:
        text, src, stem = s, "WKT", None
    if _wkt_depth(text) > MAX_WKT_DEPTH:
        raise ScenarioError(f"{src}: not usable WKT (parentheses nested deeper than "
                            f"{MAX_WKT_DEPTH} levels)")
    try:
        with np.errstate(over="ignore"):  # a number beyond a float is checked below
            g = shapely.from_wkt(text.strip())
    except (GEOSException, ValueError) as exc:
        raise ScenarioError(f"{src}: not valid WKT ({' '.join(str(exc).split())[:200]})"
                            ) from None
    if g is None or g.is_empty:
        raise ScenarioError(f"{src}: the WKT holds no geometry")
    check_obstacle_count(_wkt_count(g), src)
    for what, has, kw in (("z", shapely.has_z, "include_z"),
                          ("m", getattr(shapely, "has_m", None), "include_m")):
        if has is not None and has(g) and not np.all(  # dropped, but as GeoJSON: finite
                np.isfinite(shapely.get_coordinates(g, **{kw: True})[:, 2])):
            raise ScenarioError(f"{src}: a vertex has a non-finite {what} value (NaN or inf); "
                                f"{what} is dropped, but must be a number, as in GeoJSON")
    polys = _wkt_obstacles(shapely.force_2d(g), src)  # z and m dropped, as from GeoJSON
    for k, poly in enumerate(polys):
        if not np.all(np.isfinite(shapely.get_coordinates(poly))):
            raise ScenarioError(f"{src}: polygon {k} has a non-finite coordinate (NaN, inf, "
                                f"or a number too large for a float)")
    obstacles = [{"vertices": np.asarray(p.exterior.coords).tolist(),
                  "holes": [np.asarray(r.coords).tolist() for r in p.interiors]} for p in polys]
    return _build(obstacles, start, target, bounds, robot_radius,
                  name if name is not None else stem, src)
