"""HMOBBPSO2: this package's improved multi-objective bare-bones swarm (beyond the paper).

The paper's HMOBBPSO (:class:`~pymoo_hmobbpso.swarm.algorithms.HMOBBPSO`) is kept as
published; this is the method the package recommends. What it changes, each part kept
because an ablation at equal evaluations showed it helps (``docs/algorithms.md``,
``benchmarks/ablation.py``):

- a feasible archive of 200 members (the paper: 10; 400 when seeded by the planners), so
  the reported front is as large as the front users want (and, with the path moves below,
  an HV ratio the archive of 100 capped);
- a bare-bones update whose spread does not collapse: polynomial mutation ("turbulence")
  of each coordinate with probability ``mutation_rate``;
- good coordinates passed on: a coordinate not drawn from the
  Gaussian is the leader's with probability ``p_leader`` (0.3; the paper keeps the
  personal best's), and the Gaussian is drawn less often (``p_gauss`` 0.2, the paper 0.5).
  The Gaussian's midpoint of two values lies between their basins; copying moves a
  coordinate into the leader's basin. On multimodal distance functions (MW2, MW4, MW6)
  this is what makes the swarm converge;
- leaders by the paper's crowding tournament: with leader coordinates copied, uniform
  leaders pull the swarm to the archive's dense parts and leave gaps (MW3, and the
  cluttered map);
- for :class:`~pymoo_hmobbpso.PathPlanning`, 4 N path-aware local moves of feasible paths
  per generation (shortcuts, string pulling, moves toward a fitted smooth curve, turns
  clipped to a share of the sharpest, the sharpest turns evened out by a minimax descent
  inside the free intervals, balanced descents of the larger of the largest turn and the
  clearance, each over a nearby target, moves toward the centres of the lines' free
  intervals, the segment nearest to an obstacle moved away from it,
  :mod:`pymoo_hmobbpso.swarm.pathmoves`),
  part of them from the shortest path of each route class
  (:mod:`pymoo_hmobbpso.swarm.pathclasses`), and, for paths that still collide, one end of
  a colliding segment moved into a free interval; an initial sampling of 20 N smooth random
  paths with their waypoints moved off the obstacles; nothing of this on other problems;
- optional: the DE repair (``repair="paper"`` the paper's, ``"greedy"`` one that keeps a
  mutant only if its constraint degree falls) and restarts of stagnating particles; both
  off by default (see the ablation).

Every evaluation, local moves and repairs included, counts in ``evaluator.n_eval``, and a
run with ``("n_eval", E)`` evaluates exactly E solutions (the last batch is cut).

The swarm's state lives in numpy arrays; pymoo Populations are built only where pymoo's
interfaces read them (``pop``, ``opt`` and the result), so a run costs little more than its
evaluations. The problem is evaluated directly (``Problem.evaluate``) and the evaluations
are added to ``evaluator.n_eval``; constraint degrees follow pymoo's default rule
(sum of positive G, plus |H| beyond 1e-4).
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np
from pymoo.core.algorithm import Algorithm
from pymoo.core.population import Population
from pymoo.core.result import Result
from pymoo.core.sampling import Sampling
from pymoo.operators.sampling.rnd import FloatRandomSampling

from pymoo_hmobbpso.checks import (
    check_choice,
    check_float,
    check_int,
    check_probability,
    int_range,
)
from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.swarm.archives import TRUNCATIONS, archive_offer, binary_tournament
from pymoo_hmobbpso.swarm.display import SwarmOutput
from pymoo_hmobbpso.swarm.domination import (
    constrained_relation,
    constrained_relation_compiled,
)
from pymoo_hmobbpso.swarm.engine import run_length, warn_no_feasible
from pymoo_hmobbpso.swarm.pathclasses import ClassBests
from pymoo_hmobbpso.swarm.pathmoves import (
    PathSampling,
    blends,
    free_intervals,
    path_moves,
    random_paths,
    supports_path_moves,
)
from pymoo_hmobbpso.swarm.repair import mutation_probability

__all__ = ["HMOBBPSO2", "LEADERS", "REPAIRS"]

#: leader selection rules: uniform over the archive, or the paper's crowding tournament
LEADERS = ("uniform", "crowding")
#: whose paths the local moves start from: archive members, personal bests, half each
SOURCES = ("archive", "pbest", "mixed")
#: repair rules: none, the paper's DE repair (eq. 10), the greedy repair
REPAIRS = ("none", "paper", "greedy")


class _Set:
    """Rows of X, F, cv and the raw G, H of a set of evaluated solutions.

    The five are column views of one float array ``data`` = [X | F | cv | G | H], so that
    selecting, stacking or replacing rows is one array operation instead of five.
    """

    __slots__ = ("data", "X", "F", "cv", "G", "H", "crowding")

    def __init__(self, X, F, cv, G, H, crowding=None):
        self._view(np.concatenate([X, F, np.reshape(cv, (-1, 1)), G, H], axis=1),
                   (X.shape[1], F.shape[1], G.shape[1]), crowding)

    def _view(self, data: np.ndarray, widths: tuple[int, int, int], crowding=None) -> None:
        n_var, n_obj, n_g = widths
        f, c = n_var, n_var + n_obj
        self.data, self.crowding = data, crowding
        self.X, self.F, self.cv = data[:, :f], data[:, f:c], data[:, c]
        self.G, self.H = data[:, c + 1:c + 1 + n_g], data[:, c + 1 + n_g:]

    def _like(self, data: np.ndarray) -> _Set:
        """A set of the same columns holding ``data``."""
        out = _Set.__new__(_Set)
        out._view(data, (self.X.shape[1], self.F.shape[1], self.G.shape[1]))
        return out

    @classmethod
    def empty(cls, n_var: int, n_obj: int, n_g: int, n_h: int) -> _Set:
        out = cls.__new__(cls)
        out._view(np.zeros((0, n_var + n_obj + 1 + n_g + n_h)), (n_var, n_obj, n_g),
                  np.zeros(0))
        return out

    def __len__(self) -> int:
        return len(self.data)

    @property
    def F_cv(self) -> np.ndarray:
        """[F | cv] (a view): the space of the infeasible archive."""
        return self.data[:, self.X.shape[1]:self.X.shape[1] + self.F.shape[1] + 1]

    def take(self, idx) -> _Set:
        return self._like(self.data[idx])

    def concat(self, other: _Set) -> _Set:
        return self._like(np.concatenate([self.data, other.data]))

    def put(self, mask: np.ndarray, other: _Set) -> None:
        """Rows at the boolean ``mask`` become ``other``'s, in place."""
        self.data[mask] = other.data

    def copy(self) -> _Set:
        return self._like(self.data.copy())

    def population(self) -> Population:
        if len(self) == 0:
            return Population.empty()
        pop = Population.new(X=self.X, F=self.F, G=self.G, H=self.H)
        if self.crowding is not None and len(self.crowding) == len(self):
            pop.set("crowding", self.crowding)
        return pop


