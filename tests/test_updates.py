"""The position updates (Step 3): bare bones (eq. 13) and the three velocity baselines."""

from __future__ import annotations

import numpy as np
import pytest

from pymoo_hmobbpso.swarm.updates import (
    BareBonesUpdate,
    ConstrictionUpdate,
    LinearInertiaUpdate,
    TimeVaryingUpdate,
    VelocityUpdate,
    linear_schedule,
)

LO, HI = np.full(3, -100.0), np.full(3, 100.0)


def test_linear_schedule_at_start_and_end():
    assert linear_schedule((0.9, 0.4), 0.0) == 0.9
    assert linear_schedule((0.9, 0.4), 1.0) == pytest.approx(0.4)
    assert linear_schedule((0.9, 0.4), 0.5) == pytest.approx(0.65)
    assert linear_schedule(0.729, 0.3) == 0.729


class TestTable1Coefficients:
    def test_mocpso_is_constant(self):
        u = ConstrictionUpdate()
        assert not u.needs_run_length
        assert u.coefficients(0.0) == u.coefficients(1.0) == (0.729, 1.49, 1.49)

    def test_molpso_inertia_decreases_linearly(self):
        u = LinearInertiaUpdate()
        assert u.needs_run_length
        assert u.coefficients(0.0) == (0.9, 2.0, 2.0)
        assert u.coefficients(1.0) == pytest.approx((0.4, 2.0, 2.0))

    def test_moltpso_time_varying_coefficients(self):
        u = TimeVaryingUpdate()
        assert u.needs_run_length
        assert u.coefficients(0.0) == (0.9, 2.5, 0.5)
        assert u.coefficients(1.0) == pytest.approx((0.4, 0.5, 2.5))
        assert u.coefficients(0.5) == pytest.approx((0.65, 1.5, 1.5))

    def test_bare_bones_needs_no_length_and_no_velocity(self):
        u = BareBonesUpdate()
        assert not u.needs_run_length and not u.uses_velocity


class TestBareBones:
    def test_equal_personal_and_global_best_stays_put(self):
        P = np.random.default_rng(0).random((20, 3))
        X, V = BareBonesUpdate().do(None, None, P, P.copy(), LO, HI, 0.0, np.random.default_rng(1))
        np.testing.assert_array_equal(X, P)
        assert V is None

    def test_eq13_keeps_pbest_half_the_time_else_gaussian(self):
        n = 40_000
        P, G = np.zeros((n, 3)), np.full((n, 3), 2.0)
        X, _ = BareBonesUpdate().do(None, None, P, G, LO, HI, 0.0, np.random.default_rng(2))
        kept = X == 0.0
        assert abs(kept.mean() - 0.5) < 0.01
        drawn = X[~kept]
        assert abs(drawn.mean() - 1.0) < 0.05  # mean (P + G) / 2
        assert abs(drawn.std() - 2.0) < 0.05  # sd |P - G|

    def test_draws_are_put_back_on_the_bounds(self):
        P, G = np.zeros((500, 3)), np.full((500, 3), 50.0)
        X, _ = BareBonesUpdate().do(None, None, P, G, -np.ones(3), np.ones(3), 0.0,
                                    np.random.default_rng(3))  # fmt: skip
        assert X.min() >= -1 and X.max() <= 1
        assert np.any(X == 1.0) and np.any(X == -1.0)

    def test_p_gauss_is_validated(self):
        with pytest.raises(ValueError, match="p_gauss"):
            BareBonesUpdate(p_gauss=1.5)


class TestVelocity:
    def test_no_attraction_means_pure_inertia(self):
        rng = np.random.default_rng(0)
        X, V = rng.random((10, 3)), rng.random((10, 3)) * 0.1
        Xn, Vn = VelocityUpdate(w=0.5).do(X, V, X, X, LO, HI, 0.0, np.random.default_rng(1))
        np.testing.assert_allclose(Vn, 0.5 * V)
        np.testing.assert_allclose(Xn, X + 0.5 * V)

    def test_attraction_is_between_zero_and_c1_plus_c2(self):
        X, P = np.zeros((2000, 3)), np.ones((2000, 3))
        _, V = VelocityUpdate(w=0.0, c1=1.0, c2=2.0).do(
            X, np.zeros_like(X), P, P, LO, HI, 0.0, np.random.default_rng(4)
        )
        assert V.min() >= 0 and V.max() <= 3.0
        assert abs(V.mean() - 1.5) < 0.05  # E[c1 r1 + c2 r2] = (c1 + c2) / 2

    def test_velocity_is_clamped(self):
        X, P = np.zeros((50, 3)), np.full((50, 3), 90.0)
        _, V = VelocityUpdate(w=0.0, c1=2.0, c2=2.0, velocity_clamp=0.1).do(
            X, None, P, P, LO, HI, 0.0, np.random.default_rng(5)
        )
        assert np.abs(V).max() <= 0.1 * 200 + 1e-12

    def test_leaving_the_box_puts_on_bound_and_reverses_velocity(self):
        X = np.array([[0.9, 0.0, -0.9]])
        V = np.array([[0.5, 0.1, -0.5]])
        Xn, Vn = VelocityUpdate(w=1.0, c1=0.0, c2=0.0).do(
            X, V, X, X, -np.ones(3), np.ones(3), 0.0, np.random.default_rng(0)
        )
        np.testing.assert_allclose(Xn, [[1.0, 0.1, -1.0]])
        np.testing.assert_allclose(Vn, [[-0.5, 0.1, 0.5]])

    def test_schedule_drives_the_update(self):
        # with P = G = X only the inertia acts: w at the start and at the end of the run
        X, V = np.zeros((1, 3)), np.ones((1, 3))
        u = TimeVaryingUpdate(velocity_clamp=10.0)
        _, V0 = u.do(X, V, X, X, LO, HI, 0.0, np.random.default_rng(0))
        _, V1 = u.do(X, V, X, X, LO, HI, 1.0, np.random.default_rng(0))
        np.testing.assert_allclose(V0, 0.9)
        np.testing.assert_allclose(V1, 0.4)

    @pytest.mark.parametrize(
        ("kwargs", "match"),
        [
            ({"w": "fast"}, "w must be"),
            ({"c1": (2.5,)}, "c1 must be"),
            ({"c2": (1, 2, 3)}, "c2 must be"),
            ({"w": float("inf")}, "w must be"),
            ({"velocity_clamp": 0}, "velocity_clamp"),
        ],
    )
    def test_invalid_coefficients_are_named(self, kwargs, match):
        with pytest.raises(ValueError, match=match):
            VelocityUpdate(**kwargs)
