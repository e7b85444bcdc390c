"""The feasible and the infeasible archive (paper IV.C) as pymoo ``Survival`` operators.

Both archives keep the distinct non-dominated members of (old archive + new solutions)
and, while over capacity, remove one member at a time: the one with the smallest crowding
distance, recomputed after every removal, so the extremes (infinite distance) stay. They
differ in whom they accept and in what "dominated" means:

- :class:`FeasibleArchive`: feasible solutions only, Pareto domination on the objectives;
- :class:`InfeasibleArchive`: infeasible solutions only, Pareto domination on
  (objectives, constraint degree), the paper's IV.B rule for two infeasible particles.

The survivors carry their crowding distance under the key ``"crowding"``; the global-best
selection (:func:`binary_tournament`) and the DE repair's "best" read it.

Two interfaces: pymoo's ``do(problem, pop, n_survive=, random_state=)`` on Populations,
and :meth:`~_CrowdingArchive.select` on arrays, which the swarm engine uses so that it
reads each individual's values only once. Put the current members first in both, so that
a newcomer equal to a member is the one rejected::

    merged = Population.merge(archive, candidates)
    archive = FeasibleArchive().do(problem, merged, n_survive=10, random_state=rng)
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pymoo.core.population import Population
from pymoo.core.survival import Survival

from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.swarm.domination import (
    _crowding,
    _offer_front,
    _stable_orders,
    _truncate,
    non_dominated,
    unique_rows,
)

__all__ = [
    "FeasibleArchive",
    "InfeasibleArchive",
    "TRUNCATIONS",
    "archive_offer",
    "archive_selection",
    "binary_tournament",
]


def archive_selection(
    F: np.ndarray, n_keep: int, random_state: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """(indices, crowding) of the rows of ``F`` (n, k) that form the archive.

    The rows are made distinct (first occurrence kept), filtered to the non-dominated ones
    and truncated by :func:`~pymoo_hmobbpso.swarm.domination.truncate_by_crowding` to ``n_keep``;
    ``crowding`` is the survivors' crowding distance among themselves.
    """
    if len(F) == 0:
        return np.zeros(0, dtype=int), np.zeros(0)
    cand = np.flatnonzero(unique_rows(F))
    return _truncated(F, cand[non_dominated(F[cand])], n_keep, random_state)


def _truncated(F: np.ndarray, cand: np.ndarray, n_keep: int,
               random_state: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The non-dominated candidate rows ``cand`` of F cut to ``n_keep``, and their crowding.

    :func:`~pymoo_hmobbpso.swarm.domination.truncate_by_crowding` and then
    :func:`~pymoo_hmobbpso.swarm.domination.crowding_distance` of the survivors, sharing one
    sort of the candidates (a sort restricted to the survivors is theirs: it is stable).
    """
    Fc = np.ascontiguousarray(F[cand], dtype=float)
    order = _stable_orders(Fc)
    if len(Fc) > n_keep:
        alive = _truncate(Fc, order, int(n_keep), random_state.random(len(Fc)))
    else:
        alive = np.ones(len(Fc), dtype=np.bool_)
    return cand[alive], _crowding(Fc, order, alive)[alive]


