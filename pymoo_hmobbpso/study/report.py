"""The paper's tables and figures (section V) from the runs a study stored.

``make_report(out)`` reads ``out/study.json`` and the run files and writes::

    out/report.md                      ties everything together
    out/tables/runs.csv                one row per run: HV, SP, SP_n, front size, time
    out/tables/reference-points.csv    the HV normalisation and reference point of each map
    out/tables/hv-sp-<map>-<variant>.{md,csv}    Tables 2-4 / 6-8
    out/tables/coverage-<map>.{md,csv}           Tables 5 / 9 (best runs and all pairs)
    out/figures/paths-<map>-<variant>.png        Figs 3-8: the best run's paths per algorithm
    out/figures/front-<map>-<variant>.png        Fig 9: the best run's 3-D front per algorithm
    out/figures/hv-box-<map>.png                 HV of all runs per variant and algorithm

Hypervolume S(M, r): one normalisation and one reference point per map, shared by every
algorithm, variant and run: objectives are mapped to [0, 1] by the ideal and nadir of the
union of all final fronts of that map, and r = (1.1, 1.1, 1.1) in normalised units; pymoo's
``HV`` computes the volume. A run without a feasible path has S = 0.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pymoo_hmobbpso.errors import ReportError, StudyError
from pymoo_hmobbpso.indicators import Coverage, Spacing, normalised_hv
from pymoo_hmobbpso.problem import OBJECTIVES
from pymoo_hmobbpso.progress import clock as _clock
from pymoo_hmobbpso.registry import ALGORITHMS, DISPLAY_NAMES, VARIANTS
from pymoo_hmobbpso.study.design import RunSpec, problem_of, variant_slug
from pymoo_hmobbpso.study.store import inside, load_manifest, load_run, real_folder, write_atomic

__all__ = ["make_report", "load_study", "reference_points", "run_indicators", "hv_table",
           "coverage_table", "compare_hv", "StudyData", "ReportError", "REF", "ALPHA"]

#: The reference point in normalised objectives.
REF = 1.1
#: Significance level of the rank-sum test.
ALPHA = 0.05
REFERENCE = "hmobbpso"
#: The paper's S(M, r) and SP table of each (map, variant).
PAPER_TABLES = {("paper-exp1", "rand/1"): 2, ("paper-exp1", "rand/2"): 3,
                ("paper-exp1", "current-to-best/1"): 4,
                ("paper-exp2", "rand/1"): 6, ("paper-exp2", "rand/2"): 7,
                ("paper-exp2", "current-to-best/1"): 8}
#: The paper's C-metric table of each map.
PAPER_C_TABLES = {"paper-exp1": 5, "paper-exp2": 9}



# --------------------------------------------------------------------------- loading
@dataclass
class StudyData:
    """A study's manifest and the runs found intact (keyed by run file path).

    ``missing`` lists absent runs and runs of another map version or design; ``corrupt``
    the files that cannot be used, with the reason of each in ``problems``.
    """

    out: Path
    manifest: dict[str, Any]
    runs: dict[str, dict[str, Any]] = field(default_factory=dict)
    missing: list[str] = field(default_factory=list)
    corrupt: list[str] = field(default_factory=list)
    problems: dict[str, str] = field(default_factory=dict)

    def runs_of(self, map_name: str, algorithm: str | None = None,
                variant: str | None | bool = False) -> list[dict[str, Any]]:
        """Runs of a map (and algorithm, and variant unless ``variant`` is False), by seed."""
        out = [r for r in self.runs.values() if r["spec"]["map"] == map_name
               and (algorithm is None or r["spec"]["algorithm"] == algorithm)
               and (variant is False or r["spec"]["variant"] == variant)]
        return sorted(out, key=lambda r: r["spec"]["seed"])


def _load_listed(data: StudyData, rel: str) -> None:
    """Read one run file listed in study.json into ``data`` (or list it as missing/corrupt)."""
    try:
        run = load_run(inside(data.out, rel, str(data.out / "study.json")))
    except FileNotFoundError:
        data.missing.append(rel)
        return
    except StudyError as exc:  # CorruptRunFile included: the file is named in the message
        data.corrupt.append(rel)
        data.problems[rel] = str(exc)
        return
    digest = data.manifest["maps"].get(run["spec"]["map"], {}).get("sha256")
    if run["scenario"]["sha256"] != digest or RunSpec(**run["spec"]).relpath != rel:
        data.missing.append(rel)  # a run of another version of the map or design
        return
    data.runs[rel] = run


def load_study(out: str | Path) -> StudyData:
    """Read the manifest and every run file it lists; bad files are listed, not used.

    Raises :class:`ReportError` if ``study.json`` is missing or invalid, or no run is usable.
    """
    out = Path(out)
    try:
        manifest = load_manifest(out)
    except StudyError as exc:
        raise ReportError(str(exc)) from None
    data = StudyData(out=out, manifest=manifest)
    for rel in manifest["runs"]:
        _load_listed(data, rel)
    if not data.runs:
        raise ReportError(f"{out}: no finished runs to report "
                          f"({len(data.missing)} missing, {len(data.corrupt)} corrupt)")
    return data


def _front(run: dict[str, Any]) -> np.ndarray:
    F = np.asarray(run["result"]["F"], dtype=float)
    return F.reshape(-1, 3) if F.size else np.empty((0, 3))


# --------------------------------------------------------------------------- indicators
def reference_points(data: StudyData) -> dict[str, dict[str, Any]]:
    """Per map: ideal and nadir of the union of all stored fronts, r normalised and raw."""
    refs: dict[str, dict[str, Any]] = {}
    for name in data.manifest["maps"]:
        fronts = [_front(r) for r in data.runs_of(name)]
        union = np.concatenate(fronts) if fronts else np.empty((0, 3))
        if len(union) == 0:
            refs[name] = {"ideal": None, "nadir": None, "ref_normalised": [REF] * 3,
                          "ref": None, "n_points": 0}
            continue
        ideal, nadir = union.min(axis=0), union.max(axis=0)
        refs[name] = {"ideal": ideal.tolist(), "nadir": nadir.tolist(),
                      "ref_normalised": [REF] * 3,
                      "ref": (ideal + REF * (nadir - ideal)).tolist(),
                      "n_points": int(len(union))}
    return refs


def _row(run: dict[str, Any], rel: str, ref: dict[str, Any]) -> dict[str, Any]:
    s, F = run["spec"], _front(run)
    n = len(F)
    scaled = ref["ideal"] is not None and n >= 2
    return {
        "map": s["map"], "algorithm": s["algorithm"], "variant": s["variant"],
        "F": s["F"], "seed": s["seed"], "n_front": n,
        "hv": normalised_hv(F, ref["ideal"], ref["nadir"], REF) if n else 0.0,
        "sp": Spacing()(F) if n >= 2 else math.nan,
        "sp_norm": Spacing(zero_to_one=True, ideal=ref["ideal"], nadir=ref["nadir"])(F)
        if scaled else math.nan,
        "n_eval": run["result"]["n_eval"], "wall_s": run["meta"]["wall_s"],
        "cpu_s": run["meta"]["cpu_s"], "file": rel,
    }


def run_indicators(data: StudyData, refs: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per run: its spec, front size, HV, SP (raw), SP_n (normalised), time."""
    return [_row(data.runs[rel], rel, refs[data.runs[rel]["spec"]["map"]])
            for rel in data.manifest["runs"] if rel in data.runs]


