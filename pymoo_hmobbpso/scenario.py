"""The workspace model: start, target, polygonal obstacles and the workspace bounds.

A :class:`Scenario` validates what the user gives (every bad item raises a
:class:`ScenarioError` that names it), keeps the obstacles exactly as given in
``.obstacles``, and derives what the evaluator needs: the effective obstacles
(inflated by the robot radius, holes filled) and their convex parts, each tagged with
the index of the obstacle it belongs to, so that a collision still counts once per
obstacle as the user gave it.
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

from pymoo_hmobbpso.errors import (
    ScenarioError,
)
from pymoo_hmobbpso.geometry import TOUCH_TOL, ConvexParts, convex_decomposition

FORMAT_VERSION = 1

__all__ = ["Scenario", "ScenarioError", "FORMAT_VERSION"]



def _finite_vector(value: Any, n: int, what: str, form: str, item: str) -> np.ndarray:
    """``value`` as a finite float array of shape (n,), or a ScenarioError naming ``what``."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{what} must be {form}, got {value!r}") from exc
    if v.shape != (n,):
        raise ScenarioError(f"{what} must be {form}, got {value!r}")
    if not np.all(np.isfinite(v)):
        raise ScenarioError(f"{what} has a non-finite {item} (NaN or inf): {value!r}")
    return v


def _as_point(value: Any, what: str) -> np.ndarray:
    return _finite_vector(value, 2, what, "a pair of numbers (x, y)", "coordinate")


