"""HMOBBPSO2's ablation: from the paper's HMOBBPSO to HMOBBPSO2, one mechanism at a time.

Every row runs at equal evaluations (``("n_eval", 10000)`` by default, local moves and
repairs included) on the same seeds; HV ratio to the map's reference front
(``benchmarks/reference.py``: provisional until ``PathPlanning.pareto_front`` exists, and
then united with every front measured here), best-length gap to the encoded optimum,
collision-free runs. Each row's p-value is a two-sided Wilcoxon rank-sum test of its HV
ratios against the previous row's on the same map (with ``--against ROW``, against that
row's, the first of ``--rows``).

    python benchmarks/ablation.py --seeds 30 --jobs 2 --json benchmarks/results/ablation.json
    python benchmarks/ablation.py --seeds 5 --maps cluttered --rows paper a100 uniform
    python benchmarks/ablation.py --seeds 10 --maps design --rows nrep smoothclear
    python benchmarks/ablation.py --seeds 8 --problems mw2 mw3 --rows nrep lead3g2 crowd
    python benchmarks/ablation.py --seeds 5 --maps slaloms --rows away unblock unblock10
    python benchmarks/ablation.py --seeds 10 --rows hmobbpso2 moves2 --against hmobbpso2
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.stats import ranksums

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks.reference import (
    MAPS,
    Reference,
    encoded_optimum,
    feasible_front,
    length_gap,
    map_problem,
    planner_reference,
    run_logged,
)
from pymoo_hmobbpso.swarm.pathmoves import PathSampling  # noqa: E402

#: row name -> (label, HMOBBPSO2 keyword arguments, or None for the paper's class)
#: the bare-bones update of the paper (eq. 13), which HMOBBPSO2 used before the leader rows
EQ13 = dict(p_gauss=0.5, p_leader=0.0)
#: HMOBBPSO2's evened descents and bottleneck moves before the finer ones: 80 steps at
#: most, the 16-norm, uniform bottleneck steps, no balanced descents (every row before
#: "epower")
FORMER = dict(even_steps=80, even_power=16, away_fine=0.0, balance_moves=0.0)
#: HMOBBPSO2's defaults before the evened turns: no evened turns, 0.4 N path moves, an
#: archive of 100 cut by crowding, 10 N initial samples not snapped off the obstacles (the
#: older rows)
CLIP = dict(even_moves=0.0, local_moves=0.4, archive_size=100, init_samples=10.0,
            sampling=PathSampling(), archive_truncation="crowding", **FORMER)
#: HMOBBPSO2 before the route mechanisms and the leader rows: what the older rows start from
PREV = {**CLIP, **dict(local_moves=0.2, smooth_moves=0.0, clear_moves=0.0, away_moves=0.0,
                       unblock_moves=0.0, fit_moves=0.0, clip_moves=0.0, class_moves=0.0,
                       sparse_moves=False, leader="uniform", **EQ13)}
PAPER = dict(PREV, archive_size=10, leader="crowding", mutation_rate=0.0, local_moves=0,
             repair="paper", sampling="random", init_samples=1.0)
CORE = dict(PREV, sampling="random", init_samples=1.0)
ROUTE = dict(smooth_moves=0.2, clear_moves=0.2, local_moves=0.4, class_moves=0.3)
#: the leader rows' update: leader coordinates copied (0.3), Gaussian drawn less often
LEAD = dict(p_leader=0.3, p_gauss=0.2)
#: the smoothness move before the fitted-curve moves: easing the sharpest turn
EASE = dict(CLIP, smooth_moves=0.2, fit_moves=0.0, clip_moves=0.0)
ROWS: dict[str, tuple[str, dict | None]] = {
    "paper": ("HMOBBPSO (paper, rand/1)", None),
    "norepair": ("HMOBBPSO, no DE repair", {"variant": None}),
    "a100": ("HMOBBPSO2 core + archive 100", {**PAPER, "archive_size": 100}),
    "uniform": ("+ uniform leaders", {**PAPER, "archive_size": 100, "leader": "uniform"}),
    "pm": ("+ turbulence (PM, 1/n)", {**PAPER, "archive_size": 100, "leader": "uniform",
                                      "mutation_rate": None}),
    "moves": ("+ path moves (0.2 N)", {**PAPER, "archive_size": 100, "leader": "uniform",
                                       "mutation_rate": None, "local_moves": 0.2}),
    "nrep0": ("- DE repair", dict(CORE)),
    "paths": ("+ smooth random paths (N)", {**PREV, "init_samples": 1.0}),
    "nrep": ("+ 10 N initial samples (HMOBBPSO2 before issue 12)", dict(PREV)),
    # issue 12: the route mechanisms, one at a time from "nrep"
    "smoothclear": ("+ ease the sharpest turn, toward interval centres (0.2 of moves each)",
                    {**PREV, "smooth_moves": 0.2, "clear_moves": 0.2}),
    "sc4": ("+ 0.4 N path moves (was 0.2 N)", {**PREV, **ROUTE, "class_moves": 0.0}),
    "sc4cls": ("+ 0.3 of the path moves from each route class's shortest",
               {**PREV, **ROUTE}),
    "cand": ("+ move sources by crowding tournament",
             {**PREV, **ROUTE, "sparse_moves": True}),
    # issue 12: tried and dropped (or measured separately)
    "smooth": ("ease the sharpest turn alone (0.2)", {**PREV, "smooth_moves": 0.2}),
    "clear": ("toward interval centres alone (0.2)", {**PREV, "clear_moves": 0.2}),
    "detour10": ("detours through free points (0.1 of moves)", {**PREV, "detour": 0.1}),
    "detour30": ("detours through free points (0.3 of moves)", {**PREV, "detour": 0.3}),
    "init20": ("initial samples 20 N", {**PREV, "init_samples": 20.0}),
    "blend": ("HMOBBPSO2 + blends of front neighbours (0.3 of moves)",
              {**PREV, **ROUTE, "sparse_moves": True, "blend_moves": 0.3}),
    "candsnap": ("HMOBBPSO2 + half the initial paths snapped off obstacles",
                 {**PREV, **ROUTE, "sparse_moves": True,
                  "sampling": PathSampling(snap=0.5)}),
    "prev": ("HMOBBPSO2 before issue 12 (= nrep)", dict(PREV)),
    # before issue 12, relative to "nrep"
    "greedy": ("+ greedy DE repair", {**PREV, "repair": "greedy"}),
    "restart": ("+ restarts (30 gens)", {**PREV, "stagnation": 30}),
    "mixed": ("path moves also from personal bests", {**PREV, "local_source": "mixed"}),
    "pbestsrc": ("path moves from personal bests", {**PREV, "local_source": "pbest"}),
    "splice": ("+ splices (0.3)", {**PREV, "splice": 0.3}),
    "mixsplice": ("mixed sources + splices", {**PREV, "local_source": "mixed", "splice": 0.3}),
    "mixgreedy": ("mixed sources + greedy repair", {**PREV, "local_source": "mixed",
                                                     "repair": "greedy"}),
    "uniformsampling": ("uniform initial swarm", {**PREV, "sampling": "random"}),
    "restart20": ("+ restarts (20 gens)", {**PREV, "stagnation": 20}),
    "restart10": ("+ restarts (10 gens)", {**PREV, "stagnation": 10}),
    "init5": ("initial samples 5 N", {**PREV, "init_samples": 5.0}),
    "init10": ("initial samples 10 N", {**PREV, "init_samples": 10.0}),
    "init10mixed": ("initial 10 N, mixed move sources", {**PREV, "init_samples": 10.0,
                                                         "local_source": "mixed"}),
    "init10greedy": ("initial 10 N, greedy repair", {**PREV, "init_samples": 10.0,
                                                      "repair": "greedy"}),
    "init10r20": ("initial 10 N, restarts 20", {**PREV, "init_samples": 10.0,
                                                 "stagnation": 20}),
    "init10a200": ("archive 200 instead of 100", {**PREV, "init_samples": 10.0,
                                                  "archive_size": 200}),
    "init10mixa200": ("initial 10 N, mixed, archive 200", {**PREV, "init_samples": 10.0,
                                                          "archive_size": 200,
                                                          "local_source": "mixed"}),
    "a50": ("HMOBBPSO2 (before issue 12), archive 50", {**PREV, "archive_size": 50}),
    "moves10": ("HMOBBPSO2 (before issue 12), 0.1 N path moves",
                {**PREV, "local_moves": 0.1}),
    "moves40": ("HMOBBPSO2 (before issue 12), 0.4 N path moves",
                {**PREV, "local_moves": 0.4}),
    # issue 12: the update, one change at a time from "nrep" (measured on the MW problems too)
    "lead3": ("+ leader coordinates (0.3)", {**PREV, "p_leader": 0.3}),
    "lead3g2": ("+ leader coordinates (0.3), p_gauss 0.2", {**PREV, **LEAD}),
    "lead5g2": ("+ leader coordinates (0.5), p_gauss 0.2", {**PREV, **LEAD, "p_leader": 0.5}),
    "crowd": ("+ crowding-tournament leaders", {**PREV, **LEAD, "leader": "crowding"}),
    # issue 12: both halves together, from "cand"
    "candlead": ("+ leader coordinates (0.3), p_gauss 0.2",
                 {**PREV, **ROUTE, "sparse_moves": True, **LEAD}),
    "crowd2": ("+ crowding-tournament leaders", {**EASE, "away_moves": 0.0, "unblock_moves": 0.0}),
    # the bottleneck, unblocking and fitted-curve moves, one at a time
    "away": ("+ bottleneck segments moved away from their obstacles (0.2 of moves)",
             {**EASE, "unblock_moves": 0.0}),
    "unblock": ("+ colliding segments unblocked (0.9 of moves while infeasible)", dict(EASE)),
    "fit": ("moves toward a fitted smooth curve instead of easing the sharpest turn",
            {**CLIP, "clip_moves": 0.0}),
    "clip": ("+ turns clipped to a share of the sharpest (0.2 of moves)", dict(CLIP)),
    # the evened turns and what they made worth it, one at a time from "clip"
    "even": ("+ sharpest turns evened out inside the free intervals (0.4 of moves)",
             {**CLIP, "even_moves": 0.4}),
    "moves4n": ("+ 4 N path moves (was 0.4 N)", {**CLIP, "even_moves": 0.4, "local_moves": 4.0}),
    "a200": ("+ archive of 200 (was 100)", {**CLIP, "even_moves": 0.4, "local_moves": 4.0,
                                            "archive_size": 200}),
    "snap": ("+ 20 N initial samples, snapped off the obstacles",
             {"archive_truncation": "crowding", **FORMER}),
    "hv": ("+ a full archive cut by hypervolume contribution", dict(FORMER)),
    # the finer descents and bottleneck moves, one at a time from "hv"
    "epower": ("+ the evened descent's norm drawn in 16..256 for each move",
               dict(FORMER, even_power=(16, 256))),
    "esteps": ("+ evened descents of up to 80 -> 250 steps as the run goes on",
               dict(FORMER, even_power=(16, 256), even_steps=(80, 250))),
    "fine": ("+ finer bottleneck moves late in the run", dict(balance_moves=0.0)),
    "hmobbpso2": ("+ balanced descents in 0.1 of the moves (= HMOBBPSO2)", {}),
    # tried on the way (from "fine"), and kept as options that are off by default
    "guard": ("+ 0.6 of the evened descents guarded at the bottleneck",
              dict(even_guard=0.6, balance_moves=0.0)),
    "tilt": ("+ guarded descents, + bottleneck moves tilted along their probed gradient",
             dict(even_guard=0.6, away_tilt=1.0, balance_moves=0.0)),
    "guardbal": ("balanced descents (0.05) + guarded descents + tilted bottleneck moves",
                 dict(even_guard=0.6, away_tilt=1.0, balance_moves=0.05)),
    "p-hv": ("planner-seeded, before the finer moves", dict(FORMER, sampling="planner")),
    "p-epower": ("planner-seeded, + the norm drawn in 16..256",
                 dict(FORMER, even_power=(16, 256), sampling="planner")),
    "p-esteps": ("planner-seeded, + descents of up to 80 -> 250 steps",
                 dict(FORMER, even_power=(16, 256), even_steps=(80, 250),
                      sampling="planner")),
    "p-fine": ("planner-seeded, + finer bottleneck moves",
               dict(balance_moves=0.0, sampling="planner")),
    "p-hmobbpso2": ("planner-seeded, + balanced descents (= HMOBBPSO2)",
                    dict(sampling="planner")),
    "p-guard": ("planner-seeded, + guarded evened descents",
                dict(even_guard=0.6, balance_moves=0.0, sampling="planner")),
    "p-tilt": ("planner-seeded, + guarded descents, + tilted bottleneck moves",
               dict(even_guard=0.6, away_tilt=1.0, balance_moves=0.0, sampling="planner")),
    "p-guardbal": ("planner-seeded, balanced descents (0.05) + guarded and tilted moves",
                   dict(even_guard=0.6, away_tilt=1.0, balance_moves=0.05,
                        sampling="planner")),
    "balance5": ("balanced descents in 0.05 of the moves", dict(balance_moves=0.05)),
    "p-balance5": ("planner-seeded, balanced descents in 0.05 of the moves",
                   dict(balance_moves=0.05, sampling="planner")),
    # time against quality: less local search (issue 12's time goal)
    "moves2": ("path moves 2 N instead of 4 N", dict(local_moves=2.0)),
    "moves1": ("path moves N instead of 4 N", dict(local_moves=1.0)),
    "nomoves": ("no path moves", dict(local_moves=0)),
    "evshort": ("evened descents of at most 40-120 steps instead of 80-250",
                dict(even_steps=(40, 120))),
    "bal10": ("balanced descents of at most 10 iterations instead of 20",
              dict(balance_steps=10)),
    "p-moves2": ("planner-seeded, path moves 2 N", dict(local_moves=2.0, sampling="planner")),
    "p-moves1": ("planner-seeded, path moves N", dict(local_moves=1.0, sampling="planner")),
    "p-nomoves": ("planner-seeded, no path moves", dict(local_moves=0, sampling="planner")),
    "p-evshort": ("planner-seeded, evened descents of at most 40-120 steps",
                  dict(even_steps=(40, 120), sampling="planner")),
    "p-bal10": ("planner-seeded, balanced descents of at most 10 iterations",
                dict(balance_steps=10, sampling="planner")),
    # tried and dropped
    "awayonly": ("bottleneck moves instead of moves toward interval centres",
                 {**EASE, "clear_moves": 0.0, "unblock_moves": 0.0}),
    "away4": ("bottleneck moves (0.4) instead of moves toward interval centres",
              {**EASE, "away_moves": 0.4, "clear_moves": 0.0, "unblock_moves": 0.0}),
    "unblock10": ("colliding segments unblocked in every move while infeasible",
                  {**EASE, "unblock_moves": 1.0}),
    "fit2": ("+ moves toward a smooth curve fitted to the path (0.2 of moves)",
             {**CLIP, "fit_moves": 0.2, "smooth_moves": 0.2, "clip_moves": 0.0}),
    "clip3": ("turns clipped in 0.3 of moves", {**CLIP, "clip_moves": 0.3}),
}
DEFAULT_ROWS = ("paper", "norepair", "a100", "uniform", "pm", "moves", "nrep0", "paths",
                "nrep", "smoothclear", "sc4", "sc4cls", "cand", "candlead", "crowd2",
                "away", "unblock", "fit", "clip", "even", "moves4n", "a200", "snap",
                "hv", "epower", "esteps", "fine", "hmobbpso2")
#: the finer descents and bottleneck moves, unseeded and planner-seeded (the row
#: ``hmobbpso2`` of ``results/ablation-finer.*`` is ``fine`` here)
FINER_ROWS = ("hv", "epower", "esteps", "fine", "p-hv", "p-epower", "p-esteps", "p-fine")
#: the balanced descents from the finer moves, and what was tried on the way
BALANCE_ROWS = ("fine", "hmobbpso2", "balance5", "guard", "tilt", "guardbal", "p-fine",
                "p-hmobbpso2", "p-balance5", "p-guard", "p-tilt", "p-guardbal")
#: less local search for less time: each against HMOBBPSO2 (``--against hmobbpso2`` and
#: ``--against p-hmobbpso2``, one table each)
SPEED_ROWS = ("hmobbpso2", "moves2", "moves1", "nomoves", "evshort", "bal10")
P_SPEED_ROWS = tuple(f"p-{row}" for row in SPEED_ROWS)
#: the design slaloms of the unblocking moves (benchmarks/mapgen.py, never held out)
SLALOMS = ["slalom-101"] + [f"slalom-{s}" for s in range(104, 113)]
#: the update's rows, from HMOBBPSO2 before issue 12 (maps and MW problems)
LEADER_ROWS = ("nrep", "lead3g2", "crowd")
#: alternatives tried on top of HMOBBPSO2 and dropped
DROPPED_ROWS = ("nrep", "greedy", "restart20", "mixed", "splice", "init10a200", "lead3",
                "lead5g2")
#: issue 12's alternatives, tried on the built-in maps and dropped
ROUTE_DROPPED_ROWS = ("nrep", "smooth", "clear", "detour10", "detour30", "init20", "cand",
                      "blend", "candsnap")


def make(row: str):
    kwargs = ROWS[row][1]
    if kwargs is None or "variant" in kwargs:
        from pymoo_hmobbpso.swarm.algorithms import HMOBBPSO

        return HMOBBPSO(**(kwargs or {}))
    from pymoo_hmobbpso.swarm.hmobbpso2 import HMOBBPSO2

    return HMOBBPSO2(**kwargs)


def run_one(task):
    from pymoo.optimize import minimize

    name, row, seed, n_eval = task
    problem = map_problem(name)
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, make(row), ("n_eval", n_eval), seed=seed)
    wall = time.perf_counter() - t
    F = feasible_front(problem, res.X)
    return {"map": name, "row": row, "seed": seed, "wall": wall,
            "n_eval": int(res.algorithm.evaluator.n_eval), "F": F.tolist()}


def run_pymoo(task):
    """One row on a pymoo problem: median-able IGD of the feasible final set (inf if none)."""
    from pymoo.indicators.igd import IGD
    from pymoo.optimize import minimize
    from pymoo.problems import get_problem

    name, row, seed, n_eval = task
    problem = get_problem(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, make(row), ("n_eval", n_eval), seed=seed)
    F = np.zeros((0, problem.n_obj)) if res.F is None else np.atleast_2d(res.F)
    igd = float(IGD(problem.pareto_front())(F)) if len(F) else float("inf")
    return {"problem": name, "row": row, "seed": seed, "igd": igd}


def print_pymoo(runs, problems, rows):
    print("| row | " + " | ".join(problems) + " |")
    print("|---|" + "---|" * len(problems))
    for row in rows:
        med = [np.median([r["igd"] for r in runs if r["problem"] == p and r["row"] == row])
               for p in problems]
        print(f"| {ROWS[row][0]} | " + " | ".join(f"{m:.4f}" for m in med) + " |")


def repair_stats(name: str, seed: int, n_eval: int = 10000) -> dict:
    """What the paper's DE repair does in one HMOBBPSO run: mutants, feasible mutants,
    mutants better than the particle they replace (lower cv), generations before it can act."""
    from pymoo.optimize import minimize

    from pymoo_hmobbpso.problem import PathPlanning
    from pymoo_hmobbpso.scenario import Scenario
    from pymoo_hmobbpso.swarm.algorithms import HMOBBPSO

    algo = HMOBBPSO()
    stats = {"mutants": 0, "feasible": 0, "lower_cv": 0, "first_gen": None}
    inner = algo.mutate_infeasible

    def counted():
        before = algo._swarm.cv.copy()
        inner()
        if algo.n_mutated:
            changed = np.any(algo._swarm.X != algo._swarm_prev_X, axis=1)
            stats["mutants"] += int(changed.sum())
            stats["feasible"] += int((algo._swarm.cv[changed] <= 0).sum())
            stats["lower_cv"] += int((algo._swarm.cv[changed] < before[changed]).sum())
            if stats["first_gen"] is None:
                stats["first_gen"] = int(algo.n_gen)

    def snapshot_then_count():
        algo._swarm_prev_X = algo._swarm.X.copy()
        counted()

    algo.mutate_infeasible = snapshot_then_count
    problem = PathPlanning(Scenario.builtin(name))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        minimize(problem, algo, ("n_eval", n_eval), seed=seed, copy_algorithm=False)
    stats["n_eval"] = int(algo.evaluator.n_eval)
    stats["n_gen"] = int(algo.n_gen)
    return stats


def summarise(runs, maps, rows, against: str | None = None):
    from pymoo_hmobbpso.planners import shortest_encoded_path

    problems = {m: map_problem(m) for m in maps}
    refs = {m: Reference(m) if m in MAPS else planner_reference(m, problems[m]) for m in maps}
    for r in runs:
        refs[r["map"]].add(np.asarray(r["F"]).reshape(-1, 3))
    opt = {m: encoded_optimum(m) if m in MAPS else shortest_encoded_path(problems[m]).length
           for m in maps}
    table = []
    for m in maps:
        prev = base = None
        for row in rows:
            rs = [r for r in runs if r["map"] == m and r["row"] == row]
            if not rs:
                continue
            Fs = [np.asarray(r["F"]).reshape(-1, 3) for r in rs]
            hv = np.array([refs[m].hv_ratio(F) for F in Fs])
            gaps = [length_gap(F, opt[m]) for F in Fs if len(F)]
            p = float(ranksums(hv, prev).pvalue) if prev is not None else float("nan")
            if against == row:
                base = hv
            table.append({
                "map": m, "row": row, "label": ROWS[row][0], "n": len(rs),
                "feasible": sum(len(F) > 0 for F in Fs), "hv": float(np.median(hv)),
                "hv_mean": float(hv.mean()), "p_vs_prev": p,
                "gap": float(np.median(gaps)) if gaps else float("nan"),
                "size": float(np.median([len(F) for F in Fs])),
                "n_eval": float(np.median([r["n_eval"] for r in rs])),
                "wall": float(np.median([r["wall"] for r in rs])),
                "reference": refs[m].label,
            })
            prev = base if against is not None else hv
    return table


def print_table(table, against: str | None = None):
    vs = "previous row" if against is None else ROWS[against][0]
    print(f"| map | row | feasible | HV ratio median | p vs {vs} | length gap median "
          "| front size | n_eval | s/run |")
    print("|---|---|---|---|---|---|---|---|---|")
    for t in table:
        p = "" if np.isnan(t["p_vs_prev"]) else f"{t['p_vs_prev']:.3g}"
        print(f"| {t['map']} | {t['label']} | {t['feasible']}/{t['n']} | {t['hv']:.4f} | {p} "
              f"| {100 * t['gap']:.2f} % | {t['size']:.0f} | {t['n_eval']:.0f} "
              f"| {t['wall']:.2f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=list(MAPS))
    ap.add_argument("--rows", nargs="+", default=list(DEFAULT_ROWS), choices=list(ROWS))
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--seed-start", type=int, default=1)
    ap.add_argument("--n-eval", type=int, default=10000)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--log", type=Path, help="append every run here as it ends (JSON lines)")
    ap.add_argument("--from-log", action="store_true", help="summarise --log, run nothing")
    ap.add_argument("--against", choices=list(ROWS),
                    help="p-values against this row (the first of --rows) instead of the "
                         "previous row")
    ap.add_argument("--problems", nargs="+",
                    help="pymoo problems instead of the maps: median IGD per row")
    ap.add_argument("--repair-stats", action="store_true",
                    help="only count what the paper's DE repair does, per map")
    args = ap.parse_args()
    if args.maps == ["design"]:  # the generated maps the path mechanisms may be tuned on
        from benchmarks.mapgen import names

        args.maps = names("design")
    elif args.maps == ["slaloms"]:  # the slaloms the unblocking moves were designed on
        args.maps = list(SLALOMS)
    if args.repair_stats:
        print("| map | mutants | feasible mutants | mutants with lower cv | first generation it "
              "acts | generations |")
        print("|---|---|---|---|---|---|")
        for m in args.maps:
            st = [repair_stats(m, s, args.n_eval)
                  for s in range(args.seed_start, args.seed_start + args.seeds)]
            mut = sum(x["mutants"] for x in st)
            print(f"| {m} | {mut} | {100 * sum(x['feasible'] for x in st) / max(mut, 1):.1f} % "
                  f"| {100 * sum(x['lower_cv'] for x in st) / max(mut, 1):.1f} % "
                  f"| {np.median([x['first_gen'] or np.nan for x in st]):.0f} "
                  f"| {np.median([x['n_gen'] for x in st]):.0f} |")
        return
    seeds = range(args.seed_start, args.seed_start + args.seeds)
    if args.problems:
        tasks = [(p, row, s, args.n_eval) for s in seeds for p in args.problems
                 for row in args.rows]
        runs = run_logged(run_pymoo, tasks, args.jobs, args.log) if not args.from_log else \
            [json.loads(line) for line in args.log.read_text().splitlines() if line]
        print_pymoo(runs, args.problems, args.rows)
        return
    tasks = [(m, row, s, args.n_eval) for s in seeds
             for m in args.maps for row in args.rows]
    t0 = time.perf_counter()
    if args.from_log:
        runs = [json.loads(line) for line in args.log.read_text().splitlines() if line]
        runs = [r for r in runs if r["map"] in args.maps and r["row"] in args.rows
                and args.seed_start <= r["seed"] < args.seed_start + args.seeds]
    else:
        runs = run_logged(run_one, tasks, args.jobs, args.log)
    if args.against is not None and args.rows[0] != args.against:
        ap.error("--against names the first of --rows")
    table = summarise(runs, args.maps, args.rows, args.against)
    print_table(table, args.against)
    print(f"\n{len(runs)} runs in {time.perf_counter() - t0:.0f} s; reference: "
          f"{table[0]['reference'] if table else '-'}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"table": table}, indent=1))


if __name__ == "__main__":
    main()
