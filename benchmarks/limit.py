"""How close plan() gets to the physical limit: the true shortest path, and OMPL's paths.

Per map (every built-in map with a path, a slalom of four walls, and the built-in floor plan
when the package has one) and seed: ``plan(scenario, seed)`` with its defaults (no time
limit, so every run repeats exactly), then

- **gap**: the front's shortest path / the true shortest path (``shortest_path``) - 1;
- **wall s / CPU s** of the whole call (``time.perf_counter`` / ``time.process_time``);
- **front**: the number of paths;
- **OMPL dominated**: when ``benchmarks/results/ompl_peer.json`` (from
  ``benchmarks/ompl_peer.py``) exists, the share of its OMPL results on that map (every
  planner, budget and seed: the length and clearance of the run's shortest valid path) for
  which the front has a path at least as short and at least as far from the obstacles;
- **floor plan** (when present): ``--pairs`` random pairs of free points as S and T, every
  path collision-free and the shortest within 2 % of the true shortest path.

    python benchmarks/limit.py                     # 10 seeds, writes results/limit.json / .md
    python benchmarks/limit.py --seeds 2 --maps paper-exp1 slalom
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's package
from pymoo_hmobbpso import Scenario, plan  # noqa: E402
from pymoo_hmobbpso.errors import NoPathError  # noqa: E402
from pymoo_hmobbpso.planners import shortest_path  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
OMPL_PLANNERS = ("RRTstar", "InformedRRTstar", "BITstar", "PRMstar", "RRTstar-clearance")


def slalom() -> Scenario:
    """Four thin walls from alternate sides, sealed against the border: the shortest path
    bends at every wall tip, where the S-T lines (parallel to the walls) rarely are."""
    walls = []
    for k, x in enumerate((20, 40, 60, 80)):
        y0, y1 = (-5, 70) if k % 2 == 0 else (30, 105)
        walls.append([(x - 1, y0), (x + 1, y0), (x + 1, y1), (x - 1, y1)])
    return Scenario((5, 50), (95, 50), walls, name="slalom",
                    description="four walls from alternate sides (benchmarks/limit.py)")


def floor_plan_name() -> str | None:
    """The built-in floor plan's name, if the package ships one (an occupancy grid, not
    always listed among the JSON maps)."""
    for name in ("floor-plan", *[n for n in Scenario.builtin_names() if "floor" in n]):
        try:
            Scenario.builtin(name)
        except ValueError:
            continue
        return name
    return None


def load(name: str) -> Scenario:
    return slalom() if name == "slalom" else Scenario.builtin(name)


def ompl_results(path: Path) -> dict[str, list[tuple[float, float, str]]]:
    """map -> [(length, clearance, planner)] of every valid OMPL run."""
    if not path.exists():
        return {}
    out: dict[str, list] = {}
    for r in json.loads(path.read_text())["records"]:
        if r["contender"] in OMPL_PLANNERS and r.get("n_valid", 0) > 0:
            out.setdefault(r["map"], []).append((r["length"], r["clearance"], r["contender"]))
    return out


def dominated_share(F: np.ndarray, clearance: np.ndarray, peers) -> tuple[float, list]:
    missed = [p for p in peers if not np.any((F[:, 0] <= p[0]) & (clearance >= p[1]))]
    return 1.0 - len(missed) / len(peers), missed


def run_map(name: str, seeds: list[int], peers, log) -> list[dict]:
    sc = load(name)
    true = shortest_path(sc).length
    union = shapely.union_all(sc.effective_polygons)
    recs = []
    for seed in seeds:
        w0, c0 = time.perf_counter(), time.process_time()
        res = plan(sc, seed=seed)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        free = all(not shapely.LineString(W).intersects(union) for W in res.paths)
        rec = {"map": name, "seed": seed, "true": true, "best": res.best_length,
               "gap": res.best_length / true - 1.0, "wall": wall, "cpu": cpu,
               "front": len(res), "collision_free": bool(free), "n_eval": res.n_eval,
               "algorithm": res.algorithm, "st_lines": res.encoding["st"]["n_lines"],
               "auto_lines": res.encoding["st"]["auto_n_lines"],
               "auto_gap": res.encoding["st"]["auto_gap"],
               "route_lines": res.encoding["route"]["n_lines"],
               "max_clearance": float(res.clearance.max())}
        if peers:
            share, missed = dominated_share(res.F, res.clearance, peers)
            rec["ompl_dominated"] = share
            rec["ompl_missed"] = missed
        recs.append(rec)
        log(f"  {name} seed {seed}: gap {100 * rec['gap']:.4f} %, front {len(res)}, "
            f"{wall:.1f} s wall, {cpu:.1f} s CPU"
            + (f", OMPL dominated {100 * rec['ompl_dominated']:.1f} %" if peers else ""))
    return recs


def floor_pairs(name: str, pairs: int, log) -> list[dict]:
    base = Scenario.builtin(name)
    rng = np.random.default_rng(7)
    union = shapely.union_all(base.effective_polygons)
    x0, y0, x1, y1 = base.bounds
    recs = []
    while len(recs) < pairs:
        P = rng.uniform((x0, y0), (x1, y1), size=(2, 2))
        if any(union.distance(shapely.Point(p)) < 0.5 for p in P):
            continue
        data = base.to_dict()
        data["start"], data["target"] = P[0].tolist(), P[1].tolist()
        sc = Scenario.from_dict(data)
        try:
            true = shortest_path(sc).length
        except NoPathError:
            continue
        w0 = time.perf_counter()
        res = plan(sc, seed=1)
        free = all(not shapely.LineString(W).intersects(union) for W in res.paths)
        recs.append({"start": P[0].tolist(), "target": P[1].tolist(), "true": true,
                     "best": res.best_length, "gap": res.best_length / true - 1.0,
                     "collision_free": bool(free), "front": len(res),
                     "wall": time.perf_counter() - w0})
        log(f"  {name} pair {len(recs)}: gap {100 * recs[-1]['gap']:.4f} %")
    return recs


def markdown(recs: list[dict], floor: list[dict], floor_name: str | None, has_ompl: bool) -> str:
    head = ("| map | true shortest | m (auto → used) | median gap | worst gap | front | "
            "median wall s | median CPU s | all collision-free |")
    sep = "|---|---|---|---|---|---|---|---|---|"
    if has_ompl:
        head += " OMPL results dominated (worst seed) |"
        sep += "---|"
    rows = [head, sep]
    for m in dict.fromkeys(r["map"] for r in recs):
        rs = [r for r in recs if r["map"] == m]
        g = [100 * r["gap"] for r in rs]
        row = (f"| {m} | {rs[0]['true']:.4f} | {rs[0]['auto_lines']} → {rs[0]['st_lines']} | "
               f"{np.median(g):.4f} % | {max(g):.4f} % | {int(np.median([r['front'] for r in rs]))}"
               f" | {np.median([r['wall'] for r in rs]):.1f} | "
               f"{np.median([r['cpu'] for r in rs]):.1f} | "
               f"{'yes' if all(r['collision_free'] for r in rs) else 'NO'} |")
        if has_ompl:
            sh = [r["ompl_dominated"] for r in rs if "ompl_dominated" in r]
            row += f" {100 * min(sh):.1f} % |" if sh else " — |"
        rows.append(row)
    n = len({r["seed"] for r in recs})
    out = [f"plan() with its defaults, {n} seeds per map ({recs[0]['algorithm']}); gap = "
           "shortest front path / true shortest path - 1.", "", *rows]
    if floor:
        g = [100 * r["gap"] for r in floor]
        out += ["", f"**{floor_name}**: {len(floor)} random pairs of free points; worst gap "
                f"{max(g):.4f} %, median {np.median(g):.4f} %; all collision-free: "
                f"{'yes' if all(r['collision_free'] for r in floor) else 'NO'}."]
    return "\n".join(out) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=None,
                    help="map names (default: built-in maps with a path, slalom, floor plan)")
    ap.add_argument("--seeds", type=int, default=10, help="seeds 1..SEEDS (default 10)")
    ap.add_argument("--pairs", type=int, default=10, help="floor-plan S/T pairs (default 10)")
    ap.add_argument("--ompl", type=Path, default=RESULTS / "ompl_peer.json",
                    help="OMPL results of benchmarks/ompl_peer.py (used when it exists)")
    ap.add_argument("--json", type=Path, default=RESULTS / "limit.json")
    ap.add_argument("--md", type=Path, default=RESULTS / "limit.md")
    a = ap.parse_args(argv)
    floor = floor_plan_name()
    maps = a.maps or [*Scenario.builtin_names(), "slalom", *([floor] if floor else [])]
    seeds = list(range(1, a.seeds + 1))
    peers = ompl_results(a.ompl)
    recs = []

    def log(msg: str) -> None:
        print(msg, flush=True)

    for m in maps:
        try:
            shortest_path(load(m))
        except NoPathError:
            log(f"{m}: skipped, S and T are not connected")
            continue
        recs += run_map(m, seeds, peers.get(m), log)
    floor_recs = floor_pairs(floor, a.pairs, log) if floor and a.pairs else []
    a.json.parent.mkdir(parents=True, exist_ok=True)
    meta = {"seeds": seeds, "ompl_file": str(a.ompl) if peers else None,
            "python": sys.version.split()[0], "machine": platform.machine(),
            "cpus": os.cpu_count(), "floor_plan": floor}
    a.json.write_text(json.dumps({"meta": meta, "records": recs, "floor_plan": floor_recs},
                                 indent=1) + "\n")
    table = markdown(recs, floor_recs, floor, bool(peers))
    a.md.write_text(table)
    print(table)


if __name__ == "__main__":
    main()
