"""normalised_hv: the one union-normalised hypervolume of the report (and the benchmarks)."""

from __future__ import annotations

import moocore
import numpy as np
import pytest

from pymoo_hmobbpso.indicators import normalised_hv


def test_matches_moocore_on_the_normalised_front():
    rng = np.random.default_rng(3)
    F = rng.uniform([10, 0, 0], [20, 90, 1], (12, 3))
    lo, hi = F.min(axis=0), F.max(axis=0)
    expected = moocore.hypervolume((F - lo) / (hi - lo), ref=[1.1] * 3)
    assert normalised_hv(F, lo, hi) == pytest.approx(expected, rel=1e-12)
    assert normalised_hv(F, lo, hi, ref=2.0) > normalised_hv(F, lo, hi)


def test_zero_range_objective_is_only_shifted():
    F = np.array([[1.0, 5.0, 0.0], [2.0, 5.0, 1.0]])  # smoothness constant
    lo, hi = F.min(axis=0), F.max(axis=0)
    shifted = (F - lo) / np.array([1.0, 1.0, 1.0])
    expected = moocore.hypervolume(shifted, ref=[1.1] * 3)
    assert normalised_hv(F, lo, hi) == pytest.approx(expected)
    one = np.array([[3.0, 4.0, 5.0]])  # a single point: every range is zero
    assert normalised_hv(one, one[0], one[0]) == pytest.approx(1.1 ** 3)


def test_edge_cases():
    assert normalised_hv(np.empty((0, 3)), [0, 0, 0], [1, 1, 1]) == 0.0
    assert normalised_hv([[5.0, 5.0, 5.0]], [0, 0, 0], [1, 1, 1]) == 0.0  # beyond r
    with pytest.raises(ValueError, match="NaN or infinite"):
        normalised_hv([[np.nan, 0, 0]], [0, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="nadir must be >= ideal"):
        normalised_hv([[0, 0, 0]], [1, 1, 1], [0, 0, 0])
    with pytest.raises(ValueError, match="objectives"):
        normalised_hv([[0, 0]], [0, 0, 0], [1, 1, 1])
