"""Seeding a population with planned paths (a pymoo ``Sampling``)."""

from __future__ import annotations

import warnings

import numpy as np
from pymoo.core.sampling import Sampling
from pymoo.operators.sampling.rnd import FloatRandomSampling

from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.model import PathModel
from pymoo_hmobbpso.planners.base import (
    DEFAULT_RESOLUTION,
    NoPathError,
    PlannerSeedingWarning,
    _check_problem,
    _check_resolution,
)
from pymoo_hmobbpso.planners.encoded import (
    safest_encoded_path,
    shortest_encoded_path,
    tradeoff_encoded_paths,
)

_SEED_CACHE: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}


class PlannerSampling(Sampling):
    """Initial population seeded with the exact planners' paths; the rest random.

    The first rows are the shortest encoded path and the safest encoded path; then, in
    ``front_share`` of the slots left, paths of the three-objective front of a coarse
    lattice (``front_resolution`` points per line, the exact front's first step,
    unrefined), picked one at a time for the largest gain in hypervolume, so that they
    spread over its route classes and trade-offs; in the rest (all of them with
    ``front_resolution=0``, the former seeding), trade-off paths between the shortest and
    the safest (the shortest grid path keeping each of a ladder of clearance levels, see
    :func:`tradeoff_encoded_paths`), which cover the fine length-clearance trade-offs of
    the shortest route that the hypervolume picks pass over. Together ``n_seeds`` rows (a
    count, or a fraction of the population when a float < 1). The remaining rows are
    uniform in the bounds, drawn from the ``random_state`` pymoo passes, so a seeded run is
    reproducible. Planner results are cached per (scenario, encoding, resolutions). On a
    map where no encoded path is collision-free every row is random (with a
    :class:`PlannerSeedingWarning`).

    Works with any pymoo algorithm that takes ``sampling=`` (e.g. ``NSGA2``) and with the
    swarms of this package (``sampling="planner"``). ``HMOBBPSO2``, which samples more
    paths than its swarm holds, takes its extra ones from :meth:`fill`: the front of a
    finer lattice (``fill_resolution`` points per line; 0: none, smooth random paths only).
    """

    def __init__(self, n_seeds: int | float = 0.2, resolution: int = DEFAULT_RESOLUTION,
                 tradeoff_resolution: int = 120, front_resolution: int = 60,
                 front_share: float = 0.75, fill_resolution: int = 120) -> None:
        super().__init__()
        if isinstance(n_seeds, bool) or not isinstance(n_seeds, (int, float, np.number)) \
                or not np.isfinite(n_seeds) or n_seeds < 0 \
                or (isinstance(n_seeds, (float, np.floating)) and n_seeds > 1):
            raise HMOBBPSOError(
                f"n_seeds must be a count >= 0 or a fraction in [0, 1], got {n_seeds!r}")
        self.n_seeds = n_seeds
        self.resolution = _check_resolution(resolution)
        self.tradeoff_resolution = _check_resolution(tradeoff_resolution)
        self.front_resolution = 0 if front_resolution == 0 else _check_resolution(
            front_resolution)
        if isinstance(front_share, bool) or not isinstance(front_share, (int, float)) \
                or not 0.0 <= front_share <= 1.0:
            raise HMOBBPSOError(f"front_share must be a share in [0, 1], got {front_share!r}")
        self.front_share = float(front_share)
        self.fill_resolution = 0 if fill_resolution == 0 else _check_resolution(
            fill_resolution)

    def n_rows(self, n_samples: int) -> int:
        """How many planner rows a sample of ``n_samples`` gets (``n_seeds`` as a count or
        a share, at most ``n_samples``); the rest are smooth random paths."""
        if isinstance(self.n_seeds, (float, np.floating)):
            return min(n_samples, int(round(self.n_seeds * n_samples)))
        return min(n_samples, int(self.n_seeds))

    def seeds(self, problem: PathModel, n: int) -> np.ndarray:
        """Up to n planner rows: shortest, safest, then lattice-front and trade-off paths.
        Shape (<= n, m)."""
        problem = _check_problem(problem)
        key = (*_problem_key(problem), self.resolution, self.tradeoff_resolution,
               self.front_resolution, self.front_share, n)
        if key not in _SEED_CACHE:
            first = [shortest_encoded_path(problem, self.resolution).x,
                     safest_encoded_path(problem, self.tradeoff_resolution).x]
            n_front = int(np.ceil(self.front_share * (n - 2))) if n > 2 else 0
            front = self._front_rows(problem, first, n_front) \
                if self.front_resolution and n_front else []
            X = self._with_tradeoffs(problem, first, n - len(front))
            if front:  # after the shortest and the safest, before any trade-off
                head = min(2, len(X))
                X = np.vstack([X[:head], front, X[head:]])
                _, idx = np.unique(X, axis=0, return_index=True)
                X = X[np.sort(idx)][:n]
            _remember(key, X)
        return _SEED_CACHE[key].copy()

    def fill(self, problem: PathModel, n: int) -> np.ndarray:
        """Up to n paths of the front of a lattice of ``fill_resolution`` points per line
        (unrefined, collision-free), spread over it by the archive's crowding truncation
        when it has more: the same rows on every call. Shape (<= n, m); none when
        ``fill_resolution`` is 0, n is 0 or no lattice path is collision-free.

        More of the planners' front than the swarm's seeds can hold, for an algorithm that
        evaluates more initial paths than its swarm has particles (``HMOBBPSO2``)."""
        problem = _check_problem(problem)
        if not self.fill_resolution or n <= 0:
            return np.zeros((0, problem.n_var))
        front_key = ("fill", *_problem_key(problem), self.fill_resolution)
        key = (*front_key, n)
        if key not in _SEED_CACHE:
            from pymoo_hmobbpso.planners.front import _lattice_front
            from pymoo_hmobbpso.swarm.archives import archive_offer

            if front_key not in _SEED_CACHE:  # the lattice's front once, its spreads per n
                _remember(front_key, _lattice_front(problem, self.fill_resolution))
            X, F = _SEED_CACHE[front_key]
            if len(X) > n:  # a fixed generator: the same spread on every call
                X = X[archive_offer(F[:0], F, n, np.random.default_rng(0))[1]]
            _remember(key, X)
        return _SEED_CACHE[key].copy()

    def _with_tradeoffs(self, problem: PathModel, first: list, n: int) -> np.ndarray:
        """The shortest and the safest path, then trade-off paths spread evenly by length:
        up to n rows."""
        rows = list(first)
        if n > 2:
            rows += [p.x for p in tradeoff_encoded_paths(
                problem, n, resolution=self.tradeoff_resolution)]
        X = np.unique(np.asarray(rows), axis=0)
        # shortest and safest first, trade-offs by length
        order = np.argsort(problem.length(X))
        X = X[order]
        head = [np.flatnonzero((X == r).all(axis=1))[0] for r in rows[:2]]
        rest = [k for k in range(len(X)) if k not in head]
        picked = list(dict.fromkeys(head))
        rest = np.asarray(rest, dtype=np.int64)
        if len(rest) > n - len(picked) > 0:  # spread the trade-offs evenly
            rest = rest[np.round(np.linspace(0, len(rest) - 1, n - len(picked))).astype(int)]
        return X[picked + list(rest)][:n]

    def _front_rows(self, problem: PathModel, first: list, k: int) -> list:
        """Up to k paths of the coarse lattice front, none equal to a row of ``first``,
        picked greedily for the largest hypervolume gain (in the lattice front's own
        normalisation, reference point 1.1)."""
        from pymoo_hmobbpso.planners.front import _lattice_front

        X, F = _lattice_front(problem, self.front_resolution)
        new = ~np.any(np.all(X[:, None, :] == np.asarray(first)[None], axis=2), axis=1)
        X, F = X[new], F[new]
        return [X[i] for i in _greedy_hv(F, k)]

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        k = self.n_rows(n_samples)
        S = np.zeros((0, problem.n_var))
        if k > 0:
            try:
                S = self.seeds(problem, k)
            except NoPathError as exc:
                warnings.warn(f"planner seeding skipped: {exc}", PlannerSeedingWarning,
                              stacklevel=2)
        R = FloatRandomSampling()._do(problem, n_samples - len(S), random_state=random_state)
        return np.vstack([S, R])


