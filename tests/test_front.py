"""The exact Pareto front of the encoding: brute force on small lattices, the shipped fronts,
the extremes, the cache, the pymoo hook and short runs of two algorithms against it."""

from __future__ import annotations

import itertools
import os
import warnings

import moocore
import numpy as np
import pytest
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.indicators.igd_plus import IGDPlus
from pymoo.optimize import minimize

from pymoo_hmobbpso import HMOBBPSO
from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.indicators import additive_epsilon, front_quality
from pymoo_hmobbpso.planners import (
    FRONT_RESOLUTION,
    NoPathError,
    front_cache_dir,
    pareto_front_of,
    safest_encoded_path,
    shortest_encoded_path,
)
from pymoo_hmobbpso.planners import front as front_module
from pymoo_hmobbpso.problem import OBJECTIVES, PathPlanning
from pymoo_hmobbpso.scenario import Scenario

WITH_PATH = [n for n in Scenario.builtin_names() if n != "walled-off"]
PAIRS = [OBJECTIVES, ("length", "safety"), ("length", "smoothness")]


def small_map() -> Scenario:
    """Three obstacles between S and T in a 20 x 10 box; two of them block the line ST."""
    return Scenario(
        (1.0, 5.0), (19.0, 5.2),
        [[(6, 2), (9, 2), (9, 7.5), (6, 7.5)],
         [(12, 4), (14, 1), (15.5, 8.5)],
         [(3, 8), (5, 8.5), (4, 9.6)]],
        bounds=(0, 0, 20, 10), name="small")


def brute_front(problem: PathPlanning, K: int, cols: list[int]) -> np.ndarray:
    """The non-dominated F (in ``cols``) of all K^m lattice paths, by enumeration."""
    axes = [np.linspace(lo, hi, K) for lo, hi in zip(problem.xl, problem.xu, strict=True)]
    X = np.array(list(itertools.product(*axes)))
    out = problem.evaluate(X, return_as_dictionary=True)
    F = out["F"][out["G"][:, 0] <= 0][:, cols]
    dominated = np.array([np.any(np.all(F <= f, axis=1) & np.any(F < f, axis=1)) for f in F])
    return np.unique(F[~dominated], axis=0)


def same_points(A: np.ndarray, B: np.ndarray, tol: float = 1e-9) -> bool:
    """Every point of A has a point of B within tol in every objective, and back."""
    def covered(P, Q):
        return all(np.any(np.all(np.abs(Q - p) <= tol * (1 + np.abs(p)), axis=1)) for p in P)
    return covered(A, B) and covered(B, A)


@pytest.mark.parametrize("walls", [False, True])
@pytest.mark.parametrize("objectives", PAIRS)
@pytest.mark.parametrize("m, K", [(3, 9), (4, 7)])
def test_lattice_front_equals_brute_force(m, K, objectives, walls):
    problem = PathPlanning(small_map(), n_lines=m, wall_clearance=walls)
    cols = [OBJECTIVES.index(o) for o in objectives]
    front = pareto_front_of(problem, objectives, resolution=K, refine=False, cache=False)
    brute = brute_front(problem, K, cols)
    assert len(brute) >= 1
    assert same_points(front.F, brute)
    # no two front points within the tolerance of each other: the sets match one to one
    assert len(np.unique(np.round(front.F, 6), axis=0)) == len(brute)


@pytest.mark.parametrize("name, m, K", [("paper-exp1", 4, 7), ("cluttered", 4, 7),
                                        ("nonconvex", 3, 9)])
def test_lattice_front_on_a_builtin_map_equals_brute_force(name, m, K):
    problem = PathPlanning(Scenario.builtin(name), n_lines=m)
    front = pareto_front_of(problem, resolution=K, refine=False, cache=False)
    assert same_points(front.F, brute_front(problem, K, [0, 1, 2]))


def test_lattice_front_with_many_points_equals_brute_force():
    problem = PathPlanning(small_map(), n_lines=3)
    front = pareto_front_of(problem, resolution=15, refine=False, cache=False)
    brute = brute_front(problem, 15, [0, 1, 2])
    assert len(brute) >= 8 and same_points(front.F, brute)


