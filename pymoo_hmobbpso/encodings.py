"""Encodings that reach the limit: as many S-T lines as the map needs, and route frames.

The paper's encoding (:class:`~pymoo_hmobbpso.PathPlanning`, m lines perpendicular to the
straight segment S-T) stays the default and is not changed here. This module adds two
options, built on it:

- ``n_lines="auto"`` (:func:`auto_lines`, :func:`encoded_problem`): the smallest m, on a
  ladder searched upward, whose encoded optimum (:func:`shortest_encoded_path`) is within a
  tolerance of the true shortest path (:func:`shortest_path`);
- a *route frame* (:func:`route_frame`, :class:`RoutePlanning`): the m lines are normals of a
  reference route (by default the visibility-graph shortest path) instead of the segment S-T,
  so paths that double back (rooms, doors, spirals) are expressible.

``PathPlanning`` itself cannot take these options: the planners that choose m and the route
import ``PathPlanning``, and the package keeps its imports free of cycles. The options are
therefore spelled ``encoded_problem(scenario, n_lines="auto", frame="route")``, which returns
a ``PathPlanning`` or a :class:`RoutePlanning` (a ``PathPlanning`` subclass).

How the route-frame lines are placed (``docs/plan.md``):

1. a line through every inner corner of the route, along the angle bisector of the corner
   (so that ``y' = 0`` on every line is the route itself, corners included);
2. more lines inside the route's segments, perpendicular to them, spread by arc length
   (every segment gets a share of the remaining lines proportional to its length);
3. each line's half-lengths on both sides are the free width along it: from its origin on the
   route to the first obstacle or wall (0 on the obstacle side of a corner), so no line reaches
   through a wall into another corridor;
4. then no two lines may cross inside their extents: where two would, the one that reaches
   farther from its origin is cut to 0.9 of the distance to the crossing. At sharp turns this
   is what keeps the bisector lines and their neighbours apart.

Route-frame paths are evaluated exactly: waypoints (origin + y' x normal of each line), then
:func:`~pymoo_hmobbpso.postprocess.path_objectives` (the package's compiled collision and
clearance kernel and the numpy length and smoothness of polylines). theta_0, the first turn of
the smoothness objective, is measured against ``heading``: by default the route's first
direction (the way the robot leaves S along the route), or any direction given, e.g. S->T to
score paths exactly as the paper's problem does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from pymoo.core.problem import Problem
from shapely.geometry import LineString

from pymoo_hmobbpso.checks import check_float, check_int
from pymoo_hmobbpso.errors import HMOBBPSOError, NoPathError
from pymoo_hmobbpso.geometry import path_collisions_and_clearance
from pymoo_hmobbpso.planners import shortest_encoded_path, shortest_path
from pymoo_hmobbpso.postprocess import path_objectives
from pymoo_hmobbpso.problem import PathPlanning
from pymoo_hmobbpso.scenario import Scenario

__all__ = ["AUTO_LADDER", "AutoLines", "RouteFrame", "RoutePlanning", "auto_lines",
           "encoded_problem", "route_frame", "clearance_routes"]

#: The values of m that ``n_lines="auto"`` tries, in order; the last is the cap.
AUTO_LADDER = (1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 14, 16, 20, 24, 28, 32, 40, 48, 56, 64)
#: Grid values per line of the encoded optimum computed while searching m (its refinement
#: removes the grid: the refined value does not depend on it once the grid finds the class).
AUTO_RESOLUTION = 200
#: A line whose extent is cut is cut to this fraction of the distance to the crossing.
_CROSS_KEEP = 0.9

_AUTO_CACHE: dict[tuple, AutoLines] = {}


# ====================================================================== n_lines="auto"
@dataclass(frozen=True)
class AutoLines:
    """What :func:`auto_lines` found.

    ``n_lines`` is the chosen m; ``gap`` its encoded optimum's length / true shortest - 1;
    ``reached`` whether the gap is within ``tol`` (False: the cap was hit and ``n_lines`` is
    the ladder's best); ``tried`` the (m, gap) pairs computed, in order (inf: no encoded
    path with that m).
    """

    n_lines: int
    gap: float
    tol: float
    reached: bool
    encoded_length: float
    shortest_length: float
    tried: tuple[tuple[int, float], ...] = field(default=(), repr=False)


def auto_lines(scenario: Scenario, tol: float = 0.005, *, max_lines: int = AUTO_LADDER[-1],
               resolution: int = AUTO_RESOLUTION, alpha: float = 1.0,
               wall_clearance: bool = False) -> AutoLines:
    """The smallest m of :data:`AUTO_LADDER` (up to ``max_lines``) whose encoded optimum is
    within ``tol`` (relative) of the true shortest path.

    The ladder is searched upward and the first m within the tolerance is returned; the
    encoded optimum is not monotone in m (the lines move when m changes), so a smaller m off
    the ladder may also qualify. When no m up to the cap qualifies, the m with the smallest
    gap is returned with ``reached=False``. Results are cached per scenario and settings.
    Raises :class:`NoPathError` when S and T are not connected at all.
    """
    if not isinstance(scenario, Scenario):
        raise HMOBBPSOError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    tol = check_float(tol, "tol", 0.0, low_open=True)
    max_lines = check_int(max_lines, "max_lines", 1)
    key = (repr(scenario.to_dict()), tol, max_lines, resolution, alpha, bool(wall_clearance))
    if key in _AUTO_CACHE:
        return _AUTO_CACHE[key]
    true = shortest_path(scenario).length
    tried: list[tuple[int, float]] = []
    best = (np.inf, 0, np.inf)
    ladder = [m for m in AUTO_LADDER if m < max_lines] + [max_lines]
    for m in ladder:
        problem = PathPlanning(scenario, n_lines=m, alpha=alpha, wall_clearance=wall_clearance)
        try:
            length = shortest_encoded_path(problem, resolution).length
        except NoPathError:
            length = np.inf
        gap = length / true - 1.0
        tried.append((m, gap))
        if gap < best[0]:
            best = (gap, m, length)
        if gap <= tol:
            break
    gap, m, length = best
    if m == 0:
        raise NoPathError(f"no collision-free path of the S-T encoding with up to {max_lines} "
                          f"lines exists on {scenario.name or 'the scenario'}; try a route "
                          f"frame (frame='route')")
    result = AutoLines(n_lines=m, gap=float(gap), tol=tol, reached=bool(gap <= tol),
                       encoded_length=float(length), shortest_length=float(true),
                       tried=tuple(tried))
    if len(_AUTO_CACHE) > 64:
        _AUTO_CACHE.clear()
    _AUTO_CACHE[key] = result
    return result


# ====================================================================== route frames
@dataclass(frozen=True)
class RouteFrame:
    """m lines along a reference route: waypoint j is ``origins[j] + y'_j * normals[j]``.

    ``route`` (k, 2) is the reference polyline from S to T; ``origins`` (m, 2) the lines'
    points on it, ``normals`` (m, 2) their unit directions (y' > 0 is left of the route);
    ``lo`` <= 0 <= ``hi`` (m,) the y' extents; ``arc`` (m,) each origin's arc length along
    the route; ``corner`` (m,) True for the lines through the route's corners; ``heading``
    the route's first unit direction.
    """

    route: np.ndarray
    origins: np.ndarray
    normals: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    arc: np.ndarray
    corner: np.ndarray
    heading: np.ndarray

    @property
    def n_lines(self) -> int:
        return len(self.origins)

    def points(self, Y: np.ndarray) -> np.ndarray:
        """The waypoints on the lines for y' values ``Y`` (..., m): shape (..., m, 2)."""
        Y = np.asarray(Y, dtype=float)
        return self.origins + Y[..., None] * self.normals

    def project(self, path: np.ndarray) -> np.ndarray:
        """y' of a polyline on every line: where the line meets it nearest to its origin
        (within the extent), else the extent point nearest to the polyline. Shape (m,)."""
        P = np.asarray(path, dtype=float)
        a, b = P[:-1], P[1:]
        y = np.zeros(self.n_lines)
        for j, (o, n) in enumerate(zip(self.origins, self.normals, strict=True)):
            e = b - a
            den = n[0] * e[:, 1] - n[1] * e[:, 0]
            w = a - o
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / den  # along the line
                s = (w[:, 0] * n[1] - w[:, 1] * n[0]) / den  # along the segment
            hit = (np.abs(den) > 1e-15) & (s >= 0) & (s <= 1) & (t >= self.lo[j]) & \
                (t <= self.hi[j])
            if np.any(hit):
                y[j] = t[hit][np.argmin(np.abs(t[hit]))]
            else:
                tv = np.clip((P - o) @ n, self.lo[j], self.hi[j])
                dist = np.hypot(*(o + tv[:, None] * n - P).T)
                y[j] = tv[np.argmin(dist)]
        return y


def _left(d: np.ndarray) -> np.ndarray:
    return np.stack([-d[..., 1], d[..., 0]], axis=-1)


def _free_extent(o: np.ndarray, n: np.ndarray, union, box, reach: float,
                 tiny: float) -> float:
    """Distance from ``o`` along ``n`` to the first obstacle or wall (0 if it starts inside)."""
    ray = LineString([o, o + reach * n]).intersection(box)
    if ray.is_empty:
        return 0.0
    if union is None:
        return float(ray.length)
    probe = shapely.Point(o + tiny * n)
    if union.covers(probe):
        return 0.0
    free = ray.difference(union)
    start = shapely.Point(o)
    for piece in shapely.get_parts(free):
        if piece.distance(start) <= 2 * tiny:
            coords = np.asarray(piece.coords)
            return float(np.max(np.hypot(*(coords - o).T)))
    return 0.0


def _uncross(origins: np.ndarray, normals: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    """Cut extents (in place) so that no two lines cross inside them."""
    m = len(origins)
    for _ in range(3):  # a cut can only remove crossings; repeat for the ones left
        changed = False
        for i in range(m):
            for j in range(i + 1, m):
                ni, nj = normals[i], normals[j]
                den = ni[0] * nj[1] - ni[1] * nj[0]
                if abs(den) < 1e-12:
                    continue
                w = origins[j] - origins[i]
                t = (w[0] * nj[1] - w[1] * nj[0]) / den
                s = (w[0] * ni[1] - w[1] * ni[0]) / den
                if not (lo[i] <= t <= hi[i] and lo[j] <= s <= hi[j]):
                    continue
                if abs(t) >= abs(s):
                    k, v = i, t
                else:
                    k, v = j, s
                if v > 0:
                    hi[k] = _CROSS_KEEP * v
                else:
                    lo[k] = _CROSS_KEEP * v
                changed = True
        if not changed:
            return


def route_frame(scenario: Scenario, route: np.ndarray | None = None,
                n_lines: int | None = None, spacing: float | None = None) -> RouteFrame:
    """Lines along ``route`` (default: the true shortest path, :func:`shortest_path`).

    One line through every inner corner (angle-bisector direction) plus lines perpendicular
    to the segments, spread by arc length: ``n_lines`` in all (at least one per corner;
    default: the corners plus 8 more, the paper's density along a straight route), or one
    every ``spacing`` along the route. Extents: the free width along each line, then cut so
    that no two lines cross (module docstring).
    """
    if not isinstance(scenario, Scenario):
        raise HMOBBPSOError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    R = _checked_route(shortest_path(scenario).waypoints if route is None else route)
    D = np.diff(R, axis=0)
    seg = np.hypot(D[:, 0], D[:, 1])
    U = D / seg[:, None]
    fill = _lines_per_segment(seg, len(R) - 2, n_lines, spacing)
    O, N, arc, corner = _place_lines(R, D, seg, U, fill)
    lo, hi = _line_extents(scenario, O, N)
    return RouteFrame(route=R, origins=O, normals=N, lo=lo, hi=hi, arc=arc, corner=corner,
                      heading=U[0].copy())


def _checked_route(route: np.ndarray) -> np.ndarray:
    """``route`` as a (k >= 2, 2) float array of finite points without repeated points."""
    R = np.array(route, dtype=float)
    if R.ndim != 2 or R.shape[1] != 2 or len(R) < 2 or not np.all(np.isfinite(R)):
        raise HMOBBPSOError(f"route must be a (k >= 2, 2) array of finite points, got shape "
                            f"{R.shape}")
    keep = np.ones(len(R), dtype=bool)
    keep[1:] = np.hypot(*np.diff(R, axis=0).T) > 0
    R = R[keep]
    if len(R) < 2:
        raise HMOBBPSOError("route must have two distinct points")
    return R


def _lines_per_segment(seg: np.ndarray, n_corner: int, n_lines: int | None,
                       spacing: float | None) -> np.ndarray:
    """How many perpendicular lines each route segment gets (the corners' lines apart):
    one every ``spacing``, or ``n_lines`` in all spread by arc length (largest remainders)."""
    if spacing is not None:
        spacing = check_float(spacing, "spacing", 0.0, low_open=True)
        return np.maximum(np.ceil(seg / spacing).astype(int) - 1, 0)
    m = n_corner + 8 if n_lines is None else check_int(n_lines, "n_lines", max(1, n_corner))
    extra = m - n_corner
    share = extra * seg / float(seg.sum())
    fill = np.floor(share).astype(int)
    rest = extra - int(fill.sum())
    fill[np.argsort(-(share - fill))[:rest]] += 1
    return fill


def _place_lines(R: np.ndarray, D: np.ndarray, seg: np.ndarray, U: np.ndarray,
                 fill: np.ndarray) -> tuple[np.ndarray, ...]:
    """Origins, unit normals, arc positions and corner flags of the lines, in route order:
    an angle-bisector line at every inner corner, ``fill[k]`` perpendiculars on segment k."""
    origins, normals, arc, corner = [], [], [], []
    s0 = 0.0
    for k in range(len(seg)):
        if k > 0:  # the corner at R[k]
            d1, d2 = U[k - 1], U[k]
            v = d2 - d1
            cross = d1[0] * d2[1] - d1[1] * d2[0]
            if np.hypot(*v) < 1e-12:
                nrm = _left(d1)
            else:
                nrm = v / np.hypot(*v) * (1.0 if cross >= 0 else -1.0)
            origins.append(R[k])
            normals.append(nrm)
            arc.append(s0)
            corner.append(True)
        for i in range(1, fill[k] + 1):
            f = i / (fill[k] + 1)
            origins.append(R[k] + f * D[k])
            normals.append(_left(U[k]))
            arc.append(s0 + f * seg[k])
            corner.append(False)
        s0 += seg[k]
    if not origins:
        raise HMOBBPSOError("a route frame needs at least one line (n_lines >= 1)")
    return np.asarray(origins), np.asarray(normals), np.asarray(arc), np.asarray(corner)


def _line_extents(scenario: Scenario, O: np.ndarray, N: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Each line's y' interval: the free width on both sides, then cut so no two cross."""
    union = shapely.union_all(scenario.effective_polygons) if scenario.n_obstacles else None
    if union is not None:
        shapely.prepare(union)
    x0, y0, x1, y1 = scenario.bounds
    bx = shapely.box(x0, y0, x1, y1)
    reach = float(np.hypot(x1 - x0, y1 - y0))
    tiny = 1e-9 * max(reach, 1.0)
    lo = np.array([-_free_extent(o, -n, union, bx, reach, tiny) for o, n in zip(O, N,
                                                                             strict=True)])
    hi = np.array([_free_extent(o, n, union, bx, reach, tiny) for o, n in zip(O, N,
                                                                           strict=True)])
    _uncross(O, N, lo, hi)
    # a degenerate extent on one side (a corner against its obstacle) keeps a sliver so
    # that every variable has lo < hi; waypoints there collide and are rejected
    return np.minimum(lo, -tiny), np.maximum(hi, tiny)


class RoutePlanning(PathPlanning):
    """The paper's three objectives and constraint on paths encoded in a route frame.

    Decision variable j is y'_j on line j of ``frame`` (a :class:`RouteFrame`, a route as a
    (k, 2) array, or None for the true shortest path); the path is S, the m line points, T.
    Evaluation: :func:`~pymoo_hmobbpso.postprocess.path_objectives` on those waypoints (the
    compiled collision / clearance kernel, exact). ``heading`` is the direction theta_0 is
    measured against (default: the route's first direction). A ``PathPlanning`` for
    everything that takes polylines (``refine_front``, plotting, outputs); the S-T-frame
    planners (``shortest_encoded_path`` and the others, ``PlannerSampling``) do not apply.
    """

    def __init__(self, scenario: Scenario, frame: RouteFrame | np.ndarray | None = None, *,
                 n_lines: int | None = None, alpha: float = 1.0, wall_clearance: bool = False,
                 heading: np.ndarray | None = None, **kwargs) -> None:
        if not isinstance(scenario, Scenario):
            raise HMOBBPSOError(f"scenario must be a Scenario, got {type(scenario).__name__}")
        if not isinstance(frame, RouteFrame):
            frame = route_frame(scenario, frame, n_lines=n_lines)
        self.scenario = scenario
        self.frame = frame
        self.n_lines = frame.n_lines
        self.alpha = check_float(alpha, "alpha", 0.0, low_open=True)
        self.wall_clearance = bool(wall_clearance)
        self.st_length = scenario.distance_st
        h = frame.heading if heading is None else np.asarray(heading, dtype=float)
        if h.shape != (2,) or not np.all(np.isfinite(h)) or np.hypot(*h) == 0:
            raise HMOBBPSOError(f"heading must be a non-zero (x, y) direction, got {heading!r}")
        #: theta_0 is measured against this unit vector (path_objectives reads ``u``)
        self.u = h / np.hypot(*h)
        self.normal = _left(self.u)
        self.line_x = self.all_x = None  # not an S-T line encoding
        Problem.__init__(self, n_var=self.n_lines, n_obj=3, n_ieq_constr=1, xl=frame.lo.copy(),
                         xu=frame.hi.copy(), vtype=float, **kwargs)

    def to_global(self, xp, yp):  # noqa: D102 - no global x' axis in a route frame
        raise HMOBBPSOError("a route frame has no x' axis; use waypoints(X)")

    to_local = to_global

    def waypoints(self, X: np.ndarray) -> np.ndarray:
        """Global waypoints S, p_1..p_m, T: shape (N, m+2, 2), or (m+2, 2) for a 1-D X."""
        X2, single = self._rows(X)
        W = np.empty((len(X2), self.n_lines + 2, 2))
        W[:, 0] = self.scenario.start
        W[:, -1] = self.scenario.target
        W[:, 1:-1] = self.frame.points(X2)
        return W[0] if single else W

    def local_y(self, X: np.ndarray) -> np.ndarray:
        """y' of all m + 2 waypoints (0 at S and T): shape (N, m+2)."""
        return np.pad(np.atleast_2d(np.asarray(X, dtype=float)), ((0, 0), (1, 1)))

    def _objectives(self, X: np.ndarray):
        W = self.waypoints(self.check_X(np.atleast_2d(X)))
        return path_objectives(self, list(W)) if len(W) else (np.zeros((0, 3)),
                                                              np.zeros(0, int), np.zeros(0))

    def length(self, X: np.ndarray) -> np.ndarray:
        """Path length, shape (N,)."""
        return self._objectives(X)[0][:, 0]

    def smoothness(self, X: np.ndarray) -> np.ndarray:
        """max(theta_0 against ``heading``, the turns at the waypoints) in degrees, (N,)."""
        return self._objectives(X)[0][:, 1]

    def collisions_and_clearance(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Collision degree and clearance of each path: two (N,) arrays."""
        W = self.waypoints(np.atleast_2d(X))
        walls = self.scenario.bounds if self.wall_clearance else None
        return path_collisions_and_clearance(W, self.scenario.parts, walls=walls)

    def _evaluate(self, x, out, *args, **kwargs):
        W = self.waypoints(self.check_X(x))
        D = np.diff(W, axis=1)
        # waypoints that coincide carry no direction: drop the repeat (path_objectives wants
        # no zero-length segment), keeping the array rectangular by repeating the last point
        if np.any((D[..., 0] == 0) & (D[..., 1] == 0)):
            paths = []
            for w in W:
                keep = np.ones(len(w), dtype=bool)
                keep[1:] = np.any(w[1:] != w[:-1], axis=1)
                paths.append(w[keep])
        else:
            paths = list(W)
        F, cv, _ = path_objectives(self, paths)
        out["F"] = F
        out["G"] = cv[:, None].astype(float)

    def __repr__(self) -> str:
        return (f"RoutePlanning({self.scenario.name or 'scenario'!s}, n_lines={self.n_lines}, "
                f"alpha={self.alpha}, wall_clearance={self.wall_clearance})")


def encoded_problem(scenario: Scenario, n_lines: int | str = 8, frame: str | RouteFrame |
                    np.ndarray = "st", *, tol: float = 0.005, alpha: float = 1.0,
                    wall_clearance: bool = False, heading: np.ndarray | None = None,
                    ) -> PathPlanning:
    """The problem for an encoding: ``frame="st"`` (the paper's lines perpendicular to S-T)
    with ``n_lines`` an int or ``"auto"`` (:func:`auto_lines` with ``tol``); or
    ``frame="route"`` (the true shortest path as route), a route array or a
    :class:`RouteFrame`, with ``n_lines`` an int, or ``"auto"`` / 8 for the corners plus 8.
    """
    if isinstance(frame, str):
        if frame not in ("st", "route"):
            raise HMOBBPSOError(f"unknown frame {frame!r}; known: st, route")
        if frame == "st":
            if isinstance(n_lines, str):
                if n_lines != "auto":
                    raise HMOBBPSOError(f"n_lines must be an integer >= 1 or 'auto', got "
                                        f"{n_lines!r}")
                n_lines = auto_lines(scenario, tol, alpha=alpha,
                                     wall_clearance=wall_clearance).n_lines
            return PathPlanning(scenario, n_lines=n_lines, alpha=alpha,
                                wall_clearance=wall_clearance)
        frame = None
    m = None if isinstance(n_lines, str) else n_lines
    if isinstance(n_lines, str) and n_lines != "auto":
        raise HMOBBPSOError(f"n_lines must be an integer >= 1 or 'auto', got {n_lines!r}")
    if not isinstance(frame, RouteFrame):
        frame = route_frame(scenario, frame, n_lines=m)
    return RoutePlanning(scenario, frame, alpha=alpha, wall_clearance=wall_clearance,
                         heading=heading)


# ====================================================================== clearance routes
def _grown(scenario: Scenario, d: float, quad_segs: int = 4) -> Scenario:
    """The scenario with every (effective) obstacle grown by about ``d`` (polygonal buffer
    circumscribing the round one), robot radius 0. Raises ScenarioError if S or T is covered."""
    union = shapely.union_all(scenario.effective_polygons)
    grown = union.buffer(d / np.cos(np.pi / (4 * quad_segs)), quad_segs=quad_segs)
    box = shapely.box(*scenario.bounds)
    polys = [g for g in shapely.get_parts(grown)
             if not g.is_empty and g.area > 0 and g.intersection(box).area > 0]
    rings = [np.asarray(g.exterior.coords) for g in polys]
    if any(len(g.interiors) for g in polys):  # rooms inside walls: keep them as holes
        given = [{"vertices": r, "holes": [np.asarray(h.coords) for h in g.interiors]}
                 if len(g.interiors) else r for r, g in zip(rings, polys, strict=True)]
        try:
            return Scenario(scenario.start, scenario.target, given, scenario.bounds, 0.0,
                            scenario.name, scenario.description)
        except HMOBBPSOError:  # a Scenario without holes: a pocket cannot be reached anyway
            pass
    return Scenario(scenario.start, scenario.target, rings, scenario.bounds, 0.0,
                    scenario.name, scenario.description)


def clearance_routes(scenario: Scenario, levels: int | None = None, first: float = 1e-5,
                     ratio: float = 2.0, fine_ratio: float = 1.25, fine_from: float = 0.005,
                     bisections: int = 4, jump: float = 0.01) -> list[tuple[float, np.ndarray]]:
    """Shortest paths keeping a ladder of clearances: [(d, waypoints), ...], d increasing.

    Each is the visibility-graph shortest path around the obstacles grown by d (a polygonal
    offset with 4 segments per quarter circle, circumscribing the round one), so it is
    collision-free with clearance about d and it is the shortest path of its homotopy class
    at that clearance, up to the polygonal offset. The ladder: d starts at ``first`` x |ST|
    and grows by ``ratio``, from ``fine_from`` x |ST| on by ``fine_ratio`` (large clearances
    cost length quickly), up to a last level at 0.98 of the largest clearance S and T allow
    (at most ``levels`` rungs). Then ``bisections`` bisection steps find the largest d at
    which S and T stay connected, when the ladder stops before its end, and the d at which
    the shortest route jumps (by more than ``jump``, relative) to a longer homotopy class,
    where a narrow passage closes. The first route is the true shortest path's class moved
    off the corners it touches.
    """
    if scenario.n_obstacles == 0:
        return [(np.inf, np.stack([scenario.start, scenario.target]))]
    pts = shapely.points(np.stack([scenario.start, scenario.target]))
    union = shapely.union_all(scenario.effective_polygons)
    room = float(np.min(shapely.distance(pts, union)))
    L = scenario.distance_st
    ladder = [first * L]
    while ladder[-1] < room:
        ladder.append(ladder[-1] * (ratio if ladder[-1] < fine_from * L else fine_ratio))
    ladder = [d for d in ladder if d < 0.98 * room] + [0.98 * room]

    def route(d: float) -> np.ndarray | None:
        try:
            return shortest_path(_grown(scenario, d)).waypoints
        except (NoPathError, HMOBBPSOError):
            return None

    def length(W: np.ndarray) -> float:
        return float(np.hypot(*np.diff(W, axis=0).T).sum())

    found: dict[float, np.ndarray] = {}
    failed = None
    for d in ladder[:levels]:
        W = route(d)
        if W is None:
            failed = d
            break
        found[d] = W
    if not found:
        return []
    if failed is not None:  # the largest connected clearance
        lo, hi = max(found), failed
        for _ in range(bisections):
            mid = 0.5 * (lo + hi)
            W = route(mid)
            if W is None:
                hi = mid
            else:
                found[mid], lo = W, mid
    ds = sorted(found)
    for a, b in zip(ds[:-1], ds[1:], strict=True):  # where a passage closes
        la, lb = length(found[a]), length(found[b])
        moved = shapely.LineString(found[a]).hausdorff_distance(shapely.LineString(found[b]))
        if lb <= la * (1 + jump) or moved <= 5 * (b - a):  # same class: moved by about b - a
            continue
        lo, hi = a, b
        for _ in range(bisections):
            mid = 0.5 * (lo + hi)
            W = route(mid)
            if W is None:
                break
            found[mid] = W
            if length(W) - la < lb - length(W):
                lo = mid
            else:
                hi = mid
    return [(d, found[d]) for d in sorted(found)]