def _remember(key: tuple, value: object) -> None:
    """Keep ``value`` in the planners' cache, emptied first when it holds more than 32."""
    if len(_SEED_CACHE) > 32:
        _SEED_CACHE.clear()
    _SEED_CACHE[key] = value


def _problem_key(problem: PathModel) -> tuple:
    """What the planners' rows depend on: the model's kind, map, encoding and safety."""
    return (type(problem).__qualname__, repr(problem.scenario.to_dict()), problem.n_lines,
            problem.wall_clearance, problem.alpha)


def _greedy_hv(F: np.ndarray, k: int) -> list[int]:
    """Indices of up to k rows of F, each the one that adds most hypervolume to those
    before it (objectives normalised by F's ideal and nadir; first index on ties)."""
    import moocore

    if len(F) == 0 or k <= 0:
        return []
    lo, hi = F.min(axis=0), F.max(axis=0)
    N = (F - lo) / np.where(hi > lo, hi - lo, 1.0)
    ref = np.full(F.shape[1], 1.1)
    picked: list[int] = []
    for _ in range(min(k, len(F))):
        gain = [-1.0 if i in picked else moocore.hypervolume(N[picked + [i]], ref=ref)
                for i in range(len(F))]
        picked.append(int(np.argmax(gain)))
    return picked


def resolve_sampling(value: object = None) -> Sampling:
    """Map a ``sampling=`` argument to a pymoo Sampling.

    ``None`` or ``"random"`` -> ``FloatRandomSampling()`` (the paper's initialisation);
    ``"planner"`` -> :class:`PlannerSampling` with its defaults; a ``Sampling`` instance is
    returned unchanged. Anything else raises ``ValueError``.
    """
    if value is None or (isinstance(value, str) and value == "random"):
        return FloatRandomSampling()
    if isinstance(value, str) and value == "planner":
        return PlannerSampling()
    if isinstance(value, Sampling):
        return value
    raise HMOBBPSOError(
        f"sampling must be 'random', 'planner' or a pymoo Sampling instance, got {value!r}")
