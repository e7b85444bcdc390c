"""HMOBBPSO2, the package's improved swarm: reproducible, exact evaluation budget, generic."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from pymoo.core.problem import Problem
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from pymoo_hmobbpso import HMOBBPSO2, PathPlanning, Scenario
from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.registry import make_algorithm, uses_variant
from pymoo_hmobbpso.swarm.domination import dominates, non_dominated
from pymoo_hmobbpso.swarm.engine import NoFeasibleSolutionWarning
from pymoo_hmobbpso.swarm.pathmoves import (
    PathSampling,
    path_moves,
    pull,
    random_paths,
    shortcut,
)


@pytest.fixture(scope="module")
def exp1():
    return PathPlanning(Scenario.builtin("paper-exp1"))


def _run(problem, n_eval=1500, seed=3, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return minimize(problem, HMOBBPSO2(**kwargs), ("n_eval", n_eval), seed=seed)


def test_seeded_runs_are_identical_and_seeds_differ(exp1):
    a, b, c = _run(exp1), _run(exp1), _run(exp1, seed=4)
    assert np.array_equal(a.X, b.X) and np.array_equal(a.F, b.F)
    assert not (a.X.shape == c.X.shape and np.array_equal(a.X, c.X))


@pytest.mark.parametrize("n_eval", [37, 1667, 2000])
def test_n_eval_termination_counts_every_evaluation_exactly(exp1, n_eval):
    res = _run(exp1, n_eval=n_eval, repair="greedy")
    algo = res.algorithm
    assert algo.evaluator.n_eval == n_eval
    assert sum(algo.counts.values()) == n_eval
    if n_eval >= 1667:
        assert algo.counts["local"] > 0 and algo.counts["repair"] > 0


def test_n_gen_termination_also_works(exp1):
    res = minimize(exp1, HMOBBPSO2(pop_size=20, init_samples=1.0), ("n_gen", 5), seed=1)
    # 20 initial + 4 generations of 20 particles and (once a path is feasible) 4 N = 80
    # path moves
    counts = res.algorithm.counts
    assert counts["swarm"] == 20 + 4 * 20 and counts["local"] in (0, 80, 160, 240, 320)
    assert res.algorithm.evaluator.n_eval == sum(counts.values())


def test_result_is_feasible_non_dominated_and_collision_free(exp1):
    res = _run(exp1, n_eval=3000)
    assert res.X is not None and len(res.X) > 10
    assert np.all(res.CV <= 0)
    assert non_dominated(res.F).all()
    cv, _ = exp1.collisions_and_clearance(res.X)
    assert np.all(cv == 0)
    assert res.opt.get("crowding").shape == (len(res.X),)


@pytest.mark.parametrize("name", ["zdt1", "srn"])
def test_generic_pymoo_problems(name):
    problem = get_problem(name)
    res = _run(problem, n_eval=3000, seed=1)
    assert res.algorithm.evaluator.n_eval == 3000
    assert res.algorithm.counts["local"] == 0  # no path moves off PathPlanning
    assert res.X is not None and len(res.F) > 5
    assert np.all(res.CV <= 0) and non_dominated(res.F).all()
    assert np.all(res.X >= problem.xl) and np.all(res.X <= problem.xu)


class Walled(Problem):
    def __init__(self):
        super().__init__(n_var=2, n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"] = x.copy()
        out["G"] = 1.0 + x[:, :1]


def test_no_feasible_solution_warns_and_returns_none():
    with pytest.warns(NoFeasibleSolutionWarning, match="no collision-free"):
        res = minimize(Walled(), HMOBBPSO2(pop_size=10), ("n_eval", 300), seed=1)
    assert res.X is None and len(res.algorithm.infeasible_archive) > 0


def test_path_moves_never_make_a_feasible_member_infeasible_or_dominated(exp1):
    res = _run(exp1, n_eval=1500, local_moves=0)
    algo = res.algorithm
    before = algo._feasible
    old_F = before.F.copy()
    algo.archive_size = 10_000  # no crowding truncation: only domination may remove
    algo._budget = np.inf
    rng = np.random.default_rng(0)
    X, origin = path_moves(before.X, 400, algo.xl, algo.xu, rng, splice=0.3)
    cand = algo._evaluate(X, "local")
    algo._update_archives(cand)
    after = algo._feasible
    assert np.all(after.cv <= 0)
    for f in old_F:
        kept = np.any(np.all(after.F == f, axis=1))
        beaten = np.any(dominates(after.F, f))
        assert kept or beaten
    # shortcuts and pulls shorten: a candidate never beats its origin's length by growing
    base = before.X[origin]
    assert origin.min() >= 0 and origin.max() < len(before.X)
    assert X.shape == base.shape


def test_shortcut_and_pull_never_lengthen_a_path(exp1):
    rng = np.random.default_rng(1)
    X = random_paths(exp1, 200, rng)
    i = rng.integers(0, exp1.n_lines, size=200)
    j = np.minimum(i + 2 + rng.integers(0, exp1.n_lines, size=200), exp1.n_lines + 1)
    assert np.all(exp1.length(shortcut(X, i, j)) <= exp1.length(X) + 1e-9)
    lo = rng.integers(1, exp1.n_lines + 1, size=200)
    t = rng.random(200)
    assert np.all(exp1.length(pull(X, t, lo, lo)) <= exp1.length(X) + 1e-9)


def test_path_sampling_is_smooth_paths_on_maps_and_uniform_elsewhere(exp1):
    rng = np.random.default_rng(2)
    X = PathSampling().do(exp1, 100, random_state=rng).get("X")
    assert X.shape == (100, exp1.n_lines)
    assert np.all(X >= exp1.xl) and np.all(X <= exp1.xu)
    U = PathSampling().do(get_problem("zdt1"), 50, random_state=rng).get("X")
    assert U.shape == (50, 30) and U.min() >= 0 and U.max() <= 1


def test_planner_seeding_puts_the_exact_extremes_in_the_front(exp1):
    from pymoo_hmobbpso.planners import shortest_encoded_path

    res = _run(exp1, n_eval=600, sampling="planner")
    assert res.F[:, 0].min() <= shortest_encoded_path(exp1).length + 1e-9


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"pop_size": 0}, "pop_size must be an integer >= 1"),
    ({"archive_size": 1.5}, "archive_size must be an integer"),
    ({"leader": "best"}, "unknown leader 'best'"),
    ({"repair": "magic"}, "unknown repair 'magic'"),
    ({"local_moves": -1}, "local_moves"),
    ({"local_moves": -0.5}, "local_moves \\(a count, or a float: a share of pop_size\\) must be"),
    ({"init_samples": 0.5}, "init_samples must be a number in"),
    ({"p_gauss": 2}, "p_gauss must be a number in"),
    ({"F": 0}, "F \\(the DE scale factor\\) must be a number in"),
    ({"stagnation": 0}, "stagnation must be an integer >= 1"),
    ({"splice": -0.1}, "splice must be a number in"),
    ({"even_moves": 1.5}, "even_moves must be a number in"),
    ({"even_steps": 0}, "even_steps must be an integer >= 1"),
    ({"even_steps": (250, 80)}, "even_steps must be a pair \\(lo, hi\\) with lo <= hi"),
    ({"even_steps": (80, 160, 250)}, "even_steps must be an integer or a pair"),
    ({"even_power": (1, 16)}, "even_power must be an integer >= 2"),
    ({"even_power": 2.5}, "even_power must be an integer or a pair"),
    ({"even_steps": "80"}, "even_steps must be an integer or a pair"),
    ({"away_fine": 1.0}, "away_fine must be a number in"),
    ({"even_power": (16, 2**70)}, "even_power must be at most 65536"),
    ({"even_steps": (80, 10**9)}, "even_steps must be at most 1000000"),
    ({"archive_truncation": "random"}, "unknown archive_truncation 'random'"),
    ({"sampling": "grid"}, "sampling must be"),
    ({"local_source": "x"}, "unknown local_source"),
])
def test_bad_arguments_give_clear_errors(kwargs, match):
    with pytest.raises(HMOBBPSOError, match=match):
        HMOBBPSO2(**kwargs)


def test_the_archive_is_larger_by_default_when_the_planners_seed_the_swarm():
    from pymoo_hmobbpso.planners import PlannerSampling

    assert HMOBBPSO2().archive_size == 200
    assert HMOBBPSO2(sampling="planner").archive_size == 400
    assert HMOBBPSO2(sampling=PlannerSampling()).archive_size == 400
    assert HMOBBPSO2(sampling="planner", archive_size=50).archive_size == 50


def test_planner_seeded_swarm_samples_the_finer_lattice_front_beside_its_seeds(exp1):
    from pymoo_hmobbpso.planners import PlannerSampling

    def first_batch(sampling):
        seen = []
        problem = PathPlanning(exp1.scenario)
        sampling.seeds(problem, 2), sampling.fill(problem, 190)  # the planners run before
        inner = problem._evaluate

        def recording(x, out, *args, **kwargs):
            seen.append(np.array(x))
            inner(x, out, *args, **kwargs)

        problem._evaluate = recording
        minimize(problem, HMOBBPSO2(pop_size=10, sampling=sampling), ("n_eval", 250), seed=2)
        return seen[0], problem

    X, problem = first_batch(PlannerSampling())
    assert len(X) == 200  # 20 N: N from the sampling, then the fill (all 190 here)
    fill = PlannerSampling().fill(problem, 190)
    assert len(fill) == 190  # paper-exp1's lattice front has more than the 190 slots
    np.testing.assert_array_equal(X[:2], PlannerSampling().seeds(problem, 2))  # 0.2 N
    np.testing.assert_array_equal(X[10:], fill)
    X0, _ = first_batch(PlannerSampling(fill_resolution=0))  # the former extras: random
    np.testing.assert_array_equal(X0[:10], X[:10])
    assert not any(np.any(np.all(fill == x, axis=1)) for x in X0[10:])
    Xn, _ = first_batch(PlannerSampling(n_seeds=0))  # no planner rows at all
    assert not any(np.any(np.all(fill == x, axis=1)) for x in Xn)


def test_the_front_is_cut_by_hypervolume_and_by_crowding_beyond_three_objectives(exp1):
    from pymoo_hmobbpso.indicators import hv_ratio

    R = exp1.pareto_front()
    better = 0
    for seed in range(1, 7):
        runs = {t: minimize(exp1, HMOBBPSO2(pop_size=20, archive_size=30,
                                            archive_truncation=t), ("n_eval", 3000), seed=seed)
                for t in ("hypervolume", "crowding")}
        assert all(len(r.F) == 30 for r in runs.values())  # full archives, cut differently
        better += hv_ratio(runs["hypervolume"].F, R) > hv_ratio(runs["crowding"].F, R)
    assert better >= 4  # 5 of the 6 here (each objective's best kept; 1 of 6 without)
    for problem, cut in ((get_problem("zdt1"), "crowding"), (get_problem("dtlz2", n_obj=4),
                         "crowding"), (get_problem("dtlz2", n_obj=3), "hypervolume")):
        run = minimize(problem, HMOBBPSO2(pop_size=10), ("n_eval", 200), seed=1).algorithm
        assert run._truncation == cut


def test_initial_samples_and_free_intervals_follow_the_problem(exp1):
    from pymoo.problems import get_problem

    on_map = minimize(exp1, HMOBBPSO2(pop_size=10, even_moves=0.4, clear_moves=0.0,
                                      away_moves=0.0, unblock_moves=0.0, class_moves=0.0),
                      ("n_eval", 300), seed=1).algorithm
    assert on_map._n_init == 200 and on_map._free is not None  # the evened turns read them
    plain = minimize(get_problem("zdt1"), HMOBBPSO2(pop_size=10), ("n_eval", 300),
                     seed=1).algorithm
    assert plain._n_init == 100 and plain._free is None


def test_unbounded_problem_is_refused():
    class Free(Problem):
        def __init__(self):
            super().__init__(n_var=2, n_obj=2)

        def _evaluate(self, x, out, *args, **kwargs):
            out["F"] = x

    with pytest.raises(HMOBBPSOError, match="finite bounds"):
        minimize(Free(), HMOBBPSO2(), ("n_eval", 100), seed=1)


def test_registry_builds_it_and_it_takes_no_variant():
    algo = make_algorithm("HMOBBPSO2", pop_size=30)
    assert isinstance(algo, HMOBBPSO2) and algo.pop_size == 30
    assert not uses_variant("hmobbpso2")
    with pytest.raises(HMOBBPSOError, match="takes no DE variant"):
        make_algorithm("hmobbpso2", variant="rand/1")


def test_the_descents_grow_longer_and_the_bottleneck_steps_finer_as_the_run_goes_on(
        monkeypatch, exp1):
    """even_steps (first, last) is linear in the share of the run done, and so is the
    probability of a fine bottleneck step; the power pair reaches the moves as given."""
    import pymoo_hmobbpso.swarm.hmobbpso2 as module

    seen = []
    real = module.path_moves

    def spy(*args, **kwargs):
        seen.append((kwargs["even_steps"], kwargs["even_power"], kwargs["away_fine"],
                     kwargs["away_finest"], kwargs["even_guard"], kwargs["away_tilt"],
                     kwargs["balance"], kwargs["balance_steps"]))
        return real(*args, **kwargs)

    monkeypatch.setattr(module, "path_moves", spy)
    _run(exp1, n_eval=4000, even_steps=(10, 410), even_power=(4, 64), away_fine=1e-2,
         even_guard=0.25, away_tilt=0.75, balance_moves=0.125, balance_steps=7)
    assert {s[4:] for s in seen} == {(0.25, 0.75, 0.125, 7)}  # as given
    steps = np.array([s[0] for s in seen])
    fine = np.array([s[2] for s in seen])
    assert steps[0] <= 10 + 400 * 0.3 and steps[-1] >= 10 + 400 * 0.9
    assert np.all(np.diff(steps) >= 0) and np.all(np.diff(fine) >= 0)
    assert np.allclose(fine, (steps - 10) / 400, atol=0.01)
    assert {s[1] for s in seen} == {(4, 64)} and {s[3] for s in seen} == {1e-2}
    seen.clear()
    _run(exp1, n_eval=2000, even_steps=80, away_fine=0.0)
    assert {s[0] for s in seen} == {80} and {s[2] for s in seen} == {0.0}
    assert {s[4:] for s in seen} == {(0.0, 0.0, 0.1, 20)}  # the defaults
