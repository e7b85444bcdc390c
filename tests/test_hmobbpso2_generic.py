"""HMOBBPSO2's generic parts: the bare-bones update with leader coordinates, the mutation."""

from __future__ import annotations

import numpy as np
import pytest

from pymoo_hmobbpso import HMOBBPSO2
from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.swarm.hmobbpso2 import _polynomial_mutation


def _dense_polynomial_mutation(X, xl, xu, rate, eta, rng):
    """The formula on every coordinate, then the mutated ones kept (the reference)."""
    do = rng.random(X.shape) < rate
    u = rng.random(X.shape)
    if not do.any():
        return X
    span = np.where(xu > xl, xu - xl, 1.0)
    d1, d2 = (X - xl) / span, (xu - X) / span
    p = 1.0 / (eta + 1.0)
    v_lo = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1) ** (eta + 1.0)
    v_hi = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2) ** (eta + 1.0)
    dq = np.where(u < 0.5, np.maximum(v_lo, 0.0) ** p - 1.0, 1.0 - np.maximum(v_hi, 0.0) ** p)
    return np.clip(np.where(do, X + dq * span, X), xl, xu)


@pytest.mark.parametrize("rate", [0.0, 0.05, 0.5, 1.0])
def test_sparse_polynomial_mutation_is_the_dense_formula(rate):
    xl, xu = np.array([0.0, -1.0, 2.0, 5.0]), np.array([1.0, 1.0, 2.0, 9.0])
    X = np.random.default_rng(0).uniform(xl, xu, size=(40, 4))
    got = _polynomial_mutation(X.copy(), xl, xu, rate, 20.0, np.random.default_rng(7))
    want = _dense_polynomial_mutation(X.copy(), xl, xu, rate, 20.0, np.random.default_rng(7))
    np.testing.assert_array_equal(got, want)
    assert (got >= xl).all() and (got <= xu).all()
    assert (rate == 0.0) == np.array_equal(got, X)


def _swarm_after_setup(problem, **kwargs):
    from pymoo.core.evaluator import Evaluator
    from pymoo.termination import get_termination

    algo = HMOBBPSO2(pop_size=20, mutation_rate=0.0, **kwargs)
    algo.setup(problem, termination=get_termination("n_eval", 2000), seed=4,
               evaluator=Evaluator())
    algo.next()  # the initial swarm, archives and leaders
    return algo


@pytest.mark.parametrize("p_leader", [0.0, 0.4, 1.0])
def test_non_gaussian_coordinates_come_from_the_leader_with_p_leader(p_leader):
    from pymoo.problems import get_problem

    algo = _swarm_after_setup(get_problem("zdt1"), p_gauss=0.0, p_leader=p_leader)
    P, G = algo._pbest.X.copy(), algo.leaders.copy()
    X = algo._update_positions()
    differ = P != G
    from_leader = (X == G) & differ
    assert ((X == G) | (X == P)).all()  # no Gaussian draw at p_gauss = 0
    share = from_leader.sum() / differ.sum()
    assert share == pytest.approx(p_leader, abs=0.08)


def test_p_leader_is_checked():
    with pytest.raises(HMOBBPSOError, match="p_leader must be a number in"):
        HMOBBPSO2(p_leader=1.5)


@pytest.mark.parametrize("name", ["zdt1", "bnh", "c1dtlz1"])
def test_result_from_arrays_is_pymoos_result(name):
    import warnings

    from pymoo.core.algorithm import Algorithm
    from pymoo.optimize import minimize
    from pymoo.problems import get_problem

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(get_problem(name), HMOBBPSO2(pop_size=20), ("n_eval", 1000), seed=2)
        ref = Algorithm.result(res.algorithm)  # pymoo's, individual by individual
    for key in ("X", "F", "CV", "G", "H"):
        a, b = getattr(res, key), getattr(ref, key)
        assert (a is None) == (b is None) == (name == "c1dtlz1")  # nothing feasible there
        if a is not None:
            assert a.shape == b.shape and a.dtype == b.dtype
            np.testing.assert_array_equal(a, b)
    assert (res.opt is None) == (ref.opt is None)
    assert res.algorithm.opt is res.algorithm.opt  # built once per archive


class _Lists:
    """A problem whose _evaluate gives F as a list of columns and sets no G."""

    @staticmethod
    def make(callback=None):
        from pymoo.core.problem import Problem

        class P(Problem):
            def __init__(self):
                super().__init__(n_var=3, n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0,
                                 callback=callback)

            def _evaluate(self, x, out, *args, **kwargs):
                out["F"] = [x[:, 0], 1 - x[:, 0] + x[:, 1:].sum(axis=1)]

        return P()


def test_direct_evaluation_is_what_pymoos_evaluate_returns():
    from pymoo.core.evaluator import Evaluator
    from pymoo.problems import get_problem
    from pymoo.termination import get_termination

    from pymoo_hmobbpso.swarm.hmobbpso2 import _plain_vectorised

    for problem in (_Lists.make(), get_problem("bnh")):
        X = np.random.default_rng(1).random((7, problem.n_var))
        algo = HMOBBPSO2(pop_size=5)
        algo.setup(problem, termination=get_termination("n_eval", 100), seed=1,
                   evaluator=Evaluator())
        assert algo._direct and _plain_vectorised(problem)
        Xp = np.clip(X * (problem.xu - problem.xl) + problem.xl, problem.xl, problem.xu)
        got = algo._evaluate(Xp, "swarm")
        want = problem.evaluate(Xp, return_values_of=["F", "G", "H"], return_as_dictionary=True)
        np.testing.assert_array_equal(got.F, want["F"])
        np.testing.assert_array_equal(got.G, want["G"].reshape(len(Xp), -1))
        assert np.isinf(got.G).all() == (problem.n_var == 3)  # G not set: inf, as pymoo


def test_a_problem_with_a_callback_goes_through_pymoos_evaluate():
    import warnings

    from pymoo.optimize import minimize

    calls = []
    problem = _Lists.make(callback=lambda X, out: calls.append(len(X)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, HMOBBPSO2(pop_size=10), ("n_eval", 300), seed=1)
    assert not res.algorithm._direct
    assert sum(calls) == 300  # every evaluation went through evaluate and its callback
