"""Pareto domination, the paper's constrained domination (IV.B) and crowding distance."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from pymoo.operators.survival.rank_and_crowding.metrics import calc_crowding_distance

from pymoo_hmobbpso.swarm.domination import (
    constrained_relation,
    constrained_relation_compiled,
    crowding_distance,
    dominates,
    non_dominated,
    not_covered,
    truncate_by_crowding,
    unique_rows,
)


def test_dominates_needs_no_worse_everywhere_and_better_once():
    assert dominates([1, 2], [1, 3])
    assert not dominates([1, 3], [1, 2])
    assert not dominates([1, 2], [1, 2])  # equal: no domination
    assert not dominates([0, 3], [1, 2])  # trade-off
    # broadcasting over leading axes
    got = dominates(np.array([[0, 0], [2, 2]])[:, None], np.array([[1, 1], [3, 3]])[None])
    np.testing.assert_array_equal(got, [[True, True], [False, True]])


def rel(Fa, cva, Fb, cvb):
    return int(constrained_relation([Fa], [cva], [Fb], [cvb])[0])


class TestConstrainedRelation:
    def test_both_feasible_uses_objectives_only(self):
        assert rel([1, 1, 1], 0, [2, 1, 1], 0) == 1
        assert rel([2, 1, 1], 0, [1, 1, 1], 0) == -1
        assert rel([1, 2, 1], 0, [2, 1, 1], 0) == 0

    def test_both_infeasible_adds_the_constraint_degree_as_an_objective(self):
        # better objectives but more collisions: neither dominates
        assert rel([1, 1, 1], 3, [2, 2, 2], 1) == 0
        # better objectives and fewer collisions
        assert rel([1, 1, 1], 1, [2, 2, 2], 3) == 1
        # same objectives, fewer collisions: dominates on the fourth objective
        assert rel([1, 1, 1], 3, [1, 1, 1], 2) == -1
        # a smaller cv alone does not win (this is not Deb's feasibility-first rule)
        assert rel([5, 5, 5], 1, [1, 1, 1], 2) == 0

    def test_feasible_beats_infeasible_whatever_the_objectives(self):
        assert rel([9, 9, 9], 0, [1, 1, 1], 1) == 1
        assert rel([1, 1, 1], 0.5, [9, 9, 9], 0) == -1

    def test_equal_vectors_are_mutually_non_dominated(self):
        assert rel([1, 2, 3], 0, [1, 2, 3], 0) == 0
        assert rel([1, 2, 3], 2, [1, 2, 3], 2) == 0

    def test_is_vectorised_row_by_row(self):
        Fa = np.array([[1, 1], [2, 2], [1, 1]])
        Fb = np.array([[2, 2], [1, 1], [1, 1]])
        got = constrained_relation(Fa, [0, 1, 0], Fb, [0, 0, 1])
        np.testing.assert_array_equal(got, [1, -1, 1])


def test_non_dominated_mask_on_a_hand_built_set():
    F = np.array([[1, 4], [2, 2], [4, 1], [3, 3], [2, 2], [5, 5]])
    # (3,3) is dominated by (2,2), (5,5) by everything; duplicates do not dominate each other
    np.testing.assert_array_equal(non_dominated(F), [True, True, True, False, True, False])
    assert non_dominated(np.zeros((0, 2))).shape == (0,)


def test_unique_rows_keeps_the_first_copy():
    F = np.array([[1, 2], [3, 4], [1, 2], [3, 4.0000001]])
    np.testing.assert_array_equal(unique_rows(F), [True, True, False, True])


class TestCrowdingDistance:
    def test_hand_computed_values(self):
        F = np.array([[0.0, 5.0], [1.0, 3.0], [3.0, 1.0], [4.0, 0.0]])
        cd = crowding_distance(F)
        # interior: sum over objectives of (next - previous) / range
        np.testing.assert_allclose(cd[1:3], [3 / 4 + 4 / 5, 3 / 4 + 3 / 5])
        assert np.isinf(cd[0]) and np.isinf(cd[3])

    def test_small_sets_are_all_extremes(self):
        assert np.all(np.isinf(crowding_distance(np.array([[1.0, 2.0], [2.0, 1.0]]))))
        assert crowding_distance(np.zeros((0, 3))).shape == (0,)

    def test_constant_objective_contributes_nothing(self):
        F = np.array([[0.0, 7.0], [1.0, 7.0], [3.0, 7.0], [4.0, 7.0]])
        cd = crowding_distance(F)
        np.testing.assert_allclose(cd[1:3], [3 / 4, 3 / 4])

    @settings(max_examples=50, deadline=None)
    @given(arrays(np.float64, st.tuples(st.integers(3, 12), st.integers(2, 4)), unique=True,
                  elements=st.floats(0, 100, allow_nan=False)))  # fmt: skip
    def test_interior_values_match_pymoo(self, F):
        # unique=True: no two values are equal, so pymoo's tie handling plays no part
        ours, theirs = crowding_distance(F), calc_crowding_distance(F)
        finite = np.isfinite(theirs)
        np.testing.assert_array_equal(np.isfinite(ours), finite)
        np.testing.assert_allclose(ours[finite], theirs[finite] * F.shape[1])


    @settings(max_examples=80, deadline=None)
    @given(arrays(np.float64, st.tuples(st.integers(3, 10), st.integers(2, 3)),
                  elements=st.integers(0, 3).map(float)))  # few values: many ties
    def test_ties_follow_the_documented_stable_rule(self, F):
        """With ties, equal values keep their row order: a plain loop over the definition."""
        n, k = F.shape
        ref = np.zeros(n)
        for j in range(k):
            order = sorted(range(n), key=lambda i: (F[i, j], i))
            span = F[order[-1], j] - F[order[0], j]
            if span == 0:
                continue
            ref[order[0]] = ref[order[-1]] = np.inf
            for a in range(1, n - 1):
                ref[order[a]] += (F[order[a + 1], j] - F[order[a - 1], j]) / span
        np.testing.assert_array_equal(crowding_distance(F), ref)

    def test_pymoo_agrees_on_the_extremes_of_a_set_with_ties(self):
        F = np.array([[0.0, 4.0], [1.0, 2.0], [1.0, 2.5], [2.0, 1.0], [4.0, 0.0]])
        ours, theirs = crowding_distance(F), calc_crowding_distance(F)
        np.testing.assert_array_equal(np.isinf(ours), np.isinf(theirs))


class TestTruncation:
    rng = np.random.default_rng(0)

    def test_keeps_the_extremes(self):
        F = np.array([[0, 10], [1, 9], [1.1, 8.9], [1.2, 8.8], [5, 5], [10, 0]], dtype=float)
        kept = truncate_by_crowding(F, 3, self.rng)
        assert {0, 5} <= set(kept.tolist())
        assert len(kept) == 3

    def test_is_iterative_not_one_shot(self):
        F = np.array([[0, 10], [1, 8.1], [3, 4.9], [4, 3.6], [6, 1.6], [7, 0.9]])
        cd = crowding_distance(F)
        one_shot = sorted(np.argsort(-cd, kind="stable")[:3].tolist())
        assert one_shot == [0, 1, 5]  # a one-shot cut keeps x = 0, 1, 7
        # removing one at a time and recomputing keeps x = 0, 4, 7: the gaps stay even
        assert truncate_by_crowding(F, 3, self.rng).tolist() == [0, 3, 5]

    @settings(max_examples=30, deadline=None)
    @given(st.integers(0, 10_000), st.integers(6, 14))
    def test_matches_a_reference_loop(self, seed, n_keep):
        # n_keep >= 6 = the most extremes 3 objectives can have, so no infinite ties
        F = np.random.default_rng(seed).random((15, 3))
        idx = list(range(len(F)))
        while len(idx) > n_keep:
            cd = crowding_distance(F[idx])
            idx.pop(int(np.argmin(cd)))  # random data: no ties
        assert truncate_by_crowding(F, n_keep, np.random.default_rng(1)).tolist() == idx

    def test_ties_are_broken_by_the_generator_reproducibly(self):
        F = np.array([[0.0, 1.0], [1.0, 0.0], [0.5, 0.5]])  # keep 1 of 3 extremes-only
        a = truncate_by_crowding(F[:2], 1, np.random.default_rng(5))
        b = truncate_by_crowding(F[:2], 1, np.random.default_rng(5))
        assert a.tolist() == b.tolist()
        picks = {truncate_by_crowding(F[:2], 1, np.random.default_rng(s))[0] for s in range(20)}
        assert picks == {0, 1}

    def test_nothing_to_remove_draws_nothing(self):
        rng = np.random.default_rng(3)
        state = rng.bit_generator.state
        assert truncate_by_crowding(np.eye(3), 5, rng).tolist() == [0, 1, 2]
        assert rng.bit_generator.state == state


@pytest.mark.parametrize("n_obj", [2, 3, 5])
def test_non_dominated_agrees_with_pairwise_definition(n_obj):
    F = np.random.default_rng(n_obj).integers(0, 4, size=(30, n_obj)).astype(float)
    expected = [not any(dominates(F[j], F[i]) for j in range(len(F))) for i in range(len(F))]
    np.testing.assert_array_equal(non_dominated(F), expected)


@pytest.mark.parametrize("seed", range(5))
def test_compiled_constrained_relation_is_the_numpy_one(seed):
    rng = np.random.default_rng(seed)
    n, k = 200, 1 + seed % 3
    Fa, Fb = (rng.integers(0, 3, size=(n, k)).astype(float) for _ in range(2))
    cva, cvb = (rng.choice([-1.0, 0.0, 0.0, 1.0, 2.0], n) for _ in range(2))
    Fa[0, 0], cvb[1] = np.nan, np.nan
    got = constrained_relation_compiled(Fa, cva, Fb, cvb)
    np.testing.assert_array_equal(got, constrained_relation(Fa, cva, Fb, cvb))
    assert set(got.tolist()) == {-1, 0, 1}


def test_not_covered_drops_dominated_and_equal_rows_only():
    old = np.array([[0.0, 2.0], [2.0, 0.0]])
    new = np.array([[0.0, 2.0], [1.0, 3.0], [1.0, 1.0], [3.0, 3.0], [-1.0, 5.0], [np.nan, 0.0]])
    assert not_covered(new, old).tolist() == [False, False, True, False, True, True]
    assert not_covered(new, old[:0]).all()


@pytest.mark.parametrize("seed", range(5))
def test_archive_of_uncovered_newcomers_is_the_archive_of_all(seed):
    from pymoo_hmobbpso.swarm.archives import archive_selection

    rng = np.random.default_rng(seed)
    pool = rng.integers(0, 6, size=(80, 2)).astype(float)
    idx, _ = archive_selection(pool, 8, np.random.default_rng(0))
    archive, new = pool[idx], rng.integers(0, 6, size=(30, 2)).astype(float)
    full = np.vstack([archive, new])
    a, ca = archive_selection(full, 8, np.random.default_rng(seed))
    kept = np.vstack([archive, new[not_covered(new, archive)]])
    b, cb = archive_selection(kept, 8, np.random.default_rng(seed))
    np.testing.assert_array_equal(full[a], kept[b])
    np.testing.assert_array_equal(ca, cb)
