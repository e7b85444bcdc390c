"""The true shortest path: a visibility graph over the obstacle corners and Dijkstra."""

from __future__ import annotations

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import Polygon

from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.geometry import path_collisions_and_clearance
from pymoo_hmobbpso.model import PathModel
from pymoo_hmobbpso.planners.base import NoPathError, PlannedPath
from pymoo_hmobbpso.scenario import Scenario


def _corner_nodes(polys: list[Polygon], bounds) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Convex corners of the obstacle union inside the box: points, previous and next vertex.

    Rings are oriented with the obstacle on the left (exterior CCW, holes CW); a left turn
    is a convex corner of the obstacle, the only places a shortest path can bend.
    """
    P, Pp, Pn = [], [], []
    for poly in polys:
        poly = shapely.orient_polygons(poly, exterior_cw=False)
        for ring in [poly.exterior, *poly.interiors]:
            v = np.asarray(ring.coords)[:-1]
            prv, nxt = np.roll(v, 1, axis=0), np.roll(v, -1, axis=0)
            e1, e2 = v - prv, nxt - v
            convex = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] > 0
            x0, y0, x1, y1 = bounds
            inbox = (v[:, 0] >= x0) & (v[:, 0] <= x1) & (v[:, 1] >= y0) & (v[:, 1] <= y1)
            keep = convex & inbox
            P.append(v[keep])
            Pp.append(prv[keep])
            Pn.append(nxt[keep])
    if not P:
        z = np.zeros((0, 2))
        return z, z, z
    return np.concatenate(P), np.concatenate(Pp), np.concatenate(Pn)


def shortest_path(scenario: Scenario) -> PlannedPath:
    """The true shortest collision-free path from start to target (no encoding restriction).

    Reduced visibility graph: nodes are S, T and the convex corners of the union of the
    effective (radius-inflated) obstacles inside the workspace; edges are the segments
    tangent to the obstacles at both corner ends that do not enter any obstacle's interior
    (shapely's exact predicates); Dijkstra (scipy) on it. Touching is allowed here, so the
    length is the infimum of collision-free path lengths: a valid lower bound for every
    planner, attained by no path the evaluator accepts when the optimum touches a corner.
    ``x`` is None; ``clearance`` is measured on the returned polyline (usually 0). A
    :class:`PathPlanning` is accepted in place of its scenario.

    Raises :class:`NoPathError` when start and target are not connected.
    """
    if isinstance(scenario, PathModel):
        scenario = scenario.scenario
    if not isinstance(scenario, Scenario):
        raise HMOBBPSOError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    union = shapely.union_all(scenario.effective_polygons)
    polys = [g for g in shapely.get_parts(union) if isinstance(g, Polygon) and not g.is_empty]
    C, Cp, Cn = _corner_nodes(polys, scenario.bounds)
    pts = np.vstack([scenario.start, scenario.target, C])
    n = len(pts)
    i, j = np.triu_indices(n, k=1)
    d = pts[j] - pts[i]

    def tangent(at: np.ndarray, other: np.ndarray, sign: float) -> np.ndarray:
        ok = at < 2  # S and T: no condition
        c = at[~ok] - 2
        dd = sign * d[~ok]
        a = Cp[c] - C[c]
        b = Cn[c] - C[c]
        ca = dd[:, 0] * a[:, 1] - dd[:, 1] * a[:, 0]
        cb = dd[:, 0] * b[:, 1] - dd[:, 1] * b[:, 0]
        ok = ok.copy()
        ok[~ok] = ca * cb >= 0
        return ok

    keep = tangent(i, j, 1.0) & tangent(j, i, -1.0) & (np.hypot(d[:, 0], d[:, 1]) > 0)
    i, j = i[keep], j[keep]
    lines = shapely.linestrings(np.stack([pts[i], pts[j]], axis=1))
    if polys:
        tree = shapely.STRtree(polys)
        li, pi = tree.query(lines, predicate="intersects")
        enters = ~shapely.relate_pattern(lines[li], np.asarray(polys, dtype=object)[pi],
                                         "F********")
        blocked = np.zeros(len(lines), dtype=bool)
        blocked[li[enters]] = True
    else:
        blocked = np.zeros(len(lines), dtype=bool)
    i, j = i[~blocked], j[~blocked]
    w = np.hypot(*(pts[j] - pts[i]).T)
    G = coo_matrix((w, (i, j)), shape=(n, n)).tocsr()
    dist, pred = dijkstra(G, directed=False, indices=0, return_predecessors=True)
    if not np.isfinite(dist[1]):
        raise NoPathError(
            f"start and target of {scenario.name or 'the scenario'} are not connected: every "
            f"path is blocked by obstacles")
    order = [1]
    while order[-1] != 0:
        order.append(int(pred[order[-1]]))
    W = pts[order[::-1]]
    W[0], W[-1] = scenario.start, scenario.target
    _, clr = path_collisions_and_clearance(W[None], scenario.parts)
    return PlannedPath(x=None, waypoints=W, length=float(dist[1]), clearance=float(clr[0]),
                       grid_value=float(dist[1]), resolution=None)