def _as_ring(value: Any, what: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{what} must be a list of (x, y) vertices: {exc}") from exc
    if v.ndim != 2 or v.shape[1] != 2:
        raise ScenarioError(
            f"{what} must be a list of (x, y) vertices, got an array of shape {v.shape}"
        )
    if not np.all(np.isfinite(v)):
        raise ScenarioError(f"{what} has a non-finite coordinate (NaN or inf)")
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


def _polygon_from_vertices(v: np.ndarray, what: str) -> Polygon:
    ring = LinearRing(v)
    poly = Polygon(ring)
    d = v - v[0]
    scale = float(np.abs(d).max()) ** 2
    if np.abs(d[:, 0, None] * d[None, :, 1] - d[:, 1, None] * d[None, :, 0]).max() <= 1e-14 * scale:
        raise ScenarioError(f"{what} has zero area (its vertices are collinear)")
    if not ring.is_simple or not poly.is_valid or poly.area <= 0.0:
        reason = explain_validity(poly) if not poly.is_valid else "its boundary crosses itself"
        raise ScenarioError(f"{what} is not a simple polygon: self-intersecting ring ({reason})")
    return poly


class Scenario:
    """A 2-D workspace: start ``S``, target ``T``, simple-polygon obstacles and bounds.

    Parameters
    ----------
    start, target
        ``(x, y)`` of the robot's start and target (robot centre when ``robot_radius > 0``).
    obstacles
        A sequence of polygons, each a sequence of ``(x, y)`` vertices (either orientation;
        convex or not; a repeated closing vertex is allowed).
    bounds
        ``(xmin, ymin, xmax, ymax)`` of the rectangular workspace.
    robot_radius
        Obstacles are inflated by this radius (shapely ``buffer``), so a path point is the
        centre of a disc-shaped robot.
    name
        Optional name, used in plots and reports.
    """

    def __init__(
        self,
        start: Sequence[float],
        target: Sequence[float],
        obstacles: Iterable[Sequence[Sequence[float]]],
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
        except (TypeError, ValueError) as exc:
            raise ScenarioError(f"robot_radius must be a number, got {robot_radius!r}") from exc
        if not math.isfinite(r) or r < 0:
            raise ScenarioError(f"robot_radius must be finite and >= 0, got {robot_radius!r}")
        size = max(self.bounds[2] - self.bounds[0], self.bounds[3] - self.bounds[1])
        if r >= size:
            raise ScenarioError(
                f"robot_radius {r:g} is not smaller than the workspace ({size:g} across)"
            )
        self.robot_radius = r

        if isinstance(obstacles, (str, bytes)) or not isinstance(obstacles, Iterable):
            raise ScenarioError("obstacles must be a list of polygons (lists of (x, y) vertices)")
        rings = [_as_ring(o, f"obstacle {k}") for k, o in enumerate(obstacles)]
        self.obstacles: list[np.ndarray] = rings
        self._given = [_polygon_from_vertices(v, f"obstacle {k}") for k, v in enumerate(rings)]
        area = box(*self.bounds)
        for k, poly in enumerate(self._given):
            if not poly.intersects(area) or poly.intersection(area).area <= 0:
                raise ScenarioError(
                    f"obstacle {k} lies entirely outside the workspace bounds {self.bounds}"
                )

        self.start = _as_point(start, "start")
        self.target = _as_point(target, "target")
        for label, p in (("start", self.start), ("target", self.target)):
            self._check_free(label, p)
        if np.allclose(self.start, self.target, rtol=0, atol=TOUCH_TOL):
            raise ScenarioError(f"start and target are the same point {tuple(self.start)}")

    # ------------------------------------------------------------------ validation
    @staticmethod
    def _check_bounds(bounds: Sequence[float]) -> tuple[float, float, float, float]:
        b = _finite_vector(bounds, 4, "bounds", "(xmin, ymin, xmax, ymax)", "value")
        if not (b[0] < b[2] and b[1] < b[3]):
            raise ScenarioError(
                f"bounds must satisfy xmin < xmax and ymin < ymax, got {tuple(b.tolist())}"
            )
        return tuple(float(x) for x in b)  # type: ignore[return-value]

    def _check_free(self, label: str, p: np.ndarray) -> None:
        x0, y0, x1, y1 = self.bounds
        if not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
            raise ScenarioError(
                f"{label} {tuple(p.tolist())} is outside the workspace bounds {self.bounds}"
            )
        pt = shapely.Point(p)
        for k, poly in enumerate(self.effective_polygons):
            d = poly.distance(pt)
            if d <= TOUCH_TOL:
                where = "inside" if poly.contains(pt) else "on the boundary of"
                inflated = " (inflated by the robot radius)" if self.robot_radius > 0 else ""
                raise ScenarioError(
                    f"{label} {tuple(p.tolist())} is {where} obstacle {k}{inflated}"
                )

    # ------------------------------------------------------------------ derived geometry
    @cached_property
    def polygons(self) -> list[Polygon]:
        """The obstacles as shapely polygons, exactly as given (not inflated)."""
        return list(self._given)

    @cached_property
    def effective_polygons(self) -> list[Polygon]:
        """The obstacles the robot centre must avoid: inflated by ``robot_radius``, holes filled.

        A hole can only appear when inflation closes a pocket; a path from outside can
        neither enter nor see it, so filling it changes no collision and no distance.
        """
        out = []
        for poly in self._given:
            g = poly.buffer(self.robot_radius, quad_segs=16) if self.robot_radius > 0 else poly
            if g.geom_type == "MultiPolygon":  # cannot happen for a buffer >= 0, kept for safety
                g = shapely.union_all(list(g.geoms)).convex_hull
            out.append(Polygon(g.exterior))
        return out

    @cached_property
    def parts(self) -> ConvexParts:
        """Convex parts of the effective obstacles, packed for the evaluation kernels."""
        return convex_decomposition(self.effective_polygons)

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
        d["obstacles"] = [v.tolist() for v in self.obstacles]
        return d

    @classmethod
    def from_dict(cls, data: Any, source: str = "scenario") -> Scenario:
        """Build a scenario from the dict of the file format; errors name the bad key."""
        if not isinstance(data, dict):
            raise ScenarioError(f"{source}: the top level must be a JSON object")
        for key in ("start", "target", "obstacles"):
            if key not in data:
                raise ScenarioError(f"{source}: missing key {key!r}")
        obstacles = data["obstacles"]
        if not isinstance(obstacles, list):
            raise ScenarioError(f"{source}: 'obstacles' must be a list of polygons")
        polys = []
        for k, o in enumerate(obstacles):
            if isinstance(o, dict):
                if "vertices" not in o:
                    raise ScenarioError(f"{source}: obstacle {k} has no 'vertices' key")
                o = o["vertices"]
            if not isinstance(o, list):
                raise ScenarioError(f"{source}: obstacle {k} must be a list of [x, y] vertices")
            for j, v in enumerate(o):
                ok = isinstance(v, list) and len(v) == 2
                ok = ok and all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in v)
                if not ok:
                    raise ScenarioError(
                        f"{source}: obstacle {k} vertex {j} must be [x, y] numbers, got {v!r}"
                    )
            polys.append(o)
        for key in ("start", "target"):
            v = data[key]
            if not (isinstance(v, list) and len(v) == 2 and all(
                isinstance(c, (int, float)) and not isinstance(c, bool) for c in v
            )):
                raise ScenarioError(f"{source}: {key!r} must be [x, y] numbers, got {v!r}")
        bounds = data.get("bounds", [0.0, 0.0, 100.0, 100.0])
        if not (isinstance(bounds, list) and len(bounds) == 4):
            raise ScenarioError(f"{source}: 'bounds' must be [xmin, ymin, xmax, ymax]")
        radius = data.get("robot_radius", 0.0)
        if not isinstance(radius, (int, float)) or isinstance(radius, bool):
            raise ScenarioError(f"{source}: 'robot_radius' must be a number, got {radius!r}")
        name = data.get("name")
        if name is not None and not isinstance(name, str):
            raise ScenarioError(f"{source}: 'name' must be a string")
        try:
            return cls(
                data["start"], data["target"], polys, bounds=bounds, robot_radius=radius,
                name=name, description=data.get("description"),
            )
        except ScenarioError as exc:
            raise ScenarioError(f"{source}: {exc}") from None

    @classmethod
    def from_file(cls, path: str | Path) -> Scenario:
        """Read a scenario JSON file (format: ``docs/scenario-format.md``)."""
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as exc:
            raise ScenarioError(f"cannot read scenario file {str(p)!r}: {exc.strerror}") from None
        except UnicodeDecodeError as exc:
            raise ScenarioError(
                f"{p}: not a UTF-8 text file (byte {exc.start}: {exc.reason})"
            ) from None
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ScenarioError(
                f"{p}: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
            ) from None
        sc = cls.from_dict(data, source=str(p))
        if sc.name is None:
            sc.name = p.stem
        return sc

    def to_file(self, path: str | Path) -> Path:
        """Write the scenario as JSON; returns the path written."""
        p = Path(path)
        p.write_text(json.dumps(self.to_dict(), indent=2) + "\n", encoding="utf-8")
        return p

    @staticmethod
    def _builtin_dir() -> Path:
        packaged = resources.files("pymoo_hmobbpso") / "problems"
        if packaged.is_dir():
            return Path(str(packaged))
        return Path(__file__).resolve().parent.parent / "problems"  # source checkout

    @classmethod
    def builtin_names(cls) -> list[str]:
        """Names of the maps shipped with the package (the files in ``problems/``)."""
        return sorted(p.stem for p in cls._builtin_dir().glob("*.json"))

    @classmethod
    def builtin(cls, name: str) -> Scenario:
        """Load a shipped map by name, e.g. ``Scenario.builtin("paper-exp1")``."""
        names = cls.builtin_names()
        if name not in names:
            raise ScenarioError(
                f"unknown built-in scenario {name!r}; known: {', '.join(names) or '(none)'}"
            )
        return cls.from_file(cls._builtin_dir() / f"{name}.json")

    @classmethod
    def load(cls, name_or_path: str | Path) -> Scenario:
        """A built-in name or a path to a scenario file (what the command line accepts)."""
        s = str(name_or_path)
        if s in cls.builtin_names():
            return cls.builtin(s)
        if s.endswith(".json") or Path(s).exists():
            return cls.from_file(s)
        raise ScenarioError(
            f"{s!r} is neither a built-in scenario nor a file; "
            f"known built-ins: {', '.join(cls.builtin_names())}"
        )

    # ------------------------------------------------------------------ misc
    def with_radius(self, robot_radius: float) -> Scenario:
        """A copy with another robot radius."""
        return Scenario(self.start, self.target, self.obstacles, self.bounds, robot_radius,
                        self.name, self.description)

    def with_endpoints(self, start: Sequence[float] | None = None,
                       target: Sequence[float] | None = None) -> Scenario:
        """A copy with another start and/or target (validated like a new scenario)."""
        return Scenario(self.start if start is None else start,
                        self.target if target is None else target,
                        self.obstacles, self.bounds, self.robot_radius, self.name,
                        self.description)

    def __repr__(self) -> str:
        nm = f"{self.name!r}, " if self.name else ""
        return (f"Scenario({nm}start={tuple(self.start.tolist())}, "
                f"target={tuple(self.target.tolist())}, {self.n_obstacles} obstacles, "
                f"bounds={self.bounds}, robot_radius={self.robot_radius})")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scenario):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]
