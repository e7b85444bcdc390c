"""The four swarms end to end: pymoo drop-ins, reproducible, on test problems and the maps."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import shapely
from pymoo.core.algorithm import Algorithm
from pymoo.core.problem import Problem
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from pymoo.termination.max_time import TimeBasedTermination

from pymoo_hmobbpso import HMOBBPSO, MOCPSO, MOLPSO, MOLTPSO
from pymoo_hmobbpso.swarm.domination import non_dominated
from pymoo_hmobbpso.swarm.engine import MultiObjectiveSwarm, NoFeasibleSolutionWarning, run_length
from pymoo_hmobbpso.swarm.updates import (
    BareBonesUpdate,
    ConstrictionUpdate,
    LinearInertiaUpdate,
    TimeVaryingUpdate,
)

ALL = [HMOBBPSO, MOCPSO, MOLPSO, MOLTPSO]
VARIANTS = ["rand/1", "rand/2", "current-to-best/1"]


class Walled(Problem):
    """No feasible point anywhere: G = 1 + x0 > 0 on [0, 1]^2."""

    def __init__(self):
        super().__init__(n_var=2, n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"] = x.copy()
        out["G"] = 1.0 + x[:, :1]


def run(cls, problem, n_gen=20, seed=1, **kwargs):
    return minimize(problem, cls(**kwargs), ("n_gen", n_gen), seed=seed)


# ---------------------------------------------------------------------- construction


@pytest.mark.parametrize(
    ("cls", "update"),
    [
        (HMOBBPSO, BareBonesUpdate),
        (MOCPSO, ConstrictionUpdate),
        (MOLPSO, LinearInertiaUpdate),
        (MOLTPSO, TimeVaryingUpdate),
    ],
)
def test_each_algorithm_is_the_engine_with_its_update(cls, update):
    algorithm = cls()
    assert isinstance(algorithm, MultiObjectiveSwarm) and isinstance(algorithm, Algorithm)
    assert type(algorithm.update) is update
    assert (algorithm.pop_size, algorithm.archive_size, algorithm.infeasible_archive_size) == (
        50,
        10,
        10,
    )
    assert (algorithm.variant, algorithm.F, algorithm.infeasible_leader_probability) == (
        "rand/1",
        0.5,
        0.0,
    )


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"pop_size": 0}, "pop_size must be an integer >= 1"),
        ({"pop_size": 2.5}, "pop_size"),
        ({"archive_size": 0}, "archive_size must be an integer >= 1"),
        ({"infeasible_archive_size": -1}, "infeasible_archive_size must be an integer >= 1"),
        ({"variant": "best/2"}, "unknown DE variant 'best/2'; known: rand/1, rand/2"),
        ({"variant": ["rand/1"]}, "DE variant must be one of"),
        ({"F": 0.0}, r"F \(the DE scale factor\) must be a number in \(0, 2\]"),
        ({"infeasible_leader_probability": 1.5}, "infeasible_leader_probability must be a"),
        ({"sampling": "sobol"}, "sampling must be 'random', 'planner' or a pymoo Sampling"),
        ({"sampling": 3}, "sampling must be a pymoo Sampling"),
    ],
)
@pytest.mark.parametrize("cls", [HMOBBPSO, MOLTPSO])
def test_invalid_arguments_raise_a_value_error_naming_them(cls, kwargs, match):
    with pytest.raises(ValueError, match=match):
        cls(**kwargs)


def test_problem_without_bounds_is_refused():
    class Unbounded(Problem):
        def __init__(self):
            super().__init__(n_var=2, n_obj=2)

        def _evaluate(self, x, out, *args, **kwargs):
            out["F"] = x

    with pytest.raises(ValueError, match="finite bounds"):
        minimize(Unbounded(), HMOBBPSO(), ("n_gen", 2), seed=1)


# ---------------------------------------------------------------------- schedules


def test_schedule_needs_a_known_run_length():
    problem = get_problem("bnh")
    for cls in (MOLPSO, MOLTPSO):
        with pytest.raises(ValueError, match=r"run length.*\('n_gen', 200\)"):
            minimize(problem, cls(), seed=1)  # pymoo's default termination: no length
        with pytest.raises(ValueError, match="run length"):
            minimize(problem, cls(), TimeBasedTermination(1.0), seed=1)
    # the constant-coefficient swarms do not need one
    HMOBBPSO().setup(problem, seed=1)
    MOCPSO().setup(problem, seed=1)


def test_run_length_reads_generation_and_evaluation_budgets():
    from pymoo.core.termination import TerminateIfAny
    from pymoo.termination import get_termination

    assert run_length(get_termination("n_gen", 30)) == [("n_gen", 30)]
    assert run_length(get_termination("n_eval", 900)) == [("n_eval", 900)]
    both = TerminateIfAny(get_termination("n_gen", 30), get_termination("n_eval", 900))
    assert run_length(both) == [("n_gen", 30), ("n_eval", 900)]
    assert run_length(get_termination("time", "00:00:05")) == []


class _Spy(TimeVaryingUpdate):
    """Records the progress of every position update."""

    def __init__(self):
        super().__init__()
        self.seen: list[float] = []

    def do(self, X, V, P, G, xl, xu, progress, random_state):
        self.seen.append(progress)
        return super().do(X, V, P, G, xl, xu, progress, random_state)


@pytest.mark.parametrize("termination", [("n_gen", 12), ("n_eval", 600)])
def test_schedule_runs_from_t0_to_T(termination):
    # variant None: no repair evaluations, so 600 evaluations are exactly 12 generations
    res = minimize(get_problem("bnh"), MOLTPSO(update=_Spy(), variant=None), termination, seed=1)
    seen = res.algorithm.update.seen
    assert len(seen) == 11  # generation 1 is the random swarm
    assert seen[0] == 0.0 and seen[-1] == 1.0
    np.testing.assert_allclose(np.diff(seen), 0.1)
    w, c1, c2 = res.algorithm.update.coefficients(seen[-1])
    assert (w, c1, c2) == pytest.approx((0.4, 0.5, 2.5))


# ---------------------------------------------------------------------- runs


@pytest.mark.parametrize("cls", ALL)
@pytest.mark.parametrize("name", ["bnh", "tnk"])
def test_result_is_the_feasible_archive(cls, name):
    problem = get_problem(name)
    res = run(cls, problem, n_gen=30)
    archive = res.algorithm.feasible_archive
    assert 1 <= len(res.X) <= 10
    assert res.opt is archive
    np.testing.assert_array_equal(res.F, archive.get("F"))
    assert np.all(res.G <= 0)
    assert non_dominated(res.F).all()
    # the archive holds true evaluations of its X
    out = problem.evaluate(res.X, return_as_dictionary=True)
    np.testing.assert_allclose(out["F"], res.F)


@pytest.mark.parametrize("cls", [HMOBBPSO, MOLPSO])
@pytest.mark.parametrize("variant", VARIANTS)
def test_same_seed_gives_bit_identical_runs(cls, variant):
    problem = get_problem("tnk")
    a = run(cls, problem, n_gen=25, seed=7, variant=variant)
    b = run(cls, problem, n_gen=25, seed=7, variant=variant)
    assert a.algorithm.evaluator.n_eval == b.algorithm.evaluator.n_eval
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.F, b.F)
    np.testing.assert_array_equal(a.pop.get("X"), b.pop.get("X"))
    np.testing.assert_array_equal(
        a.algorithm.infeasible_archive.get("X"), b.algorithm.infeasible_archive.get("X")
    )
    c = run(cls, problem, n_gen=25, seed=8, variant=variant)
    assert not np.array_equal(a.pop.get("X"), c.pop.get("X"))


def test_repair_evaluations_are_counted():
    mutated = []
    res = minimize(
        get_problem("tnk"),
        HMOBBPSO(),
        ("n_gen", 15),
        seed=3,
        callback=lambda algorithm: mutated.append(algorithm.n_mutated),
    )
    assert sum(mutated) > 0
    assert res.algorithm.evaluator.n_eval == 50 * 15 + sum(mutated)


def test_mutants_replace_their_particles_and_are_evaluated():
    algorithm = HMOBBPSO(pop_size=30)
    algorithm.setup(get_problem("tnk"), termination=("n_gen", 50), seed=2)
    while algorithm.has_next() and algorithm.n_mutated == 0:
        algorithm.next()
    assert algorithm.n_mutated > 0
    X, F = algorithm.pop.get("X", "F")
    np.testing.assert_allclose(algorithm.problem.evaluate(X, return_values_of=["F"]), F)
    moved = np.any(X != algorithm.off.get("X"), axis=1)  # off = the Step 3 positions
    assert moved.sum() == algorithm.n_mutated


def test_infeasible_leader_probability_one_takes_every_leader_there():
    algorithm = HMOBBPSO(infeasible_leader_probability=1.0)
    algorithm.setup(get_problem("tnk"), termination=("n_gen", 10), seed=1)
    for _ in range(3):
        algorithm.next()
        assert len(algorithm.feasible_archive) > 0 and len(algorithm.infeasible_archive) > 0
        members = algorithm.infeasible_archive.get("X")
        hits = (algorithm.leaders[:, None, :] == members[None]).all(axis=2).any(axis=1)
        assert hits.all()


def test_default_leaders_come_from_the_feasible_archive():
    algorithm = HMOBBPSO()
    algorithm.setup(get_problem("tnk"), termination=("n_gen", 10), seed=1)
    for _ in range(3):
        algorithm.next()
        members = algorithm.feasible_archive.get("X")
        hits = (algorithm.leaders[:, None, :] == members[None]).all(axis=2).any(axis=1)
        assert hits.all()


@pytest.mark.parametrize("name", ["osy", "dtlz2", "zdt1"])
def test_runs_on_more_constraints_and_objectives(name):
    problem = get_problem(name)
    res = run(MOLTPSO, problem, n_gen=10)
    F = np.atleast_2d(res.F)
    assert F.shape[1] == problem.n_obj and len(F) > 0
    # what is reported is feasible by the problem's own constraints, and non-dominated
    G = problem.evaluate(np.atleast_2d(res.X), return_values_of=["G"])
    assert G is None or np.all(np.atleast_2d(G) <= 0)
    dominated = [(np.all(F <= f, axis=1) & np.any(F < f, axis=1)).any() for f in F]
    assert not any(dominated)


@pytest.mark.parametrize("cls", [HMOBBPSO, MOCPSO])
def test_no_feasible_solution_warns_and_keeps_the_infeasible_archive(cls):
    with pytest.warns(NoFeasibleSolutionWarning, match=r"no collision-free \(feasible\)") as rec:
        res = run(cls, Walled(), n_gen=10)
    assert res.X is None and res.F is None and res.opt is None
    infeasible = res.algorithm.infeasible_archive
    assert len(infeasible) > 0
    least = infeasible.get("CV").min()
    assert f"constraint degree {least:g}" in str(rec[0].message)


def test_verbose_table_columns(capsys):
    minimize(get_problem("tnk"), HMOBBPSO(), ("n_gen", 3), seed=1, verbose=True)
    lines = capsys.readouterr().out.splitlines()
    header = lines[1].split("|")
    names = [h.strip() for h in header]
    assert names == ["n_gen", "n_eval", "n_feas", "n_arch", "n_iarch", "cv_min", "f1_min", "f2_min"]
    last = [c.strip() for c in lines[-1].split("|")]
    assert last[0] == "3" and int(last[3]) <= 10


# ---------------------------------------------------------------------- built-in maps

import pymoo_hmobbpso.problem as problem_mod  # noqa: E402 - the package's own: never skipped
import pymoo_hmobbpso.scenario as scenario_mod  # noqa: E402

MAPS = scenario_mod.Scenario.builtin_names()


def collision_free(problem, X):
    """Every archived path misses every obstacle, checked with shapely."""
    W = problem.waypoints(np.atleast_2d(X))
    segments = shapely.linestrings(np.stack([W[:, :-1], W[:, 1:]], axis=2).reshape(-1, 2, 2))
    obstacles = shapely.union_all(problem.scenario.effective_polygons)
    return not np.any(shapely.intersects(segments, obstacles))


def path_problem(name):
    return problem_mod.PathPlanning(scenario_mod.Scenario.builtin(name))


@pytest.mark.slow
@pytest.mark.parametrize("name", MAPS)
def test_every_builtin_map_cheap_feasibility(name):
    """A cheap version of benchmarks/feasibility.py: 2 seeds x 40 generations per variant."""
    problem = path_problem(name)
    walled = name == "walled-off"
    for variant in VARIANTS:
        for seed in (1, 2):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", NoFeasibleSolutionWarning)
                res = run(HMOBBPSO, problem, n_gen=40, seed=seed, variant=variant)
            warned = any(issubclass(w.category, NoFeasibleSolutionWarning) for w in caught)
            if walled:
                assert res.X is None and warned
            else:
                assert res.X is not None and not warned, (name, variant, seed)
                assert collision_free(problem, res.X)
                assert np.all(res.G == 0)


@pytest.mark.parametrize("cls", [MOCPSO, MOLPSO, MOLTPSO])
def test_baselines_run_on_a_map_with_every_variant(cls):
    problem = path_problem("paper-exp1")
    for variant in VARIANTS:
        res = run(cls, problem, n_gen=15, variant=variant)
        assert res.algorithm.evaluator.n_eval >= 15 * 50
        assert res.X is not None, (cls.__name__, variant)  # seed 1 finds a path with each
        assert collision_free(problem, res.X) and np.all(res.G <= 0)


def test_any_pymoo_survival_can_be_the_feasible_archive():
    from pymoo.operators.survival.rank_and_crowding import RankAndCrowding

    res = run(HMOBBPSO, get_problem("zdt1"), n_gen=10, feasible_survival=RankAndCrowding())
    archive = res.algorithm.feasible_archive
    assert 1 <= len(archive) <= 10
    # the leader tournament needs a crowding distance on every member
    assert not np.isnan(np.asarray(archive.get("crowding"), dtype=float)).any()


@pytest.mark.parametrize("cls", [HMOBBPSO, MOLTPSO])
def test_planner_sampling_by_name_seeds_the_swarm(cls):
    from pymoo.operators.sampling.rnd import FloatRandomSampling

    from pymoo_hmobbpso import PathPlanning, PlannerSampling, Scenario
    from pymoo_hmobbpso.planners import shortest_encoded_path

    assert isinstance(cls(sampling="random").sampling, FloatRandomSampling)
    alg = cls(sampling="planner")
    assert isinstance(alg.sampling, PlannerSampling)
    with pytest.raises(ValueError, match="sampling"):
        cls(sampling="grid")
    problem = PathPlanning(Scenario.builtin("paper-exp1"))
    res = minimize(problem, alg, ("n_gen", 1), seed=3)
    # the first generation already holds the exact shortest encoded path, collision-free
    best = shortest_encoded_path(problem)
    assert res.F is not None and res.F[:, 0].min() <= best.length + 1e-9


def test_no_feasible_warning_points_at_the_callers_line():
    from pymoo_hmobbpso import PathPlanning, Scenario

    with pytest.warns(NoFeasibleSolutionWarning) as record:
        minimize(PathPlanning(Scenario.builtin("walled-off")), HMOBBPSO(), ("n_gen", 2), seed=1)
    assert record[0].filename == __file__
