"""The feasible and infeasible archives (paper IV.C) and the leader tournament."""

from __future__ import annotations

import numpy as np
import pytest
from pymoo.core.population import Population
from pymoo.core.survival import Survival
from pymoo.problems import get_problem

from pymoo_hmobbpso.indicators import hv_ratio
from pymoo_hmobbpso.swarm.archives import (
    FeasibleArchive,
    InfeasibleArchive,
    archive_selection,
    binary_tournament,
)

PROBLEM = get_problem("bnh")  # any constrained problem: the archives only read F and CV


def make_pop(F, cv):
    """Evaluated individuals with given objectives and constraint degree (G = cv)."""
    F = np.asarray(F, dtype=float)
    G = np.asarray(cv, dtype=float).reshape(-1, 1)
    return Population.new(X=np.arange(len(F), dtype=float)[:, None], F=F, G=G)


def ids(pop):
    return pop.get("X")[:, 0].astype(int).tolist()


def test_archives_are_pymoo_survivals():
    assert isinstance(FeasibleArchive(), Survival)
    assert isinstance(InfeasibleArchive(), Survival)


class TestFeasibleArchive:
    def test_keeps_feasible_non_dominated_only(self):
        F = [[1, 4], [2, 2], [4, 1], [3, 3], [0, 0]]
        cv = [0, 0, 0, 0, 1]  # (0, 0) dominates everything but is infeasible
        out = FeasibleArchive().do(PROBLEM, make_pop(F, cv), n_survive=10, random_state=None)
        assert ids(out) == [0, 1, 2]

    def test_rejects_a_newcomer_equal_to_a_member(self):
        member = make_pop([[1, 2]], [0])
        newcomer = make_pop([[1, 2]], [0])
        merged = Population.merge(member, newcomer)
        out = FeasibleArchive().do(
            PROBLEM, merged, n_survive=10, random_state=np.random.default_rng(0)
        )
        assert len(out) == 1 and out[0] is member[0]

    def test_truncation_keeps_extremes_and_stores_crowding(self):
        x = np.array([0, 1, 1.1, 1.2, 5, 10.0])
        pop = make_pop(np.c_[x, 10 - x], np.zeros(6))
        out = FeasibleArchive().do(PROBLEM, pop, n_survive=3, random_state=np.random.default_rng(0))
        assert ids(out) == [0, 4, 5]  # the cluster near x = 1 goes, the extremes stay
        cd = out.get("crowding")
        assert np.isinf(cd[0]) and np.isinf(cd[2]) and np.isfinite(cd[1])

    def test_no_feasible_solution_gives_an_empty_archive(self):
        out = FeasibleArchive().do(PROBLEM, make_pop([[1, 1], [2, 0]], [1, 2]), n_survive=5)
        assert len(out) == 0

    @pytest.mark.parametrize("n_survive", [10, 200])
    def test_selection_agrees_with_a_brute_force_definition(self, n_survive):
        """Kept = the feasible rows no feasible row dominates, cut to ``n_survive`` by crowding
        with every objective's extremes kept (checked pair by pair, not with the archive's
        own helpers)."""
        rng = np.random.default_rng(4)
        F, cv = rng.random((120, 3)), (rng.random(120) < 0.3).astype(float)
        feasible = np.flatnonzero(cv == 0)
        front = [i for i in feasible
                 if not any(np.all(F[j] <= F[i]) and np.any(F[j] < F[i]) for j in feasible)]
        pop = FeasibleArchive().do(
            PROBLEM, make_pop(F, cv), n_survive=n_survive, random_state=np.random.default_rng(1)
        )
        kept = ids(pop)
        if n_survive >= len(front):
            assert kept == front
        else:
            assert len(front) > n_survive and len(kept) == n_survive  # truncation happened
            assert set(kept) <= set(front)
            extremes = {front[int(np.argmin(F[front, j]))] for j in range(3)} | \
                {front[int(np.argmax(F[front, j]))] for j in range(3)}
            assert extremes <= set(kept)


class TestInfeasibleArchive:
    def test_non_domination_on_objectives_plus_cv(self):
        F = [[1, 1], [1, 1], [5, 5], [0.5, 0.5], [2, 2], [9, 9]]
        cv = [3, 1, 1, 4, 2, 0]
        out = InfeasibleArchive().do(
            PROBLEM, make_pop(F, cv), n_survive=10, random_state=np.random.default_rng(0)
        )
        # 0 is dominated by 1 (same F, more cv); 2 is dominated by 1; 4 by 1; 5 is feasible
        assert ids(out) == [1, 3]

    def test_keeps_the_least_infeasible_when_truncating(self):
        x = np.linspace(0.0, 1.0, 30)
        F = np.c_[x, 1.0 - x]  # 30 mutually non-dominated points of equal cv ...
        cv = np.full(30, 3.0)
        cv[17] = 0.5  # ... and one interior point that is the unique least infeasible
        out = InfeasibleArchive().do(PROBLEM, make_pop(F, cv), n_survive=4,
                                     random_state=np.random.default_rng(2))
        assert len(out) == 4  # 30 non-dominated members: truncation really happened
        assert 17 in ids(out)


def test_archive_selection_on_empty_input():
    idx, cd = archive_selection(np.zeros((0, 2)), 3, np.random.default_rng(0))
    assert idx.shape == (0,) and cd.shape == (0,)


