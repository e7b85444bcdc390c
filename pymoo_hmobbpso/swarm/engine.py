"""The one multi-objective swarm engine behind HMOBBPSO, MOCPSO, MOLPSO and MOLTPSO.

A pymoo ``Algorithm`` driven by its lifecycle hooks; each hook calls the paper's steps (IV.E):

- ``_initialize_infill``: Step 2, a random swarm (evaluated by pymoo);
- ``_initialize_advance``: Step 2, personal bests = swarm, :meth:`update_archives`,
  :meth:`select_global_best`;
- ``_infill``: Step 3, :meth:`update_position` (the only algorithm-specific part);
- ``_advance``: Step 4 :meth:`update_archives`; Step 5 :meth:`mutate_infeasible` (mutants
  evaluated here, counted in ``n_eval`` and offered to the archives); Step 6
  :meth:`update_personal_best` and :meth:`select_global_best`;
- ``_set_optimum``: ``opt`` = the feasible archive.

State (all pymoo Populations): ``pop`` the swarm (with ``"V"`` for velocity swarms),
``pbest`` the personal bests, ``feasible_archive`` and ``infeasible_archive`` (with
``"crowding"``); ``leaders`` (n, n_var) holds each particle's global best. The name
``archive`` is left to pymoo's base class. Next to each Population the engine keeps its
X, F and CV arrays (:class:`Members`), read once when the individuals are evaluated:
``Individual.get`` costs microseconds per individual, the numpy work on 60 points less.

Every random number comes from ``self.random_state`` (also passed to every pymoo operator),
so one seed gives bit-identical runs.
"""

from __future__ import annotations

import sys
import warnings
from typing import Any

import numpy as np
from pymoo.core.algorithm import Algorithm
from pymoo.core.population import Population
from pymoo.core.sampling import Sampling
from pymoo.core.survival import Survival
from pymoo.core.termination import TerminateIfAny, Termination
from pymoo.operators.sampling.rnd import FloatRandomSampling
from pymoo.termination.collection import TerminationCollection
from pymoo.termination.max_eval import MaximumFunctionCallTermination
from pymoo.termination.max_gen import MaximumGenerationTermination

from pymoo_hmobbpso.checks import check_int, check_probability
from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.swarm.archives import FeasibleArchive, InfeasibleArchive, binary_tournament
from pymoo_hmobbpso.swarm.display import SwarmOutput
from pymoo_hmobbpso.swarm.domination import constrained_relation, crowding_distance
from pymoo_hmobbpso.swarm.repair import DERepair, check_scale_factor, check_variant
from pymoo_hmobbpso.swarm.updates import PositionUpdate

__all__ = ["MultiObjectiveSwarm", "Members", "run_length", "NoFeasibleSolutionWarning"]


class NoFeasibleSolutionWarning(UserWarning):
    """A run ended with an empty feasible archive (for paths: no collision-free path)."""


def _caller_stacklevel() -> int:
    """The ``warnings`` stack level of the first frame outside pymoo and this package.

    A warning then points at the user's ``minimize(...)`` line, however deep pymoo's
    lifecycle calls the hook that raises it.
    """
    frame, level = sys._getframe(1), 1
    while frame is not None and frame.f_globals.get("__name__", "").startswith("pymoo"):
        frame, level = frame.f_back, level + 1
    return level


def warn_no_feasible(algorithm: Any, infeasible_cv: np.ndarray) -> None:
    """The :class:`NoFeasibleSolutionWarning` at the end of a run without a feasible solution,
    naming the least constraint degree found (pointing at the user's ``minimize`` line)."""
    least = float(infeasible_cv.min()) if len(infeasible_cv) else float("nan")
    warnings.warn(
        f"{type(algorithm).__name__}: no collision-free (feasible) solution was found; the "
        f"least infeasible solution has constraint degree {least:g} "
        "(see res.algorithm.infeasible_archive)",
        NoFeasibleSolutionWarning,
        stacklevel=_caller_stacklevel(),
    )


def run_length(termination: Termination | None) -> list[tuple[str, float]]:
    """The known lengths of a termination: ``[("n_gen", N)]``, ``[("n_eval", N)]``, both, or [].

    Reads :class:`MaximumGenerationTermination` and :class:`MaximumFunctionCallTermination`,
    also inside ``TerminateIfAny`` / ``TerminationCollection`` (the run then ends with
    whichever comes first). pymoo's default termination stops on tolerances and has no
    length a schedule could follow, so it yields [].
    """
    if isinstance(termination, MaximumGenerationTermination):
        n = termination.n_max_gen
        return [("n_gen", n)] if n is not None and np.isfinite(n) else []
    if isinstance(termination, MaximumFunctionCallTermination):
        n = termination.n_max_evals
        return [("n_eval", n)] if n is not None and np.isfinite(n) else []
    if isinstance(termination, TerminateIfAny):
        children = termination.criteria
    elif isinstance(termination, TerminationCollection):
        children = termination.terminations
    else:
        return []
    return [length for child in children for length in run_length(child)]




