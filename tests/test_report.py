"""The report: one HV reference per map, tables recomputed independently, tests, figures."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import moocore
import numpy as np
import pytest

from pymoo_hmobbpso import Coverage, Spacing, run_study
from pymoo_hmobbpso.study import load_run
from pymoo_hmobbpso.study.report import (
    REF,
    ReportError,
    compare_hv,
    load_study,
    make_report,
)

DESIGN = dict(maps=["paper-exp1"], algorithms=["hmobbpso", "molpso", "nsga2"],
              variants=["rand/1", "rand/2"], runs=3, n_gen=12, pop_size=16, progress=False)


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("study")
    run_study(out, jobs=1, **DESIGN)
    make_report(out)
    return out


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def fronts(out: Path) -> dict[str, np.ndarray]:
    return {str(p.relative_to(out)): np.asarray(load_run(p)["result"]["F"]).reshape(-1, 3)
            for p in out.glob("runs/*/*.json")}


def test_report_files(study):
    for name in ("report.md", "tables/runs.csv", "tables/reference-points.csv",
                 "tables/hv-sp-paper-exp1-rand1.csv", "tables/hv-sp-paper-exp1-rand2.md",
                 "tables/coverage-paper-exp1.csv", "figures/paths-paper-exp1-rand1.png",
                 "figures/front-paper-exp1-rand2.png", "figures/hv-box-paper-exp1.png"):
        path = study / name
        assert path.exists() and path.stat().st_size > 0, name
    md = (study / "report.md").read_text()
    assert "the paper's Table 2" in md and "the paper's Table 3" in md
    assert "the paper's Table 5" in md and "r = (1.1, 1.1, 1.1)" in md
    for fig in ("figures/paths-paper-exp1-rand1.png", "figures/hv-box-paper-exp1.png"):
        assert f"]({fig})" in md
    assert (study / "figures/hv-box-paper-exp1.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_one_reference_point_per_map_from_the_union_of_all_fronts(study):
    union = np.concatenate([F for F in fronts(study).values() if len(F)])
    ref = json.loads((study / "tables/reference-points.json").read_text())["paper-exp1"]
    assert np.array_equal(ref["ideal"], union.min(axis=0))
    assert np.array_equal(ref["nadir"], union.max(axis=0))
    assert ref["ref_normalised"] == [REF] * 3 and ref["n_points"] == len(union)
    expected_raw = union.min(axis=0) + REF * (union.max(axis=0) - union.min(axis=0))
    assert np.allclose(ref["ref"], expected_raw)


def test_hv_and_spacing_of_every_run_recomputed(study):
    F_by_file = fronts(study)
    union = np.concatenate([F for F in F_by_file.values() if len(F)])
    lo, hi = union.min(axis=0), union.max(axis=0)
    rows = read_csv(study / "tables/runs.csv")
    assert len(rows) == len(F_by_file) == 3 * (2 * 2 + 1)
    for row in rows:
        F = F_by_file[row["file"]]
        hv = moocore.hypervolume((F - lo) / (hi - lo), ref=[REF] * 3) if len(F) else 0.0
        assert float(row["hv"]) == pytest.approx(hv, rel=1e-12, abs=1e-15)
        assert 0.0 <= hv <= REF ** 3
        assert int(row["n_front"]) == len(F)
        if len(F) >= 2:
            assert float(row["sp"]) == pytest.approx(Spacing()(F))
        else:
            assert row["sp"] == ""  # n/a, not 0, in the per-run table


def test_hv_table_matches_the_runs(study):
    rows = read_csv(study / "tables/runs.csv")
    table = read_csv(study / "tables/hv-sp-paper-exp1-rand1.csv")
    assert [t["algorithm"] for t in table] == ["HMOBBPSO", "MOLPSO", "NSGA-II"]
    for t in table:
        algo = {"HMOBBPSO": "hmobbpso", "MOLPSO": "molpso", "NSGA-II": "nsga2"}[t["algorithm"]]
        mine = [r for r in rows if r["algorithm"] == algo and r["variant"] in ("rand/1", "")]
        hv = [float(r["hv"]) for r in mine]
        assert len(mine) == 3 == int(t["runs"])
        assert float(t["hv_max"]) == max(hv) and float(t["hv_min"]) == min(hv)
        assert float(t["hv_mean"]) == pytest.approx(np.mean(hv))
        best = max(mine, key=lambda r: (float(r["hv"]), -int(r["seed"])))
        assert int(t["best_seed"]) == int(best["seed"])
        assert t["sp_best"] == best["sp"]
        if algo == "hmobbpso":
            assert t["mark"] == "" and t["p_vs_hmobbpso"] == ""
        else:
            assert t["mark"] in ("+", "−", "≈")
    nsga = [t for t in table if t["algorithm"] == "NSGA-II"][0]
    nsga2 = [t for t in read_csv(study / "tables/hv-sp-paper-exp1-rand2.csv")
             if t["algorithm"] == "NSGA-II"][0]
    assert nsga["hv_mean"] == nsga2["hv_mean"]  # the same runs serve every variant


def test_coverage_table_between_best_runs(study):
    rows = read_csv(study / "tables/runs.csv")
    F_by_file = fronts(study)

    def mine(algo, variant):
        return [r for r in rows if r["algorithm"] == algo and r["variant"] in (variant, "")]

    def best(algo, variant):
        return F_by_file[max(mine(algo, variant),
                             key=lambda r: (float(r["hv"]), -int(r["seed"])))["file"]]

    cov = {(r["pair"], r["variant"]): r for r in read_csv(study / "tables/coverage-paper-exp1.csv")}
    assert len(cov) == 2 * 2 * 2  # (HMOBBPSO vs MOLPSO, vs NSGA-II) x both orders x variants
    for variant in ("rand/1", "rand/2"):
        H, M = best("hmobbpso", variant), best("molpso", variant)
        assert len(H) and len(M), "the design must give both best runs a front"
        for a, b, A, B in (("HMOBBPSO", "MOLPSO", H, M), ("MOLPSO", "HMOBBPSO", M, H)):
            row = cov[(f"C({a}, {b})", variant)]
            assert float(row["best_runs"]) == pytest.approx(Coverage(B)(A))
            firsts = [F_by_file[r["file"]] for r in mine(a.lower(), variant)]
            seconds = [F_by_file[r["file"]] for r in mine(b.lower(), variant)]
            pairs = [Coverage(Y)(X) for X in firsts for Y in seconds if len(Y)]
            assert int(row["pairs"]) == len(pairs) > 0
            assert float(row["mean_all_pairs"]) == pytest.approx(np.mean(pairs))


def test_rank_sum_marks():
    rng = np.random.default_rng(0)
    a = rng.normal(1.0, 0.1, 30)
    assert compare_hv(a + 1.0, a)[1] == "+"
    assert compare_hv(a - 1.0, a)[1] == "−"
    p, mark = compare_hv(a, a)
    assert mark == "≈" and p > 0.9
    assert compare_hv(np.zeros(5), np.zeros(5)) == (1.0, "≈")  # all runs infeasible
    assert math.isnan(compare_hv([], a)[0])


def test_report_uses_only_intact_runs_and_says_so(study, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(study, copy)
    victims = sorted(copy.glob("runs/*/molpso_*.json"))[:2]
    victims[0].unlink()
    victims[1].write_text("{not json")
    data = load_study(copy)
    assert len(data.missing) == 1 and len(data.corrupt) == 1
    make_report(copy, figures=False)
    md = (copy / "report.md").read_text()
    assert "13 of 15 runs stored" in md and "1 missing, 1 corrupt" in md
    assert len(read_csv(copy / "tables/runs.csv")) == 13


def test_a_map_without_any_feasible_path(tmp_path):
    out = tmp_path / "walled"
    run_study(out, maps=["walled-off"], algorithms=["hmobbpso", "nsga2"], variants=["rand/1"],
              runs=2, n_gen=3, pop_size=10, progress=False, jobs=1)
    make_report(out)
    ref = json.loads((out / "tables/reference-points.json").read_text())["walled-off"]
    assert ref["ideal"] is None and ref["n_points"] == 0
    table = read_csv(out / "tables/hv-sp-walled-off-rand1.csv")
    assert {t["hv_max"] for t in table} == {"0.0"} and {t["feasible_runs"] for t in table} == {"0"}
    assert {t["mark"] for t in table} == {"", "≈"}
    md = (out / "report.md").read_text()
    assert "n/a" in md and "nan" not in md.lower()


def test_a_study_without_variants_names_no_paper_table(tmp_path):
    # NSGA-II alone has no DE variant: its one S(M, r) table is none of the paper's, and
    # above all not Table 5, the C-metric table of paper-exp1
    out = tmp_path / "nsga2"
    run_study(out, maps=["paper-exp1"], algorithms=["nsga2"], variants=[], runs=1, n_gen=2,
              pop_size=10, progress=False, jobs=1)
    md = make_report(out, figures=False).read_text()
    assert "### S(M, r) and SP, all runs\n" in md
    assert "the paper's Table" not in md and "C metric" not in md.split("## Definitions")[0]


def test_nothing_to_report(tmp_path):
    with pytest.raises(ReportError, match="no study.json"):
        make_report(tmp_path)
