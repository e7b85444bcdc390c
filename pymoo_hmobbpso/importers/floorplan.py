"""A deterministic floor plan as an occupancy grid: walls, doors, furniture, one unknown
store room. The built-in map ``floor-plan`` is made with it (``problems/floor-plan.yaml``)."""

from __future__ import annotations

import numpy as np

from pymoo_hmobbpso.errors import ScenarioError
from pymoo_hmobbpso.importers.grid import OccupancyGrid

__all__ = ["floor_plan", "FLOOR_PLAN_START", "FLOOR_PLAN_TARGET"]

#: Start (in the upper-left office) and target (in the lower-right office) of the built-in
#: map, in metres.
FLOOR_PLAN_START = (2.5, 17.0)
FLOOR_PLAN_TARGET = (27.0, 3.0)


def floor_plan(width: int = 600, height: int = 400, resolution: float = 0.05,
               seed: int = 0) -> OccupancyGrid:
    """A 30 m x 20 m office floor (at the defaults): outer walls 0.2 m, a corridor along
    the middle, three rooms above and below it with a 1 m door each, furniture
    (desks, tables, shelves) in every room, and one store room never mapped (unknown).

    Deterministic: the same arguments give the same grid. Sizes scale with
    ``width``/``height`` (cells) and ``resolution`` (metres per cell).
    """
    if width < 60 or height < 40:
        raise ScenarioError(f"floor_plan needs at least 60 x 40 cells, got {width} x {height}")
    rng = np.random.default_rng(seed)
    occ = np.zeros((height, width), dtype=bool)
    unk = np.zeros((height, width), dtype=bool)
    sx, sy = width / 600.0, height / 400.0  # layout in the default 600 x 400 cells

    def fill(x0, y0, x1, y1, mask=occ, value=True):
        """Cells with world-like cell coordinates x in [x0, x1), y in [y0, y1) (y up)."""
        c0, c1 = int(round(x0 * sx)), int(round(x1 * sx))
        r0, r1 = height - int(round(y1 * sy)), height - int(round(y0 * sy))
        mask[max(r0, 0):max(r1, 0), max(c0, 0):max(c1, 0)] = value

    wall = 4
    fill(0, 0, 600, wall)
    fill(0, 400 - wall, 600, 400)
    fill(0, 0, wall, 400)
    fill(600 - wall, 0, 600, 400)
    # corridor between y = 180 and y = 220 (cells), walls on both sides
    fill(0, 177, 600, 180)
    fill(0, 220, 600, 223)
    # room dividers at x = 200 and x = 400, above and below the corridor
    for x in (200, 400):
        fill(x - 1, 0, x + 2, 177)
        fill(x - 1, 223, x + 2, 400)
    # a 1 m (20 cell) door from every room to the corridor
    for k, x in enumerate((60, 260, 460)):
        off = int(rng.integers(0, 80))
        fill(x + off, 176, x + off + 20, 181, value=False)
        off = int(rng.integers(0, 80))
        fill(x + off + 20 * (k == 1), 219, x + off + 20 + 20 * (k == 1), 224, value=False)
    # furniture: a desk and a shelf per room, a table in the big rooms
    rooms = [(wall, wall, 199, 177), (202, wall, 399, 177), (402, wall, 600 - wall, 177),
             (wall, 223, 199, 400 - wall), (202, 223, 399, 400 - wall),
             (402, 223, 600 - wall, 400 - wall)]
    for k, (x0, y0, x1, y1) in enumerate(rooms):
        top = y0 >= 223  # rooms above the corridor keep clear of their door at the bottom
        # a shelf along the far wall
        sw = int(rng.integers(40, 70))
        sxp = int(rng.integers(x0 + 10, x1 - sw - 10))
        if top:
            fill(sxp, y1 - 10, sxp + sw, y1)
        else:
            fill(sxp, y0, sxp + sw, y0 + 10)
        # a desk in the middle band
        dw, dh = int(rng.integers(30, 45)), int(rng.integers(16, 24))
        dx = int(rng.integers(x0 + 25, x1 - dw - 25))
        dy = (y0 + y1) // 2 - dh // 2 + int(rng.integers(-10, 10))
        fill(dx, dy, dx + dw, dy + dh)
        if k in (1, 4):  # meeting rooms: a table and chairs
            tx, ty = (x0 + x1) // 2 - 30 + int(rng.integers(-15, 15)), (y0 + y1) // 2 + 30 * (
                1 if not top else -1) - 12
            fill(tx, ty, tx + 60, ty + 24)
            for cx in range(tx + 5, tx + 60, 18):
                fill(cx, ty - 8, cx + 6, ty - 2)
                fill(cx, ty + 26, cx + 6, ty + 32)
    # a store room at the corridor's east end, behind a closed door: never mapped
    fill(540, 181, 596, 219, mask=unk)
    fill(537, 180, 540, 220)
    return OccupancyGrid(occ, unk & ~occ, float(resolution), (0.0, 0.0), "floor plan")
