"""Pareto domination, the paper's constrained domination with variable objectives, and crowding.

Everything here works on plain arrays and knows nothing of pymoo populations, so the
archives, the personal-best update and the tests share one implementation. The sets the
swarm compares are small (an archive of ~10 plus a swarm of ~50), so the all-pairs
comparisons below are done by numpy broadcasting rather than by a sorting algorithm.

Shapes: ``F`` is (n, n_obj); ``cv`` is (n,), the constraint degree (pymoo's CV), 0 iff
feasible.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "dominates",
    "constrained_relation",
    "non_dominated",
    "unique_rows",
    "crowding_distance",
]


def dominates(Fa: np.ndarray, Fb: np.ndarray) -> np.ndarray:
    """Row-wise Pareto domination (minimisation): ``Fa[k]`` is no worse everywhere and better once.

    ``Fa`` and ``Fb`` broadcast against each other over the leading axes; the last axis holds
    the objectives. Returns a boolean array of the broadcast leading shape.
    """
    Fa = np.asarray(Fa, dtype=float)
    Fb = np.asarray(Fb, dtype=float)
    return np.all(Fa <= Fb, axis=-1) & np.any(Fa < Fb, axis=-1)


def constrained_relation(
    Fa: np.ndarray, cva: np.ndarray, Fb: np.ndarray, cvb: np.ndarray
) -> np.ndarray:
    """Paper IV.B, row by row: +1 if ``a`` dominates ``b``, -1 if ``b`` dominates ``a``, else 0.

    - both feasible: Pareto domination on the objectives;
    - both infeasible: Pareto domination on (objectives, constraint degree);
    - one feasible, one infeasible: the feasible one dominates.

    Equal vectors do not dominate each other (0), so the caller's coin flip decides.
    Shapes: ``Fa``, ``Fb`` (n, n_obj); ``cva``, ``cvb`` (n,). Returns int (n,).
    """
    Fa = np.atleast_2d(np.asarray(Fa, dtype=float))
    Fb = np.atleast_2d(np.asarray(Fb, dtype=float))
    cva = np.asarray(cva, dtype=float).reshape(-1)
    cvb = np.asarray(cvb, dtype=float).reshape(-1)
    feas_a, feas_b = cva <= 0.0, cvb <= 0.0

    # the infeasible comparison uses the constraint degree as one more objective
    Ga = np.column_stack([Fa, cva])
    Gb = np.column_stack([Fb, cvb])
    both_feas = feas_a & feas_b
    a_wins = np.where(both_feas, dominates(Fa, Fb), dominates(Ga, Gb))
    b_wins = np.where(both_feas, dominates(Fb, Fa), dominates(Gb, Ga))

    rel = a_wins.astype(int) - b_wins.astype(int)
    mixed = feas_a != feas_b
    rel[mixed] = np.where(feas_a[mixed], 1, -1)
    return rel


def non_dominated(F: np.ndarray) -> np.ndarray:
    """Boolean mask (n,) of the rows of ``F`` (n, n_obj) that no other row Pareto-dominates.

    Duplicated rows do not dominate each other, so all copies are kept; use
    :func:`unique_rows` first where copies are unwanted.
    """
    F = np.asarray(F, dtype=float)
    if len(F) == 0:
        return np.zeros(0, dtype=bool)
    dom = dominates(F[:, None, :], F[None, :, :])  # dom[i, j]: i dominates j
    return ~dom.any(axis=0)


def unique_rows(F: np.ndarray) -> np.ndarray:
    """Boolean mask (n,) keeping the first occurrence of every distinct row of ``F``.

    The archives call this before the domination filter, so a solution that is already a
    member (the bare-bones update often re-samples a personal best exactly) is not added twice.
    """
    F = np.asarray(F, dtype=float)
    if len(F) == 0:
        return np.zeros(0, dtype=bool)
    _, first = np.unique(F, axis=0, return_index=True)
    keep = np.zeros(len(F), dtype=bool)
    keep[first] = True
    return keep


def crowding_distance(F: np.ndarray) -> np.ndarray:
    """NSGA-II crowding distance of each row of ``F`` (n, n_obj), as a float array (n,).

    Each objective is normalised by its range in ``F``; the two extremes of every objective
    with a non-zero range get ``inf`` (so truncation keeps them), objectives with zero range
    contribute nothing. With two or fewer rows every row is an extreme (``inf``).
    """
    F = np.asarray(F, dtype=float)
    n, m = F.shape
    if n <= 2:
        return np.full(n, np.inf)

    order = np.argsort(F, axis=0, kind="stable")
    Fs = np.take_along_axis(F, order, axis=0)
    span = Fs[-1] - Fs[0]
    flat = span <= 0.0

    gaps = np.empty((n, m))
    gaps[1:-1] = (Fs[2:] - Fs[:-2]) / np.where(flat, 1.0, span)
    gaps[[0, -1]] = np.inf
    gaps[:, flat] = 0.0

    per_obj = np.empty((n, m))
    np.put_along_axis(per_obj, order, gaps, axis=0)
    return per_obj.sum(axis=1)
