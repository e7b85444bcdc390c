"""The DE repair of infeasible particles (paper IV.D, eqs. 9-12)."""

from __future__ import annotations

import numpy as np
import pytest
from pymoo.core.evaluator import Evaluator
from pymoo.core.population import Population
from pymoo.core.repair import Repair
from pymoo.problems import get_problem

from pymoo_hmobbpso.swarm.repair import DERepair, mutation_probability

WIDE = (np.full(4, -1e6), np.full(4, 1e6))  # bounds that never clip
SURE = 50.0  # tanh(50) == 1.0 in floating point: the particle always mutates


def mutate(variant, X, cv, A, cd=None, bounds=WIDE, seed=0, F=0.5):
    cd = np.zeros(len(A)) if cd is None else cd
    return DERepair(variant, F).mutate(X, cv, A, cd, *bounds, np.random.default_rng(seed))


def test_is_a_pymoo_repair():
    assert isinstance(DERepair(), Repair)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"variant": "best/1"}, "unknown DE variant .best/1.; known: rand/1, rand/2"),
        ({"variant": ["rand/1"]}, "DE variant must be one of"),
        ({"F": 0}, r"F .* in \(0, 2\]"),
        ({"F": -0.5}, r"F .* in \(0, 2\]"),
        ({"F": float("nan")}, "F"),
        ({"F": "0.5"}, "F"),
    ],
)
def test_invalid_arguments_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        DERepair(**kwargs)


def test_eq9_probability_is_tanh_of_cv():
    cv = np.array([0.0, 0.5, 1.0, 3.0])
    np.testing.assert_allclose(mutation_probability(cv), np.tanh(cv))
    assert mutation_probability(np.array([0.0]))[0] == 0.0


@pytest.mark.parametrize("cv", [0.25, 1.0, 2.0])
def test_share_of_mutated_particles_is_tanh_cv(cv):
    n = 20_000
    X = np.zeros((n, 4))
    A = np.eye(4)
    _, mutated = mutate("rand/1", X, np.full(n, cv), A, seed=11)
    # binomial standard error at n = 20000 is below 0.0036: 4 sigma
    assert abs(mutated.mean() - np.tanh(cv)) < 0.015


def test_feasible_particles_never_mutate():
    X = np.random.default_rng(0).random((100, 4))
    Xm, mutated = mutate("rand/1", X, np.zeros(100), np.eye(4))
    assert not mutated.any()
    np.testing.assert_array_equal(Xm, X)


def test_rand1_is_the_particle_plus_a_scaled_difference_of_two_members():
    X = np.array([[1.0, 2.0, 3.0, 4.0]] * 200)
    A = np.array([[0.0, 0.0, 0.0, 0.0], [2.0, 4.0, 6.0, 8.0]])
    Xm, mutated = mutate("rand/1", X, np.full(200, SURE), A)
    assert mutated.all()
    plus, minus = X[0] + 0.5 * (A[1] - A[0]), X[0] + 0.5 * (A[0] - A[1])
    is_plus = np.all(Xm == plus, axis=1)
    is_minus = np.all(Xm == minus, axis=1)
    assert np.all(is_plus | is_minus)  # eq. 10 with r1 != r2, base vector = the particle
    assert is_plus.any() and is_minus.any()


def test_rand2_uses_four_distinct_members():
    A = np.diag([1.0, 10.0, 100.0, 1000.0])  # each member marks its own coordinate
    X = np.zeros((300, 4))
    Xm, mutated = mutate("rand/2", X, np.full(300, SURE), A, F=0.5)
    assert mutated.all()
    coef = Xm / (0.5 * np.diag(A))  # r1, r3 -> +1, r2, r4 -> -1
    np.testing.assert_allclose(np.sort(coef, axis=1), np.tile([-1, -1, 1, 1], (300, 1)))


