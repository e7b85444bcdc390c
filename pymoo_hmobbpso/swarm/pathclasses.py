"""The shortest known collision-free path of each route class, for HMOBBPSO2's path moves.

A path's **class** here is the free interval of each line it crosses (its index in
:func:`~pymoo_hmobbpso.swarm.pathmoves.free_intervals`): two paths whose waypoints stand in
different free intervals of a line pass an obstacle on different sides. It is a cheap
stand-in for the homotopy class, read from the waypoints alone.

The feasible archive keeps only non-dominated paths, so a path of a new class, not yet
shortened, is dropped as soon as the archive's class is refined; a class whose shortest
path is the global one may so never be explored. :class:`ClassBests` keeps, for up to
``capacity`` classes, the shortest feasible path seen in it, so that part of the path moves
can go on shortening each class's best until it is good enough for the archive.
"""

from __future__ import annotations

import numpy as np

from pymoo_hmobbpso.compiled import cached_njit
from pymoo_hmobbpso.swarm.pathmoves import _interval_index, _packed
from pymoo_hmobbpso.swarm.pathmoves import interval_index as classes_of

__all__ = ["ClassBests", "classes_of"]


class ClassBests:
    """Per class (:func:`classes_of`), the shortest collision-free path offered so far.

    ``offer`` takes evaluated paths (X, their lengths, their constraint degrees) and keeps
    the feasible ones that are the shortest of their class; beyond ``capacity`` classes the
    class with the longest best is forgotten. ``X`` is the (k, m) array of the bests.
    """

    def __init__(self, intervals: list[np.ndarray], capacity: int = 30) -> None:
        self.intervals = intervals
        self.capacity = int(capacity)
        m = len(intervals)
        self.X = np.zeros((0, m))
        self.length = np.zeros(0)
        self.keys = np.zeros((0, m), dtype=np.int64)

    def __len__(self) -> int:
        return len(self.length)

    def offer(self, X: np.ndarray, length: np.ndarray, cv: np.ndarray) -> None:
        feas = np.asarray(cv) <= 0
        if not feas.any():
            return
        X = np.asarray(X, dtype=float)[feas]
        length = np.asarray(length, dtype=float)[feas]
        allX = np.concatenate([self.X, X])
        allL = np.concatenate([self.length, length])
        order = np.argsort(allL, kind="stable")  # the shortest first
        P = _packed(self.intervals)
        keys, keep = _first_per_class(self.keys, np.ascontiguousarray(X), P.lo, P.hi, P.start,
                                      order, self.capacity)  # still shortest first
        self.X, self.length, self.keys = allX[keep], allL[keep], keys[keep]


@cached_njit(nogil=True)
def _first_per_class(old, X, lo, hi, start, order, capacity):  # pragma: no cover - compiled
    """The class keys of the rows of ``old`` (keys) and ``X`` (paths, their keys
    :func:`classes_of`), and the rows ``order`` visits first for each distinct key, in that
    order, at most ``capacity`` of them."""
    keys = np.concatenate((old, _interval_index(X, lo, hi, start)))
    keep = np.empty(min(capacity, len(order)), dtype=np.int64)
    n = 0
    for i in order:
        if n == len(keep):
            break
        new = True
        for q in range(n):  # a class already kept?
            same = True
            for j in range(keys.shape[1]):
                if keys[keep[q], j] != keys[i, j]:
                    same = False
                    break
            if same:
                new = False
                break
        if new:
            keep[n] = i
            n += 1
    return keys, keep[:n]
