"""HMOBBPSO2 against NSGA-II and the paper's HMOBBPSO at equal evaluations.

Everyone gets ``("n_eval", 10000)`` (local moves and repairs included) and N = 50; the same
seeds; two-sided Wilcoxon rank-sum tests at 5 % of HMOBBPSO2 against NSGA-II.

Parts (``--part``):

- ``maps``: the built-in maps, unseeded (HMOBBPSO, NSGA-II, HMOBBPSO2) and planner-seeded
  (NSGA-II and HMOBBPSO2 with ``PlannerSampling``): HV ratio to the map's reference front
  (``benchmarks/reference.py``; provisional until ``PathPlanning.pareto_front`` exists,
  then united with every front measured here), best-length gap to the encoded optimum,
  collision-free runs, wall time per run, and for HMOBBPSO2 the wall time over the time
  spent inside the problem's evaluations (the compiled kernel);
- ``heldout``: the same unseeded comparison on a generated family of
  ``benchmarks/mapgen.py`` (``--family``: ``heldout``, never used while designing, the
  default; ``design``, the maps the path mechanisms were tuned on; ``seen``, the first
  family, whose results were seen while designing);
- ``pymoo``: the 16 pymoo problems whose Pareto front pymoo 0.6.2 computes offline,
  median IGD of the feasible final set (a run with none counts as infinite).

    python benchmarks/compare.py --part maps --seeds 30 --jobs 2 \
        --log benchmarks/results/compare-maps.jsonl --json benchmarks/results/compare-maps.json
    python benchmarks/compare.py --part heldout --family heldout --seeds 10 --jobs 2
    python benchmarks/compare.py --part pymoo --seeds 10 --jobs 2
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
from benchmarks.reference import (  # noqa: E402
    MAPS,
    Reference,
    feasible_front,
    length_gap,
    planner_reference,
    run_logged,
)

PYMOO_PROBLEMS = ("zdt1", "zdt2", "zdt3", "zdt6", "mw1", "mw2", "mw3", "mw4", "mw6", "mw8",
                  "mw12", "bnh", "srn", "c1dtlz1", "c2dtlz2", "c3dtlz4")
ALGOS_MAPS = ("hmobbpso", "nsga2", "hmobbpso2", "nsga2+planner", "hmobbpso2+planner")
ALGOS_SHORT = ("nsga2", "hmobbpso2")
LABELS = {"hmobbpso": "HMOBBPSO (paper)", "nsga2": "NSGA-II", "hmobbpso2": "HMOBBPSO2",
          "nsga2+planner": "NSGA-II + planner", "hmobbpso2+planner": "HMOBBPSO2 + planner"}


def make(algo: str):
    from pymoo.algorithms.moo.nsga2 import NSGA2

    from pymoo_hmobbpso.planners import PlannerSampling
    from pymoo_hmobbpso.swarm.algorithms import HMOBBPSO
    from pymoo_hmobbpso.swarm.hmobbpso2 import HMOBBPSO2

    return {
        "hmobbpso": lambda: HMOBBPSO(pop_size=50),
        "nsga2": lambda: NSGA2(pop_size=50),
        "hmobbpso2": lambda: HMOBBPSO2(pop_size=50),
        "nsga2+planner": lambda: NSGA2(pop_size=50, sampling=PlannerSampling()),
        "hmobbpso2+planner": lambda: HMOBBPSO2(pop_size=50, sampling="planner"),
    }[algo]()


class _Timed:
    """Wraps a problem's ``_evaluate`` to add up the time spent in it (wall and CPU)."""

    def __init__(self, problem):
        self.seconds = self.cpu = 0.0
        inner = problem._evaluate

        def timed(x, out, *args, **kwargs):
            t, c = time.perf_counter(), time.process_time()
            inner(x, out, *args, **kwargs)
            self.seconds += time.perf_counter() - t
            self.cpu += time.process_time() - c

        problem._evaluate = timed


def _problem(kind: str, name: str):
    if kind == "pymoo":
        from pymoo.problems import get_problem

        return get_problem(name)
    from pymoo_hmobbpso.problem import PathPlanning
    from pymoo_hmobbpso.scenario import Scenario

    if kind == "heldout":
        from benchmarks.mapgen import from_name

        return PathPlanning(from_name(name))
    return PathPlanning(Scenario.builtin(name))


