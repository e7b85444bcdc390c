"""Every example runs as a script (small budgets) and does what its docstring says.

The quick start runs in its own interpreter, as a user runs it; the others run as
``__main__`` in this process (``runpy``), which spares an interpreter start each.
"""

from __future__ import annotations

import json
import os
import runpy
import subprocess
import sys
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")

import pytest  # noqa: E402

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run_script(name: str, *args: str, cwd: Path) -> str:
    """Run an example in a fresh interpreter; its stdout."""
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    return proc.stdout


@pytest.fixture()
def run_example(capsys, monkeypatch):
    """Run an example as ``__main__`` in this process; its stdout."""
    import matplotlib.pyplot as plt

    def run(name: str, *args: str, cwd: Path) -> str:
        monkeypatch.chdir(cwd)
        monkeypatch.setattr(sys, "argv", [str(EXAMPLES / name), *args])
        capsys.readouterr()
        try:
            runpy.run_path(str(EXAMPLES / name), run_name="__main__")
        finally:
            plt.close("all")
        return capsys.readouterr().out

    return run


def assert_png(path: Path) -> None:
    assert path.read_bytes()[:8] == PNG_MAGIC and path.stat().st_size > 10_000


def test_every_example_is_tested():
    tested = {"quickstart.py", "compare_nsga2.py", "custom_map.py", "non_path_problem.py",
              "read_study.py", "floor_plan.py"}
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_quickstart(tmp_path):
    out = run_script("quickstart.py", "--n-gen", "60", cwd=tmp_path)
    rows = [ln.split() for ln in out.splitlines() if ln.startswith("  ")]
    assert out.startswith(f"{len(rows)} collision-free paths")
    assert 1 <= len(rows) <= 10
    lengths = [float(r[0]) for r in rows]
    straight = float(np.hypot(*np.subtract((90.593, 29.846), (10.311, 68.857))))  # |ST| 89.258
    assert lengths == sorted(lengths) and lengths[0] > straight  # longer than the segment S-T
    assert_png(tmp_path / "quickstart.png")


def test_compare_nsga2(tmp_path, run_example):
    out = run_example("compare_nsga2.py", "--n-gen", "60", "--seeds", "2", cwd=tmp_path)
    lines = out.splitlines()
    table = {ln.split()[0]: [float(v) for v in ln.split()[1:]] for ln in lines
             if ln.startswith(("HMOBBPSO ", "NSGA-II "))}
    assert set(table) == {"HMOBBPSO", "NSGA-II"}
    for mean, _std, best, size in table.values():
        assert 0.0 <= mean <= best <= 1.1 ** 3  # normalised HV with r = 1.1
        assert size >= 1
    assert table["HMOBBPSO"][3] <= 10  # the paper's archive size
    c = [float(ln.split("=")[1].split()[0]) for ln in lines if ln.startswith("C(")]
    assert len(c) == 2 and all(0.0 <= v <= 1.0 for v in c)
    assert_png(tmp_path / "compare.png")


def test_custom_map(tmp_path, run_example):
    out = run_example("custom_map.py", "--n-gen", "60", cwd=tmp_path)
    assert "robot_radius=1.5" in out and "paths; the safest keeps" in out
    doc = json.loads((tmp_path / "warehouse.json").read_text())
    assert doc["robot_radius"] == 1.5 and len(doc["obstacles"]) == 5
    assert_png(tmp_path / "custom_map.png")


def test_non_path_problem(tmp_path, run_example):
    out = run_example("non_path_problem.py", "--n-gen", "30", cwd=tmp_path)
    rows = {ln.split()[0]: ln for ln in out.splitlines() if "points on the front" in ln}
    assert set(rows) == {"HMOBBPSO", "NSGA-II"}
    for ln in rows.values():
        assert ln.endswith("all feasible: True")
        hv = float(ln.split("HV = ")[1].split(",")[0])
        assert hv > 5000  # near BNH's true front, not a stray point
    assert_png(tmp_path / "bnh.png")


@pytest.mark.parametrize("existing", [False, True], ids=["fresh", "existing-study"])
def test_read_study(tmp_path, run_example, existing):
    study = tmp_path / "s"
    if existing:
        from pymoo_hmobbpso.study import run_study

        run_study(study, maps=["paper-exp1"], algorithms=["nsga2"], runs=2, n_gen=30,
                  pop_size=20, jobs=1, progress=False)
    out = run_example("read_study.py", "--study", str(study), "--n-gen", "30", cwd=tmp_path)
    assert ("holds no study" in out) is not existing
    n = 2 if existing else 6
    assert f"{n} runs stored, 0 missing, 0 corrupt" in out
    assert "HV mean" in out
    assert_png(tmp_path / "best_run.png")


def test_floor_plan(tmp_path, run_example):
    out = run_example("floor_plan.py", "--n-gen", "10", cwd=tmp_path)
    assert "true shortest path: 31." in out and "HMOBBPSO, 10 generations" in out
    assert (tmp_path / "floor_plan.yaml").exists() and (tmp_path / "floor_plan.pgm").exists()
    assert_png(tmp_path / "floor_plan.png")
