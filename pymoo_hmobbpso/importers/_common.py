"""Limits and file reading shared by the scenario reader and the importers: every failure a
:class:`~pymoo_hmobbpso.errors.ScenarioError` naming the file."""

from __future__ import annotations

import json
import math
import os
import stat
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from pymoo_hmobbpso.errors import ScenarioError

__all__ = ["COORD_LIMIT", "MIN_EXTENT", "MAX_FILE_BYTES", "MAX_OBSTACLES", "MAX_EDGE_PAIRS",
           "MAX_INFLATE_PAIRS",
           "finite_number", "check_obstacle_count", "edge_pairs", "check_edge_pairs",
           "read_bytes", "read_text", "parse_json", "read_json"]

#: Largest coordinate magnitude accepted (bounds, start, target, vertices, radius).
COORD_LIMIT = 1e9
#: Smallest workspace side accepted; a side must also be >= 1e-4 x the largest |bound|.
MIN_EXTENT = 1e-6
#: Largest scenario, GeoJSON or WKT file read (bytes).
MAX_FILE_BYTES = 64 * 2**20
#: Most obstacles a scenario, GeoJSON or WKT file may hold (polygons; holes not counted).
#: Each is checked and decomposed on its own, about 0.2 ms apiece: 20,000 triangles load in
#: 4 s, while the 1.6 million that fit in MAX_FILE_BYTES took over 10 minutes. The same
#: number as the grid reader's MAX_GRID_BOXES.
MAX_OBSTACLES = 50_000
#: Most pairs of one obstacle's edges (outer ring and holes together) whose bounding boxes
#: meet. GEOS's self-intersection check examines every such pair, and GEOS has no faster one
#: (``is_valid`` is no quicker than ``is_simple``): an ordinary outline, or a grid map's, has
#: 1 to 3 per edge (a 100,000-vertex ring checks in 0.01 s), a star of alternating radii about
#: n²/22 (30,000 spikes: 4e7 pairs, 1 s; 100,000: 4.6e8 pairs, 10-20 s). Counting them up to
#: the limit, and checking an obstacle just below it, take about a second each; an obstacle
#: of at most 6,325 edges cannot reach it and is not counted. It is not a limit on vertices:
#: a grid map within MAX_GRID_BOXES makes single rings of 50,000 vertices and more.
MAX_EDGE_PAIRS = 20_000_000

#: Most pairs of an obstacle's edges whose bounding boxes, each grown by the robot radius,
#: meet (edges within about twice the radius of each other): inflating the obstacle by the
#: radius costs about 3-5 us per pair (a star of 10,000 vertices and 7 million such pairs,
#: radius 0.5: 33 s).
MAX_INFLATE_PAIRS = 5_000_000


def finite_number(v: Any) -> bool:
    """Whether ``v`` read from a file is a number (int or float, not a boolean) with a finite
    float value (an int of 400 digits is not: it overflows a float)."""
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:
        return False


def check_obstacle_count(count: int, source: str) -> None:
    """A ScenarioError naming ``source`` when ``count`` (counted before any geometry work)
    is over :data:`MAX_OBSTACLES`."""
    if count > MAX_OBSTACLES:
        raise ScenarioError(
            f"{source}: {count:,} obstacles, over the limit of {MAX_OBSTACLES:,}; merge or "
            f"simplify them, or crop the map, first")