@pytest.fixture(scope="module")
def small_fronts():
    """The small map's problem (4 lines), its K = 15 lattice front and its refined front
    without the net (which has its own test, on a smaller problem)."""
    problem = PathPlanning(small_map(), n_lines=4)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(front_module, "_net", lambda problem, X, F: (X, F))
        mp.setattr(front_module, "_polished", lambda problem, X, F: (X, F))
        return (problem, pareto_front_of(problem, resolution=15, refine=False, cache=False),
                pareto_front_of(problem, resolution=15, cache=False))


def test_refined_front_is_verified_and_improves_the_lattice(small_fronts):
    problem, lattice, refined = small_fronts
    out = problem.evaluate(refined.X, return_as_dictionary=True)
    assert np.array_equal(out["F"], refined.F) and np.all(out["G"] <= 0)
    # refinement only adds and shortens: every lattice point is weakly dominated
    assert np.all([np.any(np.all(refined.F <= f + 1e-12, axis=1)) for f in lattice.F])
    assert refined.F[:, 0].min() < lattice.F[:, 0].min()


@pytest.fixture(scope="module")
def shipped():
    return {name: pareto_front_of(PathPlanning(Scenario.builtin(name))) for name in WITH_PATH}


@pytest.mark.parametrize("name", WITH_PATH)
def test_shipped_front_points_are_feasible_and_reevaluate_exactly(shipped, name):
    front = shipped[name]
    assert front.source == "shipped" and front.resolution == FRONT_RESOLUTION
    problem = PathPlanning(Scenario.builtin(name))
    out = problem.evaluate(front.X, return_as_dictionary=True)
    assert np.all(out["G"][:, 0] <= 0)
    assert np.array_equal(out["F"], front.F)
    # the stored file holds exactly these values (on the machine that computed them)
    key = front_module._cache_key(problem, OBJECTIVES, FRONT_RESOLUTION, True)
    with np.load(front_module.SHIPPED_DIR / f"{key}.npz") as z:
        assert np.array_equal(z["F"], out["F"]) and np.array_equal(z["X"], front.X)
    # non-dominated (moocore's test, independent of the package's filters; a repeated row
    # counts as dominated) and sorted by length
    F = front.F
    assert moocore.is_nondominated(F).all()
    assert np.all(np.diff(F[:, 0]) >= 0)


@pytest.mark.parametrize("name", WITH_PATH)
def test_extremes_agree_with_the_planners(shipped, name):
    problem = PathPlanning(Scenario.builtin(name))
    front = shipped[name]
    best = shortest_encoded_path(problem)
    assert front.F[:, 0].min() == pytest.approx(best.length, rel=1e-9)
    safe = safest_encoded_path(problem)
    d_max = -np.log(front.F[:, 2].min()) / problem.alpha
    assert d_max == pytest.approx(safe.clearance, rel=1e-6)


@pytest.mark.parametrize("objectives", PAIRS[1:])
def test_two_objective_fronts_are_shipped_and_consistent(objectives):
    problem = PathPlanning(Scenario.builtin("paper-exp1"))
    two = pareto_front_of(problem, objectives)
    three = pareto_front_of(problem)
    assert two.source == "shipped" and two.F.shape[1] == 2
    assert np.array_equal(two.F, two.F_all[:, [OBJECTIVES.index(o) for o in objectives]])
    # the 2-objective front is at least as good as the projection of the 3-objective one
    cols = [OBJECTIVES.index(o) for o in objectives]
    proj = three.F_all[:, cols]
    assert np.all([np.any(np.all(two.F <= f + 1e-9, axis=1)) for f in proj])


def test_pymoo_hook_and_indicators_work():
    problem = PathPlanning(Scenario.builtin("paper-exp1"))
    pf = problem.pareto_front()
    front = pareto_front_of(problem)
    assert np.array_equal(pf, front.F)
    assert np.array_equal(problem.pareto_set(), front.X)
    assert IGDPlus(pf)(pf) == 0.0
    assert front_quality(pf, pf)["hv_ratio"] == pytest.approx(1.0)


