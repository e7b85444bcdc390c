"""Spacing and Coverage against direct formulas, pymoo's own spacing, and their edge cases."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from pymoo.core.indicator import Indicator
from pymoo.indicators.spacing import SpacingIndicator

from pymoo_hmobbpso import Coverage, Spacing
from pymoo_hmobbpso.indicators import weakly_dominated


def spacing_brute(F: np.ndarray) -> float:
    """Schott's SP written out: loops, L1, n - 1."""
    n = len(F)
    d = []
    for i in range(n):
        d.append(min(sum(abs(F[i][k] - F[j][k]) for k in range(len(F[i])))
                     for j in range(n) if j != i))
    mean = sum(d) / n
    return math.sqrt(sum((mean - di) ** 2 for di in d) / (n - 1))


def coverage_brute(A: np.ndarray, B: np.ndarray) -> float:
    """C(A, B) written out: share of b in B with some a in A no worse in every objective."""
    covered = sum(any(all(a[k] <= b[k] for k in range(len(b))) for a in A) for b in B)
    return covered / len(B)


def fronts(min_n: int = 1, max_n: int = 25, n_obj: int | None = None):
    """Random sets; values from a coarse grid too, so that ties and duplicates occur."""
    def build(m: int):
        fine = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
        coarse = st.integers(-3, 3).map(float)
        return arrays(np.float64, st.tuples(st.integers(min_n, max_n), st.just(m)),
                      elements=st.one_of(fine, coarse))
    return (st.just(n_obj) if n_obj else st.integers(1, 4)).flatmap(build)


@settings(max_examples=150, deadline=None)
@given(fronts(min_n=2))
def test_spacing_matches_the_direct_formula(F):
    assert Spacing()(F) == pytest.approx(spacing_brute(F), rel=1e-9, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(fronts(min_n=2))
def test_spacing_is_pymoos_times_sqrt_n_over_n_minus_1(F):
    n = len(F)
    assert Spacing()(F) == pytest.approx(SpacingIndicator()(F) * math.sqrt(n / (n - 1)),
                                         rel=1e-9, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(fronts(min_n=2, n_obj=3))
def test_normalised_spacing_is_spacing_of_the_normalised_set(F):
    ideal = F.min(axis=0) - 1.0
    nadir = F.max(axis=0) + 2.0
    expected = spacing_brute((F - ideal) / (nadir - ideal))
    got = Spacing(zero_to_one=True, ideal=ideal, nadir=nadir)(F)
    assert got == pytest.approx(expected, rel=1e-9, abs=1e-12)


def test_spacing_known_value_and_scale():
    # d = (1, 1, 2): mean 4/3, SP = sqrt(((1/3)^2 * 2 + (2/3)^2) / 2) = 1/sqrt(3)
    F = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    assert Spacing()(F) == pytest.approx(1 / math.sqrt(3))
    assert Spacing()(10 * F) == pytest.approx(10 / math.sqrt(3))
    assert Spacing()(F + 7.5) == pytest.approx(1 / math.sqrt(3))


def test_spacing_edge_cases():
    assert Spacing()(np.empty((0, 3))) == 0.0
    assert Spacing()([]) == 0.0
    assert Spacing()([[1.0, 2.0, 3.0]]) == 0.0  # one point: nothing to spread
    assert Spacing()([1.0, 2.0, 3.0]) == 0.0  # a 1-D array is one point
    assert Spacing()([[1.0, 2.0], [4.0, 6.0]]) == 0.0  # two points: d_1 = d_2
    # duplicates are points at distance 0: d = (0, 0, 2) for this set
    dup = np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [2.0, 2.0, 2.0]])
    assert Spacing()(dup) == pytest.approx(math.sqrt(4 / 3))
    assert Spacing()(np.ones((5, 3))) == 0.0  # all equal: evenly spaced at 0
    for bad in ([[1.0, np.nan]], [[np.inf, 0.0], [0.0, 1.0]]):
        with pytest.raises(ValueError, match="NaN or infinite"):
            Spacing()(bad)
    with pytest.raises(ValueError, match="2-D"):
        Spacing()(np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match="ideal and nadir"):
        Spacing(zero_to_one=True)


@settings(max_examples=150, deadline=None)
@given(fronts(max_n=15, n_obj=3), fronts(max_n=15, n_obj=3))
def test_coverage_matches_the_direct_formula(A, B):
    assert Coverage(B)(A) == pytest.approx(coverage_brute(A, B))
    assert Coverage(A)(B) == pytest.approx(coverage_brute(B, A))


@settings(max_examples=60, deadline=None)
@given(fronts(max_n=15, n_obj=2))
def test_coverage_of_a_set_by_itself_and_by_a_better_copy(A):
    assert Coverage(A)(A) == 1.0
    better = A - (np.ptp(A, axis=0) + 1.0)  # each point beats all of A in every objective
    assert Coverage(A)(better) == 1.0
    assert Coverage(better)(A) == 0.0


