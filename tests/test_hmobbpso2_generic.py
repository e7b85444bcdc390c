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