def run_one(task):
    from pymoo.optimize import minimize

    kind, name, algo, seed, n_eval = task
    problem = _problem(kind, name)
    algorithm = make(algo)
    timer = _Timed(problem)
    t, c = time.perf_counter(), time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, algorithm, ("n_eval", n_eval), seed=seed)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    out = {"kind": kind, "name": name, "algo": algo, "seed": seed, "wall": wall, "cpu": cpu,
           "kernel": timer.seconds, "kernel_cpu": timer.cpu,
           "n_eval": int(res.algorithm.evaluator.n_eval)}
    if kind == "pymoo":
        from pymoo.indicators.igd import IGD

        F = np.zeros((0, problem.n_obj)) if res.F is None else np.atleast_2d(res.F)
        feas = np.ones(len(F), dtype=bool) if res.CV is None else \
            np.atleast_2d(res.CV)[:, 0] <= 0
        F = F[feas]
        out["igd"] = float(IGD(problem.pareto_front())(F)) if len(F) else float("inf")
        out["size"] = len(F)
    else:
        out["F"] = feasible_front(problem, res.X).tolist()
    return out


def _p(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if np.allclose(a, a[0]) and np.allclose(b, a[0]):
        return 1.0
    return float(ranksums(a, b).pvalue)


def summarise_maps(runs, kind):
    names = sorted({r["name"] for r in runs}, key=lambda n: (n not in MAPS, n))
    rows = []
    for name in names:
        problem = _problem(kind, name)
        ref = Reference(name, problem) if kind == "maps" else planner_reference(name, problem)
        these = [r for r in runs if r["name"] == name]
        for r in these:
            ref.add(np.asarray(r["F"]).reshape(-1, 3))
        from pymoo_hmobbpso.planners import shortest_encoded_path

        opt = shortest_encoded_path(problem).length
        hv = {}
        for algo in dict.fromkeys(r["algo"] for r in these):
            rs = sorted((r for r in these if r["algo"] == algo), key=lambda r: r["seed"])
            Fs = [np.asarray(r["F"]).reshape(-1, 3) for r in rs]
            hv[algo] = [ref.hv_ratio(F) for F in Fs]
            gaps = [length_gap(F, opt) for F in Fs if len(F)]
            rows.append({
                "map": name, "algo": algo, "n": len(rs), "reference": ref.label,
                "feasible": sum(len(F) > 0 for F in Fs),
                "hv": float(np.median(hv[algo])),
                "gap": float(np.median(gaps)) if gaps else float("nan"),
                "gap_worst": float(np.max(gaps)) if gaps else float("nan"),
                "size": float(np.median([len(F) for F in Fs])),
                "wall": float(np.median([r["wall"] for r in rs])),
                "cpu": float(np.median([r["cpu"] for r in rs])),
                "kernel": float(np.median([r["kernel"] for r in rs])),
                "over_kernel": float(np.median([r["wall"] / max(r["kernel"], 1e-9)
                                                for r in rs])),
                "n_eval": float(np.median([r["n_eval"] for r in rs])),
            })
        for row in rows:
            if row["map"] != name:
                continue
            base = "nsga2+planner" if row["algo"].endswith("+planner") else "nsga2"
            if row["algo"].startswith("hmobbpso2") and base in hv:
                row["p_vs_nsga2"] = _p(hv[row["algo"]], hv[base])
                row["wall_vs_nsga2"] = row["wall"] / next(
                    x["wall"] for x in rows if x["map"] == name and x["algo"] == base)
    return rows


def print_maps(rows):
    print("| map | algorithm | collision-free | HV ratio median | p vs NSGA-II | length gap "
          "median | worst | front size | s/run | HMOBBPSO2 s / NSGA-II s | wall / kernel |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        p = f"{r['p_vs_nsga2']:.2g}" if "p_vs_nsga2" in r else ""
        w = f"{r['wall_vs_nsga2']:.2f}" if "wall_vs_nsga2" in r else ""
        k = f"{r['over_kernel']:.1f}" if r["algo"].startswith("hmobbpso2") else ""
        print(f"| {r['map']} | {LABELS[r['algo']]} | {r['feasible']}/{r['n']} | {r['hv']:.4f} "
              f"| {p} | {100 * r['gap']:.2f} % | {100 * r['gap_worst']:.2f} % "
              f"| {r['size']:.0f} | {r['wall']:.2f} | {w} | {k} |")


def summarise_pymoo(runs):
    rows = []
    for name in PYMOO_PROBLEMS:
        these = [r for r in runs if r["name"] == name]
        # only the seeds every algorithm finished (a stopped run leaves them unequal)
        both = set.intersection(*({r["seed"] for r in these if r["algo"] == a}
                                  for a in ALGOS_SHORT))
        these = [r for r in these if r["seed"] in both]
        if not these:
            continue
        igd = {a: [r["igd"] for r in sorted(these, key=lambda r: r["seed"]) if r["algo"] == a]
               for a in ALGOS_SHORT}
        med = {a: float(np.median(v)) for a, v in igd.items()}
        rows.append({
            "problem": name, "igd_nsga2": med["nsga2"], "igd_hmobbpso2": med["hmobbpso2"],
            "ratio": med["hmobbpso2"] / med["nsga2"] if med["nsga2"] > 0 else float("nan"),
            "p": _p(igd["hmobbpso2"], igd["nsga2"]),
            "feasible_hmobbpso2": int(np.isfinite(igd["hmobbpso2"]).sum()),
            "feasible_nsga2": int(np.isfinite(igd["nsga2"]).sum()),
            "wall_ratio": float(np.median([r["wall"] for r in these if r["algo"] == "hmobbpso2"])
                                / np.median([r["wall"] for r in these if r["algo"] == "nsga2"])),
            "n": len(igd["nsga2"]),
        })
    return rows


def print_pymoo(rows):
    print("| problem | IGD NSGA-II | IGD HMOBBPSO2 | ratio | p | runs with a feasible set "
          "(NSGA-II / HMOBBPSO2) | wall ratio |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['problem']} | {r['igd_nsga2']:.4g} | {r['igd_hmobbpso2']:.4g} "
              f"| {r['ratio']:.2f} | {r['p']:.2g} | {r['feasible_nsga2']}/{r['n']} / "
              f"{r['feasible_hmobbpso2']}/{r['n']} | {r['wall_ratio']:.2f} |")


#: HMOBBPSO2's parts timed by ``--part timing``: (column, module, attribute); the path
#: moves include the balanced descents and the evened turns
PARTS = (("path moves", "pymoo_hmobbpso.swarm.hmobbpso2", "path_moves"),
         ("balanced descents", "pymoo_hmobbpso.swarm.pathmoves", "balanced_descents"),
         ("evened turns", "pymoo_hmobbpso.swarm.pathmoves", "evened_turns"),
         ("archives", "pymoo_hmobbpso.swarm.hmobbpso2", "HMOBBPSO2._update_archives"))


class _Parts:
    """CPU seconds inside the functions of :data:`PARTS` while in the ``with`` block (each
    wrapped, then restored; the runs are otherwise unchanged)."""

    def __enter__(self):
        import importlib

        self.cpu = {name: 0.0 for name, _, _ in PARTS}
        self._undo = []
        for name, module, attr in PARTS:
            owner = importlib.import_module(module)
            *path, leaf = attr.split(".")
            for a in path:
                owner = getattr(owner, a)
            inner = getattr(owner, leaf)
            setattr(owner, leaf, self._timed(name, inner))
            self._undo.append((owner, leaf, inner))
        return self

    def _timed(self, name, inner):
        def timed(*args, **kwargs):
            c = time.process_time()
            try:
                return inner(*args, **kwargs)
            finally:
                self.cpu[name] += time.process_time() - c
        return timed

    def __exit__(self, *exc):
        for owner, leaf, inner in reversed(self._undo):
            setattr(owner, leaf, inner)


def timing(names, seeds, n_eval):
    """CPU seconds per run (one process, interleaved) and the share inside the evaluations;
    then where HMOBBPSO2's time goes (the same runs again, with its parts timed)."""
    print("| map | algorithm | CPU s/run | CPU s in the evaluations | ratio | CPU / NSGA-II's |")
    print("|---|---|---|---|---|---|")
    for name in names:
        res = {a: [run_one(("maps", name, a, s, n_eval)) for s in range(1, seeds + 1)]
               for a in ("nsga2", "hmobbpso", "hmobbpso2")}
        base = np.median([r["cpu"] for r in res["nsga2"]])
        for a, rs in res.items():
            cpu = np.median([r["cpu"] for r in rs])
            k = np.median([r["kernel_cpu"] for r in rs])
            print(f"| {name} | {LABELS[a]} | {cpu:.3f} | {k:.3f} | {cpu / k:.1f} "
                  f"| {cpu / base:.2f} |", flush=True)
    cols = [name for name, _, _ in PARTS]
    print("\nHMOBBPSO2, CPU s per run (mean of the seeds; the path moves include the "
          "balanced descents and the evened turns):\n")
    print("| map | run | evaluations | " + " | ".join(cols) + " | the rest |")
    print("|---|" + "---|" * (len(cols) + 3))
    for name in names:
        total, kernel, parts = 0.0, 0.0, dict.fromkeys(cols, 0.0)
        for s in range(1, seeds + 1):
            with _Parts() as timer:
                r = run_one(("maps", name, "hmobbpso2", s, n_eval))
            total += r["cpu"] / seeds
            kernel += r["kernel_cpu"] / seeds
            for c in cols:
                parts[c] += timer.cpu[c] / seeds
        # the evaluations happen outside the moves and the archives (after the moves)
        rest = total - kernel - parts["path moves"] - parts["archives"]
        print(f"| {name} | {total:.3f} | {kernel:.3f} | "
              + " | ".join(f"{parts[c]:.3f}" for c in cols) + f" | {rest:.3f} |",
              flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("maps", "heldout", "pymoo", "timing"), default="maps")
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--n-eval", type=int, default=10000)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--names", nargs="+")
    ap.add_argument("--family", choices=("seen", "design", "heldout", "fresh"),
                    default="heldout",
                    help="--part heldout: the generated family (benchmarks/mapgen.py)")
    ap.add_argument("--algos", nargs="+", choices=ALGOS_MAPS)
    ap.add_argument("--seed-start", type=int, default=1)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--log", type=Path, help="append every run here as it ends (JSON lines)")
    ap.add_argument("--from-log", action="store_true", help="summarise --log, run nothing")
    args = ap.parse_args()
    if args.part == "timing":
        timing(args.names or list(MAPS), args.seeds, args.n_eval)
        return
    if args.part == "maps":
        names, algos = args.names or list(MAPS) + ["walled-off"], ALGOS_MAPS
    elif args.part == "heldout":
        from benchmarks.mapgen import names as family_names

        names = args.names or family_names(args.family)
        algos = ALGOS_SHORT
    else:
        names, algos = args.names or list(PYMOO_PROBLEMS), ALGOS_SHORT
    algos = args.algos or algos
    # interleaved seed by seed, so that load on the machine hits every algorithm alike
    seeds = range(args.seed_start, args.seed_start + args.seeds)
    tasks = [(args.part, n, a, s, args.n_eval) for s in seeds
             for n in names for a in algos]
    t0 = time.perf_counter()
    if args.from_log:
        runs = [json.loads(line) for line in args.log.read_text().splitlines() if line]
        runs = list({(r["kind"], r["name"], r["algo"], r["seed"]): r for r in runs}.values())
        runs = [r for r in runs if r["kind"] == args.part and r["name"] in names
                and r["seed"] < args.seed_start + args.seeds]
    else:
        runs = run_logged(run_one, tasks, args.jobs, args.log)
    if args.part == "pymoo":
        rows = summarise_pymoo(runs)
        print_pymoo(rows)
    else:
        feasible = [r for r in runs if r["name"] != "walled-off"]
        rows = summarise_maps(feasible, args.part)
        print_maps(rows)
        walled = [r for r in runs if r["name"] == "walled-off"]
        for a in algos:
            w = [r for r in walled if r["algo"] == a]
            if w:
                print(f"walled-off {LABELS[a]}: {sum(len(r['F']) > 0 for r in w)}/{len(w)} "
                      "runs report a path (none exists)")
    print(f"\n{len(runs)} runs in {time.perf_counter() - t0:.0f} s")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"rows": rows}, indent=1))


if __name__ == "__main__":
    main()
