"""The workspace model: start, target, polygonal obstacles (holes allowed) and the bounds.

A :class:`Scenario` validates what the user gives (every bad item raises a
:class:`ScenarioError` that names it), keeps the obstacles exactly as given in
``.obstacles`` (the outer rings) and ``.holes``, and derives what the evaluator needs:
the effective obstacles (inflated by the robot radius) and their convex parts, each
tagged with the index of the obstacle it belongs to, so that a collision still counts
once per obstacle as the user gave it.

Maps from elsewhere come in through :meth:`Scenario.from_occupancy_grid` (ROS
``map_server`` YAML or an image), :meth:`Scenario.from_geojson` and
:meth:`Scenario.from_wkt` (see :mod:`pymoo_hmobbpso.importers`); :meth:`Scenario.load`
picks the reader from the file name.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LinearRing, Polygon, box
from shapely.validation import explain_validity

from pymoo_hmobbpso.errors import ScenarioError
from pymoo_hmobbpso.geometry import ConvexParts, convex_decomposition, touch_tolerance
from pymoo_hmobbpso.importers._common import (
    COORD_LIMIT,
    MAX_EDGE_PAIRS,
    MAX_FILE_BYTES,
    MAX_INFLATE_PAIRS,
    MAX_OBSTACLES,
    MIN_EXTENT,
    check_edge_pairs,
    check_obstacle_count,
    read_json,
)

#: Version of the scenario file format written by :meth:`Scenario.to_dict` (2: holes).
FORMAT_VERSION = 2

__all__ = ["Scenario", "ScenarioError", "FORMAT_VERSION", "COORD_LIMIT", "MIN_EXTENT",
           "MAX_FILE_BYTES", "MAX_OBSTACLES", "MAX_EDGE_PAIRS", "MAX_INFLATE_PAIRS"]


def _plain(p: Any) -> tuple[float, ...]:
    """A point as a tuple of plain floats (prints ``(10.0, 5.0)``, not ``np.float64``)."""
    return tuple(float(x) for x in np.asarray(p, dtype=float).ravel())


def _in_range(v: np.ndarray, what: str) -> None:
    big = float(np.abs(v).max(initial=0.0))
    if big > COORD_LIMIT:
        raise ScenarioError(
            f"{what} has a coordinate of magnitude {big:.3g}; coordinates must lie within "
            f"+-{COORD_LIMIT:g} (rescale or shift the map)")


def _finite_vector(value: Any, n: int, what: str, form: str, item: str) -> np.ndarray:
    """``value`` as a finite float array of shape (n,), or a ScenarioError naming ``what``."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ScenarioError(f"{what} must be {form}, got {_short(value)}") from exc
    if v.shape != (n,):
        raise ScenarioError(f"{what} must be {form}, got {_short(value)}")
    if not np.all(np.isfinite(v)):
        raise ScenarioError(f"{what} has a non-finite {item} (NaN or inf): {_short(value)}")
    _in_range(v, what)
    return v


def _short(value: Any, limit: int = 80) -> str:
    try:
        text = repr(value)
    except (ValueError, RecursionError):  # a 5000-digit int, a deep list
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _as_point(value: Any, what: str) -> np.ndarray:
    return _finite_vector(value, 2, what, "a pair of numbers (x, y)", "coordinate")