def test_walled_off_raises_no_path_error():
    problem = PathPlanning(Scenario.builtin("walled-off"))
    with pytest.raises(NoPathError):
        pareto_front_of(problem, resolution=20, cache=False)
    with pytest.raises(NoPathError):
        problem.pareto_front()


def test_bad_arguments():
    problem = PathPlanning(small_map(), n_lines=3)
    with pytest.raises(ValueError, match="objectives"):
        pareto_front_of(problem, ("smoothness", "safety"))
    with pytest.raises(ValueError, match="resolution"):
        pareto_front_of(problem, resolution=1)
    with pytest.raises(HMOBBPSOError):
        pareto_front_of("paper-exp1")


def test_disk_cache_round_trip_and_unwritable_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(front_module, "_MEMO", {})
    problem = PathPlanning(small_map(), n_lines=3)
    first = pareto_front_of(problem, resolution=12, refine=False)
    assert first.source == "computed"
    files = list((tmp_path / "pymoo-hmobbpso" / "fronts").glob("*.npz"))
    assert len(files) == 1
    monkeypatch.setattr(front_module, "_MEMO", {})
    again = pareto_front_of(PathPlanning(small_map(), n_lines=3), resolution=12, refine=False)
    assert again.source == "cache"
    assert np.array_equal(again.F, first.F) and np.array_equal(again.X, first.X)
    # another content, another key: alpha changes F
    other = pareto_front_of(PathPlanning(small_map(), n_lines=3, alpha=2.0), resolution=12,
                            refine=False)
    assert other.source == "computed"
    # a corrupt cache file is recomputed, not trusted
    files[0].write_bytes(b"not a front")
    monkeypatch.setattr(front_module, "_MEMO", {})
    assert pareto_front_of(problem, resolution=12, refine=False).source == "computed"
    # an unusable cache folder: no cache, no crash
    blocker = tmp_path / "file"
    blocker.write_text("x")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    assert front_cache_dir() is None
    monkeypatch.setattr(front_module, "_MEMO", {})
    assert pareto_front_of(problem, resolution=12, refine=False).source == "computed"
    monkeypatch.setenv("PYMOO_HMOBBPSO_CACHE", "off")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert front_cache_dir() is None


@pytest.mark.skipif(os.name == "nt" or os.geteuid() == 0, reason="root ignores permissions")
def test_read_only_cache_folder(tmp_path, monkeypatch):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    monkeypatch.setenv("XDG_CACHE_HOME", str(folder))
    try:
        assert front_cache_dir() is None
    finally:
        folder.chmod(0o700)


@pytest.mark.parametrize("make", [lambda: HMOBBPSO(pop_size=30), lambda: NSGA2(pop_size=30)])
def test_no_short_run_beats_the_reference(shipped, make):
    problem = PathPlanning(Scenario.builtin("nonconvex"))
    ref = shipped["nonconvex"].F
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, make(), ("n_gen", 60), seed=3)
    out = problem.evaluate(np.atleast_2d(res.opt.get("X")), return_as_dictionary=True)
    F = out["F"][out["G"][:, 0] <= 0]
    assert len(F)
    assert additive_epsilon(ref, F) <= 0.005


def test_non_dominated_filter_matches_the_definition():
    rng = np.random.default_rng(5)
    for _ in range(20):
        F = rng.integers(0, 5, size=(40, 3)).astype(float)
        keep = front_module._non_dominated(F)
        dominated = [np.any(np.all(F <= f, axis=1) & np.any(F < f, axis=1)) for f in F]
        assert {tuple(F[k]) for k in keep} == {tuple(f) for f, d in zip(F, dominated,
                                                                       strict=True) if not d}
        assert len(keep) == len({tuple(F[k]) for k in keep})  # one per distinct value