def edge_pairs(rings: list[np.ndarray], limit: int = MAX_EDGE_PAIRS,
               margin: float = 0.0) -> int:
    """Pairs of edges of ``rings`` (each an (n, 2) array of vertices, closed implicitly)
    whose bounding boxes, grown by ``margin`` on every side, meet: exact up to ``limit``,
    and a number above it as soon as the count passes it. Each step holds a few million
    pairs at most, whatever the geometry."""
    rings = [np.asarray(r, dtype=float) for r in rings]
    starts = np.concatenate(rings)
    ends = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    lo, hi = np.minimum(starts, ends) - margin, np.maximum(starts, ends) + margin
    boxes = shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
    tree = shapely.STRtree(boxes)
    n, done, ordered, chunk = len(boxes), 0, 0, 256
    while done < n:
        step = min(chunk, n - done)
        hits = tree.query(boxes[done:done + step]).shape[1]  # (i, j), (j, i) and (i, i)
        done, ordered = done + step, ordered + hits
        if (ordered - done) // 2 > limit:  # a pair is counted at most twice
            return (ordered - done) // 2
        chunk = int(min(4096, max(1, step * 2**21 // max(hits, 1))))
    return (ordered - n) // 2


def check_edge_pairs(rings: list[np.ndarray], what: str, radius: float = 0.0) -> None:
    """A ScenarioError naming ``what`` when the obstacle made of ``rings`` has more than
    :data:`MAX_EDGE_PAIRS` pairs of edges whose bounding boxes meet, raised before GEOS sees
    it (its self-intersection check would take seconds to minutes); with a robot ``radius``
    > 0, also when more than :data:`MAX_INFLATE_PAIRS` pairs of edges have bounding boxes
    that meet once each is grown by the radius (inflating the obstacle by it examines each
    such pair). Nothing is counted when the edges are too few to reach the limits."""
    n = sum(len(r) for r in rings)
    pairs = n * (n - 1) // 2
    grown = edge_pairs(rings, MAX_INFLATE_PAIRS, radius) \
        if radius > 0 and pairs > MAX_INFLATE_PAIRS else 0
    # growing the boxes only adds pairs: within the inflation limit, also within the other
    if radius > 0 and grown <= MAX_INFLATE_PAIRS:
        return
    if pairs > MAX_EDGE_PAIRS and edge_pairs(rings, MAX_EDGE_PAIRS) > MAX_EDGE_PAIRS:
        raise ScenarioError(
            f"{what} is too intricate to check: more than {MAX_EDGE_PAIRS:,} pairs of its {n:,} "
            f"edges have overlapping bounding boxes, over the limit of {MAX_EDGE_PAIRS:,} "
            f"(MAX_EDGE_PAIRS; an ordinary outline has 1 to 3 per edge), and the check for "
            f"self-intersections examines every such pair; simplify it or split it into smaller "
            f"obstacles first")
    if grown > MAX_INFLATE_PAIRS:
        raise ScenarioError(
            f"{what} is too intricate to inflate by the robot radius {radius:g}: more than "
            f"{MAX_INFLATE_PAIRS:,} pairs of its {n:,} edges have bounding boxes within "
            f"{2 * radius:g} (twice the radius) of each other, over the limit of "
            f"{MAX_INFLATE_PAIRS:,} (MAX_INFLATE_PAIRS), and inflating it examines every such "
            f"pair; simplify its outline (an occupancy grid's with tolerance=), split it, or "
            f"use a smaller radius")


# ---------------------------------------------------------------------- reading files
def read_bytes(path: Path, what: str, max_bytes: int = MAX_FILE_BYTES) -> bytes:
    """The file's bytes, or a ScenarioError naming it (unreadable, not a regular file, or
    over ``max_bytes``). A FIFO or a device is refused without waiting on it."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except ValueError:  # a NUL byte in the name
        raise ScenarioError(f"cannot read {what} {str(path)!r}: invalid file name") from None
    except OSError as exc:
        raise ScenarioError(f"cannot read {what} {str(path)!r}: {exc.strerror}") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        kind = "a folder" if stat.S_ISDIR(st.st_mode) else "not a regular file"
        raise ScenarioError(f"{path}: {what} is {kind}")
    with os.fdopen(fd, "rb") as fh:
        if st.st_size > max_bytes:
            raise ScenarioError(f"{path}: {what} is {st.st_size:,} bytes, over the limit of "
                                f"{max_bytes:,} bytes")
        try:
            data = fh.read(st.st_size + 1)  # not a buffer of max_bytes for a small file
            if len(data) > st.st_size:  # it grew meanwhile
                data += fh.read(max_bytes + 1 - len(data))
        except OSError as exc:
            raise ScenarioError(f"cannot read {what} {str(path)!r}: {exc.strerror}") from None
    if len(data) > max_bytes:
        raise ScenarioError(f"{path}: {what} is over the limit of {max_bytes:,} bytes")
    return data


def read_text(path: Path, what: str, max_bytes: int = MAX_FILE_BYTES) -> str:
    """The file as UTF-8 text, or a ScenarioError naming it."""
    data = read_bytes(path, what, max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not a UTF-8 text file (byte {exc.start}: {exc.reason})"
                            ) from None


def parse_json(text: str, source: str) -> Any:
    """JSON text as Python data; every failure (syntax, 20,000 nested arrays, a number
    of 5,000 digits) a ScenarioError naming ``source``."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ScenarioError(
            f"{source}: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
        ) from None
    except RecursionError:
        raise ScenarioError(f"{source}: not a usable JSON file (nested too deeply)") from None
    except ValueError as exc:  # e.g. an integer beyond Python's digit limit
        raise ScenarioError(f"{source}: not a usable JSON file ({exc})") from None


def read_json(path: Path, what: str, max_bytes: int = MAX_FILE_BYTES) -> Any:
    """A JSON file (UTF-8, at most ``max_bytes``) as Python data, or a ScenarioError."""
    return parse_json(read_text(path, what, max_bytes), str(path))