def _polynomial_mutation(X, xl, xu, rate, eta, rng):
    """Deb's polynomial mutation of each coordinate with probability ``rate`` (in the box).

    Only the mutated coordinates are computed (about one per row at the default rate).
    """
    do = rng.random(X.shape) < rate
    u = rng.random(X.shape)
    if not do.any():
        return X
    r, c = np.nonzero(do)
    u = u[r, c]
    lo_b, hi_b = xl[c], xu[c]
    span = np.where(hi_b > lo_b, hi_b - lo_b, 1.0)
    x = X[r, c]
    d1, d2 = (x - lo_b) / span, (hi_b - x) / span
    p = 1.0 / (eta + 1.0)
    lo = u < 0.5
    v_lo = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1) ** (eta + 1.0)
    v_hi = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2) ** (eta + 1.0)
    dq = np.where(lo, np.maximum(v_lo, 0.0) ** p - 1.0, 1.0 - np.maximum(v_hi, 0.0) ** p)
    X = X.copy()
    X[r, c] = np.clip(x + dq * span, lo_b, hi_b)
    return X


def _paths() -> PathSampling:
    """The default sampling on a ``PathPlanning``: smooth random paths, snapped off the
    obstacles (also the extra initial samples beside the planners' seeds)."""
    return PathSampling(snap=1.0)


def _planners_seed(sampling: Sampling) -> bool:
    """Whether ``sampling`` is the planners' (``PlannerSampling``); the planners are not
    imported for it (a PlannerSampling exists only once they are)."""
    planners = sys.modules.get("pymoo_hmobbpso.planners")
    return planners is not None and isinstance(sampling, planners.PlannerSampling)


def _plain_vectorised(problem: Any) -> bool:
    """Whether ``problem.evaluate(X)`` is pymoo's plain path: ``_evaluate(X, out)`` and a
    reshape (no elementwise runner, callback, NaN replacement or overridden step)."""
    from pymoo.core.problem import Problem

    cls = type(problem)
    return (isinstance(problem, Problem) and not problem.elementwise
            and problem.callback is None and problem.replace_nan_values_by is None
            and all(getattr(cls, m) is getattr(Problem, m) for m in (
                "evaluate", "do", "_evaluate_vectorized", "_format_dict")))


def _column(v: Any, n: int, k: int) -> np.ndarray:
    """An output of ``_evaluate`` as a float (n, k) array, as pymoo formats it (a list of
    columns is stacked; a value not set is inf)."""
    if v is None:
        return np.full((n, k), np.inf)
    if isinstance(v, list):
        v = np.column_stack(v)
    return np.asarray(v, dtype=float).reshape(n, k)  # copied into the set's array


