"""The swarm's Steps 5 and 6 (paper IV.B-IV.D) one at a time, on a set-up algorithm."""

from __future__ import annotations

import numpy as np
import pytest
from pymoo.core.population import Population

from pymoo_hmobbpso import HMOBBPSO, PathPlanning, Scenario
from pymoo_hmobbpso.planners import shortest_encoded_path
from pymoo_hmobbpso.swarm.engine import Members


@pytest.fixture(scope="module")
def problem() -> PathPlanning:
    return PathPlanning(Scenario.builtin("paper-exp1"))


def _started(problem: PathPlanning, pop_size: int = 12) -> HMOBBPSO:
    algorithm = HMOBBPSO(pop_size=pop_size)
    algorithm.setup(problem, termination=("n_gen", 50), seed=3)
    algorithm.next()  # the initial swarm, evaluated and archived
    return algorithm


def _members(X: np.ndarray, F: np.ndarray, cv: np.ndarray) -> Members:
    pop = Population.new(X=X, F=F, G=cv[:, None])
    return Members(pop, X, F, cv)


def test_personal_best_rule(problem):
    """A dominating position replaces its personal best, a dominated one never does, and a
    tie (mutually non-dominated) replaces it about half of the time."""
    algorithm = _started(problem)
    n = 3000
    X = np.zeros((n, problem.n_var))
    old_F = np.tile([10.0, 10.0, 0.5], (n, 1))
    new_F = old_F.copy()
    kind = np.arange(n) % 3
    new_F[kind == 0] -= 1.0                # dominates
    new_F[kind == 1] += 1.0                # dominated
    new_F[kind == 2] += [1.0, -1.0, 0.0]   # non-dominated either way
    algorithm._pbest = _members(X, old_F, np.zeros(n))
    algorithm._swarm = _members(X + 1.0, new_F, np.zeros(n))
    algorithm.update_personal_best()
    replaced = algorithm._pbest.X[:, 0] == 1.0
    assert replaced[kind == 0].all()
    assert not replaced[kind == 1].any()
    share = replaced[kind == 2].mean()
    assert 0.45 < share < 0.55  # 1000 coin flips: 5 standard deviations is 0.079


def test_a_feasible_position_always_replaces_an_infeasible_personal_best(problem):
    algorithm = _started(problem)
    n = 50
    X = np.zeros((n, problem.n_var))
    algorithm._pbest = _members(X, np.tile([1.0, 1.0, 0.1], (n, 1)), np.ones(n))
    algorithm._swarm = _members(X + 1.0, np.tile([99.0, 99.0, 0.9], (n, 1)), np.zeros(n))
    algorithm.update_personal_best()
    assert np.all(algorithm._pbest.X == 1.0)


def test_mutants_are_evaluated_counted_and_offered_to_the_archives(problem, monkeypatch):
    """A repair that finds a good feasible path must never lose it: the mutant enters the
    feasible archive, replaces its particle, and its evaluation is counted."""
    algorithm = _started(problem)
    best = shortest_encoded_path(problem, resolution=100).x  # feasible, shorter than the swarm
    assert not any(np.allclose(best, x) for x in algorithm.feasible_archive.get("X"))
    row = 4

    def mutate(X, cv, *args, **kwargs):
        out, mask = X.copy(), np.zeros(len(X), dtype=bool)
        out[row], mask[row] = best, True
        return out, mask

    monkeypatch.setattr(algorithm.repair, "mutate", mutate)
    before = algorithm.evaluator.n_eval
    algorithm.mutate_infeasible()
    assert algorithm.evaluator.n_eval == before + 1
    assert algorithm.n_mutated == 1
    np.testing.assert_array_equal(algorithm._swarm.X[row], best)
    archived = algorithm.feasible_archive.get("X")
    assert any(np.array_equal(best, x) for x in archived)


@pytest.mark.parametrize("termination", [("n_gen", 0), ("n_gen", -1), ("n_eval", 0)])
def test_an_empty_run_length_is_refused(problem, termination):
    from pymoo.optimize import minimize

    from pymoo_hmobbpso.errors import HMOBBPSOError

    with pytest.raises(HMOBBPSOError, match="run length"):
        minimize(problem, HMOBBPSO(), termination, seed=1)
