"""Pareto domination, the paper's constrained domination with variable objectives, and crowding.

Everything here works on plain arrays and knows nothing of pymoo populations, so the
archives, the personal-best update and the tests share one implementation.

The archive kernels (distinct rows, non-domination, crowding, iterative truncation) are
compiled with numba (cached on disk): an archive update compares ~60 points and removes up
to ~50 of them one at a time, each removal recomputing the crowding distances, which costs
one or two microseconds compiled and a hundred times more as numpy calls.

Shapes: ``F`` is (n, k) (k objectives, or objectives + constraint degree); ``cv`` is (n,),
the constraint degree (pymoo's CV), 0 iff feasible.
"""

from __future__ import annotations

import numpy as np

from pymoo_hmobbpso.compiled import cached_njit

__all__ = [
    "dominates",
    "constrained_relation",
    "constrained_relation_compiled",
    "non_dominated",
    "not_covered",
    "offer_front",
    "unique_rows",
    "crowding_distance",
    "truncate_by_crowding",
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
    cva = np.maximum(np.asarray(cva, dtype=float).reshape(-1), 0.0)
    cvb = np.maximum(np.asarray(cvb, dtype=float).reshape(-1), 0.0)
    feas_a, feas_b = cva <= 0.0, cvb <= 0.0

    # for two infeasible points the constraint degree is one more objective; for two
    # feasible points it is 0 in both and changes nothing
    Ga = np.column_stack([Fa, cva])
    Gb = np.column_stack([Fb, cvb])
    rel = dominates(Ga, Gb).astype(int) - dominates(Gb, Ga).astype(int)
    mixed = feas_a != feas_b
    rel[mixed] = np.where(feas_a[mixed], 1, -1)
    return rel


def constrained_relation_compiled(
    Fa: np.ndarray, cva: np.ndarray, Fb: np.ndarray, cvb: np.ndarray
) -> np.ndarray:
    """:func:`constrained_relation` in one compiled loop (the same result, int (n,)).

    For callers that compare a swarm with its personal bests every generation, where the
    numpy version's dozen temporary arrays cost more than the comparison.
    """
    Fa = np.ascontiguousarray(np.atleast_2d(Fa), dtype=float)
    Fb = np.ascontiguousarray(np.atleast_2d(Fb), dtype=float)
    cva = np.ascontiguousarray(np.asarray(cva, dtype=float).reshape(-1))
    cvb = np.ascontiguousarray(np.asarray(cvb, dtype=float).reshape(-1))
    return _constrained_relation(Fa, cva, Fb, cvb)


def not_covered(F_new: np.ndarray, F_old: np.ndarray) -> np.ndarray:
    """Boolean mask (n_new,): rows of ``F_new`` that no row of ``F_old`` dominates or equals.

    Where ``F_old`` is an archive (distinct, mutually non-dominated rows), the rows outside
    the mask would be removed by :func:`~pymoo_hmobbpso.swarm.archives.archive_selection`
    of (archive + newcomers) anyway; dropping them first gives the same archive and skips
    the selection when no newcomer is left.
    """
    F_new = np.ascontiguousarray(F_new, dtype=float)
    F_old = np.ascontiguousarray(F_old, dtype=float)
    return _not_covered(F_new, F_old)


def offer_front(F_old: np.ndarray, F_new: np.ndarray) -> np.ndarray:
    """Indices into ``vstack([F_old, F_new])`` of its distinct non-dominated rows (the first
    copy of each), when ``F_old`` is distinct and mutually non-dominated.

    Only comparisons with the new rows can remove anything, so this costs
    O(n_old * n_new + n_new^2) instead of O(n^2): a large front offered a few points.
    """
    F_old = np.ascontiguousarray(F_old, dtype=float)
    F_new = np.ascontiguousarray(F_new, dtype=float)
    fresh, _, keep = _offer_front(F_old, F_new)
    n_old = len(F_old)
    return np.concatenate([keep[keep < n_old], n_old + fresh[keep[keep >= n_old] - n_old]])


def non_dominated(F: np.ndarray) -> np.ndarray:
    """Boolean mask (n,) of the rows of ``F`` (n, k) that no other row Pareto-dominates.

    Duplicated rows do not dominate each other, so all copies are kept; use
    :func:`unique_rows` first where copies are unwanted.
    """
    F = np.ascontiguousarray(F, dtype=float)
    return _non_dominated(F, np.ones(len(F), dtype=np.bool_))


def unique_rows(F: np.ndarray) -> np.ndarray:
    """Boolean mask (n,) keeping the first occurrence of every distinct row of ``F``.

    The archives call this before the domination filter, so a solution that is already a
    member (the bare-bones update often re-samples a personal best exactly) is not added twice.
    """
    return _unique_rows(np.ascontiguousarray(F, dtype=float))


def crowding_distance(F: np.ndarray) -> np.ndarray:
    """NSGA-II crowding distance of each row of ``F`` (n, k), as a float array (n,).

    Each objective is normalised by its range in ``F``; the two extremes of every objective
    with a non-zero range get ``inf`` (so truncation keeps them), objectives with zero range
    contribute nothing. With two or fewer rows every row is an extreme (``inf``). Among equal
    values the earlier row comes first (stable order).
    """
    F = np.ascontiguousarray(F, dtype=float)
    n = len(F)
    order = _stable_orders(F)
    return _crowding(F, order, np.ones(n, dtype=np.bool_))


def truncate_by_crowding(
    F: np.ndarray, n_keep: int, random_state: np.random.Generator
) -> np.ndarray:
    """Indices (sorted) of the rows of ``F`` that survive iterative crowding truncation.

    One row is removed at a time, the one of smallest crowding distance, and the distances
    are recomputed after each removal (a one-shot cut would empty sparse regions next to a
    dense one); extremes have infinite distance and stay while finite ones remain. Ties for
    the smallest distance are broken by random keys drawn from ``random_state`` (drawn only
    when something has to go).
    """
    F = np.ascontiguousarray(F, dtype=float)
    n = len(F)
    if n <= n_keep:
        return np.arange(n)
    keys = random_state.random(n)
    alive = _truncate(F, _stable_orders(F), int(n_keep), keys)
    return np.flatnonzero(alive)


def _stable_orders(F: np.ndarray) -> np.ndarray:
    """(k, n) C-contiguous: row j sorts the points by objective j (stable)."""
    return np.ascontiguousarray(np.argsort(F, axis=0, kind="stable").T)


# ---------------------------------------------------------------------- compiled kernels
@cached_njit(nogil=True)
def _unique_rows(F):  # pragma: no cover - compiled
    n, k = F.shape
    keep = np.ones(n, dtype=np.bool_)
    for i in range(n):
        for j in range(i):
            if keep[j]:
                same = True
                for d in range(k):
                    if F[i, d] != F[j, d]:
                        same = False
                        break
                if same:
                    keep[i] = False
                    break
    return keep


@cached_njit(nogil=True)
def _constrained_relation(Fa, cva, Fb, cvb):  # pragma: no cover - compiled
    n, k = Fa.shape
    rel = np.zeros(n, dtype=np.int64)
    for i in range(n):
        ca = 0.0 if cva[i] <= 0.0 else cva[i]  # NaN stays NaN (infeasible), as np.maximum
        cb = 0.0 if cvb[i] <= 0.0 else cvb[i]
        if (ca <= 0.0) != (cb <= 0.0):
            rel[i] = 1 if ca <= 0.0 else -1
            continue
        a_le = b_le = True  # a no worse than b everywhere / b no worse than a
        a_lt = b_lt = False
        for d in range(k + 1):
            x = Fa[i, d] if d < k else ca
            y = Fb[i, d] if d < k else cb
            if not x <= y:
                a_le = False
            if not y <= x:
                b_le = False
            if x < y:
                a_lt = True
            if y < x:
                b_lt = True
        rel[i] = int(a_le and a_lt) - int(b_le and b_lt)
    return rel


@cached_njit(nogil=True)
def _not_covered(F_new, F_old):  # pragma: no cover - compiled
    n, k = F_new.shape
    out = np.ones(n, dtype=np.bool_)
    for i in range(n):
        for j in range(F_old.shape[0]):
            no_worse = True
            for d in range(k):
                if not F_old[j, d] <= F_new[i, d]:  # NaN: not covered
                    no_worse = False
                    break
            if no_worse:  # dominates or equals
                out[i] = False
                break
    return out


@cached_njit(nogil=True, inline="always")
def _compare(A, a, B, b):  # pragma: no cover - compiled
    """(no objective of A[a] above B[b]'s, some below): A[a] dominates B[b] iff both."""
    better = False
    for d in range(A.shape[1]):
        if A[a, d] > B[b, d]:
            return False, False
        if A[a, d] < B[b, d]:
            better = True
    return True, better


@cached_njit(nogil=True)
def _merge_front(F_old, F_new):  # pragma: no cover - compiled
    """_non_dominated(F, _unique_rows(F)) of F = vstack([F_old, F_new]) when F_old is an
    archive (distinct, mutually non-dominated) and no old row dominates or equals a new one:
    only comparisons with new rows can remove anything."""
    n_old = F_old.shape[0]
    n_new = F_new.shape[0]
    keep = np.ones(n_old + n_new, dtype=np.bool_)
    for j in range(n_new):
        for m in range(n_new):
            if m == j:
                continue
            no_worse, better = _compare(F_new, m, F_new, j)
            if no_worse and (better or m < j):  # dominated, or a later copy of row m
                keep[n_old + j] = False
                break
    for i in range(n_old):
        for m in range(n_new):
            no_worse, better = _compare(F_new, m, F_old, i)
            if no_worse and better:
                keep[i] = False
                break
    return keep


@cached_njit(nogil=True)
def _offer_front(F_old, F_new):  # pragma: no cover - compiled
    """An archive F_old offered F_new: (the new rows no old row dominates or equals, F =
    F_old and those rows stacked, the rows of F that :func:`_merge_front` keeps)."""
    fresh = np.nonzero(_not_covered(F_new, F_old))[0]
    n_old = F_old.shape[0]
    F = np.empty((n_old + len(fresh), F_new.shape[1]))
    F[:n_old] = F_old
    for i in range(len(fresh)):
        F[n_old + i] = F_new[fresh[i]]
    return fresh, F, np.nonzero(_merge_front(F_old, F[n_old:]))[0]


@cached_njit(nogil=True)
def _non_dominated(F, candidate):  # pragma: no cover - compiled
    """Among rows with candidate[i], those no other candidate dominates."""
    n = F.shape[0]
    out = candidate.copy()
    for i in range(n):
        if not candidate[i]:
            continue
        for j in range(n):
            if j == i or not candidate[j]:
                continue
            no_worse, better = _compare(F, j, F, i)
            if no_worse and better:
                out[i] = False
                break
    return out


@cached_njit(nogil=True)
def _crowding(F, order, alive):  # pragma: no cover - compiled
    """Crowding distance of the alive rows (others: nan); order is (k, n) per-objective sort."""
    n, k = F.shape
    cd = np.full(n, np.nan)
    m = 0
    for i in range(n):
        if alive[i]:
            cd[i] = 0.0
            m += 1
    if m <= 2:
        for i in range(n):
            if alive[i]:
                cd[i] = np.inf
        return cd
    buf = np.empty(m, dtype=np.int64)
    for d in range(k):
        c = 0
        for t in range(n):
            i = order[d, t]
            if alive[i]:
                buf[c] = i
                c += 1
        span = F[buf[m - 1], d] - F[buf[0], d]
        if span <= 0.0:
            continue
        cd[buf[0]] = np.inf
        cd[buf[m - 1]] = np.inf
        for t in range(1, m - 1):
            cd[buf[t]] += (F[buf[t + 1], d] - F[buf[t - 1], d]) / span
    return cd


@cached_njit(nogil=True)
def _truncate(F, order, n_keep, keys):  # pragma: no cover - compiled
    n = F.shape[0]
    alive = np.ones(n, dtype=np.bool_)
    n_alive = n
    while n_alive > n_keep:
        cd = _crowding(F, order, alive)
        worst = -1
        for i in range(n):
            if not alive[i]:
                continue
            if worst < 0 or cd[i] < cd[worst] or (cd[i] == cd[worst] and keys[i] < keys[worst]):
                worst = i
        alive[worst] = False
        n_alive -= 1
    return alive