def compare_hv(x: Sequence[float], ref: Sequence[float], alpha: float = ALPHA
               ) -> tuple[float, str]:
    """Wilcoxon rank-sum (Mann-Whitney U, two-sided) of HV samples ``x`` against ``ref``.

    Returns (p, mark): '+' x is significantly larger (better), '−' significantly smaller,
    '≈' no significant difference at level ``alpha``.
    """
    from scipy.stats import mannwhitneyu

    x, ref = np.asarray(x, dtype=float), np.asarray(ref, dtype=float)
    if len(x) == 0 or len(ref) == 0:
        return math.nan, ""
    if np.ptp(np.concatenate([x, ref])) == 0:  # all equal: no evidence of a difference
        return 1.0, "≈"
    res = mannwhitneyu(x, ref, alternative="two-sided")
    p = float(res.pvalue)
    if p >= alpha:
        return p, "≈"
    return p, "+" if res.statistic > len(x) * len(ref) / 2 else "−"


def _algorithms(data: StudyData) -> list[str]:
    chosen = data.manifest["algorithms"]
    return [a for a in ALGORITHMS if a in chosen]


def _variants(data: StudyData) -> list[str]:
    chosen = data.manifest["variants"] or []
    return [v for v in VARIANTS if v in chosen]


def _runs_for(rows: list[dict[str, Any]], name: str, algo: str, variant: str | None
              ) -> list[dict[str, Any]]:
    """Rows of one algorithm on a map; NSGA-II (no variant) serves every variant."""
    return [r for r in rows if r["map"] == name and r["algorithm"] == algo
            and (r["variant"] is None or r["variant"] == variant)]