def test_current_to_best_uses_the_member_of_maximum_crowding():
    A = np.diag([1.0, 10.0, 100.0, 1000.0])
    cd = np.array([0.2, 5.0, 0.1, 0.3])  # member 1 is the best
    X = np.full((300, 4), 7.0)
    Xm, mutated = mutate("current-to-best/1", X, np.full(300, SURE), A, cd=cd, F=0.5)
    assert mutated.all()
    diff = (Xm - X - 0.5 * (A[1] - X)) / (0.5 * np.diag(A))  # = e_r1 - e_r2
    np.testing.assert_allclose(np.sort(diff, axis=1), np.tile([-1, 0, 0, 1], (300, 1)), atol=1e-9)
    assert np.allclose(diff[:, 1], 0)  # r1, r2 differ from the best


def test_current_to_best_breaks_ties_between_maxima_at_random():
    A = np.diag([1.0, 10.0, 100.0, 1000.0])
    cd = np.array([np.inf, 0.1, np.inf, 0.2])
    X = np.zeros((400, 4))
    Xm, _ = mutate("current-to-best/1", X, np.full(400, SURE), A, cd=cd, F=1.0)
    # with F = 1 and X = 0: X' = e_best + e_r1 - e_r2 (scaled), r1, r2 != best; a best
    # among the two maxima always shows a +1, and either maximum can be the one
    scaled = np.round(Xm / np.diag(A))
    plus_0, plus_2 = scaled[:, 0] == 1, scaled[:, 2] == 1
    assert np.all(plus_0 | plus_2)
    only_0, only_2 = plus_0 & ~plus_2, plus_2 & ~plus_0
    assert only_0.sum() > 50 and only_2.sum() > 50


@pytest.mark.parametrize(
    ("variant", "needed"), [("rand/1", 2), ("rand/2", 4), ("current-to-best/1", 3)]
)
def test_skipped_while_the_archive_is_too_small(variant, needed):
    assert DERepair(variant).n_required == needed
    X = np.zeros((10, 4))
    _, mutated = mutate(variant, X, np.full(10, SURE), np.eye(4)[: needed - 1])
    assert not mutated.any()
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    A = np.eye(4)[: needed - 1]
    DERepair(variant).mutate(X, np.full(10, SURE), A, np.zeros(len(A)), *WIDE, rng)
    assert rng.bit_generator.state == state  # a skipped repair draws nothing
    _, mutated = mutate(variant, X, np.full(10, SURE), np.eye(4)[:needed])
    assert mutated.all()


def test_result_is_clipped_to_the_bounds():
    X = np.full((50, 4), 0.9)
    A = np.array([[0.0] * 4, [1.0] * 4])
    Xm, _ = mutate("rand/1", X, np.full(50, SURE), A, bounds=(np.zeros(4), np.ones(4)), F=2.0)
    assert Xm.min() >= 0.0 and Xm.max() <= 1.0
    assert {0.0, 1.0} <= set(np.unique(Xm))


def test_do_returns_fresh_unevaluated_individuals_for_the_mutants():
    problem = get_problem("bnh")
    rng = np.random.default_rng(3)
    pop = Population.new(X=rng.random((20, 2)) * [5, 3])
    Evaluator().eval(problem, pop)
    pop.set("G", np.where(np.arange(20)[:, None] < 10, 2.0, -1.0))  # 10 infeasible particles
    pop.set("CV", None)
    for ind in pop:
        ind._CV = None  # recompute CV from the edited G
    archive = Population.new(X=np.array([[1.0, 1.0], [2.0, 2.0], [3.0, 1.0]]))
    archive.set("crowding", np.array([np.inf, 1.0, np.inf]))

    out = DERepair("rand/1").do(
        problem, pop, archive=archive, random_state=np.random.default_rng(0)
    )
    changed = np.array([a is not b for a, b in zip(out, pop, strict=True)])
    assert changed[:10].sum() >= 6 and not changed[10:].any()  # tanh(2) = 0.96
    evaluator = Evaluator()
    evaluator.eval(problem, out)
    assert evaluator.n_eval == changed.sum()  # only the mutants are evaluated
    assert all(ind.get("mutated") for ind in out[changed])


def test_same_generator_state_gives_the_same_mutation():
    rng = np.random.default_rng(0)
    X, cv, A = rng.random((30, 4)), rng.integers(0, 3, 30).astype(float), rng.random((6, 4))
    a = mutate("rand/2", X, cv, A, seed=42)
    b = mutate("rand/2", X, cv, A, seed=42)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