class HMOBBPSO2(Algorithm):
    """This package's improved multi-objective bare-bones PSO (see the module docstring).

    Parameters
    ----------
    pop_size
        Particles N (default 50).
    archive_size
        Capacity of the feasible archive, the reported front (default None: 400 with the
        planners' seeding, ``sampling="planner"`` or a ``PlannerSampling``, else 200; decided
        from the ``sampling`` given here, so a sampling assigned later keeps the size).
    archive_truncation
        How a full feasible archive is cut: ``"hypervolume"`` (the members that add least
        hypervolume go, each objective's best stays; objectives normalised by the
        candidates' ideal and nadir, reference point 1.1) or ``"crowding"`` (the paper's:
        the smallest crowding distance goes). Default None: hypervolume with three
        objectives (as a ``PathPlanning`` has), where crowding distance misjudges how
        crowded a member is, and crowding with two (where it does not, and spreads the
        front more evenly: lower IGD on ZDT2, ZDT6, BNH, SRN) or more than three (where
        exact contributions cost more). Leaders are drawn by crowding either way.
    infeasible_archive_size
        Capacity of the infeasible archive that leads the swarm while nothing feasible is
        known (default 10, the paper's).
    leader
        ``"crowding"`` (default: the paper's binary tournament on crowding distance) or
        ``"uniform"`` (each particle's leader is a uniformly drawn archive member).
    p_gauss
        Per-coordinate probability of the Gaussian draw in the bare-bones update (eq. 13;
        default 0.2, the paper's 0.5).
    p_leader
        Per-coordinate probability that a coordinate not drawn from the Gaussian is the
        leader's instead of the personal best's (a uniform crossover of the two; default
        0.3); 0 is the paper's update, which keeps the personal best's.
    mutation_rate
        Per-coordinate probability of polynomial mutation after the update; None (default)
        means 1 / n_var, 0 switches it off.
    mutation_eta
        Distribution index of the polynomial mutation (default 20).
    init_samples
        Solutions sampled for the initial swarm, as a multiple of ``pop_size`` (default
        None: 20 where the path moves act, on a ``PathPlanning``; 10 on other problems,
        where 20 is worse on MW3 and MW12, and on ``plan()``'s route-frame problem):
        N from ``sampling`` (so planner seeding gives the same seeds as to any other
        algorithm of swarm size N), the rest from ``sampling`` itself when it is not the
        planner's; with the planner's, first the front of its finer lattice
        (:meth:`PlannerSampling.fill`, up to all of the rest; none with ``n_seeds=0``),
        then ``PathSampling``. All are evaluated and offered to the archives, and the best
        N (feasible by non-dominated rank, then the least infeasible) start the swarm.
    local_moves
        Path-aware local moves per generation on a ``PathPlanning`` (shortcuts and string
        pulling of feasible archive members, evaluated with the swarm and offered to the
        archive): a count (an int), or a share of ``pop_size`` (a float; default 4.0, i.e.
        200 for N = 50). Ignored on other problems.
    local_source, splice
        Where the path moves start (``"archive"``, ``"pbest"``, ``"mixed"``) and the share
        of moves that splice two paths (off by default, see the ablation).
    detour, smooth_moves, clear_moves
        Shares of the path moves that are, instead of a shortcut or pull, a detour through
        a random free point of one line, an easing of the path's sharpest turn, or a move of
        the waypoints nearest to an obstacle toward the centres of their free intervals
        (:mod:`pymoo_hmobbpso.swarm.pathmoves`); defaults 0, 0 (``fit_moves`` replaced
        it), 0.2.
    fit_moves
        Share of the path moves that move a path toward its least-squares fit by a smooth
        curve of 2-4 sine modes (``pathmoves.toward_smooth_curve``; default 0.2).
    away_moves
        Share of the path moves that move the path's bottleneck segment (the one nearest to
        an obstacle) away from it (``pathmoves.away_from_obstacles``; default 0.2).
    unblock_moves
        Share of the path moves, in a generation with moves of personal bests (with the
        default ``local_source``: while no feasible path is known), that, for a colliding
        path, put one end of a random colliding segment at a random point of a free
        interval of its line (``pathmoves.unblocked``; default 0.9; a collision-free path
        keeps its other move).

    clip_moves
        Share of the path moves that clip the path's turns to a random share of its sharpest
        and close it again at T (``pathmoves.clipped_turns``; default 0.2), once a
        collision-free path is known (a move for smoothness, which a colliding path's
        search does not need).

    even_moves
        Share of the path moves that even out the path's sharpest turns: descent steps on
        a smooth stand-in for its largest turn, each waypoint kept inside its free
        interval, a random margin from the obstacles and a random tube around the path
        (``pathmoves.evened_turns``; default 0.4), once a collision-free path is known.
    even_steps
        The evened descent's most steps (each move takes a random number up to it): an
        int, or a pair (lo, hi) that grows linearly from lo to hi with the share of the run
        done (default (80, 250): short descents while the front moves, long ones for the
        precision a converged front needs; a constant 80 was the former default). The share
        comes from an ``n_gen`` or ``n_eval`` termination; without one (a time limit, or
        pymoo's default termination) it stays 0, and so does this schedule.
    even_power
        The power of the norm of the turns the evened descent follows: an int, or a pair
        (lo, hi) drawn log-uniformly for each move (default (16, 256): the higher, the
        nearer the minimax path; 16 was the former default).
    even_guard
        Share of the evened descents whose path's bottleneck segment (the one nearest to an
        obstacle) is guarded: its free ends may move only to the side where that segment
        gains clearance, so the turns even out at the path's clearance (default 0: with
        the balanced descents it adds nothing measurable; 0.6 of them lifted planner-seeded
        narrow-passage from 0.985 to 0.989 without).
    away_fine
        Finer bottleneck moves as the run goes on: with probability equal to the share of
        the run done (as for ``even_steps``), a move's step is a share of the room that is
        log-uniform in [``away_fine``, 1) instead of uniform in [0, 1) (default 1e-3; 0
        switches it off).
    away_tilt
        Share of the bottleneck moves whose segment, where both its ends are free, moves
        along the probed gradient of its clearance instead of shifting whole: a segment
        held on either side, as in a narrow passage, turns toward the centre line (default
        0: with the balanced descents it adds nothing measurable).
    balance_moves
        Share of the path moves that are balanced descents: Gauss-Newton iterations on a
        smooth stand-in for the larger of the path's largest turn and its clearance, each
        over a nearby target, so the path moves to a nearby point of the front, better in
        both where it can (``pathmoves.balanced_descents``; default 0.1; 0 was the former
        default), once a collision-free path is known. The smoothest path at a clearance
        turns as much at several waypoints and keeps that clearance at several segments,
        which no other move reaches.
    balance_steps
        A balanced descent's most iterations (each takes a random number up to it; default
        20).

    The shares of the targeted moves are drawn one after the other for each candidate, a
    later one replacing an earlier one (centres, bottleneck, fitted curve, clipped turns,
    evened turns, balanced descents, unblocking), so with the defaults about 0.06 of the
    moves are centre moves, 0.07 bottleneck moves, 0.09 fitted-curve moves, 0.11 clipped
    turns, 0.36 evened turns and 0.1 balanced descents.
    class_moves
        Share of the path moves that start from the shortest known path of a route class
        (:mod:`pymoo_hmobbpso.swarm.pathclasses`) instead of an archive member (default 0.3).
    blend_moves
        Share of the path moves that are blends of an archive member and its nearest
        neighbour in objectives (a point on the segment between them).
    sparse_moves
        Draw the archive members the path moves start from by a crowding tournament (the
        extremes' infinite crowding counted as the largest finite one) instead of uniformly
        (default True).
    repair
        ``"none"`` (default), ``"paper"`` (the paper's DE repair, rand/1) or ``"greedy"``
        (DE toward the nearest feasible member, kept only if the constraint degree falls).
    F
        DE scale factor of the repair (default 0.5).
    stagnation
        Re-draw a particle (a smooth random path on a ``PathPlanning``, else uniformly in
        the box) when its personal best has not changed for
        this many generations; None (default) never.
    sampling
        ``"paths"`` (default: :class:`~pymoo_hmobbpso.swarm.pathmoves.PathSampling` with
        ``snap=1.0``, smooth random paths whose waypoints on an obstacle are moved beside
        it, on a ``PathPlanning``; uniform on other problems), ``"random"``
        (uniform in the box), ``"planner"`` (for ``PathPlanning``: part of the swarm seeded
        with the exact planners' paths) or a pymoo ``Sampling``.
    """

    # long: one check per parameter, in the order of the signature
    def __init__(
        self,
        pop_size: int = 50,
        archive_size: int | None = None,
        infeasible_archive_size: int = 10,
        leader: str = "crowding",
        p_gauss: float = 0.2,
        p_leader: float = 0.3,
        mutation_rate: float | None = None,
        mutation_eta: float = 20.0,
        init_samples: float | None = None,
        local_moves: int | float = 4.0,
        local_source: str = "archive",
        splice: float = 0.0,
        detour: float = 0.0,
        smooth_moves: float = 0.0,
        clear_moves: float = 0.2,
        away_moves: float = 0.2,
        unblock_moves: float = 0.9,
        fit_moves: float = 0.2,
        clip_moves: float = 0.2,
        even_moves: float = 0.4,
        even_steps: int | tuple[int, int] = (80, 250),
        even_power: int | tuple[int, int] = (16, 256),
        even_guard: float = 0.0,
        away_fine: float = 1e-3,
        away_tilt: float = 0.0,
        balance_moves: float = 0.1,
        balance_steps: int = 20,
        class_moves: float = 0.3,
        sparse_moves: bool = True,
        blend_moves: float = 0.0,
        repair: str | None = "none",
        F: float = 0.5,
        stagnation: int | None = None,
        sampling: Sampling | str | None = None,
        archive_truncation: str | None = None,
        output: Any = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(output=SwarmOutput() if output is None else output, **kwargs)
        self.pop_size = check_int(pop_size, "pop_size", 1)
        self.archive_size = None if archive_size is None else check_int(
            archive_size, "archive_size", 1)
        self.infeasible_archive_size = check_int(
            infeasible_archive_size, "infeasible_archive_size", 1)
        self.archive_truncation = None if archive_truncation is None else check_choice(
            archive_truncation, "archive_truncation", TRUNCATIONS)
        self.leader = check_choice(leader, "leader", LEADERS)
        self.p_gauss = check_probability(p_gauss, "p_gauss")
        self.p_leader = check_probability(p_leader, "p_leader")
        self.mutation_rate = None if mutation_rate is None else check_probability(
            mutation_rate, "mutation_rate")
        self.mutation_eta = check_float(mutation_eta, "mutation_eta", 0.0, low_open=True)
        what = "local_moves (a count, or a float: a share of pop_size)"
        if isinstance(local_moves, float):
            self.local_moves: int | float = check_float(local_moves, what, 0.0)
        else:
            self.local_moves = check_int(local_moves, what, 0)
        self.init_samples = None if init_samples is None else check_float(
            init_samples, "init_samples", 1.0)
        self.local_source = check_choice(local_source, "local_source", SOURCES)
        self.splice = check_probability(splice, "splice")
        self.detour = check_probability(detour, "detour")
        self.smooth_moves = check_probability(smooth_moves, "smooth_moves")
        self.clear_moves = check_probability(clear_moves, "clear_moves")
        self.away_moves = check_probability(away_moves, "away_moves")
        self.unblock_moves = check_probability(unblock_moves, "unblock_moves")
        self.fit_moves = check_probability(fit_moves, "fit_moves")
        self.clip_moves = check_probability(clip_moves, "clip_moves")
        self.even_moves = check_probability(even_moves, "even_moves")
        self.even_steps = int_range(even_steps, "even_steps", 1, 10**6)
        self.even_power = int_range(even_power, "even_power", 2, 2**16)
        self.even_guard = check_probability(even_guard, "even_guard")
        self.away_fine = check_float(away_fine, "away_fine", 0.0, 1.0, high_open=True)
        self.away_tilt = check_probability(away_tilt, "away_tilt")
        self.balance_moves = check_probability(balance_moves, "balance_moves")
        self.balance_steps = check_int(balance_steps, "balance_steps", 1, maximum=10**4)
        self.class_moves = check_probability(class_moves, "class_moves")
        self.sparse_moves = bool(sparse_moves)
        self.blend_moves = check_probability(blend_moves, "blend_moves")
        self.repair = check_choice("none" if repair is None else repair, "repair", REPAIRS)
        self.F = check_float(F, "F (the DE scale factor)", 0.0, 2.0, low_open=True)
        self.stagnation = None if stagnation is None else check_int(stagnation, "stagnation", 1)
        if sampling is None or (isinstance(sampling, str) and sampling == "paths"):
            sampling = _paths()
        elif isinstance(sampling, str) and sampling == "random":
            sampling = FloatRandomSampling()
        elif isinstance(sampling, str):
            from pymoo_hmobbpso.planners import resolve_sampling  # scipy only when asked for

            try:
                sampling = resolve_sampling(sampling)
            except ValueError as exc:
                raise HMOBBPSOError(str(exc)) from None
        if not isinstance(sampling, Sampling):
            raise HMOBBPSOError(
                f"sampling must be 'random', 'planner' or a pymoo Sampling, got {sampling!r}")
        self.sampling = sampling
        if self.archive_size is None:  # seeded runs converge further: room for more paths
            self.archive_size = 400 if _planners_seed(sampling) else 200
        self.leaders: np.ndarray | None = None
        self.n_local = self.n_repaired = 0
        #: evaluations by kind over the run: swarm updates, local moves, repairs
        self.counts = {"swarm": 0, "local": 0, "repair": 0}
        self._budget = np.inf

    # ------------------------------------------------------------------ pymoo's views
    @property
    def pop(self) -> Population | None:  # type: ignore[override]
        """The swarm's current positions as a Population (built when read)."""
        s = self.__dict__.get("_swarm")
        return None if s is None else s.population()

    @pop.setter
    def pop(self, value: Any) -> None:  # pymoo's base assigns it; the arrays are the state
        pass

    @property
    def opt(self) -> Population | None:  # type: ignore[override]
        """The feasible archive as a Population (the run's result; built once per archive)."""
        a = self.__dict__.get("_feasible")
        if a is None:
            return None
        built = self.__dict__.get("_opt_view")
        if built is None or built[0] is not a:  # the archive is replaced whenever it changes
            built = self._opt_view = (a, a.population())
        return built[1]

    @opt.setter
    def opt(self, value: Any) -> None:
        pass

    @property
    def feasible_archive(self) -> Population:
        """Feasible archive, with ``"crowding"``."""
        return self._feasible.population()

    @property
    def infeasible_archive(self) -> Population:
        """Infeasible archive, with ``"crowding"``."""
        return self._infeasible.population()

    @property
    def pbest(self) -> Population:
        """Personal bests, one per particle."""
        return self._pbest.population()

    # ------------------------------------------------------------------ lifecycle
    def _setup(self, problem: Any, **kwargs: Any) -> None:
        xl, xu = problem.bounds()
        if xl is None or xu is None or not (np.all(np.isfinite(xl)) and np.all(np.isfinite(xu))):
            raise HMOBBPSOError(
                "HMOBBPSO2 needs a problem with finite bounds xl and xu "
                "(particles are kept inside the box)")
        self.xl = np.asarray(xl, dtype=float)
        self.xu = np.asarray(xu, dtype=float)
        budgets = [n for kind, n in run_length(self.termination) if kind == "n_eval"]
        self._budget = min(budgets) if budgets else np.inf
        self._paths = supports_path_moves(problem)
        n_var = problem.n_var
        self._rate = 1.0 / n_var if self.mutation_rate is None else self.mutation_rate
        if isinstance(self.local_moves, float):
            self._n_local = int(round(self.local_moves * self.pop_size))
        else:
            self._n_local = self.local_moves
        init = self.init_samples
        if init is None:  # more samples where the path moves make each one count more
            init = 20.0 if self._paths else 10.0
        self._n_init = int(round(init * self.pop_size))
        if not self._paths:
            self._n_local = 0
        self._dims = (n_var, problem.n_obj, problem.n_ieq_constr, problem.n_eq_constr)
        self._truncation = self.archive_truncation or (
            "hypervolume" if problem.n_obj == 3 else "crowding")
        self._direct = _plain_vectorised(problem)
        # the lines' free intervals: for the route classes and the moves that read them
        wants = self.class_moves or (self._n_local and (
            self.detour or self.clear_moves or self.away_moves or self.unblock_moves
            or self.even_moves))
        self._free = free_intervals(problem) if self._paths and wants else None
        self._classes = None
        empty = _Set.empty(*self._dims)
        self._feasible, self._infeasible = empty, empty.take(slice(0, 0))

    def _initialize_infill(self) -> None:
        n_init = max(self.pop_size, self._n_init)
        X = self._sample(self.sampling, self.pop_size)
        if n_init > self.pop_size:  # the extra samples: planner seeds only in the swarm's N
            extra = self.sampling
            if _planners_seed(self.sampling):  # the finer lattice's front, then random paths
                if self.sampling.n_rows(self.pop_size):  # no planner rows with n_seeds=0
                    X = np.vstack([X, self.sampling.fill(self.problem, n_init - len(X))])
                extra = _paths()
            if n_init > len(X):  # a sampling may give fewer rows than asked: fill up
                X = np.vstack([X, self._sample(extra, n_init - len(X))])
        X = np.clip(X, self.xl, self.xu)
        swarm = self._evaluate(X, "swarm")
        if self.class_moves and self._paths:  # the shortest path of each route class
            self._classes = ClassBests(self._free)
            self._classes.offer(swarm.X, swarm.F[:, 0], swarm.cv)
        if len(swarm) > self.pop_size:  # the best N of the samples start the swarm
            self._update_archives(swarm)
            swarm = swarm.take(self._best_rows(swarm, self.pop_size))
        if len(swarm) < self.pop_size:  # a budget smaller than the swarm
            if len(swarm) == 0:
                raise HMOBBPSOError("the evaluation budget is too small for one evaluation")
            rows = np.arange(self.pop_size) % len(swarm)
            swarm = swarm.take(rows)
        self._swarm = swarm
        self._pbest = swarm.copy()
        self._age = np.zeros(self.pop_size, dtype=int)
        self._update_archives(swarm)
        self._select_leaders()
        return None

    def _sample(self, sampling: Sampling, n: int) -> np.ndarray:
        """X of ``n`` samples, as ``sampling.do(...).get("X")`` gives them; without the
        Population that pymoo's ``Sampling.do`` builds around the array when the sampling
        keeps that ``do`` and its ``_do`` returns rows."""
        kwargs = {"algorithm": self, "random_state": self.random_state}
        if type(sampling).do is Sampling.do:
            X = sampling._do(self.problem, n, **kwargs)
            if isinstance(X, np.ndarray) and X.ndim == 2:
                return np.asarray(X, dtype=float)
            return np.asarray(Population.new("X", X).get("X"), dtype=float)
        return np.asarray(sampling.do(self.problem, n, **kwargs).get("X"), dtype=float)

    def _best_rows(self, s: _Set, n: int) -> np.ndarray:
        """The n best rows: feasible by non-dominated rank, then infeasible by cv; random ties."""
        from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

        rank = np.full(len(s), np.inf)
        feas = np.flatnonzero(s.cv <= 0)
        if len(feas):
            rank[feas] = NonDominatedSorting().do(s.F[feas], return_rank=True)[1]
        key = np.where(s.cv <= 0, rank, 1e12 + s.cv)
        tie = self.random_state.random(len(s))
        return np.lexsort((tie, key))[:n]

    def _initialize_advance(self, infills: Population | None = None, **kwargs: Any) -> None:
        pass

    def _infill(self) -> None:
        return None

    def _advance(self, infills: Population | None = None, **kwargs: Any) -> None:
        X = self._update_positions()
        origin = None
        if self._n_local:  # candidates from the paths as they stand, evaluated with the swarm
            L, origin = self._propose_moves()
            X = np.vstack([X, L])
        new = self._evaluate(X, "swarm")
        k = min(len(new), self.pop_size)
        if len(new) > k:
            self.counts["swarm"] -= len(new) - k
            self.counts["local"] += len(new) - k
        self.n_local = len(new) - k
        if k == 0:
            return
        moved = np.zeros(self.pop_size, dtype=bool)
        moved[:k] = True
        self._swarm.put(moved, new.take(slice(0, k)))
        self._update_archives(new)
        if self.repair != "none":
            self._repair(moved)
        self._update_personal_best(moved)
        if origin is not None and len(new) > k:
            self._improve_personal_best(origin, new.take(slice(k, None)))
        self._select_leaders()

    def _propose_moves(self) -> tuple[np.ndarray, np.ndarray]:
        """Path-move candidates and their origins (-1: from the archive, else a particle)."""
        rng, n = self.random_state, self._n_local
        if self.local_source == "archive":
            n_arch = n if len(self._feasible) else 0
        elif self.local_source == "pbest":
            n_arch = 0
        else:
            n_arch = n // 2 if len(self._feasible) else 0
        parts, origin = [], []
        n_pb = n - n_arch  # from personal bests; class moves and blends replace archive moves
        classes = self._classes
        if classes is not None:  # the last generation's positions, then moves of class bests
            classes.offer(self._swarm.X, self._swarm.F[:, 0], self._swarm.cv)
            n_cls = min(int(round(self.class_moves * n)), n_arch) if len(classes) else 0
            n_arch -= n_cls
        else:
            n_cls = 0
        n_bl = min(int(round(self.blend_moves * n)), n_arch) if len(self._feasible) > 1 else 0
        n_arch -= n_bl
        if n_bl:  # between neighbouring members of the front
            parts.append(blends(self._feasible.X, self._feasible.F, n_bl, rng))
            origin.append(np.full(n_bl, -1))
        extra = (self.splice, self.detour, self._free, self.smooth_moves, self.clear_moves,
                 self.away_moves, self.problem)
        sources, picks = [], []  # one call of path_moves for every source
        if n_arch:
            A = self._feasible.X
            if self.sparse_moves and len(A) > 1:  # members in sparse regions, by crowding
                c = np.asarray(self._feasible.crowding, dtype=float)
                finite = np.isfinite(c)
                c = np.where(finite, c, c[finite].max() if finite.any() else 1.0)
                A = A[binary_tournament(c, n_arch, rng)]
            sources.append(A)
            picks.append(rng.integers(len(A), size=n_arch))
        if n_cls:
            sources.append(classes.X)
            picks.append(rng.integers(len(classes.X), size=n_cls))
        if n_pb:
            sources.append(self._pbest.X)
            picks.append(rng.integers(self.pop_size, size=n_pb))
        if sources:
            start, shifted = 0, []  # picks index each source; rows index their stack
            for S, p in zip(sources, picks, strict=True):
                shifted.append(p + start)
                start += len(S)
            rows = np.concatenate(shifted)
            L, _ = path_moves(np.vstack(sources), 0, self.xl, self.xu, rng, *extra,
                              origin=rows, **self._move_settings(bool(n_pb)))
            parts.append(L)
            who = np.full(len(rows), -1)
            if n_pb:  # moves of personal bests remember whose
                who[-n_pb:] = picks[-1]
            origin.append(who)
        if len(parts) == 1:  # one block of candidates (no blends)
            return parts[0], origin[0]
        return np.vstack(parts), np.concatenate(origin)

    def _move_settings(self, from_pbest: bool) -> dict:
        """This generation's shares and settings of the targeted path moves: unblocking for
        moves of personal bests, the smoothness moves once a collision-free path is known,
        longer descents and finer bottleneck steps as the run goes on."""
        known = len(self._feasible) > 0
        done = self.progress()
        first, last = self.even_steps
        return {"unblock": self.unblock_moves if from_pbest else 0.0, "fit": self.fit_moves,
                "clip": self.clip_moves if known else 0.0,
                "even": self.even_moves if known else 0.0,
                "even_steps": int(round(first + done * (last - first))),
                "even_power": self.even_power, "even_guard": self.even_guard,
                "away_fine": done if self.away_fine > 0.0 else 0.0,
                "away_finest": self.away_fine, "away_tilt": self.away_tilt,
                "balance": self.balance_moves if known else 0.0,
                "balance_steps": self.balance_steps}

    def _improve_personal_best(self, origin: np.ndarray, cand: _Set) -> None:
        """A move of a personal best replaces it when it dominates it (IV.B's rule)."""
        if self._classes is not None:
            self._classes.offer(cand.X, cand.F[:, 0], cand.cv)
        origin = origin[: len(cand)]
        rows = np.flatnonzero(origin >= 0)
        if len(rows) == 0:
            return
        _, first = np.unique(origin[rows], return_index=True)
        rows = rows[first]
        who = origin[rows]
        rel = constrained_relation(cand.F[rows], cand.cv[rows], self._pbest.F[who],
                                   self._pbest.cv[who])
        better = rel > 0
        if better.any():
            mask = np.zeros(self.pop_size, dtype=bool)
            mask[who[better]] = True
            order = np.argsort(who[better])
            self._pbest.put(mask, cand.take(rows[better][order]))
            self._age[who[better]] = 0

    def advance(self, infills: Population | None = None, **kwargs: Any) -> Any:
        """pymoo's ``Algorithm.advance``, except that it returns None while the run goes on.

        pymoo's returns ``self.opt`` after every step, and ``opt`` is built from the arrays
        when read; ``run()`` ignores the value, so it is built only when asked for.
        """
        self.off = infills
        if not self.is_initialized:
            self.n_iter = 1
            self._initialize_advance(infills=infills, **kwargs)
            self.is_initialized = True
            self._post_advance()
        else:
            val = self._advance(infills=infills, **kwargs)
            if val is None or val:
                self._post_advance()
        if self.termination.has_terminated():
            self.finalize()
            return self.result()
        return None

    def _set_optimum(self) -> None:
        pass

    def result(self) -> Result:
        """pymoo's ``Algorithm.result``, with X, F, CV, G, H taken from the archive's arrays.

        pymoo's reads them back individual by individual from ``opt`` (built twice) and
        computes each CV anew; the values are the same (every member is feasible: CV 0).
        """
        res = Result()
        res.start_time = self.start_time
        res.end_time = time.time()
        res.exec_time = res.end_time - res.start_time
        res.pop, res.archive, res.data = self.pop, self.archive, self.data
        a = self.__dict__.get("_feasible")
        X = F = CV = G = H = None
        res.opt = None
        if a is not None and len(a):
            res.opt = self.opt
            X, F, G, H = (v.copy() for v in (a.X, a.F, a.G, a.H))
            CV = np.zeros((len(a), 1))
            if self.problem.n_obj == 1 and len(X) == 1:
                X, F, CV, G, H = X[0], F[0], CV[0], G[0], H[0]
        res.X, res.F, res.CV, res.G, res.H = X, F, CV, G, H
        res.problem, res.history = self.problem, self.history
        return res

    def _finalize(self) -> None:
        if len(self._feasible) == 0:
            warn_no_feasible(self, self._infeasible.cv)

    # ------------------------------------------------------------------ steps
    def _evaluate(self, X: np.ndarray, kind: str) -> _Set:
        """Evaluate the rows of X the budget allows (the first ones), count them."""
        left = self._budget - self.evaluator.n_eval
        if left < len(X):
            X = X[: max(int(left), 0)]
        n_var, n_obj, n_g, n_h = self._dims
        if len(X) == 0:
            return _Set.empty(n_var, n_obj, n_g, n_h)
        out = self._problem_values(X)
        F = _column(out["F"], len(X), n_obj)
        G = _column(out["G"], len(X), n_g) if n_g else np.zeros((len(X), 0))
        H = _column(out["H"], len(X), n_h) if n_h else np.zeros((len(X), 0))
        cv = np.maximum(G, 0.0).sum(axis=1)
        cv += np.maximum(np.abs(H) - 1e-4, 0.0).sum(axis=1) if n_h else 0.0
        self.evaluator.n_eval += len(X)
        self.counts[kind] += len(X)
        return _Set(X, F, cv, G, H)

    def _problem_values(self, X: np.ndarray) -> dict:
        """F, G, H of the rows of X from pymoo's ``Problem.evaluate``, or, for a plain
        vectorised problem (pymoo's own ``evaluate``, no callback, no NaN replacement), from
        the problem's ``_evaluate`` directly: what ``evaluate`` calls, without its per-call
        checks and copies (a sixth of the time outside the evaluations on a map)."""
        if not self._direct:
            return self.problem.evaluate(X, return_values_of=["F", "G", "H"],
                                         return_as_dictionary=True)
        out: dict = {"F": None, "G": None, "H": None}
        self.problem._evaluate(X, out)
        return out

    def _update_archives(self, new: _Set) -> None:
        feas = new.cv <= 0.0
        if feas.any():
            self._feasible = self._offer(self._feasible, new.take(feas), self.archive_size,
                                         lambda s: s.F, self._truncation)
        if (~feas).any():
            self._infeasible = self._offer(self._infeasible, new.take(~feas),
                                           self.infeasible_archive_size,
                                           lambda s: s.F_cv)

    def _offer(self, archive: _Set, cand: _Set, size: int, space,
               truncation: str = "crowding") -> _Set:
        """The archive after ``cand`` is offered (:func:`archive_offer`: with crowding, the
        archive that :func:`archive_selection` of both would give, and no selection at all
        in the many generations in which a member dominates or equals every candidate)."""
        got = archive_offer(space(archive), space(cand), size, self.random_state, truncation)
        if got is None:
            return archive
        new, idx, crowding = got
        merged = archive.concat(cand.take(new)) if len(archive) else cand.take(new)
        out = merged.take(idx)
        out.crowding = crowding
        return out

    def progress(self) -> float:
        """Share of the run done, from the termination (0 when unknown)."""
        values = [0.0]
        for kind, n in run_length(self.termination):
            values.append(self.n_gen / max(n, 1) if kind == "n_gen"
                          else self.evaluator.n_eval / max(n, 1))
        return float(np.clip(max(values), 0.0, 1.0))

    def _update_positions(self) -> np.ndarray:
        rng = self.random_state
        P, G = self._pbest.X, self.leaders
        gauss = rng.random(P.shape) < self.p_gauss
        sample = rng.normal((P + G) / 2.0, np.abs(P - G))
        if self.p_leader > 0:  # copied coordinates carry a leader's basin, not a midpoint
            P = np.where(rng.random(P.shape) < self.p_leader, G, P)
        X = np.clip(np.where(gauss, sample, P), self.xl, self.xu)
        if self._rate > 0:
            X = _polynomial_mutation(X, self.xl, self.xu, self._rate, self.mutation_eta, rng)
        if self.stagnation is not None:
            stale = self._age >= self.stagnation
            if stale.any():
                k = int(stale.sum())
                X[stale] = random_paths(self.problem, k, rng) if self._paths else \
                    rng.uniform(self.xl, self.xu, size=(k, len(self.xl)))
                self._age[stale] = 0
                self._restart = stale
            else:
                self._restart = None
        return X

    def _update_personal_best(self, moved: np.ndarray) -> None:
        swarm, pbest = self._swarm, self._pbest
        rel = constrained_relation_compiled(swarm.F, swarm.cv, pbest.F, pbest.cv)
        coin = self.random_state.random(len(rel)) < 0.5
        replace = moved & ((rel > 0) | ((rel == 0) & coin))
        restart = getattr(self, "_restart", None)
        if restart is not None:
            replace |= restart & moved
            self._restart = None
        self._age += 1
        self._age[replace] = 0
        if replace.any():
            pbest.put(replace, swarm.take(replace))

    def _select_leaders(self) -> None:
        rng = self.random_state
        n = self.pop_size
        archive = self._feasible if len(self._feasible) else self._infeasible
        if len(archive) == 0:
            raise RuntimeError("both archives are empty: the problem returned no usable F")
        if self.leader == "uniform" and archive is self._feasible:
            pick = rng.integers(len(archive), size=n)
        else:
            pick = binary_tournament(archive.crowding, n, rng)
        self.leaders = archive.X[pick]

    def _repair(self, moved: np.ndarray) -> None:
        """DE repair of infeasible particles (the paper's or the greedy one)."""
        self.n_repaired = 0
        A = self._feasible
        if len(A) < 2:
            return
        rng = self.random_state
        swarm = self._swarm
        u = rng.random(self.pop_size)
        rows = np.flatnonzero(moved & (swarm.cv > 0) & (u <= mutation_probability(swarm.cv)))
        if len(rows) == 0:
            return
        keys = rng.random((len(rows), len(A)))
        r = np.argsort(keys, axis=1)[:, :2]
        Xi = swarm.X[rows]
        diff = self.F * (A.X[r[:, 0]] - A.X[r[:, 1]])
        if self.repair == "paper":
            trial = Xi + diff
        else:  # pulled toward the nearest feasible member (decision space)
            d = ((Xi[:, None, :] - A.X[None, :, :]) ** 2).sum(axis=2)
            near = A.X[np.argmin(d, axis=1)]
            trial = Xi + self.F * (near - Xi) + diff
        trial = np.clip(trial, self.xl, self.xu)
        mutants = self._evaluate(trial, "repair")
        k = len(mutants)
        if k == 0:
            return
        rows = rows[:k]
        self._update_archives(mutants)
        if self.repair == "greedy":
            better = mutants.cv < swarm.cv[rows]
            rows, mutants = rows[better], mutants.take(better)
        mask = np.zeros(self.pop_size, dtype=bool)
        mask[rows] = True
        order = np.argsort(rows)
        swarm.put(mask, mutants.take(order))
        self.n_repaired = len(rows)