def _present(data: StudyData, rows: list[dict[str, Any]], name: str, variant: str | None
             ) -> list[str]:
    """The algorithms with runs on the map under the variant, in the tables' order."""
    return [a for a in _algorithms(data) if _runs_for(rows, name, a, variant)]


def _best(rows: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The run with maximal HV (the lowest seed among equals), or None."""
    if not rows:
        return None
    return max(rows, key=lambda r: (r["hv"], -r["seed"]))


def hv_table(rows: list[dict[str, Any]], data: StudyData, name: str, variant: str | None
             ) -> list[dict[str, Any]]:
    """Table 2-4 / 6-8 layout for one map and variant: one dict per algorithm."""
    ref_rows = _runs_for(rows, name, REFERENCE, variant)
    table = []
    for algo in _algorithms(data):
        rs = _runs_for(rows, name, algo, variant)
        if not rs:
            continue
        hv = np.array([r["hv"] for r in rs])
        best = _best(rs)
        sp_ok = [r["sp_norm"] for r in rs if not math.isnan(r["sp_norm"])]
        if algo == REFERENCE or not ref_rows:
            p, mark = math.nan, ""
        else:
            p, mark = compare_hv(hv, [r["hv"] for r in ref_rows])
        table.append({
            "algorithm": DISPLAY_NAMES[algo], "runs": len(rs),
            "feasible_runs": int(sum(r["n_front"] > 0 for r in rs)),
            "hv_max": float(hv.max()), "hv_min": float(hv.min()), "hv_mean": float(hv.mean()),
            "hv_std": float(hv.std(ddof=1)) if len(hv) > 1 else 0.0,
            "p_vs_hmobbpso": p, "mark": mark,
            "best_seed": best["seed"], "best_n_front": best["n_front"],
            "sp_best": best["sp"], "sp_norm_best": best["sp_norm"],
            "sp_norm_mean": float(np.mean(sp_ok)) if sp_ok else math.nan,
            "wall_s_mean": float(np.mean([r["wall_s"] for r in rs])),
        })
    return table


def coverage_table(rows: list[dict[str, Any]], data: StudyData, name: str
                   ) -> list[dict[str, Any]]:
    """Tables 5 / 9: C(HMOBBPSO, X) and C(X, HMOBBPSO) per variant, best runs and all pairs.

    "best": between the runs of maximal HV, as the paper does. "mean": over all pairs of
    runs (seeds i, j) whose second set is not empty; "n/a" when there is none.
    """
    fronts = {r["file"]: _front(data.runs[r["file"]]) for r in rows if r["map"] == name}
    table = []
    for algo in _algorithms(data):
        if algo == REFERENCE:
            continue
        for a, b in ((REFERENCE, algo), (algo, REFERENCE)):
            entry: dict[str, Any] = {"pair": f"C({DISPLAY_NAMES[a]}, {DISPLAY_NAMES[b]})"}
            for variant in _variants(data):
                ra, rb = _runs_for(rows, name, a, variant), _runs_for(rows, name, b, variant)
                if not ra or not rb:
                    entry[variant] = {"best": math.nan, "mean": math.nan, "pairs": 0}
                    continue
                ba, bb = _best(ra), _best(rb)
                FB = fronts[bb["file"]]
                best = Coverage(FB)(fronts[ba["file"]]) if len(FB) else math.nan
                vals = [Coverage(fronts[y["file"]])(fronts[x["file"]])
                        for x in ra for y in rb if len(fronts[y["file"]])]
                entry[variant] = {"best": best, "mean": float(np.mean(vals)) if vals else math.nan,
                                  "pairs": len(vals)}
            table.append(entry)
    return table


# --------------------------------------------------------------------------- formatting
def _fmt(x: Any, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    if isinstance(x, float):
        return f"{x:.{digits}f}"
    return str(x)


def _md(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    head = "| " + " | ".join(headers) + " |"
    rule = "|" + "|".join("---" if i == 0 else "---:" for i in range(len(headers))) + "|"
    body = ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join([head, rule, *body]) + "\n"


def _csv(path: Path, headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow(headers)
    for r in rows:
        w.writerow(["" if (isinstance(c, float) and math.isnan(c)) or c is None
                    else repr(c) if isinstance(c, float) else c for c in r])
    write_atomic(path, buf.getvalue())


def _save(fig: Any, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    write_atomic(path, buf.getvalue())


HV_HEADERS = ("Algorithm", "Maximum S(M,r)", "Minimum S(M,r)", "Average S(M,r)", "Std",
              "vs HMOBBPSO", "SP (best run)", "SP_n (best run)", "mean SP_n", "feasible runs")


def _hv_rows_md(table: list[dict[str, Any]]) -> list[list[str]]:
    out = []
    for t in table:
        mark = t["mark"] and f"{t['mark']} (p={t['p_vs_hmobbpso']:.2g})"
        out.append([t["algorithm"], _fmt(t["hv_max"]), _fmt(t["hv_min"]), _fmt(t["hv_mean"]),
                    _fmt(t["hv_std"]), mark or ("—" if t["algorithm"] == "HMOBBPSO" else ""),
                    _fmt(t["sp_best"]), _fmt(t["sp_norm_best"]), _fmt(t["sp_norm_mean"]),
                    f"{t['feasible_runs']}/{t['runs']}"])
    return out


HV_CSV = ("algorithm", "runs", "feasible_runs", "hv_max", "hv_min", "hv_mean", "hv_std",
          "p_vs_hmobbpso", "mark", "best_seed", "best_n_front", "sp_best", "sp_norm_best",
          "sp_norm_mean", "wall_s_mean")


# --------------------------------------------------------------------------- figures
def _grid(k: int) -> tuple[int, int]:
    ncols = 2 if k <= 4 else 3
    return math.ceil(k / ncols), ncols


def _figure_paths(data: StudyData, rows: list[dict[str, Any]], name: str,
                  variant: str | None, path: Path) -> None:
    from matplotlib.figure import Figure

    from pymoo_hmobbpso.plotting import plot_paths

    problem = problem_of(data.manifest["maps"][name]["scenario"], data.manifest["n_lines"])
    algos = _present(data, rows, name, variant)
    nr, nc = _grid(len(algos))
    fig = Figure(figsize=(4.6 * nc, 4.4 * nr))
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.07, top=0.92, wspace=0.25, hspace=0.25)
    for k, algo in enumerate(algos):
        ax = fig.add_subplot(nr, nc, k + 1)
        best = _best(_runs_for(rows, name, algo, variant))
        X = np.asarray(data.runs[best["file"]]["result"]["X"], dtype=float)
        title = (f"({chr(97 + k)}) {DISPLAY_NAMES[algo]}: seed {best['seed']}, "
                 f"S={best['hv']:.3f}, {best['n_front']} paths")
        plot_paths(problem, X if len(X) else None, color_by=None, ax=ax, title=title)
        ax.title.set_fontsize(9)
    what = f"DE/{variant}" if variant else "no DE variant"
    fig.suptitle(f"{name}: paths of the run with maximal S(M, r), {what}")
    _save(fig, path)


def _figure_fronts(data: StudyData, rows: list[dict[str, Any]], name: str,
                   variant: str | None, path: Path) -> None:
    from matplotlib.figure import Figure

    from pymoo_hmobbpso.plotting import plot_front

    algos = _present(data, rows, name, variant)
    bests = [_best(_runs_for(rows, name, a, variant)) for a in algos]
    fronts = [_front(data.runs[b["file"]]) for b in bests]
    shown = np.concatenate(fronts)
    nr, nc = _grid(len(algos))
    fig = Figure(figsize=(4.6 * nc, 4.2 * nr))
    fig.subplots_adjust(left=0.02, right=0.95, bottom=0.04, top=0.92, wspace=0.15, hspace=0.2)
    for k, (algo, best, F) in enumerate(zip(algos, bests, fronts, strict=True)):
        ax = fig.add_subplot(nr, nc, k + 1, projection="3d")
        plot_front(F, ax=ax, title=f"({chr(97 + k)}) {DISPLAY_NAMES[algo]}: seed {best['seed']}")
        ax.title.set_fontsize(9)
        if len(shown):  # the same axes in every panel
            lo, hi = shown.min(axis=0), shown.max(axis=0)
            pad = 0.04 * np.maximum(hi - lo, 1e-9)
            for setter, a, b in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), lo - pad, hi + pad,
                                    strict=True):
                setter(a, b)
    what = f"DE/{variant}" if variant else "no DE variant"
    fig.suptitle(f"{name}: feasible archive of the run with maximal S(M, r), {what}")
    _save(fig, path)


def _figure_box(data: StudyData, rows: list[dict[str, Any]], name: str, path: Path) -> None:
    from matplotlib.figure import Figure

    variants = _variants(data) or [None]
    fig = Figure(figsize=(1.2 + 3.8 * len(variants), 3.8))
    fig.subplots_adjust(left=0.9 / (1.2 + 3.8 * len(variants)), right=0.98, bottom=0.22,
                        top=0.86, wspace=0.08)
    axes = fig.subplots(1, len(variants), sharey=True, squeeze=False)[0]
    for ax, variant in zip(axes, variants, strict=True):
        algos = _present(data, rows, name, variant)
        samples = [[r["hv"] for r in _runs_for(rows, name, a, variant)] for a in algos]
        ax.boxplot(samples)
        jitter = np.random.default_rng(0)  # fixed: the figure is a function of the runs
        for k, ys in enumerate(samples):
            ax.plot(k + 1 + jitter.uniform(-0.12, 0.12, len(ys)), ys, ls="none", marker=".",
                    ms=3, color="#2c7fb8", alpha=0.6)
        ax.set_xticks(range(1, len(algos) + 1), [DISPLAY_NAMES[a] for a in algos],
                      rotation=30, fontsize=8)
        ax.set_title(f"DE/{variant}" if variant else name, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("S(M, r), normalised objectives, r = 1.1")
    fig.suptitle(f"{name}: hypervolume of every run")
    _save(fig, path)


# --------------------------------------------------------------------------- the report
def _write_run_tables(tdir: Path, rows: list[dict[str, Any]],
                      refs: dict[str, dict[str, Any]]) -> None:
    """``runs.csv`` and ``reference-points.{csv,json}``."""
    run_cols = ("map", "algorithm", "variant", "F", "seed", "n_front", "hv", "sp", "sp_norm",
                "n_eval", "wall_s", "cpu_s", "file")
    _csv(tdir / "runs.csv", run_cols, [[r[c] for c in run_cols] for r in rows])
    ref_rows = [[n, *(r["ideal"] or [None] * 3), *(r["nadir"] or [None] * 3),
                 *(r["ref"] or [None] * 3), REF, r["n_points"]] for n, r in refs.items()]
    _csv(tdir / "reference-points.csv",
         ["map", *[f"ideal_{o}" for o in OBJECTIVES], *[f"nadir_{o}" for o in OBJECTIVES],
          *[f"ref_{o}" for o in OBJECTIVES], "ref_normalised", "union_points"], ref_rows)
    write_atomic(tdir / "reference-points.json", json.dumps(refs, indent=1) + "\n")


def _md_stored(data: StudyData) -> list[str]:
    """How many runs are stored, and which files could not be used and why."""
    n_runs, n_have = len(data.manifest["runs"]), len(data.runs)
    md = [f"Study folder `{data.out}`: {n_have} of {n_runs} runs stored"
          + (f"; **{len(data.missing)} missing, {len(data.corrupt)} corrupt — the tables "
             f"below use only the stored runs**" if n_have < n_runs else "") + ".", ""]
    if data.problems:
        md += ["Run files that cannot be used (they are run again on resume):", ""]
        md += [f"- `{rel}`: {why}" for rel, why in list(data.problems.items())[:20]]
        more = len(data.problems) - 20
        md += ([f"- and {more} more"] if more > 0 else []) + [""]
    return md


def _md_design(data: StudyData) -> list[str]:
    m, seeds = data.manifest, data.manifest["seeds"]
    maps = ", ".join(f"{n} (F = {v['F']:g})" for n, v in m["maps"].items())
    md = ["| Design | |", "|---|---|",
          f"| maps | {maps} |",
          f"| algorithms | {', '.join(DISPLAY_NAMES[a] for a in _algorithms(data))} |",
          f"| DE variants of the swarms | {', '.join(_variants(data)) or '—'} |",
          f"| seeds | {seeds[0]}..{seeds[-1]} ({len(seeds)} runs per setting) |",
          f"| population N, generations | {m['pop_size']}, {m['n_gen']} |",
          f"| lines m | {m['n_lines']} |", ""]
    sessions = m.get("sessions", [])
    if sessions:
        md += ["Sessions of the study runner (wall-clock time of each call):", "",
               _md(["started (UTC)", "backend", "jobs", "new runs", "skipped", "failed",
                    "wall time", "interrupted"],
                   [[s["started"][:19], s["backend"], s["jobs"] or "—", s["executed"],
                     s["skipped"], s["failed"], _clock(s["wall_s"]),
                     "yes" if s["interrupted"] else "no"] for s in sessions])]
    return md


def _md_timing(data: StudyData, rows: list[dict[str, Any]]) -> list[str]:
    per_algo = [[DISPLAY_NAMES[a], len(rs := [r for r in rows if r["algorithm"] == a]),
                 f"{np.mean([r['wall_s'] for r in rs]):.2f}",
                 f"{np.mean([r['cpu_s'] for r in rs]):.2f}",
                 f"{np.mean([r['n_eval'] for r in rs]):.0f}"]
                for a in _algorithms(data) if any(r["algorithm"] == a for r in rows)]
    return ["Time of one run (wall clock, and CPU time of its process) and evaluations per run:",
            "", _md(["algorithm", "runs", "mean wall s", "mean CPU s", "mean evaluations"],
                    per_algo),
            f"Sum over runs: wall {_clock(sum(r['wall_s'] for r in rows))}, "
            f"CPU {_clock(sum(r['cpu_s'] for r in rows))}.", ""]


def _md_references(refs: dict[str, dict[str, Any]]) -> list[str]:
    return ["## Hypervolume reference points", "",
            "S(M, r) is pymoo's `HV` after mapping each objective to [0, 1] by the ideal and "
            "nadir of the union of all final fronts of the map (every algorithm, variant and "
            f"run); r = ({REF}, {REF}, {REF}) in those units, shared by all runs of the map. "
            "An objective with a zero range is only shifted. A run with no feasible path has "
            "S = 0. Values are comparable within a map only.", "",
            _md(["map", "ideal (length, smoothness °, safety)", "nadir", "r in objective units",
                 "points in union"],
                [[n, _vec(r["ideal"]), _vec(r["nadir"]), _vec(r["ref"]), r["n_points"]]
                 for n, r in refs.items()])]


def _paper(no: int | None) -> str:
    return f" (the paper's Table {no})" if no else ""


def _section_hv(data: StudyData, rows: list[dict[str, Any]], name: str, variant: str | None,
                tdir: Path, fdir: Path | None) -> list[str]:
    """The S(M, r) and SP table of one map and variant, its files and figures."""
    table = hv_table(rows, data, name, variant)
    slug = f"{name}-{variant_slug(variant)}"
    what = f"DE/{variant}" if variant else "all runs"
    order = sorted(table, key=lambda t: -t["hv_mean"])
    hv_md = _md(HV_HEADERS, _hv_rows_md(table))
    md = [f"### S(M, r) and SP, {what}{_paper(PAPER_TABLES.get((name, variant)))}", "",
          hv_md, "Order by average S(M, r): " + " > ".join(t["algorithm"] for t in order)
          + ".", ""]
    write_atomic(tdir / f"hv-sp-{slug}.md", hv_md)
    _csv(tdir / f"hv-sp-{slug}.csv", HV_CSV, [[t[c] for c in HV_CSV] for t in table])
    if fdir is not None:
        _figure_paths(data, rows, name, variant, fdir / f"paths-{slug}.png")
        _figure_fronts(data, rows, name, variant, fdir / f"front-{slug}.png")
        md += [f"![paths](figures/paths-{slug}.png)", "",
               f"![front](figures/front-{slug}.png)", ""]
    return md


def _section_coverage(data: StudyData, rows: list[dict[str, Any]], name: str,
                      tdir: Path) -> list[str]:
    """The C-metric tables of one map (best runs and all pairs) and their files."""
    variants = _variants(data)
    cov = coverage_table(rows, data, name)
    headers = ["", *[f"DE/{v}" for v in variants]]
    best, mean = (_md(headers, [[c["pair"], *[_fmt(c[v][key], 3) for v in variants]]
                                for c in cov]) for key in ("best", "mean"))
    write_atomic(tdir / f"coverage-{name}.md", "Best runs\n\n" + best + "\nAll pairs\n\n" + mean)
    _csv(tdir / f"coverage-{name}.csv", ["pair", "variant", "best_runs", "mean_all_pairs", "pairs"],
         [[c["pair"], v, c[v]["best"], c[v]["mean"], c[v]["pairs"]]
          for c in cov for v in variants])
    return [f"### C metric{_paper(PAPER_C_TABLES.get(name))}", "",
            "Between the runs with maximal S(M, r) (the paper's choice):", "", best,
            "Mean over all pairs of runs (seed i of the first, seed j of the second; "
            "pairs whose second front is empty are left out):", "", mean]


def _section_map(data: StudyData, rows: list[dict[str, Any]], name: str, tdir: Path,
                 fdir: Path | None) -> list[str]:
    md = [f"## {name} (F = {data.manifest['maps'][name]['F']:g})", ""]
    for variant in _variants(data) or [None]:
        md += _section_hv(data, rows, name, variant, tdir, fdir)
    if REFERENCE in data.manifest["algorithms"] and len(_algorithms(data)) > 1 \
            and _variants(data):
        md += _section_coverage(data, rows, name, tdir)
    if fdir is not None:
        _figure_box(data, rows, name, fdir / f"hv-box-{name}.png")
        md += [f"![HV box plot](figures/hv-box-{name}.png)", ""]
    return md


DEFINITIONS = [
    "## Definitions", "",
    "- **S(M, r)**: hypervolume, see above; larger is better.",
    "- **vs HMOBBPSO**: Wilcoxon rank-sum test (Mann–Whitney U, two-sided, "
    f"α = {ALPHA}) of the algorithm's S(M, r) over all runs against HMOBBPSO's with the "
    "same variant: **+** significantly larger (better), **−** significantly smaller, "
    "**≈** no significant difference. NSGA-II has no DE variant; its runs are compared "
    "with HMOBBPSO under every variant.",
    "- **SP**: Schott's spacing (L1 nearest-neighbour distances, n − 1 in the "
    "denominator) of the run with maximal S(M, r), on the raw objectives (length, "
    "smoothness in degrees, safety degree) as the paper reports it; **SP_n** the same "
    "on the objectives normalised as for S(M, r); **mean SP_n** over runs with at "
    "least two paths. Smaller is more even; n/a for fewer than two paths.",
    "- **C(A, B)**: the fraction of B's front weakly dominated by A's front.",
    "- Fronts are the feasible final archives (swarms: at most 10 paths) and NSGA-II's "
    "feasible first front (at most N paths).", "",
    "Per-run values: `tables/runs.csv`; reference points: `tables/reference-points.csv`.", ""]


def make_report(out: str | Path, figures: bool = True) -> Path:
    """Write ``report.md``, ``tables/`` and ``figures/`` of the study in ``out``; its path.

    Reads only inside ``out`` and writes only there. Run files that cannot be used are
    listed in ``report.md`` and left out. Raises :class:`ReportError`.
    """
    data = load_study(out)
    refs = reference_points(data)
    rows = run_indicators(data, refs)
    try:
        tdir = real_folder(data.out, "tables")
        fdir = real_folder(data.out, "figures") if figures else None
    except StudyError as exc:
        raise ReportError(str(exc)) from None
    _write_run_tables(tdir, rows, refs)
    md = ["# Study report", "", *_md_stored(data), *_md_design(data), *_md_timing(data, rows),
          *_md_references(refs)]
    for name in data.manifest["maps"]:
        md += _section_map(data, rows, name, tdir, fdir)
    path = data.out / "report.md"
    write_atomic(path, "\n".join([*md, *DEFINITIONS]))
    return path


def _vec(v: Sequence[float] | None) -> str:
    return "—" if v is None else "(" + ", ".join(f"{x:.4g}" for x in v) + ")"