class TestBinaryTournament:
    def test_two_members_always_pick_the_larger_crowding(self):
        pick = binary_tournament(np.array([0.3, np.inf]), 200, np.random.default_rng(0))
        assert np.all(pick == 1)

    def test_frequencies_follow_the_crowding_rank(self):
        # a member wins against every smaller one it meets: 0 never, 1 one third, 2 two thirds
        pick = binary_tournament(np.array([1.0, 2.0, 3.0]), 30_000, np.random.default_rng(7))
        freq = np.bincount(pick, minlength=3) / len(pick)
        np.testing.assert_allclose(freq, [0, 1 / 3, 2 / 3], atol=0.01)

    def test_single_member_and_empty_archive(self):
        assert binary_tournament(np.array([5.0]), 4, np.random.default_rng(0)).tolist() == [0] * 4
        with pytest.raises(ValueError, match="non-empty"):
            binary_tournament(np.array([]), 4, np.random.default_rng(0))

    def test_is_reproducible(self):
        cd = np.random.default_rng(0).random(10)
        a = binary_tournament(cd, 50, np.random.default_rng(9))
        b = binary_tournament(cd, 50, np.random.default_rng(9))
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("seed", range(6))
def test_archive_offer_is_archive_selection_of_archive_and_newcomers(seed):
    from pymoo_hmobbpso.swarm.archives import archive_offer, archive_selection

    rng = np.random.default_rng(seed)
    k = 2 + seed % 2
    pool = rng.integers(0, 5, size=(60, k)).astype(float)
    idx, _ = archive_selection(pool, 6, np.random.default_rng(0))
    old = pool[idx] if seed % 3 else pool[:0]
    new = rng.integers(0, 5, size=(25, k)).astype(float)
    new[:3] = old[:3] if len(old) >= 3 else new[:3]  # some newcomers equal members
    a, b = np.random.default_rng(seed), np.random.default_rng(seed)
    full = np.vstack([old, new])
    want, want_cd = archive_selection(full, 6, a)
    got = archive_offer(old, new, 6, b)
    kept, sel, cd = got if got is not None else (np.zeros(0, dtype=int), np.arange(len(old)),
                                                 want_cd)
    np.testing.assert_array_equal(np.vstack([old, new[kept]])[sel], full[want])
    np.testing.assert_array_equal(cd, want_cd)
    assert a.bit_generator.state == b.bit_generator.state  # the same draws


def test_archive_offer_of_covered_newcomers_changes_nothing_and_draws_nothing():
    from pymoo_hmobbpso.swarm.archives import archive_offer

    old = np.array([[0.0, 2.0], [1.0, 1.0], [2.0, 0.0]])
    rng = np.random.default_rng(1)
    state = rng.bit_generator.state
    assert archive_offer(old, np.array([[1.0, 1.0], [3.0, 3.0], [0.0, 2.5]]), 2, rng) is None
    assert rng.bit_generator.state == state


def _front3(rng, n):
    """n mutually non-dominated distinct points on a random concave 3-D front."""
    D = rng.random((n, 3)) + 0.05
    return D / np.linalg.norm(D, axis=1, keepdims=True)


@pytest.mark.parametrize("seed", range(4))
def test_hypervolume_truncation_drops_the_least_contributor(seed):
    from pymoo_hmobbpso.swarm.archives import archive_offer

    rng = np.random.default_rng(seed)
    old, new = _front3(rng, 12), _front3(rng, 1)
    full = np.vstack([old, new])
    # brute force: the hypervolume of the set without each point, in the set's normalisation
    ends = set(np.argmin(full, axis=0).tolist())  # each objective's best stays
    left = [-np.inf if i in ends else hv_ratio(np.delete(full, i, axis=0), full)
            for i in range(len(full))]
    state = rng.bit_generator.state
    kept, idx, cd = archive_offer(old, new, 12, rng, truncation="hypervolume")
    assert rng.bit_generator.state == state  # no draw
    gone = set(range(13)) - set(idx.tolist())
    assert gone == {int(np.argmax(left))}
    assert len(cd) == 12 and np.isinf(cd).sum() >= 3  # the survivors' crowding, extremes


@pytest.mark.parametrize("seed", range(5))
def test_hypervolume_truncation_keeps_more_hypervolume_than_crowding(seed):
    from pymoo_hmobbpso.swarm.archives import archive_offer

    rng = np.random.default_rng(seed)
    old, new = _front3(rng, 40), _front3(rng, 40)
    full = np.vstack([old, new])
    by_hv = archive_offer(old, new, 20, rng, truncation="hypervolume")
    by_cd = archive_offer(old, new, 20, np.random.default_rng(seed))
    for _, idx, _ in (by_hv, by_cd):
        assert len(idx) == 20 and len(np.unique(idx)) == 20
    stack = [np.vstack([old, new[k]])[i] for k, i, _ in (by_hv, by_cd)]
    assert hv_ratio(stack[0], full) > hv_ratio(stack[1], full)
    for j in range(3):  # each objective's best among the survivors
        assert stack[0][:, j].min() == full[:, j].min()


def test_hypervolume_truncation_falls_back_to_crowding_on_infinite_objectives():
    from pymoo_hmobbpso.swarm.archives import archive_offer

    rng = np.random.default_rng(7)
    old, new = _front3(rng, 10), _front3(rng, 5)
    new[0] = [np.inf, 0.0, 0.0]
    a = archive_offer(old, new, 8, np.random.default_rng(1), truncation="hypervolume")
    b = archive_offer(old, new, 8, np.random.default_rng(1))
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


def test_archive_offer_refuses_an_unknown_truncation():
    from pymoo_hmobbpso.errors import HMOBBPSOError
    from pymoo_hmobbpso.swarm.archives import archive_offer

    with pytest.raises(HMOBBPSOError, match="unknown truncation 'knee'"):
        archive_offer(np.zeros((0, 2)), np.ones((1, 2)), 5, np.random.default_rng(0), "knee")
