"""An independent evaluation of paths with shapely and direct formulas (the tests' oracle)."""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import LineString, Point

from pymoo_hmobbpso.geometry import TOUCH_TOL


def segment_geoms(W: np.ndarray) -> list:
    """One shapely geometry per segment (a Point for a zero-length segment)."""
    out = []
    for a, b in zip(W[:-1], W[1:], strict=True):
        out.append(Point(a) if np.array_equal(a, b) else LineString([a, b]))
    return out


def collisions_and_clearance(W: np.ndarray, polygons: list, walls=None) -> tuple[int, float]:
    """cv = #(segment, obstacle) pairs within TOUCH_TOL; d = min distance (0 if cv > 0)."""
    segs = segment_geoms(W)
    dist = np.array([[s.distance(p) for p in polygons] for s in segs]).reshape(len(segs), -1)
    cv = int((dist <= TOUCH_TOL).sum())
    d = float(dist.min()) if dist.size else math.inf
    if walls is not None:
        ring = shapely.box(*walls).exterior
        d = min(d, min(s.distance(ring) for s in segs))
    return cv, (0.0 if cv else d)


def length(W: np.ndarray) -> float:
    return LineString(W).length


def smoothness(W: np.ndarray) -> float:
    """max(theta_0, 180 - theta_j) in degrees, from the global waypoints via arccos."""
    d = np.diff(W, axis=0)
    u = (W[-1] - W[0]) / np.linalg.norm(W[-1] - W[0])

    def angle(a, b):
        na, nb = np.linalg.norm(a), np.linalg.norm(b)
        if na == 0 or nb == 0:
            return 0.0
        c = np.clip(np.dot(a, b) / (na * nb), -1.0, 1.0)
        return math.degrees(math.acos(c))

    turns = [angle(d[j], d[j + 1]) for j in range(len(d) - 1)]
    return max([angle(d[0], u)] + turns)


def evaluate(problem, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """F (N, 3) and cv (N,) of PathPlanning paths, computed with shapely."""
    W = problem.waypoints(np.atleast_2d(X))
    polys = problem.scenario.effective_polygons
    walls = problem.scenario.bounds if problem.wall_clearance else None
    F = np.empty((len(W), 3))
    cv = np.empty(len(W), dtype=int)
    for i, w in enumerate(W):
        c, d = collisions_and_clearance(w, polys, walls)
        cv[i] = c
        F[i] = (length(w), smoothness(w), math.exp(-problem.alpha * d))
    return F, cv
