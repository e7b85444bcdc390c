"""One optimisation run, the way the command line, the window and the study all run one."""

from __future__ import annotations

import threading
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pymoo.core.algorithm import Algorithm
from pymoo.core.result import Result
from pymoo.optimize import minimize

from pymoo_hmobbpso.registry import display_name, make_algorithm
from pymoo_hmobbpso.swarm.engine import NoFeasibleSolutionWarning

__all__ = ["Front", "optimise"]


@dataclass(frozen=True)
class Front:
    """The collision-free (feasible) final front of one run.

    ``X`` (n, n_var), ``F`` (n, n_obj), ``G`` (n, n_ieq): the feasible members of pymoo's
    ``res.opt``; empty arrays when no feasible solution was found. ``n_eval`` counts every
    evaluation (the swarms' repairs included).
    """

    X: np.ndarray
    F: np.ndarray
    G: np.ndarray
    n_eval: int
    name: str
    result: Result | None = field(default=None, repr=False, compare=False)

    def __len__(self) -> int:
        return len(self.F)


def _feasible_front(res: Result, n_var: int, n_obj: int) -> tuple[np.ndarray, ...]:
    if res.X is None or res.F is None:
        return np.empty((0, n_var)), np.empty((0, n_obj)), np.empty((0, 1))
    X = np.atleast_2d(np.asarray(res.X, dtype=float))
    F = np.atleast_2d(np.asarray(res.F, dtype=float))
    G = np.zeros((len(X), 0)) if res.G is None else \
        np.atleast_2d(np.asarray(res.G, dtype=float)).reshape(len(X), -1)
    keep = np.all(G <= 0.0, axis=1) if G.shape[1] else np.ones(len(X), dtype=bool)
    return X[keep], F[keep], G[keep]


def _unique_sorted(X: np.ndarray, F: np.ndarray, G: np.ndarray) -> tuple[np.ndarray, ...]:
    """Drop duplicate decision vectors (NSGA-II may keep copies) and sort by F, column by column."""
    _, keep = np.unique(np.round(X, 12), axis=0, return_index=True)
    keep = np.sort(keep)
    X, F, G = X[keep], F[keep], G[keep]
    order = np.lexsort(F.T[::-1])
    return X[order], F[order], G[order]


def optimise(problem: Any, algorithm: str | Algorithm = "hmobbpso", *,
             variant: str | None = None, scale_factor: float = 0.5, pop_size: int = 50,
             termination: Any = ("n_gen", 200), seed: int = 1, callback: Any = None,
             unique: bool = True) -> Front:
    """Run ``algorithm`` on ``problem`` with pymoo's ``minimize`` and return its feasible front.

    ``algorithm`` is a registry name (built with ``variant``, ``scale_factor`` and
    ``pop_size``) or a pymoo ``Algorithm``. The swarms' "no feasible solution" warning is
    silenced: an empty :class:`Front` says the same. ``unique`` drops duplicate solutions and
    sorts the front by length, then smoothness, then safety.
    """
    if isinstance(algorithm, str):
        name = display_name(algorithm, variant)
        algorithm = make_algorithm(algorithm, variant=variant, F=scale_factor, pop_size=pop_size)
    else:
        name = type(algorithm).__name__
    extra = {} if callback is None else {"callback": callback}
    if threading.current_thread() is threading.main_thread():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NoFeasibleSolutionWarning)
            res = minimize(problem, algorithm, termination, seed=seed, verbose=False, **extra)
    else:  # catch_warnings is not thread-safe: a worker thread (dask) filters for good
        warnings.filterwarnings("ignore", category=NoFeasibleSolutionWarning)
        res = minimize(problem, algorithm, termination, seed=seed, verbose=False, **extra)
    X, F, G = _feasible_front(res, problem.n_var, problem.n_obj)
    if unique and len(X):
        X, F, G = _unique_sorted(X, F, G)
    return Front(X=X, F=F, G=G, n_eval=int(res.algorithm.evaluator.n_eval), name=name,
                 result=res)