def _as_ring(value: Any, what: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ScenarioError(f"{what} must be a list of (x, y) vertices: {exc}") from exc
    if v.ndim != 2 or v.shape[1] != 2:
        raise ScenarioError(
            f"{what} must be a list of (x, y) vertices, got an array of shape {v.shape}"
        )
    if not np.all(np.isfinite(v)):
        raise ScenarioError(f"{what} has a non-finite coordinate (NaN or inf)")
    _in_range(v, what)
    if len(v) > 1 and np.array_equal(v[0], v[-1]):
        v = v[:-1]  # an explicitly closed ring
    # drop consecutive duplicates, they carry no geometry
    keep = np.ones(len(v), dtype=bool)
    if len(v) > 1:
        keep[1:] = np.any(v[1:] != v[:-1], axis=1)
    v = v[keep]
    if len(v) < 3:
        raise ScenarioError(f"{what} has {len(v)} distinct vertices; a polygon needs at least 3")
    return v


def _check_ring(v: np.ndarray, what: str) -> Polygon:
    """The ring as a polygon, after the zero-area and simplicity checks (O(n) memory)."""
    d = v - v[0]
    scale = float(np.abs(d).max()) ** 2
    far = d[int(np.argmax(np.abs(d).max(axis=1)))]  # the vertex farthest from v[0]
    if np.abs(far[0] * d[:, 1] - far[1] * d[:, 0]).max() <= 1e-14 * scale:
        raise ScenarioError(f"{what} has zero area (its vertices are collinear)")
    poly = Polygon(v)
    # a hole-free polygon is valid iff its ring is simple; GEOS decides that 10x faster
    # than full validity on big non-convex rings
    if not LinearRing(v).is_simple or poly.area <= 0.0:
        reason = explain_validity(poly) if not poly.is_valid else "its boundary crosses itself"
        raise ScenarioError(f"{what} is not a simple polygon: self-intersecting ring ({reason})")
    return poly


def _polygon(shell: np.ndarray, holes: list[np.ndarray], what: str) -> Polygon:
    outer = _check_ring(shell, what)
    if not holes:
        return outer
    shapely.prepare(outer)  # one index for all holes: 4,900 holes in a 40,000-vertex ring
    # took 1.8 s unprepared, 0.01 s prepared
    for j, h in enumerate(holes):
        hp = _check_ring(h, f"{what} hole {j}")
        if not outer.covers(hp):
            raise ScenarioError(f"{what} hole {j} is not inside the obstacle's outer ring")
    poly = Polygon(shell, holes)
    if not poly.is_valid:
        raise ScenarioError(f"{what} is not a valid polygon with holes: "
                            f"{explain_validity(poly)} (holes must not overlap each other)")
    if poly.area <= 0.0:
        raise ScenarioError(f"{what} has zero area (its holes cover it)")
    return poly


def _split_obstacle(o: Any, what: str) -> tuple[Any, list]:
    """(shell, holes) of an obstacle given as vertices, a dict or a shapely Polygon."""
    if isinstance(o, Polygon):
        if o.is_empty:
            raise ScenarioError(f"{what} is an empty polygon")
        return (np.asarray(o.exterior.coords),
                [np.asarray(r.coords) for r in o.interiors])
    if isinstance(o, dict):
        if "vertices" not in o:
            raise ScenarioError(f"{what} has no 'vertices' key")
        holes = o.get("holes", [])
        if isinstance(holes, (str, bytes)) or not isinstance(holes, Iterable):
            raise ScenarioError(f"{what}: 'holes' must be a list of rings")
        return o["vertices"], list(holes)
    return o, []


class Scenario:
    """A 2-D workspace: start ``S``, target ``T``, polygon obstacles and bounds.

    Parameters
    ----------
    start, target
        ``(x, y)`` of the robot's start and target (robot centre when ``robot_radius > 0``).
    obstacles
        A sequence of polygons, each a sequence of ``(x, y)`` vertices (either orientation;
        convex or not; a repeated closing vertex is allowed), a dict ``{"vertices": ring,
        "holes": [ring, ...]}`` or a shapely ``Polygon`` (holes kept).
    bounds
        ``(xmin, ymin, xmax, ymax)`` of the rectangular workspace.
    robot_radius
        Obstacles are inflated by this radius (shapely ``buffer``), so a path point is the
        centre of a disc-shaped robot.
    name
        Optional name, used in plots and reports.

    Coordinates must lie within +-:data:`COORD_LIMIT`; each side of the bounds must be at
    least :data:`MIN_EXTENT` and 1e-4 of the largest |bound|. The touch tolerance is
    ``tol = 1e-9 * extent / 100`` (``extent`` the longer side): 1e-9 on a 100-unit map.
    """

    def __init__(
        self,
        start: Sequence[float],
        target: Sequence[float],
        obstacles: Iterable[Any],
        bounds: Sequence[float] = (0.0, 0.0, 100.0, 100.0),
        robot_radius: float = 0.0,
        name: str | None = None,
        description: str | None = None,
    ) -> None:
        self.name = None if name is None else str(name)
        self.description = None if description is None else str(description)
        self.bounds = self._check_bounds(bounds)
        try:
            r = float(robot_radius)
        except (TypeError, ValueError, OverflowError) as exc:
            raise ScenarioError(
                f"robot_radius must be a number, got {_short(robot_radius)}") from exc
        if not math.isfinite(r) or r < 0:
            raise ScenarioError(f"robot_radius must be finite and >= 0, got {robot_radius!r}")
        size = max(self.bounds[2] - self.bounds[0], self.bounds[3] - self.bounds[1])
        if r >= size:
            raise ScenarioError(
                f"robot_radius {r:g} is not smaller than the workspace ({size:g} across)"
            )
        self.robot_radius = r
        #: Touch tolerance of the evaluator, relative to the workspace's size.
        self.tol = touch_tolerance(size)
        #: The occupancy grid a map was made from (drawn under the polygons), or None.
        self.grid: Any = None

        if isinstance(obstacles, (str, bytes, Polygon)) or not isinstance(obstacles, Iterable):
            raise ScenarioError("obstacles must be a list of polygons (lists of (x, y) vertices)")
        obstacles = list(obstacles)
        check_obstacle_count(len(obstacles), "Scenario")  # as for a file: before any check
        shells, holes = [], []
        for k, o in enumerate(obstacles):
            shell, hs = _split_obstacle(o, f"obstacle {k}")
            shells.append(_as_ring(shell, f"obstacle {k}"))
            holes.append([_as_ring(h, f"obstacle {k} hole {j}") for j, h in enumerate(hs)])
            # before GEOS checks or inflates it
            check_edge_pairs([shells[-1], *holes[-1]], f"obstacle {k}", r)
        self.obstacles: list[np.ndarray] = shells
        #: Holes of each obstacle (lists of rings; empty for a simple polygon).
        self.holes: list[list[np.ndarray]] = holes
        self._given = [_polygon(v, h, f"obstacle {k}")
                       for k, (v, h) in enumerate(zip(shells, holes, strict=True))]
        area = box(*self.bounds)
        x0, y0, x1, y1 = self.bounds
        for k, poly in enumerate(self._given):
            bx0, by0, bx1, by1 = poly.bounds
            if bx0 >= x0 and by0 >= y0 and bx1 <= x1 and by1 <= y1:
                continue  # inside the bounds (its area is positive): no overlay needed
            if not poly.intersects(area) or poly.intersection(area).area <= 0:
                raise ScenarioError(
                    f"obstacle {k} lies entirely outside the workspace bounds {self.bounds}"
                )

        self.start = _as_point(start, "start")
        self.target = _as_point(target, "target")
        for label, p in (("start", self.start), ("target", self.target)):
            self._check_free(label, p)
        if np.allclose(self.start, self.target, rtol=0, atol=self.tol):
            raise ScenarioError(f"start and target are the same point {_plain(self.start)}")

    # ------------------------------------------------------------------ validation
    @staticmethod
    def _check_bounds(bounds: Sequence[float]) -> tuple[float, float, float, float]:
        b = _finite_vector(bounds, 4, "bounds", "(xmin, ymin, xmax, ymax)", "value")
        if not (b[0] < b[2] and b[1] < b[3]):
            raise ScenarioError(
                f"bounds must satisfy xmin < xmax and ymin < ymax, got {_plain(b)}"
            )
        side = float(min(b[2] - b[0], b[3] - b[1]))
        need = max(MIN_EXTENT, 1e-4 * float(np.abs(b).max()))
        if side < need:
            raise ScenarioError(
                f"bounds {_plain(b)} are {side:.3g} across; a side must be at least {need:.3g} "
                f"({MIN_EXTENT:g} and 1e-4 of the largest coordinate)")
        return tuple(float(x) for x in b)  # type: ignore[return-value]

    def _check_free(self, label: str, p: np.ndarray) -> None:
        x0, y0, x1, y1 = self.bounds
        if not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
            raise ScenarioError(
                f"{label} {_plain(p)} is outside the workspace bounds {self.bounds}"
            )
        pt = shapely.Point(p)
        for k, poly in enumerate(self.effective_polygons):
            d = poly.distance(pt)
            if d <= self.tol:
                where = "inside" if poly.contains(pt) else "on the boundary of"
                inflated = " (inflated by the robot radius)" if self.robot_radius > 0 else ""
                raise ScenarioError(f"{label} {_plain(p)} is {where} obstacle {k}{inflated}")

    # ------------------------------------------------------------------ derived geometry
    @cached_property
    def polygons(self) -> list[Polygon]:
        """The obstacles as shapely polygons, exactly as given (not inflated, holes kept)."""
        return list(self._given)

    @cached_property
    def effective_polygons(self) -> list[Polygon]:
        """The obstacles the robot centre must avoid: inflated by ``robot_radius``.

        The holes of an obstacle given with holes are kept (shrunk by the radius; a hole
        narrower than the robot disappears). An obstacle given without holes has any hole
        that inflation closes filled: a path from outside can neither enter nor see it.
        """
        out = []
        for poly in self._given:
            g = poly.buffer(self.robot_radius, quad_segs=16) if self.robot_radius > 0 else poly
            if g.is_empty or g.area < poly.area:
                # GEOS returns an empty polygon for a radius far below the coordinates'
                # precision (1e-30 on a 100-unit map): the obstacle, not nothing
                g = poly
            if g.geom_type == "MultiPolygon":  # cannot happen for a buffer >= 0, kept for safety
                g = shapely.union_all(list(g.geoms)).convex_hull
            out.append(g if len(poly.interiors) else Polygon(g.exterior))
        return out

    @cached_property
    def parts(self) -> ConvexParts:
        """Convex parts of the effective obstacles, packed for the evaluation kernels."""
        return convex_decomposition(self.effective_polygons, tol=self.tol)

    @property
    def n_obstacles(self) -> int:
        return len(self.obstacles)

    @property
    def distance_st(self) -> float:
        """Euclidean distance from start to target."""
        return float(np.hypot(*(self.target - self.start)))

    # ------------------------------------------------------------------ files
    def to_dict(self) -> dict[str, Any]:
        """The scenario as a JSON-ready dict (the documented file format)."""
        d: dict[str, Any] = {"format": "pymoo-hmobbpso-scenario", "version": FORMAT_VERSION}
        if self.name is not None:
            d["name"] = self.name
        if self.description is not None:
            d["description"] = self.description
        d["bounds"] = list(self.bounds)
        d["start"] = self.start.tolist()
        d["target"] = self.target.tolist()
        d["robot_radius"] = self.robot_radius
        d["obstacles"] = [
            {"vertices": v.tolist(), "holes": [h.tolist() for h in hs]} if hs else v.tolist()
            for v, hs in zip(self.obstacles, self.holes, strict=True)
        ]
        return d

    @staticmethod
    def _check_vertices(o: Any, what: str, source: str) -> None:
        if not isinstance(o, list):
            raise ScenarioError(f"{source}: {what} must be a list of [x, y] vertices")
        for j, v in enumerate(o):
            ok = isinstance(v, list) and len(v) == 2
            ok = ok and all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in v)
            if not ok:
                raise ScenarioError(
                    f"{source}: {what} vertex {j} must be [x, y] numbers, got {_short(v)}"
                )

    @classmethod
    def from_dict(cls, data: Any, source: str = "scenario") -> Scenario:
        """Build a scenario from the dict of the file format; errors name the bad key."""
        if not isinstance(data, dict):
            raise ScenarioError(f"{source}: the top level must be a JSON object")
        version = data.get("version", 1)
        if isinstance(version, int) and not isinstance(version, bool) and \
                version > FORMAT_VERSION:
            raise ScenarioError(f"{source}: format version {version} is newer than this "
                                f"package reads ({FORMAT_VERSION}); upgrade pymoo-hmobbpso")
        for key in ("start", "target", "obstacles"):
            if key not in data:
                raise ScenarioError(f"{source}: missing key {key!r}")
        obstacles = data["obstacles"]
        if not isinstance(obstacles, list):
            raise ScenarioError(f"{source}: 'obstacles' must be a list of polygons")
        check_obstacle_count(len(obstacles), source)
        polys: list[Any] = []
        for k, o in enumerate(obstacles):
            holes: list = []
            if isinstance(o, dict):
                if "vertices" not in o:
                    raise ScenarioError(f"{source}: obstacle {k} has no 'vertices' key")
                holes = o.get("holes", [])
                if not isinstance(holes, list):
                    raise ScenarioError(f"{source}: obstacle {k} 'holes' must be a list of "
                                        f"rings")
                o = o["vertices"]
            cls._check_vertices(o, f"obstacle {k}", source)
            for j, h in enumerate(holes):
                cls._check_vertices(h, f"obstacle {k} hole {j}", source)
            polys.append({"vertices": o, "holes": holes} if holes else o)
        for key in ("start", "target"):
            v = data[key]
            if not (isinstance(v, list) and len(v) == 2 and all(
                isinstance(c, (int, float)) and not isinstance(c, bool) for c in v
            )):
                raise ScenarioError(f"{source}: {key!r} must be [x, y] numbers, got {_short(v)}")
        bounds = data.get("bounds", [0.0, 0.0, 100.0, 100.0])
        if not (isinstance(bounds, list) and len(bounds) == 4 and all(
                isinstance(c, (int, float)) and not isinstance(c, bool) for c in bounds)):
            raise ScenarioError(f"{source}: 'bounds' must be [xmin, ymin, xmax, ymax] numbers, "
                                f"got {_short(bounds)}")
        radius = data.get("robot_radius", 0.0)
        if not isinstance(radius, (int, float)) or isinstance(radius, bool):
            raise ScenarioError(f"{source}: 'robot_radius' must be a number, got {_short(radius)}")
        name = data.get("name")
        if name is not None and not isinstance(name, str):
            raise ScenarioError(f"{source}: 'name' must be a string")
        description = data.get("description")
        if description is not None and not isinstance(description, str):
            raise ScenarioError(f"{source}: 'description' must be a string")
        try:
            return cls(
                data["start"], data["target"], polys, bounds=bounds, robot_radius=radius,
                name=name, description=description,
            )
        except ScenarioError as exc:
            raise ScenarioError(f"{source}: {exc}") from None

    @classmethod
    def from_file(cls, path: str | Path) -> Scenario:
        """Read a scenario JSON file (format: ``docs/scenario-format.md``)."""
        p = Path(path)
        data = read_json(p, "scenario file")
        sc = cls.from_dict(data, source=str(p))
        if sc.name is None:
            sc.name = p.stem
        return sc

    def to_file(self, path: str | Path) -> Path:
        """Write the scenario as JSON; returns the path written."""
        p = Path(path)
        p.write_text(json.dumps(self.to_dict(), indent=2) + "\n", encoding="utf-8")
        return p

    def to_geojson(self) -> dict[str, Any]:
        """The scenario as a GeoJSON FeatureCollection (planar x, y as coordinates).

        One Polygon feature per obstacle (holes as inner rings; ``role: "obstacle"``), the
        start and target as Point features (``role: "start"``/``"target"``), the bounds as
        the collection's ``bbox``; :meth:`from_geojson` reads it back.
        """
        feats: list[dict[str, Any]] = []
        for k, (v, hs) in enumerate(zip(self.obstacles, self.holes, strict=True)):
            rings = [np.vstack([r, r[:1]]).tolist() for r in (v, *hs)]
            feats.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": rings},
                          "properties": {"role": "obstacle", "index": k}})
        for role, p in (("start", self.start), ("target", self.target)):
            feats.append({"type": "Feature", "geometry": {"type": "Point",
                                                           "coordinates": p.tolist()},
                          "properties": {"role": role}})
        out: dict[str, Any] = {"type": "FeatureCollection", "bbox": list(self.bounds),
                               "features": feats,
                               "properties": {"name": self.name,
                                              "robot_radius": self.robot_radius}}
        return out

    # ------------------------------------------------------------------ importers
    @classmethod
    def from_occupancy_grid(cls, path: str | Path, start: Sequence[float] | None = None,
                            target: Sequence[float] | None = None,
                            robot_radius: float | None = None, **options: Any) -> Scenario:
        """A scenario from a ROS ``map_server`` YAML or an occupancy image (PGM, PNG).

        ``robot_radius`` defaults to the YAML's ``robot_radius`` key, else 0.

        See :func:`pymoo_hmobbpso.importers.grid.scenario_args_from_grid` for the options
        (``resolution``, ``origin``, ``unknown``, ``tolerance``, ``min_speck_area``, ...)
        and ``docs/real-maps.md`` for the coordinate, tolerance and speck rules.
        """
        from pymoo_hmobbpso.importers.grid import scenario_args_from_grid

        kwargs, grid = scenario_args_from_grid(path, start=start, target=target,
                                               robot_radius=robot_radius, **options)
        return cls._from_args(kwargs, grid.source, grid)

    @classmethod
    def from_geojson(cls, path_or_data: str | Path | dict, start: Sequence[float] | None = None,
                     target: Sequence[float] | None = None, **options: Any) -> Scenario:
        """A scenario from GeoJSON Polygon/MultiPolygon features (a file or a dict).

        Coordinates are taken as planar; data that looks like longitude/latitude is refused
        unless ``coordinates="planar"`` (see
        :func:`pymoo_hmobbpso.importers.vector.scenario_args_from_geojson`).
        """
        from pymoo_hmobbpso.importers.vector import scenario_args_from_geojson

        kwargs, source = scenario_args_from_geojson(path_or_data, start=start, target=target,
                                                    **options)
        return cls._from_args(kwargs, source)

    @classmethod
    def from_wkt(cls, text_or_path: str | Path, start: Sequence[float],
                 target: Sequence[float], **options: Any) -> Scenario:
        """A scenario from WKT (a string or a ``.wkt`` file): Polygon, MultiPolygon or a
        GeometryCollection of them."""
        from pymoo_hmobbpso.importers.vector import scenario_args_from_wkt

        kwargs, source = scenario_args_from_wkt(text_or_path, start=start, target=target,
                                                **options)
        return cls._from_args(kwargs, source)

    @classmethod
    def _from_args(cls, kwargs: dict[str, Any], source: str, grid: Any = None) -> Scenario:
        try:
            sc = cls(**kwargs)
        except ScenarioError as exc:
            raise ScenarioError(f"{source}: {exc}") from None
        sc.grid = grid
        return sc

    # ------------------------------------------------------------------ built-ins
    @staticmethod
    def _builtin_dir() -> Path:
        packaged = resources.files("pymoo_hmobbpso") / "problems"
        if packaged.is_dir():
            return Path(str(packaged))
        return Path(__file__).resolve().parent.parent / "problems"  # source checkout

    @classmethod
    def builtin_names(cls, grids: bool = False) -> list[str]:
        """Names of the maps shipped with the package: the scenario files in ``problems/``;
        with ``grids=True`` also the occupancy-grid maps (``floor-plan``), real-map examples
        on which the paper's encoding, which cannot double back, finds no path."""
        d = cls._builtin_dir()
        names = {p.stem for p in d.glob("*.json")}
        if grids:
            names |= {p.stem for p in d.glob("*.yaml")}
        return sorted(names)

    @classmethod
    def builtin(cls, name: str) -> Scenario:
        """Load a shipped map by name, e.g. ``Scenario.builtin("paper-exp1")`` or
        ``Scenario.builtin("floor-plan")``."""
        names = cls.builtin_names(grids=True)
        if name not in names:
            raise ScenarioError(
                f"unknown built-in scenario {name!r}; known: {', '.join(names) or '(none)'}"
            )
        path = cls._builtin_dir() / f"{name}.json"
        if path.exists():
            return cls.from_file(path)
        return cls.from_occupancy_grid(cls._builtin_dir() / f"{name}.yaml")

    #: File name endings :meth:`load` reads as occupancy grids, GeoJSON and WKT.
    GRID_SUFFIXES = (".yaml", ".yml", ".pgm", ".png")
    GEOJSON_SUFFIXES = (".geojson",)
    WKT_SUFFIXES = (".wkt",)

    @classmethod
    def load(cls, name_or_path: str | Path, start: Sequence[float] | None = None,
             target: Sequence[float] | None = None, **options: Any) -> Scenario:
        """A built-in name or a path to a scenario, grid (YAML/PGM/PNG), GeoJSON or WKT
        file (what the command line accepts). ``start`` / ``target`` replace the map's (and
        are needed where the file has none); ``options`` go to the importer."""
        s = str(name_or_path)
        suffix = Path(s).suffix.lower()
        if s in cls.builtin_names(grids=True):
            sc = cls.builtin(s)
        elif suffix in cls.GRID_SUFFIXES:
            return cls.from_occupancy_grid(s, start=start, target=target, **options)
        elif suffix in cls.GEOJSON_SUFFIXES:
            return cls.from_geojson(s, start=start, target=target, **options)
        elif suffix in cls.WKT_SUFFIXES:
            if start is None or target is None:
                raise ScenarioError(f"{s}: a WKT file holds no start and target; give both")
            return cls.from_wkt(s, start=start, target=target, **options)
        elif suffix == ".json" or Path(s).exists():
            data = read_json(Path(s), "scenario file")
            if isinstance(data, dict) and data.get("type") in ("FeatureCollection", "Feature",
                                                               "Polygon", "MultiPolygon"):
                return cls.from_geojson(data, start=start, target=target,
                                        source=s, **options)
            sc = cls.from_dict(data, source=s)
            if sc.name is None:
                sc.name = Path(s).stem
        else:
            raise ScenarioError(
                f"{s!r} is neither a built-in scenario nor a file; "
                f"known built-ins: {', '.join(cls.builtin_names())}"
            )
        if start is not None or target is not None:
            sc = sc.with_endpoints(start, target)
        return sc

    # ------------------------------------------------------------------ misc
    def _obstacle_args(self) -> list[Any]:
        return [{"vertices": v, "holes": hs} if hs else v
                for v, hs in zip(self.obstacles, self.holes, strict=True)]

    def _copy(self, **kw: Any) -> Scenario:
        args = dict(start=self.start, target=self.target, obstacles=self._obstacle_args(),
                    bounds=self.bounds, robot_radius=self.robot_radius, name=self.name,
                    description=self.description)
        args.update(kw)
        sc = Scenario(**args)
        sc.grid = self.grid
        return sc

    def with_radius(self, robot_radius: float) -> Scenario:
        """A copy with another robot radius."""
        return self._copy(robot_radius=robot_radius)

    def with_endpoints(self, start: Sequence[float] | None = None,
                       target: Sequence[float] | None = None) -> Scenario:
        """A copy with another start and/or target (validated like a new scenario)."""
        return self._copy(start=self.start if start is None else start,
                          target=self.target if target is None else target)

    def __repr__(self) -> str:
        nm = f"{self.name!r}, " if self.name else ""
        return (f"Scenario({nm}start={_plain(self.start)}, "
                f"target={_plain(self.target)}, {self.n_obstacles} obstacles, "
                f"bounds={self.bounds}, robot_radius={self.robot_radius})")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scenario):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]
