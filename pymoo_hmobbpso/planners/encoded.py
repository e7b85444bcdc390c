"""The public encoded planners: shortest, safest and trade-off paths of the encoding."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pymoo_hmobbpso.model import PathModel
from pymoo_hmobbpso.planners.base import (
    DEFAULT_RESOLUTION,
    PlannedPath,
    _check_problem,
    _check_resolution,
    _no_encoded_path,
    _verified,
)
from pymoo_hmobbpso.planners.lattice import (
    _bottleneck_dp,
    _bottleneck_tables,
    _Lattice,
    _lexi_bottleneck,
    _path_through,
    _verified_dp,
    _y_of,
)
from pymoo_hmobbpso.planners.refine import (
    _polish_safest,
    _refine_safest,
    _refine_shortest,
    _shorten_keeping_clearance,
)


@dataclass(frozen=True)
class _UniformGrid:
    """The common start of the clearance planners (:func:`safest_encoded_path`,
    :func:`tradeoff_encoded_paths`): the checked problem, K, its uniform lattice, the
    feasibility mask and the segment clearances of every stage."""

    problem: PathModel
    K: int
    lattice: _Lattice
    feasible: list[np.ndarray]
    clearance: list[np.ndarray]

    @classmethod
    def of(cls, problem: PathModel, resolution: int) -> _UniformGrid:
        problem = _check_problem(problem)
        K = _check_resolution(resolution)
        L = _Lattice.uniform(problem, K)
        ok = L.feasibility()
        return cls(problem, K, L, ok, L.clearances(ok))


def shortest_encoded_path(problem: PathModel, resolution: int = DEFAULT_RESOLUTION,
                          refine: bool = True, max_classes: int = 8,
                          window: float = 0.02) -> PlannedPath:
    """The shortest collision-free path the encoding can express.

    DP over the m lines, each discretised into ``resolution`` values (exact on that grid).
    With ``refine`` every distinct homotopy class (which side of each obstacle part each
    segment passes) among the grid paths within ``window`` (relative) of the grid optimum,
    at most ``max_classes`` of them, is solved as a convex program (min length subject to
    linear side constraints with a tiny margin, scipy SLSQP) and verified by the
    evaluation kernel; the shortest verified point wins. The result then does not depend
    on the grid, as long as the grid finds the optimal class.

    Raises :class:`NoPathError` when no grid path is collision-free.
    """
    problem = _check_problem(problem)
    K = _check_resolution(resolution)
    L = _Lattice.uniform(problem, K)
    (cost_to, pred_node, cost_from, succ_node), idx = _verified_dp(L, L.feasibility())
    if idx is None:
        raise _no_encoded_path(problem, K)
    best = float(cost_to[-1][0])
    y_grid = _y_of(L, idx)
    if not refine:
        return _verified(problem, y_grid[1:-1], best, K)

    # candidate classes: best grid paths through every node within the window
    cands = [y_grid]
    for s in range(1, L.n_stages):
        through = cost_to[s] + cost_from[s]
        for k in np.flatnonzero(through <= best * (1.0 + window)):
            cands.append(_y_of(L, _path_through(pred_node, succ_node, s, int(k))))
    cands.sort(key=lambda y: problem.length(y[None, 1:-1])[0])
    cor = L.cor
    seen: set[bytes] = set()
    best_y, best_len = y_grid[1:-1], best
    for y in cands:
        sides = cor.sides(y)
        key = sides.tobytes()
        if key in seen or (sides == 0).any():
            continue
        seen.add(key)
        yr = _refine_shortest(problem, cor, y, sides)
        if yr is not None:
            ln = float(problem.length(yr[None, :])[0])
            if ln < best_len:
                best_y, best_len = yr, ln
        if len(seen) >= max_classes:
            break
    return _verified(problem, best_y, best, K)



def safest_encoded_path(problem: PathModel, resolution: int = 120, refine: bool = True,
                        max_classes: int = 4, refine_points: int = 11,
                        tol: float = 1e-3) -> PlannedPath:
    """The encoded path with the largest minimum clearance (best safety degree).

    A bottleneck DP over the m lines (``resolution`` values each) maximises the minimum
    segment clearance; among the paths that reach it, the shortest is returned. With
    ``refine``, the best grid paths of up to ``max_classes`` distinct homotopy classes whose
    bottleneck is within one grid spacing of the grid optimum (rounding a path to the grid
    costs at most half a spacing of clearance) are each improved: the same DP on local
    grids of ``refine_points`` values per line (the window halves whenever it brings no
    gain, down to ``tol`` times |ST|), then a continuous max-min polish (SLSQP on the
    smooth pieces of the clearance, the class kept by linear side constraints). The best
    clearance wins, and among the classes that reach it the path is shortened (SLSQP,
    clearance kept). The clearance is not concave in the path, so the polish is local: the
    result is a lower bound on the true maximum that matches it whenever the optimal
    class is among the candidates (in practice, when the grid resolves the map).

    The walls count in the clearance only if the problem's ``wall_clearance`` is True;
    otherwise the safest path typically runs along the workspace border.

    Raises :class:`NoPathError` when no grid path is collision-free.
    """
    grid = _UniformGrid.of(problem, resolution)
    problem, K, L, C = grid.problem, grid.K, grid.lattice, grid.clearance
    c, y = _lexi_bottleneck(L, C, grid.feasible)
    if y is None:
        raise _no_encoded_path(problem, K)
    grid_c = c
    if refine and c > 0:
        h = (problem.xu - problem.xl) / (K - 1)
        stop = tol * problem.st_length
        fv, pred, bv, succ = _bottleneck_tables(L, C)
        cands = [(c, y)]
        for s in range(1, L.n_stages):
            through = np.minimum(fv[s], bv[s])
            for k in np.flatnonzero(through >= c - h.max()):
                cands.append((float(through[k]), _y_of(L, _path_through(pred, succ, s, int(k)))))
        cands.sort(key=lambda cy: -cy[0])
        seen: set[bytes] = set()
        done: list[tuple[float, np.ndarray]] = []
        for cc, yc in cands:
            key = L.cor.sides(yc).tobytes()
            if key in seen:
                continue
            seen.add(key)
            cr, yr = _refine_safest(problem, yc, cc, 2.0 * h, refine_points, stop)
            done.append(_polish_safest(problem, yr, cr))
            if len(seen) >= max_classes:
                break
        c = max(cr for cr, _ in done)
        # the shortest of the classes that reach the best clearance
        tie = c - 1e-9 * max(1.0, problem.st_length)
        ys = [_shorten_keeping_clearance(problem, yr, min(cr, c)) for cr, yr in done if cr >= tie]
        y = min(ys, key=lambda yy: problem.length(yy[None, 1:-1])[0])
    return _verified(problem, y[1:-1], grid_c, K)


def tradeoff_encoded_paths(problem: PathModel, n: int = 8,
                           resolution: int = 120) -> list[PlannedPath]:
    """Grid paths along the length-clearance trade-off, from the shortest to the safest.

    For n clearance levels evenly spaced between the grid-shortest path's clearance and the
    grid-safest one, the shortest grid path whose every segment keeps that clearance: the
    exact (length, clearance) Pareto front of the grid, sampled. Duplicates are dropped.
    Raises :class:`NoPathError` when no grid path is collision-free.
    """
    grid = _UniformGrid.of(problem, resolution)
    problem, K, L, ok, C = grid.problem, grid.K, grid.lattice, grid.feasible, grid.clearance
    c_max = _bottleneck_dp(L, C)
    _, idx = _verified_dp(L, [o.copy() for o in ok])
    if idx is None:
        raise _no_encoded_path(problem, K)
    y0 = _y_of(L, idx)
    _, d0 = problem.collisions_and_clearance(y0[None, 1:-1])
    out: list[PlannedPath] = []
    seen: set[bytes] = set()
    for level in np.linspace(float(d0[0]), c_max, max(int(n), 1)):
        _, y = _lexi_bottleneck(L, C, ok, floor=min(level, c_max))
        if y is None or y.tobytes() in seen:
            continue
        seen.add(y.tobytes())
        out.append(_verified(problem, y[1:-1], level, K))
    return out