def test_coverage_known_values_and_asymmetry():
    A = np.array([[1.0, 1.0], [3.0, 0.0]])
    B = np.array([[2.0, 2.0], [0.5, 3.0], [3.0, 0.0]])  # (2,2) by (1,1); (3,0) by its copy
    assert Coverage(B)(A) == pytest.approx(2 / 3)
    assert Coverage(A)(B) == pytest.approx(1 / 2)  # (3,0) covers (3,0); (1,1) uncovered
    assert weakly_dominated(A, B).tolist() == [True, False, True]


def test_coverage_edge_cases():
    B = np.array([[1.0, 2.0], [2.0, 1.0]])
    assert Coverage(B)(np.empty((0, 2))) == 0.0  # an empty A covers nothing
    assert Coverage(B)([]) == 0.0
    assert Coverage([1.0, 2.0])([[0.0, 0.0]]) == 1.0  # a 1-D B is one point
    with pytest.raises(ValueError, match="empty"):
        Coverage(np.empty((0, 2)))
    with pytest.raises(ValueError, match="objectives"):
        Coverage(B)([[1.0, 2.0, 3.0]])
    with pytest.raises(ValueError, match="NaN or infinite"):
        Coverage(B)([[np.nan, 1.0]])
    with pytest.raises(ValueError, match="NaN or infinite"):
        Coverage([[np.nan, 1.0]])


def test_they_are_pymoo_indicators():
    F = np.array([[0.0, 1.0], [1.0, 0.0], [0.5, 0.5]])
    for ind in (Spacing(), Coverage(F)):
        assert isinstance(ind, Indicator)
        assert ind.do(F) == ind(F)
    assert isinstance(Spacing()(F), float) and isinstance(Coverage(F)(F), float)


def test_coverage_large_sets_are_chunked_correctly():
    rng = np.random.default_rng(3)
    A, B = rng.random((700, 3)), rng.random((9000, 3))
    expected = np.zeros(len(B), dtype=bool)
    for a in A:
        expected |= np.all(a <= B, axis=1)
    assert np.array_equal(weakly_dominated(A, B), expected)


# ------------------------------------------------------------------ against a reference front
def _brute_hv(P, ref):
    """Exact hypervolume by coordinate compression: count the dominated grid cells."""
    P = np.asarray(P, float)
    P = P[np.all(P < ref, axis=1)]
    if not len(P):
        return 0.0
    axes = [np.unique(np.r_[P[:, k], ref[k]]) for k in range(P.shape[1])]
    total = 0.0
    for cell in itertools.product(*[range(len(a) - 1) for a in axes]):
        lo = np.array([axes[k][c] for k, c in enumerate(cell)])
        hi = np.array([axes[k][c + 1] for k, c in enumerate(cell)])
        if np.any(np.all(P <= lo, axis=1)):
            total += float(np.prod(hi - lo))
    return total


def _norm(F, R):
    ideal, nadir = R.min(0), R.max(0)
    nadir = np.where(nadir > ideal, nadir, ideal + 1)
    return (F - ideal) / (nadir - ideal), (R - ideal) / (nadir - ideal)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("n_obj", [2, 3])
def test_reference_scores_match_brute_force(seed, n_obj):
    from pymoo_hmobbpso.indicators import additive_epsilon, front_quality, hv_ratio, igd_plus

    rng = np.random.default_rng(seed)
    R = rng.random((7, n_obj)) * [100, 90, 1][:n_obj]
    F = rng.random((6, n_obj)) * [120, 100, 1.2][:n_obj]
    A, Rn = _norm(F, R)
    ref = np.full(n_obj, 1.1)
    assert hv_ratio(F, R) == pytest.approx(_brute_hv(A, ref) / _brute_hv(Rn, ref), rel=1e-9)
    igd = np.mean([min(np.linalg.norm(np.maximum(a - r, 0)) for a in A) for r in Rn])
    assert igd_plus(F, R) == pytest.approx(igd, rel=1e-12)
    eps = max(min(max(r - a) for r in Rn) for a in A)
    assert additive_epsilon(R, F) == pytest.approx(eps, rel=1e-12)
    q = front_quality(F, R)
    assert q == {"hv_ratio": hv_ratio(F, R), "igd_plus": igd_plus(F, R),
                 "epsilon": additive_epsilon(R, F)}


def test_reference_scores_edge_cases():
    from pymoo.indicators.igd_plus import IGDPlus

    from pymoo_hmobbpso.indicators import additive_epsilon, hv_ratio, igd_plus

    R = np.array([[0.0, 1.0], [1.0, 0.0], [0.5, 0.5]])
    assert hv_ratio(R, R) == 1.0 and igd_plus(R, R) == 0.0 and additive_epsilon(R, R) == 0.0
    assert hv_ratio(np.empty((0, 2)), R) == 0.0 and igd_plus(np.empty((0, 2)), R) == np.inf
    assert additive_epsilon(R, R - 0.1) == pytest.approx(0.1)
    F = np.array([[0.2, 0.9], [0.9, 0.3]])
    assert igd_plus(F, R) == pytest.approx(IGDPlus(R)(F))  # R is already normalised
    with pytest.raises(ValueError):
        hv_ratio(F, np.empty((0, 2)))
    with pytest.raises(ValueError):
        igd_plus(np.array([[np.nan, 1.0]]), R)