def test_merging_new_points_equals_the_full_filter():
    """_merged(F, Fn) is _non_dominated(vstack([F, Fn])), rows and order, when F is a front:
    new points equal to old ones, to each other, dominated or dominating included."""
    rng = np.random.default_rng(7)
    for _ in range(30):
        P = rng.integers(0, 6, size=(80, 3)).astype(float)
        F = P[front_module._non_dominated(P)]
        Fn = np.vstack([rng.integers(0, 6, size=(12, 3)).astype(float), F[:2], F[:1]])
        assert np.array_equal(front_module._merged(F, Fn),
                              front_module._non_dominated(np.vstack([F, Fn])))


@pytest.mark.parametrize("goal, col", [("turn", 1), ("clearance", 2)])
def test_refinement_lowers_the_turn_or_raises_the_clearance(goal, col):
    """A lattice point improved in one bottleneck keeps the other (and its length when
    asked to), stays collision-free, and is strictly better in its goal."""
    problem = PathPlanning(small_map(), n_lines=4)
    lattice = pareto_front_of(problem, resolution=15, refine=False, cache=False)
    _, d = problem.collisions_and_clearance(lattice.X)
    better = 0
    for keep_length in (True, False):
        for k in range(len(lattice.X)):
            z = front_module._refine_point(problem, lattice.X[k], lattice.F[k], float(d[k]),
                                           OBJECTIVES, goal, keep_length=keep_length)
            if z is None:
                continue
            out = problem.evaluate(z[None, :], return_as_dictionary=True)
            F = out["F"][0]
            assert out["G"][0, 0] <= 0 and F[col] < lattice.F[k, col]
            others = [c for c in (0, 1, 2) if c != col and (keep_length or c)]
            assert np.all(F[others] <= lattice.F[k, others])
            better += 1
    assert better >= 3


def test_interpolated_candidates_are_feasible_members_of_their_class(small_fronts):
    problem, _, front = small_fronts
    X, F = front_module._interpolated(problem, front.X, front.F_all, [0, 1, 2])
    assert len(X) > len(front.X)
    out = problem.evaluate(X, return_as_dictionary=True)
    assert np.all(out["G"][:, 0] <= 0) and np.array_equal(out["F"], F)
    # every candidate lies on a segment between two members of one class
    classes = front_module._classes(problem, np.vstack([front.X, X]))
    assert len(np.unique(classes)) == len(np.unique(classes[:len(front.X)]))


def test_refined_front_goes_below_the_lattice_in_every_objective(small_fronts):
    """The lattice quantises turns and clearances; the refined front reaches past them."""
    _, lattice, refined = small_fronts
    assert np.all(refined.F.min(axis=0) <= lattice.F.min(axis=0))
    assert refined.F[:, 0].min() < lattice.F[:, 0].min()
    assert len(refined) > 2 * len(lattice)


#: Paths of benchmark runs that beat the version-2 front (FRONT_ALGORITHM = 2) by 0.011 on
#: narrow-passage (NSGA-II, seed 13) and 0.010 on cluttered (HMOBBPSO2, seed 5), where its
#: (smoothness, safety) boundary lay inside the true one, and by 0.021 on paper-exp2
#: (HMOBBPSO2, seed 28), in the interior of a homotopy class; one that beat the version-3
#: front by 0.0097 on nonconvex (HMOBBPSO2, seed 5: shorter at its turn and clearance than
#: any point of its class, bounds no step of version 3 asked for); and two that beat the
#: version-4 front by 0.0149 on paper-exp2 (HMOBBPSO2 + planner, seed 27) and 0.0078 on
#: nonconvex (HMOBBPSO2, seed 22), smoothest paths at their clearance that the balanced
#: descents reached and no SLSQP refinement did.
BEATERS = [
    ("nonconvex", [6.615226906815, 13.531328070416, 19.678511310155, 20.875115246285,
                   21.275197354619, 20.981579638731, 13.914028749420, 6.957014374710]),
    ("paper-exp2", [3.480243528276, 10.471395645041, 13.251380207515, 13.845969457165,
                    13.400572869425, 12.913416395742, 12.435018989827, 8.547631101975]),
    ("narrow-passage", [0.475399736953, 1.41609411019, 2.238336813658, 2.691094679596,
                        2.717858203969, 2.30969334239, 1.602134832398, 0.774743960187]),
    ("cluttered", [5.352379769843, 6.308722137154, 7.317427566562, 8.024480686822,
                   6.952657077803, 3.670682218904, -0.956129417411, -2.956803351435]),
    ("paper-exp2", [2.799205979259, 9.009232724173, 13.961858359285, 15.800533091307,
                    14.909103902021, 13.079586005234, 11.952871960788, 7.909224528308]),
    ("nonconvex", [3.07327612206, 9.953597129189, 19.465449264751, 24.302624324096,
                   25.816136040841, 24.344930994845, 19.564219043638, 10.156879829553]),
]


