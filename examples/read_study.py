"""Read a study's stored results: the design, every run's indicators, the best run's paths.

    hmobbpso study --out study-out ...        # run (or resume) a study first, or let
    python examples/read_study.py --study study-out [--n-gen 60]

When the folder holds no study yet, a small one is run into it first (HMOBBPSO and NSGA-II
on paper-exp1, three seeds, ``--n-gen`` generations). Everything below reads only files:
``study.json`` (the design, with each map's data) and ``runs/<map>/<run>.json`` (one
checksummed file per run with its front ``F``, decision vectors ``X`` and timing).
Writes ``best_run.png``.
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pymoo_hmobbpso import PathPlanning, Scenario
from pymoo_hmobbpso.plotting import plot_paths
from pymoo_hmobbpso.study import load_run, run_study
from pymoo_hmobbpso.study.report import load_study, reference_points, run_indicators


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", default="study-out", help="study folder (default study-out)")
    parser.add_argument("--n-gen", type=int, default=60,
                        help="generations of the small study run when the folder is empty")
    args = parser.parse_args(argv)
    out = Path(args.study)

    if not (out / "study.json").exists():
        print(f"{out} holds no study; running a small one first")
        run_study(out, maps=["paper-exp1"], algorithms=["hmobbpso", "nsga2"],
                  variants=["rand/1"], runs=3, n_gen=args.n_gen, jobs=1, progress=False)

    # the design and the intact runs (corrupt or missing files are listed, not used)
    data = load_study(out)
    m = data.manifest
    print(f"study {out}: maps {', '.join(m['maps'])}; algorithms {', '.join(m['algorithms'])}; "
          f"variants {', '.join(m['variants']) or '-'}; seeds {m['seeds'][0]}..{m['seeds'][-1]}; "
          f"{m['n_gen']} generations")
    print(f"{len(data.runs)} runs stored, {len(data.missing)} missing, {len(data.corrupt)} corrupt")

    # one file is plain JSON: spec, scenario digest, result and meta
    first = next(iter(data.runs))
    run = load_run(out / first)
    print(f"{first}: spec {run['spec']}, {run['result']['n_front']} paths, "
          f"{run['result']['n_eval']} evaluations, {run['meta']['wall_s']:.2f} s")

    # indicators of every run with one HV reference point per map, as the report uses
    rows = run_indicators(data, reference_points(data))
    groups: dict[tuple, list[float]] = defaultdict(list)
    for r in rows:
        groups[(r["map"], r["algorithm"], r["variant"] or "-")].append(r["hv"])
    print(f"{'map':12s} {'algorithm':10s} {'variant':18s} {'runs':>4s} {'HV mean':>8s} "
          f"{'HV best':>8s}")
    for (map_name, algo, variant), hv in sorted(groups.items()):
        print(f"{map_name:12s} {algo:10s} {variant:18s} {len(hv):4d} {np.mean(hv):8.4f} "
              f"{np.max(hv):8.4f}")

    # the best run's paths, rebuilt from the stored decision vectors and the stored map
    best = max(rows, key=lambda r: r["hv"])
    run = data.runs[best["file"]]
    scenario = Scenario.from_dict(m["maps"][best["map"]]["scenario"])
    problem = PathPlanning(scenario, n_lines=m["n_lines"])
    X, F = np.asarray(run["result"]["X"]), np.asarray(run["result"]["F"])
    if len(X) == 0:
        print("no run found a collision-free path")
        return
    np.testing.assert_allclose(problem.evaluate(X, return_values_of=["F"]), F)  # reproducible
    ax = plot_paths(problem, X, F, title=f"best run: {best['algorithm']} seed {best['seed']} "
                                          f"(HV {best['hv']:.3f})")
    ax.figure.savefig("best_run.png", dpi=100, bbox_inches="tight")
    plt.close(ax.figure)
    print("wrote best_run.png")


if __name__ == "__main__":
    main()