class Members:
    """A Population with its X (n, n_var), F (n, n_obj), cv (n,) arrays and optional crowding."""

    __slots__ = ("pop", "X", "F", "cv", "crowding")

    def __init__(
        self,
        pop: Population,
        X: np.ndarray | None = None,
        F: np.ndarray | None = None,
        cv: np.ndarray | None = None,
        crowding: np.ndarray | None = None,
    ) -> None:
        self.pop = pop
        if X is None:
            if len(pop) == 0:
                X, F, cv = np.zeros((0, 0)), np.zeros((0, 0)), np.zeros(0)
            else:
                X, F, CV = pop.get("X", "F", "CV")
                cv = np.asarray(CV, dtype=float)[:, 0]
        self.X, self.F, self.cv = X, F, cv
        self.crowding = crowding

    def __len__(self) -> int:
        return len(self.pop)

    def take(self, idx: np.ndarray) -> Members:
        """The members at ``idx`` (indices or a boolean mask)."""
        return Members(self.pop[idx], self.X[idx], self.F[idx], self.cv[idx])

    def replaced(self, mask: np.ndarray, new: Members) -> Members:
        """A copy in which the rows at the boolean ``mask`` are ``new``'s (one per True)."""
        pop = self.pop.copy()
        pop[mask] = new.pop
        X, F, cv = self.X.copy(), self.F.copy(), self.cv.copy()
        X[mask], F[mask], cv[mask] = new.X, new.F, new.cv
        return Members(pop, X, F, cv)

    def concat(self, other: Members) -> Members:
        """These members followed by ``other``'s."""
        if len(self) == 0:
            return other
        if len(other) == 0:
            return self
        return Members(
            Population.merge(self.pop, other.pop),
            np.concatenate([self.X, other.X]),
            np.concatenate([self.F, other.F]),
            np.concatenate([self.cv, other.cv]),
        )