@pytest.mark.parametrize("name, x", BEATERS, ids=[f"{n}-{k}" for k, (n, _) in
                                                 enumerate(BEATERS)])
def test_shipped_front_covers_paths_that_beat_its_predecessors(shipped, name, x):
    problem = PathPlanning(Scenario.builtin(name))
    out = problem.evaluate(np.array([x]), return_as_dictionary=True)
    assert out["G"][0, 0] <= 0
    assert additive_epsilon(shipped[name].F, out["F"]) <= 0.005


def test_polish_adds_verified_points_and_keeps_every_point_covered(monkeypatch):
    """The path moves add collision-free points that evaluate exactly to their F, every
    point given stays weakly dominated, the HV rises, and the same front comes every time."""
    problem = PathPlanning(small_map(), n_lines=4)
    polish = front_module._polished
    monkeypatch.setattr(front_module, "_polished", lambda problem, X, F: (X, F))
    before = pareto_front_of(problem, resolution=15, cache=False)
    X, F = polish(problem, before.X, before.F_all, rounds=2)
    assert_verified_and_higher(problem, X, F, before.F_all)
    X2, F2 = polish(problem, before.X, before.F_all, rounds=2)
    assert np.array_equal(X2, X) and np.array_equal(F2, F)


def test_polish_leaves_a_problem_without_lines_alone():
    """Where the moves do not apply (no lines perpendicular to S-T), nothing is moved."""
    problem = PathPlanning(small_map(), n_lines=3)
    problem.line_x = None  # as a route frame has it
    X, F = np.ones((3, 3)), np.ones((3, 3))
    Xp, Fp = front_module._polished(problem, X, F)
    assert Xp is X and Fp is F


def test_gap_jobs_bisect_exactly_the_wide_gaps():
    """A job pair per neighbour pair of a projection whose corner is covered only beyond
    tau; each job starts from a point that meets its relaxed target."""
    problem = PathPlanning(small_map(), n_lines=4)
    rng = np.random.default_rng(2)
    F = np.c_[rng.uniform(10, 20, 60), rng.uniform(0, 90, 60), rng.uniform(0.01, 1, 60)]
    d = -np.log(F[:, 2]) / problem.alpha
    lo, span = F.min(axis=0), np.ptp(F, axis=0)
    for pair in front_module._PAIRS:
        jobs = front_module._gap_jobs(problem, F, d, pair, lo, span, 0.01)
        G = (F[:, list(pair)] - lo[list(pair)]) / span[list(pair)]
        nd = [k for k in range(len(F)) if not np.any(np.all(G <= G[k], axis=1)
                                                      & np.any(G < G[k], axis=1))]
        nd = sorted(nd, key=lambda k: G[k, 0])
        wide = [(a, b) for a, b in itertools.pairwise(nd)
                if min(G[b, 0] - G[a, 0], G[a, 1] - G[b, 1]) > 0.01]
        assert [(jobs[2 * n][0], jobs[2 * n + 1][0]) for n in range(len(wide))] == wide
        assert len(jobs) == 2 * len(wide)
        for k, F3, dk, _, _, _ in jobs:  # the start meets its target
            assert np.all(F[k] <= F3 + 1e-12) and d[k] >= dk - 1e-12