def _hv_truncated(F: np.ndarray, cand: np.ndarray,
                  n_keep: int) -> tuple[np.ndarray, np.ndarray]:
    """The non-dominated candidate rows ``cand`` of F cut to ``n_keep`` by hypervolume
    contribution, and their crowding distance among themselves.

    Objectives normalised by the candidates' ideal and nadir, reference point 1.1 (the
    benchmarks' measure); each objective's best row stays (as crowding's infinite
    distance keeps it: without it the front's ends erode, and with them its
    normalisation); while over capacity, the ceil(excess / 2) other members that add least
    hypervolume are removed and the contributions recomputed, so the last removal is the
    exact least contributor among them (removing one at a time keeps more hypervolume
    on some fronts, but gave the same runs' HV ratios at 10 seeds and costs more). No
    random draw; on a tie the later row goes (a newcomer before a member). With
    ``n_keep`` below the number of objectives not every objective's best can stay."""
    import moocore

    Fc = np.ascontiguousarray(F[cand], dtype=float)
    keep = np.arange(len(Fc))
    lo, hi = Fc.min(axis=0), Fc.max(axis=0)
    N = (Fc - lo) / np.where(hi > lo, hi - lo, 1.0)
    ref = np.full(Fc.shape[1], 1.1)
    ends = np.zeros(len(Fc), dtype=np.bool_)  # each objective's best row stays
    ends[np.argmin(Fc, axis=0)] = True
    while len(keep) > n_keep:
        gain = np.where(ends[keep], np.inf, moocore.hv_contributions(N[keep], ref=ref))
        worst = np.lexsort((-keep, gain))  # least gain first; on a tie the later row
        keep = np.delete(keep, worst[: (len(keep) - n_keep + 1) // 2])
    alive = np.zeros(len(Fc), dtype=np.bool_)
    alive[keep] = True
    return cand[alive], _crowding(Fc, _stable_orders(Fc), alive)[alive]


#: how a full archive is cut (``archive_offer``'s ``truncation``)
TRUNCATIONS = ("crowding", "hypervolume")


def archive_offer(
    F_old: np.ndarray, F_new: np.ndarray, n_keep: int, random_state: np.random.Generator,
    truncation: str = "crowding",
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """An archive ``F_old`` (distinct, mutually non-dominated rows) offered ``F_new``.

    None when the archive stays as it is (every newcomer is dominated by or equal to a
    member); else ``(new, idx, crowding)``: ``idx`` indexes the rows of
    ``vstack([F_old, F_new[new]])`` that form the archive, ``crowding`` theirs. With
    ``truncation="crowding"`` (the paper's) the same result, and the same draws from
    ``random_state``, as :func:`archive_selection` of ``vstack([F_old, F_new])``: newcomers
    a member covers are dropped by it anyway. With ``"hypervolume"`` a full archive drops
    the members that add least hypervolume instead (no draw; objectives that are not all
    finite fall back to crowding).
    """
    if truncation not in TRUNCATIONS:
        raise HMOBBPSOError(
            f"unknown truncation {truncation!r}; known: {', '.join(TRUNCATIONS)}")
    F_old = np.ascontiguousarray(F_old, dtype=float)
    new, F, cand = _offer_front(F_old, np.ascontiguousarray(F_new, dtype=float))
    if len(new) == 0:
        return None
    if truncation == "hypervolume" and len(cand) > n_keep and np.isfinite(F[cand]).all():
        return (new, *_hv_truncated(F, cand, n_keep))
    return (new, *_truncated(F, cand, n_keep, random_state))


def binary_tournament(
    crowding: np.ndarray, n_select: int, random_state: np.random.Generator
) -> np.ndarray:
    """``n_select`` archive indices, each the larger-crowding one of two distinct random members.

    This is the leader choice of the authors' BB-MOPSO code and of SMPSO/OMOPSO: it favours
    members in sparse regions of the front. On a tie the first drawn member wins. An
    archive of one member always yields index 0.
    """
    crowding = np.asarray(crowding, dtype=float)
    n = len(crowding)
    if n == 0:
        raise HMOBBPSOError("binary_tournament needs a non-empty archive")
    if n == 1:
        return np.zeros(n_select, dtype=int)
    a = random_state.integers(n, size=n_select)
    b = (a + random_state.integers(1, n, size=n_select)) % n  # distinct from a
    return np.where(crowding[b] > crowding[a], b, a)


class _CrowdingArchive(Survival):
    """Shared body of the two archives; subclasses say which rows compete, in which space."""

    def __init__(self) -> None:
        # the archive decides feasibility itself instead of pymoo's feasible-first split
        super().__init__(filter_infeasible=False)

    def space(self, F: np.ndarray, cv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(candidate row indices, the space (n_cand, k) in which they compete)."""
        raise NotImplementedError

    def select(
        self,
        F: np.ndarray,
        cv: np.ndarray,
        n_survive: int,
        random_state: np.random.Generator,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(indices into the rows of ``F`` (n, n_obj) / ``cv`` (n,), survivors' crowding)."""
        cand, space = self.space(np.asarray(F, dtype=float), np.asarray(cv, dtype=float))
        sel, crowding = archive_selection(space, n_survive, random_state)
        return cand[sel], crowding

    def _do(
        self,
        problem: Any,
        pop: Population,
        *args: Any,
        n_survive: int | None = None,
        random_state: np.random.Generator | None = None,
        **kwargs: Any,
    ) -> Population:
        F, CV = pop.get("F", "CV")
        n_keep = len(pop) if n_survive is None else n_survive
        idx, crowding = self.select(F, CV[:, 0], n_keep, random_state)
        survivors = pop[idx]
        if len(survivors) > 0:
            survivors.set("crowding", crowding)
        return survivors


class FeasibleArchive(_CrowdingArchive):
    """Feasible archive (N_a): feasible non-dominated solutions on the objectives."""

    def space(self, F: np.ndarray, cv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # noqa: D102
        cand = np.flatnonzero(cv <= 0.0)
        return cand, F[cand]


class InfeasibleArchive(_CrowdingArchive):
    """Infeasible archive (N'_a): infeasible solutions non-dominated on (objectives, cv).

    With the constraint degree as one more objective, a least infeasible solution is an
    extreme of the archive and stays (unless there are more extremes than places); the
    archive also keeps infeasible solutions with good objectives.
    """

    def space(self, F: np.ndarray, cv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # noqa: D102
        cand = np.flatnonzero(cv > 0.0)
        return cand, np.column_stack([F[cand], cv[cand]])