class MultiObjectiveSwarm(Algorithm):
    """Constrained multi-objective PSO with two archives and the DE repair (paper IV).

    Parameters
    ----------
    update
        The position update (Step 3), e.g. :class:`~pymoo_hmobbpso.swarm.updates.BareBonesUpdate`.
    pop_size
        Number of particles N (paper: 50).
    archive_size, infeasible_archive_size
        Capacities N_a and N'_a of the feasible and infeasible archives (paper: 10, 10).
    variant
        DE repair of infeasible particles: ``"rand/1"``, ``"rand/2"``,
        ``"current-to-best/1"``, or None to switch the repair off.
    F
        DE scale factor (paper: 0.5).
    infeasible_leader_probability
        Probability that a particle's leader comes from the infeasible archive although the
        feasible one is non-empty (the paper leaves it open; default 0). While the feasible
        archive is empty every leader comes from the infeasible archive.
    sampling
        Initial swarm: a pymoo ``Sampling``, ``"random"`` (default: pymoo's
        ``FloatRandomSampling``, uniform in the box, as the paper) or ``"planner"``
        (:class:`~pymoo_hmobbpso.planners.PlannerSampling`: part of the swarm seeded with the
        exact shortest and safest encoded paths and trade-offs between them).
    feasible_survival, infeasible_survival
        The archive operators (pymoo ``Survival``; default :class:`FeasibleArchive` and
        :class:`InfeasibleArchive`, which also offer the faster array interface ``select``).
    output
        The verbose table (default :class:`~pymoo_hmobbpso.swarm.display.SwarmOutput`).
    """

    def __init__(
        self,
        update: PositionUpdate,
        pop_size: int = 50,
        archive_size: int = 10,
        infeasible_archive_size: int = 10,
        variant: str | None = "rand/1",
        F: float = 0.5,
        infeasible_leader_probability: float = 0.0,
        sampling: Sampling | str | None = None,
        feasible_survival: Survival | None = None,
        infeasible_survival: Survival | None = None,
        output: Any = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(output=SwarmOutput() if output is None else output, **kwargs)
        if sampling is None:
            sampling = FloatRandomSampling()
        elif isinstance(sampling, str):
            from pymoo_hmobbpso.planners import resolve_sampling  # scipy only when asked for

            sampling = resolve_sampling(sampling)
        feasible_survival = FeasibleArchive() if feasible_survival is None else feasible_survival
        if infeasible_survival is None:
            infeasible_survival = InfeasibleArchive()
        if not isinstance(update, PositionUpdate):
            raise HMOBBPSOError(f"update must be a PositionUpdate; got {update!r}")
        self.update = update
        self.pop_size = check_int(pop_size, "pop_size", 1)
        self.archive_size = check_int(archive_size, "archive_size", 1)
        self.infeasible_archive_size = check_int(
            infeasible_archive_size, "infeasible_archive_size", 1)
        variant = check_variant(variant, allow_none=True)
        F = check_scale_factor(F)
        for name, survival in (
            ("feasible_survival", feasible_survival),
            ("infeasible_survival", infeasible_survival),
        ):
            if not isinstance(survival, Survival):
                raise HMOBBPSOError(f"{name} must be a pymoo Survival; got {survival!r}")
        if not isinstance(sampling, Sampling):
            raise HMOBBPSOError(f"sampling must be a pymoo Sampling; got {sampling!r}")
        self.variant = variant
        self.F = F
        self.repair = None if variant is None else DERepair(variant=variant, F=F)
        self.infeasible_leader_probability = check_probability(
            infeasible_leader_probability, "infeasible_leader_probability")
        self.sampling = sampling
        self.feasible_survival = feasible_survival
        self.infeasible_survival = infeasible_survival

        self.leaders: np.ndarray | None = None
        self.n_mutated = 0
        self._swarm = self._pbest = Members(Population.empty())
        self._feasible = self._infeasible = Members(Population.empty())
        self._V: np.ndarray | None = None
        self._lengths: list[tuple[str, float]] = []

    # ------------------------------------------------------------------ public state

    @property
    def pbest(self) -> Population:
        """Personal bests, one per particle."""
        return self._pbest.pop

    @property
    def feasible_archive(self) -> Population:
        """Feasible archive (N_a), with ``"crowding"``; the run's result."""
        return self._feasible.pop

    @property
    def infeasible_archive(self) -> Population:
        """Infeasible archive (N'_a), with ``"crowding"``; kept after the run for inspection."""
        return self._infeasible.pop

    # ------------------------------------------------------------------ pymoo lifecycle

    def _setup(self, problem: Any, **kwargs: Any) -> None:
        xl, xu = problem.bounds()
        if xl is None or xu is None or not (np.all(np.isfinite(xl)) and np.all(np.isfinite(xu))):
            raise HMOBBPSOError(
                f"{type(self).__name__} needs a problem with finite bounds xl and xu "
                "(particles are kept inside the box)"
            )
        self.xl = np.asarray(xl, dtype=float)
        self.xu = np.asarray(xu, dtype=float)
        self._lengths = run_length(self.termination)
        for kind, n in self._lengths:
            if not n >= 1:  # NaN too
                raise HMOBBPSOError(f"the run length ({kind!r}, {n!r}) must be at least 1")
        if self.update.needs_run_length and not self._lengths:
            raise HMOBBPSOError(
                f"{type(self).__name__}'s coefficient schedule needs the run length: pass a "
                "termination such as ('n_gen', 200) or ('n_eval', 10000) "
                f"(got {type(self.termination).__name__})"
            )

    def _initialize_infill(self) -> Population:
        pop = self.sampling.do(
            self.problem, self.pop_size, algorithm=self, random_state=self.random_state
        )
        pop.set("X", np.clip(pop.get("X"), self.xl, self.xu))
        return pop

    def _initialize_advance(self, infills: Population | None = None, **kwargs: Any) -> None:
        # Step 2: the first positions are the personal bests
        swarm = Members(infills)
        if self.update.uses_velocity:
            self._V = np.zeros_like(swarm.X)
            infills.set("V", self._V)
        self._set_swarm(swarm)
        self._pbest = Members(infills.copy(), swarm.X, swarm.F, swarm.cv)
        self.update_archives(swarm)
        self.select_global_best()

    def _infill(self) -> Population:
        return self.update_position()

    def _advance(self, infills: Population | None = None, **kwargs: Any) -> None:
        swarm = Members(infills)
        self._set_swarm(swarm)
        self.update_archives(swarm)  # Step 4
        self.mutate_infeasible()  # Step 5
        self.update_personal_best()  # Step 6
        self.select_global_best()

    def _set_optimum(self) -> None:
        self.opt = self.feasible_archive

    def _finalize(self) -> None:
        if len(self._feasible) == 0:
            warn_no_feasible(self, self._infeasible.cv)

    # ------------------------------------------------------------------ the paper's steps

    def progress(self) -> float:
        """Share of the run done before the coming position update: 0 first, 1 last.

        With ``("n_gen", T)`` the updates happen at generations 2..T, so progress is
        (n_gen - 2) / (T - 2). With ``("n_eval", E)`` it is the share of the evaluation
        budget spent, (n_eval - N) / (E - 2N), the same as the generation share when no
        repair evaluations happen. With both, the larger (whichever ends the run first).
        0 when no length is known.
        """
        values = [0.0]
        for kind, n in self._lengths:
            if kind == "n_gen":
                values.append((self.n_gen - 2) / max(n - 2, 1))
            else:
                spent = self.evaluator.n_eval - self.pop_size
                values.append(spent / max(n - 2 * self.pop_size, 1))
        return float(np.clip(max(values), 0.0, 1.0))

    def update_position(self) -> Population:
        """Step 3: new positions (and velocities) from personal bests and leaders."""
        X, V = self.update.do(
            self._swarm.X,
            self._V,
            self._pbest.X,
            self.leaders,
            self.xl,
            self.xu,
            self.progress(),
            self.random_state,
        )
        self._V = V
        return Population.new(X=X) if V is None else Population.new(X=X, V=V)

    def update_archives(self, candidates: Members) -> None:
        """Step 4: offer evaluated solutions to both archives (old members first)."""
        self._feasible = self._survive(
            self.feasible_survival, self._feasible.concat(candidates), self.archive_size
        )
        self._infeasible = self._survive(
            self.infeasible_survival,
            self._infeasible.concat(candidates),
            self.infeasible_archive_size,
        )

    def mutate_infeasible(self) -> None:
        """Step 5: DE repair of infeasible particles; mutants are evaluated and archived.

        A mutant replaces its particle (keeping the velocity) and then competes with the
        personal best in Step 6 like any new position. It is also offered to the archives,
        so a repair that finds a feasible solution is never lost.
        """
        self.n_mutated = 0
        if self.repair is None:
            return
        swarm, archive = self._swarm, self._feasible
        X, mutated = self.repair.mutate(
            swarm.X, swarm.cv, archive.X, archive.crowding, self.xl, self.xu, self.random_state
        )
        if not mutated.any():
            return
        mutants = Population.new(X=X[mutated])
        if self._V is not None:
            mutants.set("V", self._V[mutated])
        mutants.set("n_gen", self.n_gen)
        self.evaluator.eval(self.problem, mutants, algorithm=self)
        mutants = Members(mutants)
        self._set_swarm(swarm.replaced(mutated, mutants))
        self.n_mutated = int(mutated.sum())
        self.update_archives(mutants)

    def update_personal_best(self) -> None:
        """Step 6a: replace a personal best the new position dominates (IV.B), coin flip on ties."""
        swarm, pbest = self._swarm, self._pbest
        rel = constrained_relation(swarm.F, swarm.cv, pbest.F, pbest.cv)
        coin = self.random_state.random(len(rel)) < 0.5
        replace = (rel > 0) | ((rel == 0) & coin)
        if replace.any():
            self._pbest = pbest.replaced(replace, swarm.take(replace))

    def select_global_best(self) -> None:
        """Step 6b: each particle's leader by a crowding tournament in an archive (IV.C).

        From the feasible archive; from the infeasible one while the feasible one is empty,
        or with ``infeasible_leader_probability`` otherwise.
        """
        n = len(self._swarm)
        feas, infeas = self._feasible, self._infeasible
        if len(feas) == 0 and len(infeas) == 0:
            raise RuntimeError("both archives are empty: the problem returned no usable F")
        if len(feas) == 0:
            from_infeasible = np.ones(n, dtype=bool)
        elif len(infeas) == 0 or self.infeasible_leader_probability <= 0.0:
            from_infeasible = np.zeros(n, dtype=bool)
        else:
            from_infeasible = self.random_state.random(n) < self.infeasible_leader_probability

        leaders = np.empty_like(self._swarm.X)
        for archive, rows in ((feas, ~from_infeasible), (infeas, from_infeasible)):
            k = int(rows.sum())
            if k:
                pick = binary_tournament(archive.crowding, k, self.random_state)
                leaders[rows] = archive.X[pick]
        self.leaders = leaders

    # ------------------------------------------------------------------ helpers

    def _set_swarm(self, swarm: Members) -> None:
        self._swarm = swarm
        self.pop = swarm.pop

    def _survive(self, survival: Survival, merged: Members, n_survive: int) -> Members:
        """Apply an archive operator; the array interface when it has one (ours do)."""
        if len(merged) == 0:
            return merged
        if hasattr(survival, "select"):
            idx, crowding = survival.select(merged.F, merged.cv, n_survive, self.random_state)
            kept = merged.take(idx)
            if len(kept):
                kept.pop.set("crowding", crowding)
        else:
            survivors = survival.do(
                self.problem, merged.pop, n_survive=n_survive, random_state=self.random_state
            )
            kept = Members(survivors)
            crowding = survivors.get("crowding") if len(survivors) else np.zeros(0)
            if len(survivors) and any(c is None for c in crowding):
                crowding = crowding_distance(kept.F)
                survivors.set("crowding", crowding)
        kept.crowding = np.asarray(crowding, dtype=float)
        return kept