def assert_verified_and_higher(problem, X, F, before):
    """X is collision-free and evaluates exactly to F, F weakly dominates every row of
    ``before`` and has a higher HV (in ``before``'s normalisation)."""
    from pymoo.indicators.hv import HV

    out = problem.evaluate(X, return_as_dictionary=True)
    assert np.all(out["G"][:, 0] <= 0) and np.array_equal(out["F"], F)
    assert additive_epsilon(F, before) <= 0.0
    lo, hi = before.min(axis=0), before.max(axis=0)
    hv = HV(ref_point=np.full(3, 1.1))
    assert hv((F - lo) / (hi - lo)) > hv((before - lo) / (hi - lo)) * (1 + 1e-4)


def test_boundary_pushes_the_smoothness_safety_projection_out(monkeypatch):
    """On a small map the boundary step adds verified points, keeps every point it was
    given or one that dominates it, and raises the HV."""
    problem = PathPlanning(small_map(), n_lines=4)
    boundary = front_module._boundary
    monkeypatch.setattr(front_module, "_boundary", lambda problem, X, F: (X, F))
    monkeypatch.setattr(front_module, "_net", lambda problem, X, F: (X, F))
    monkeypatch.setattr(front_module, "_polished", lambda problem, X, F: (X, F))
    before = pareto_front_of(problem, resolution=15, cache=False)
    X, F = boundary(problem, before.X, before.F_all)
    assert_verified_and_higher(problem, X, F, before.F_all)


def test_net_covers_the_shortest_paths_under_any_bounds(monkeypatch):
    """After the net, no shortest path under random (turn, safety) bounds, refined from the
    three shortest front points of each class within them, beats the front by more than
    the net's step; before it, one does (so the check can fail)."""
    problem = PathPlanning(small_map(), n_lines=3)
    net = front_module._net
    monkeypatch.setattr(front_module, "_net", lambda problem, X, F: (X, F))
    monkeypatch.setattr(front_module, "_polished", lambda problem, X, F: (X, F))
    before = pareto_front_of(problem, resolution=9, cache=False)
    h = 0.03
    X, F = net(problem, before.X, before.F_all, h=h, grid=4)
    out = problem.evaluate(X, return_as_dictionary=True)
    assert np.all(out["G"][:, 0] <= 0) and np.array_equal(out["F"], F)
    assert additive_epsilon(F, before.F_all) <= 0.0
    rng = np.random.default_rng(1)
    lo, span = F.min(axis=0), np.ptp(F, axis=0)
    cls = front_module._classes(problem, X)
    found = []
    for s, c in zip(rng.uniform(lo[1], lo[1] + span[1], 40),
                    rng.uniform(lo[2], lo[2] + span[2], 40), strict=True):
        inside = np.flatnonzero((F[:, 1] <= s) & (F[:, 2] <= c))
        for label in np.unique(cls[inside]):
            rows = inside[cls[inside] == label]
            for k in rows[np.argsort(F[rows, 0])][:3]:
                z = front_module._refine_point(problem, X[k], np.array([F[k, 0], s, c]),
                                               -np.log(c) / problem.alpha, OBJECTIVES)
                if z is not None:
                    found.append(z)
    out = problem.evaluate(np.array(found), return_as_dictionary=True)
    paths = (out["F"][out["G"][:, 0] <= 0] - lo) / span
    assert additive_epsilon((before.F_all - lo) / span, paths) > h
    assert additive_epsilon((F - lo) / span, paths) <= h


def test_net_leaves_a_front_without_a_range_alone(monkeypatch):
    """One point (no range of turn or safety): nothing to net, no refinement asked for."""
    problem = PathPlanning(small_map(), n_lines=3)
    X = np.array([[3.0, 3.0, 3.0]])
    F = problem.evaluate(X, return_as_dictionary=True)["F"]

    def refine(*args, **kwargs):
        raise AssertionError("the net asked for a refinement")

    monkeypatch.setattr(front_module, "_refine_point", refine)
    Xn, Fn = front_module._net(problem, X, F)
    assert Xn is X and Fn is F
