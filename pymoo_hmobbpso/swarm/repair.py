"""The DE repair of infeasible particles (paper IV.D, eqs. 9-12) as a pymoo ``Repair``.

An infeasible particle ``X_i`` of constraint degree ``cv_i > 0`` mutates with probability
``tanh(cv_i)`` (eq. 9), by difference vectors of distinct members of the feasible archive:

- ``"rand/1"`` (eq. 10): ``X_i + F (X_r1 - X_r2)``;
- ``"rand/2"`` (eq. 11): ``X_i + F (X_r1 - X_r2) + F (X_r3 - X_r4)``;
- ``"current-to-best/1"`` (eq. 12): ``X_i + F (X_best - X_i) + F (X_r1 - X_r2)``, where
  ``X_best`` is the archive member of maximum crowding distance (the paper's wording; ties,
  e.g. between the infinite-distance extremes, are broken at random) and ``r1``, ``r2`` are
  distinct from it.

The base vector is the particle itself, not a random member as in classic DE/rand/1: the
paper moves the blocked path toward the feasible region instead of replacing it. The
mutation is skipped while the archive holds fewer members than the variant needs (2, 4 or
3). Results are clipped to the bounds.
"""

from __future__ import annotations

from numbers import Real
from typing import Any

import numpy as np
from pymoo.core.population import Population
from pymoo.core.repair import Repair
from pymoo.util import default_random_state

from pymoo_hmobbpso.checks import check_choice, check_float

__all__ = ["DERepair", "VARIANTS", "mutation_probability"]

#: variant name -> number of distinct archive members it needs
VARIANTS: dict[str, int] = {"rand/1": 2, "rand/2": 4, "current-to-best/1": 3}


def _is_real(value: object) -> bool:
    return isinstance(value, Real) and not isinstance(value, bool)


def check_variant(variant: object, allow_none: bool = False) -> str | None:
    """``variant`` if it names a DE variant (or is None and ``allow_none``); else an error."""
    if variant is None and allow_none:
        return None
    return check_choice(variant, "DE variant", VARIANTS)


def check_scale_factor(F: object) -> float:
    """``F``, the DE scale factor, as a float in (0, 2] (Storn and Price's range)."""
    return check_float(F, "F (the DE scale factor)", 0.0, 2.0, low_open=True)


def mutation_probability(cv: np.ndarray) -> np.ndarray:
    """Eq. 9: ``tanh(cv)``, 0 for feasible particles and approaching 1 as cv grows."""
    return np.tanh(np.maximum(np.asarray(cv, dtype=float), 0.0))


class DERepair(Repair):
    """Moves infeasible particles toward the feasible archive by a DE mutation (eqs. 9-12)."""

    def __init__(self, variant: str = "rand/1", F: float = 0.5) -> None:
        super().__init__()
        self.variant = check_variant(variant)
        self.F = check_scale_factor(F)

    @property
    def n_required(self) -> int:
        """How many distinct feasible-archive members the variant needs."""
        return VARIANTS[self.variant]

    def mutate(
        self,
        X: np.ndarray,
        cv: np.ndarray,
        archive_X: np.ndarray,
        archive_crowding: np.ndarray,
        xl: np.ndarray,
        xu: np.ndarray,
        random_state: np.random.Generator,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return (new positions (n, n_var), boolean mask (n,) of the particles that mutated).

        ``X`` (n, n_var) are the particles and ``cv`` (n,) their constraint degrees;
        ``archive_X`` (n_a, n_var) and ``archive_crowding`` (n_a,) describe the feasible
        archive. Rows that did not mutate are returned unchanged.
        """
        X = np.asarray(X, dtype=float)
        cv = np.asarray(cv, dtype=float).reshape(-1)
        out = X.copy()
        n_a = 0 if archive_X is None else len(archive_X)
        if n_a < self.n_required:  # too few members: skipped, nothing drawn
            return out, np.zeros(len(X), dtype=bool)

        # one uniform per particle, feasible or not, as in the paper's Fig. 2
        u = random_state.random(len(X))
        mutated = (cv > 0.0) & (u <= mutation_probability(cv))
        if not mutated.any():
            return out, mutated

        A = np.asarray(archive_X, dtype=float)
        rows = np.flatnonzero(mutated)
        Xi = X[rows]
        keys = random_state.random((len(rows), n_a))  # random keys -> distinct members per row

        if self.variant == "current-to-best/1":
            cd = np.asarray(archive_crowding, dtype=float)
            is_best = cd == cd.max()
            best = np.argmax(np.where(is_best, random_state.random((len(rows), n_a)), -1.0), axis=1)
            keys[np.arange(len(rows)), best] = np.inf  # r1, r2 differ from the best
            r = np.argsort(keys, axis=1)[:, :2]
            trial = Xi + self.F * (A[best] - Xi) + self.F * (A[r[:, 0]] - A[r[:, 1]])
        else:
            r = np.argsort(keys, axis=1)[:, : self.n_required]
            trial = Xi + self.F * (A[r[:, 0]] - A[r[:, 1]])
            if self.variant == "rand/2":
                trial += self.F * (A[r[:, 2]] - A[r[:, 3]])

        out[rows] = np.clip(trial, xl, xu)
        return out, mutated

    @default_random_state
    def do(
        self,
        problem: Any,
        pop: Population,
        archive: Population | None = None,
        random_state: np.random.Generator | None = None,
        **kwargs: Any,
    ) -> Population:
        """Return a copy of ``pop`` whose mutated members are new, not yet evaluated individuals.

        ``pop`` must be evaluated (its CV drives eq. 9). ``archive`` is the feasible archive
        (a Population carrying ``"crowding"``); without it, ``kwargs["algorithm"]``'s
        ``feasible_archive`` is used. The new members carry the key ``"mutated"`` = True, so
        ``Evaluator.eval`` evaluates (and counts) exactly them. This replaces pymoo's
        ``Repair.do`` as a whole (whose ``_do`` would see positions without their CV).
        """
        if archive is None:
            archive = getattr(kwargs.get("algorithm"), "feasible_archive", None)
        out = pop.copy()
        if archive is None or len(archive) == 0 or len(pop) == 0:
            return out
        X, CV = pop.get("X", "CV")
        crowding = archive.get("crowding")
        if crowding is None or any(c is None for c in np.atleast_1d(crowding)):
            crowding = np.zeros(len(archive))
        xl, xu = problem.bounds()
        Xm, mutated = self.mutate(X, CV[:, 0], archive.get("X"), crowding, xl, xu, random_state)
        if mutated.any():
            fresh = Population.new(X=Xm[mutated])
            fresh.set("mutated", True)
            out[mutated] = fresh
        return out
