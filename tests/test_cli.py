"""The ``hmobbpso`` command line, end to end in temporary folders.

Most commands run in-process through ``cli.main(argv)`` (fast); a few run as real
processes to check the entry points, the exit codes and Ctrl-C.
"""

from __future__ import annotations

import json
import math
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import shapely  # noqa: E402
from _signals import default_sigint  # noqa: E402
from shapely.geometry import shape  # noqa: E402

from pymoo_hmobbpso.app import arguments, cli, progress  # noqa: E402
from pymoo_hmobbpso.problem import PathPlanning  # noqa: E402
from pymoo_hmobbpso.scenario import Scenario  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture()
def box_file(tmp_path: Path) -> Path:
    """A small map: one block between S and T, another off the straight route."""
    sc = Scenario((10, 50), (90, 40), [[(40, 30), (60, 30), (60, 70), (40, 70)],
                                       [(20, 70), (30, 90), (10, 85)]], name="box")
    return sc.to_file(tmp_path / "box.json")


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    """``cli.main(argv)``: exit code (argparse's SystemExit included), stdout, stderr."""
    try:
        code = cli.main(list(argv))
    except SystemExit as exc:  # argparse's errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def assert_png(path: Path) -> None:
    assert path.is_file(), path
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert len(data) > 10_000  # a drawn figure, not an empty canvas


def is_number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def validate_geojson(doc: object) -> None:
    """The GeoJSON structure (RFC 7946) of a FeatureCollection of LineStrings."""
    assert isinstance(doc, dict)
    assert doc["type"] == "FeatureCollection"
    assert isinstance(doc["features"], list) and doc["features"]
    for feat in doc["features"]:
        assert isinstance(feat, dict)
        assert feat["type"] == "Feature"
        assert set(feat) <= {"type", "id", "geometry", "properties", "bbox"}
        if "id" in feat:
            assert isinstance(feat["id"], (str, int)) and not isinstance(feat["id"], bool)
        geom = feat["geometry"]
        assert isinstance(geom, dict) and set(geom) == {"type", "coordinates"}
        assert geom["type"] == "LineString"
        coords = geom["coordinates"]
        assert isinstance(coords, list) and len(coords) >= 2
        for pos in coords:
            assert isinstance(pos, list) and len(pos) == 2
            assert all(is_number(c) for c in pos)
        assert isinstance(feat["properties"], dict)


def load_strict_json(path: Path) -> object:
    def reject(name: str) -> None:
        raise AssertionError(f"{path} holds {name}, which is not JSON")

    return json.loads(path.read_text(encoding="utf-8"), parse_constant=reject)


# ---------------------------------------------------------------------- help
def test_help_on_every_subcommand(capsys):
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    commands = set(sub.choices)
    assert {"demo", "scenarios", "show", "run", "gui", "study", "report"} <= commands
    for argv in [["--help"], *[[c, "--help"] for c in sorted(commands)]]:
        with pytest.raises(SystemExit) as exc:
            cli.main(argv)
        assert exc.value.code == 0
        out = capsys.readouterr().out
        assert out.startswith("usage: hmobbpso"), argv
    with pytest.raises(SystemExit):
        cli.main(["--version"])
    assert capsys.readouterr().out.strip().startswith("hmobbpso 0.")


def test_no_command_prints_help(capsys):
    code, out, _ = run_cli(capsys)
    assert code == 2
    assert "run" in out and "scenarios" in out


# ---------------------------------------------------------------------- scenarios / show
def test_scenarios_lists_every_builtin(capsys):
    code, out, err = run_cli(capsys, "scenarios")
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert lines[0].split()[:2] == ["name", "obstacles"]
    listed = [ln.split()[0] for ln in lines[1:]]
    assert listed == Scenario.builtin_names(grids=True) and "floor-plan" in listed
    row = next(ln for ln in lines if ln.startswith("paper-exp1"))
    assert "(10.311, 68.857)" in row and "(90.593, 29.846)" in row
    code, out, _ = run_cli(capsys, "scenarios", "--long")
    assert Scenario.builtin("paper-exp1").description in out


def test_show_builtin_and_file(capsys, tmp_path, box_file):
    out = tmp_path / "map.png"
    code, stdout, err = run_cli(capsys, "show", "paper-exp1", "-o", str(out))
    assert code == 0 and err == "" and str(out) in stdout
    assert_png(out)
    svg = tmp_path / "box.svg"
    code, _, _ = run_cli(capsys, "show", str(box_file), "-o", str(svg), "--lines",
                         "--robot-radius", "2")
    assert code == 0
    text = svg.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text
    # no extension: matplotlib writes PNG to 'map.png'; the message names that file
    code, stdout, _ = run_cli(capsys, "show", "paper-exp1", "-o", str(tmp_path / "map"))
    assert code == 0 and stdout.strip() == f"wrote {tmp_path / 'map.png'}"
    assert not (tmp_path / "map").exists()
    assert_png(tmp_path / "map.png")


# ---------------------------------------------------------------------- run / demo
def test_run_writes_front_plots_json_geojson(capsys, tmp_path, box_file):
    outdir = tmp_path / "out"
    code, out, err = run_cli(capsys, "run", "--scenario", str(box_file), "--n-gen", "15",
                             "--pop-size", "20", "--seed", "3", "--n-lines", "6",
                             "--alpha", "0.5", "--variant", "rand/2", "-o", str(outdir))
    assert code == 0
    assert "gen" in err and "15/15" in err  # the progress display
    for name in ("paths.png", "front.png"):
        assert_png(outdir / name)

    doc = load_strict_json(outdir / "front.json")
    assert doc["format"] == "pymoo-hmobbpso-front"
    assert doc["settings"] == {"n_lines": 6, "alpha": 0.5, "algorithm": "hmobbpso",
                               "variant": "rand/2", "F": 0.5, "n_gen": 15, "pop_size": 20,
                               "seed": 3, "robot_radius": 0.0}
    scenario = Scenario.from_dict(doc["scenario"])
    assert scenario == Scenario.from_file(box_file)
    paths = doc["paths"]
    assert 1 <= len(paths) <= 10  # the feasible archive of HMOBBPSO holds at most 10

    # the printed table: a header and one row per path, in the same order as the files
    table = [ln for ln in out.splitlines() if ln[:4].strip().isdigit()]
    assert len(table) == len(paths)
    for row, p in zip(table, paths, strict=True):
        idx, length, smooth, safety, clearance = row.split()
        assert int(idx) == p["index"]
        assert float(length) == pytest.approx(p["objectives"]["length"], abs=1e-3)
        assert float(smooth) == pytest.approx(p["objectives"]["smoothness"], abs=1e-2)
        assert float(safety) == pytest.approx(p["objectives"]["safety"], rel=1e-3)

    # every stored path is what its objectives say, and collision-free
    problem = PathPlanning(scenario, n_lines=6, alpha=0.5)
    X = np.array([p["x"] for p in paths])
    F, G = problem.evaluate(X, return_values_of=["F", "G"])
    assert np.all(G <= 0)
    stored = np.array([[p["objectives"][k] for k in ("length", "smoothness", "safety")]
                       for p in paths])
    np.testing.assert_allclose(stored, F, rtol=1e-12)
    assert list(stored[:, 0]) == sorted(stored[:, 0])  # sorted by length
    for p, W in zip(paths, problem.waypoints(X), strict=True):
        assert len(p["waypoints"]) == 6 + 2
        np.testing.assert_allclose(p["waypoints"], W)
        assert p["waypoints"][0] == [10.0, 50.0] and p["waypoints"][-1] == [90.0, 40.0]
        assert p["clearance"] == pytest.approx(-math.log(p["objectives"]["safety"]) / 0.5)

    gj = load_strict_json(outdir / "front.geojson")
    validate_geojson(gj)
    assert len(gj["features"]) == len(paths)
    for feat, p in zip(gj["features"], paths, strict=True):
        assert feat["geometry"]["coordinates"] == p["waypoints"]
        props = feat["properties"]
        assert props["scenario"] == "box" and props["algorithm"] == "hmobbpso"
        for k in ("length", "smoothness", "safety"):
            assert props[k] == p["objectives"][k]
        # the geometry is the path: its length is the length objective
        line = shape(feat["geometry"])
        assert line.geom_type == "LineString"
        assert line.length == pytest.approx(props["length"], rel=1e-9)
        assert not any(line.crosses(o) or line.within(o) for o in scenario.polygons)


def test_run_nsga2_with_robot_radius(capsys, tmp_path, box_file):
    outdir = tmp_path / "n"
    code, out, _ = run_cli(capsys, "run", "-s", str(box_file), "-a", "nsga2", "--n-gen", "40",
                           "--pop-size", "20", "--robot-radius", "2.5", "-q", "-o", str(outdir))
    assert code == 0
    assert "NSGA-II on box" in out
    doc = load_strict_json(outdir / "front.json")
    assert doc["settings"]["algorithm"] == "nsga2" and doc["settings"]["variant"] is None
    assert doc["scenario"]["robot_radius"] == 2.5
    # clearance is measured to the inflated obstacles; true clearance is >= radius more
    for p in doc["paths"]:
        line = shapely.LineString(p["waypoints"])
        d = min(line.distance(o) for o in Scenario.from_dict(doc["scenario"]).polygons)
        assert d == pytest.approx(p["clearance"] + 2.5, abs=0.05)
    rows = {tuple(p["x"]) for p in doc["paths"]}
    assert len(rows) == len(doc["paths"])  # NSGA-II's duplicates dropped
    validate_geojson(load_strict_json(outdir / "front.geojson"))


def test_clearance_is_measured_when_the_safety_degree_underflows(capsys, tmp_path, box_file):
    # with alpha = 1000 exp(-alpha d) is 0.0 for any clearance above ~0.75: -ln(safety)
    # would be inf, which neither the table nor strict JSON can show
    outdir = tmp_path / "a"
    code, out, err = run_cli(capsys, "run", "-s", str(box_file), "--n-gen", "15",
                             "--pop-size", "20", "--alpha", "1000", "-q", "-o", str(outdir))
    assert code == 0, err
    doc = load_strict_json(outdir / "front.json")
    problem = PathPlanning(Scenario.from_dict(doc["scenario"]), n_lines=8, alpha=1000.0)
    X = np.array([p["x"] for p in doc["paths"]])
    _, d = problem.collisions_and_clearance(X)
    assert any(p["objectives"]["safety"] == 0.0 for p in doc["paths"])
    assert [p["clearance"] for p in doc["paths"]] == pytest.approx(d, rel=1e-9)
    assert all(0 < p["clearance"] < math.inf for p in doc["paths"])
    table = [ln.split() for ln in out.splitlines() if ln[:4].strip().isdigit()]
    assert [float(r[4]) for r in table] == pytest.approx(d, abs=1e-3)
    gj = load_strict_json(outdir / "front.geojson")
    validate_geojson(gj)
    assert [f["properties"]["clearance"] for f in gj["features"]] == pytest.approx(d, rel=1e-9)


def test_run_with_exact_references(capsys, tmp_path, box_file):
    outdir = tmp_path / "ref"
    code, out, _ = run_cli(capsys, "run", "-s", str(box_file), "--n-gen", "15", "-q",
                           "--pop-size", "20", "--reference", "-o", str(outdir))
    assert code == 0
    assert "exact reference paths" in out
    assert "shortest encoded path" in out and "true shortest path (not in the encoding)" in out
    doc = load_strict_json(outdir / "front.json")
    ref = doc["reference"]
    assert set(ref) == {"shortest", "safest", "true-shortest"}
    lengths = [p["objectives"]["length"] for p in doc["paths"]]
    clearances = [p["clearance"] for p in doc["paths"]]
    # exact bounds: no front path is shorter than the shortest encoded path, which is no
    # shorter than the true shortest path; none is safer than the safest encoded path
    assert ref["true-shortest"]["length"] <= ref["shortest"]["length"] + 1e-9
    assert ref["shortest"]["length"] <= min(lengths) + 1e-9
    assert ref["safest"]["clearance"] >= max(clearances) - 1e-9
    assert ref["shortest"]["waypoints"][0] == [10.0, 50.0]
    assert len(ref["shortest"]["x"]) == 8 and "x" not in ref["true-shortest"]
    assert_png(outdir / "paths.png")
    shot = tmp_path / "ref.png"
    code, _, _ = run_cli(capsys, "show", str(box_file), "--reference", "-o", str(shot))
    assert code == 0
    assert_png(shot)


def test_demo_small_budget(capsys, tmp_path):
    outdir = tmp_path / "demo-out"
    code, out, err = run_cli(capsys, "demo", "--out", str(outdir), "--n-gen", "60")
    assert code == 0
    assert out.startswith("HMOBBPSO (rand/1) on paper-exp1, 60 generations, seed 1:")
    assert "length" in out and "smoothness (°)" in out and "safety" in out
    assert "60/60" in err
    assert_png(outdir / "paths.png")
    assert_png(outdir / "front.png")
    settings = load_strict_json(outdir / "front.json")["settings"]
    assert settings == {"n_lines": 8, "alpha": 1.0, "algorithm": "hmobbpso", "variant": "rand/1",
                        "F": 0.5, "n_gen": 60, "pop_size": 50, "seed": 1, "robot_radius": 0.0}


def test_run_is_reproducible(capsys, tmp_path, box_file):
    outs = []
    for k in range(2):
        code, out, _ = run_cli(capsys, "run", "-s", str(box_file), "--n-gen", "8", "-q",
                               "--pop-size", "12", "-o", str(tmp_path / f"r{k}"))
        assert code == 0
        outs.append(out.split("wrote")[0])
    assert outs[0] == outs[1]


def test_no_collision_free_path(capsys, tmp_path):
    code, out, err = run_cli(capsys, "run", "-s", "walled-off", "--n-gen", "3", "-q",
                             "--pop-size", "10", "-o", str(tmp_path / "w"))
    assert code == arguments.EXIT_NO_PATH
    assert len(err.strip().splitlines()) == 1
    assert "no collision-free path" in err


class _Algo:
    """What the progress display reads of a pymoo algorithm."""

    def __init__(self, gen: int) -> None:
        self.n_gen = gen
        self.evaluator = type("E", (), {"n_eval": 50 * gen})()
        self.opt = None


def test_progress_lines_when_not_a_terminal():
    import io

    stream = io.StringIO()
    bar = progress.Progress(200, label="HMOBBPSO on box", stream=stream)
    bar.begin()
    for gen in range(1, 201):
        bar(_Algo(gen))
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("HMOBBPSO on box [---") and " 0/200 gen" in lines[0]
    assert lines[-1].count("#") == bar.bar.width and "200/200 gen" in lines[-1]
    assert "10000 evals" in lines[-1]
    assert 10 <= len(lines) <= 12  # about one line per tenth of the run


def test_progress_bar_fits_a_narrow_terminal(monkeypatch):
    import io

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    monkeypatch.setenv("COLUMNS", "72")
    stream = Terminal()
    bar = progress.Progress(1000, label="HMOBBPSO (current-to-best/1) on narrow-passage",
                       stream=stream)
    for gen in (0, 500, 1000):
        bar(_Algo(gen))
    frames = stream.getvalue().split("\r")[1:]
    assert len(frames) == 3
    assert all(len(f.rstrip("\n")) <= 71 for f in frames)
    assert frames[-1].endswith("\n") and "1000/1000 gen" in frames[-1]
    assert frames[1].startswith("HMOBBPSO")


# ---------------------------------------------------------------------- bad input
BAD_INPUT = [
    (["run", "-s", "no-such-map"], "neither a built-in scenario nor a file"),
    (["run", "-s", "{missing}"], "cannot read scenario file"),
    (["run", "-s", "{broken}"], "not valid JSON"),
    (["run", "-s", "{invalid}"], "missing key 'target'"),
    (["run", "--n-gen", "0"], "--n-gen: must be an integer >= 1"),
    (["run", "--n-gen", "ten"], "--n-gen: expected an integer"),
    (["run", "--pop-size", "1"], "--pop-size: must be an integer >= 2"),
    (["run", "--seed", "-4"], "--seed: must be an integer >= 0"),
    (["run", "--n-lines", "0"], "--n-lines: must be an integer >= 1"),
    (["run", "--alpha", "0"], "--alpha: must be a number in (0, inf)"),
    (["run", "--alpha", "inf"], "--alpha: must be a number"),
    (["run", "--robot-radius", "-1"], "--robot-radius: must be a number in [0, inf)"),
    (["run", "--robot-radius", "40", "--n-gen", "2"], "inside obstacle"),
    (["run", "--F", "3"], "--F/-F: must be a number in (0, 2]"),
    (["run", "-a", "pso"], "invalid choice: 'pso'"),
    (["run", "--variant", "best/1"], "invalid choice: 'best/1'"),
    (["run", "-a", "nsga2", "--variant", "rand/1"], "takes no DE variant"),
    (["run", "--n-gen", "2", "-o", "{file}/sub"], "cannot create output folder"),
    (["run", "--bogus"], "unrecognized arguments: --bogus"),
    (["show", "no-such-map", "-o", "x.png"], "neither a built-in scenario nor a file"),
    (["show", "paper-exp1", "-o", "x.notaformat"], "is not supported"),
    (["show", "paper-exp1", "-o", "{missing}/x.png"], "does not exist"),
    (["show", "paper-exp1"], "no display available"),
    (["show"], "the following arguments are required: MAP-OR-FILE"),
    (["gui", "paper-exp1"], "no display available"),
    (["gui", "no-such-map"], "neither a built-in scenario nor a file"),
    (["demo", "--n-gen", "-1"], "--n-gen: must be an integer >= 1"),
    (["report", "--out", "{missing}"], "no study.json"),
    (["nonsense"], "invalid choice: 'nonsense'"),
]


@pytest.mark.parametrize(("argv", "message"), BAD_INPUT,
                         ids=[" ".join(a) for a, _ in BAD_INPUT])
def test_bad_input_is_one_line(capsys, tmp_path, monkeypatch, argv, message):
    (tmp_path / "broken.json").write_text("{ not json")
    (tmp_path / "invalid.json").write_text('{"start": [1, 1], "obstacles": []}')
    (tmp_path / "afile").write_text("x")
    subs = {"missing": str(tmp_path / "missing.json"), "broken": str(tmp_path / "broken.json"),
            "invalid": str(tmp_path / "invalid.json"), "file": str(tmp_path / "afile")}
    argv = [a.format(**subs) for a in argv]
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(capsys, *argv)
    assert code not in (0, None)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert lines[0].startswith("hmobbpso")
    assert message in lines[0]


# ---------------------------------------------------------------------- gui / study
def test_gui_snapshot(capsys, tmp_path, box_file):
    shot = tmp_path / "gui.png"
    code, out, err = run_cli(capsys, "gui", str(box_file), "--run", "--n-gen", "5",
                             "--pop-size", "10", "--snapshot", str(shot))
    assert code == 0, err
    assert_png(shot)


def test_study_and_report(capsys, tmp_path):
    out = tmp_path / "study"
    code, _, err = run_cli(capsys, "study", "--maps", "paper-exp1", "--algorithms", "hmobbpso",
                           "--variants", "rand/1", "--runs", "1", "--n-gen", "3", "--pop-size",
                           "10", "--jobs", "1", "--quiet", "--no-report", "--out", str(out))
    assert code == 0, err
    assert (out / "study.json").is_file()
    assert list((out / "runs").rglob("*.json"))
    code, _, err = run_cli(capsys, "report", "--out", str(out))
    assert code == 0, err
    assert (out / "report.md").is_file()


# ---------------------------------------------------------------------- real processes
def _env() -> dict[str, str]:
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    env.pop("HMOBBPSO_DEBUG", None)
    return env


def test_console_script_and_module(tmp_path):
    # the console script when installed (python -m runs in the Ctrl-C test below)
    script = Path(sys.executable).with_name("hmobbpso")
    cmd = [str(script)] if script.exists() else [sys.executable, "-m", "pymoo_hmobbpso"]
    proc = subprocess.run([*cmd, "scenarios"], capture_output=True, text=True, env=_env(),
                          cwd=tmp_path, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "paper-exp1" in proc.stdout
    proc = subprocess.run([*cmd, "run", "-s", "nope"],
                          capture_output=True, text=True, env=_env(), cwd=tmp_path, timeout=120)
    assert proc.returncode == 1
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_exits_130_without_traceback(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-m", "pymoo_hmobbpso", "run", "--n-gen", "1000000", "-o", "o"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(), cwd=tmp_path,
        preexec_fn=default_sigint)
    try:
        assert proc.stderr is not None
        ready, _, _ = select.select([proc.stderr], [], [], 120)  # fail, never hang
        assert ready, "no progress line within 120 s"
        first = proc.stderr.readline()  # the progress display: the run is starting
        assert "0/1000000 gen" in first, first
        time.sleep(1.0)  # well into the generations
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    assert "Traceback" not in err
    assert "interrupted" in err
    assert not (tmp_path / "o" / "front.json").exists()


def test_a_map_without_obstacles_writes_valid_json(capsys, tmp_path):
    """Clearance is infinite without obstacles: null in JSON, inf in the table."""
    empty = tmp_path / "empty.json"
    empty.write_text('{"start": [10, 50], "target": [90, 50], "obstacles": []}')
    code, out, err = run_cli(capsys, "run", "-s", str(empty), "--n-gen", "3", "--pop-size", "8",
                             "-q", "-o", str(tmp_path / "o"))
    assert code == 0, err
    doc = json.loads((tmp_path / "o" / "front.json").read_text())  # strict JSON: no Infinity
    assert doc["paths"] and all(p["clearance"] is None for p in doc["paths"])
    geo = json.loads((tmp_path / "o" / "front.geojson").read_text())
    assert all(f["properties"]["clearance"] is None for f in geo["features"])
    assert " inf" in out


@pytest.mark.parametrize("target", [".", "sub/", "sub", ""])
def test_an_image_option_that_names_a_folder_is_refused(capsys, tmp_path, monkeypatch, target):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    code, _, err = run_cli(capsys, "show", "paper-exp1", "-o", target)
    assert code == 2 and "must name an image file" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sub"]  # nothing written
    assert not any((tmp_path / "sub").iterdir())


def test_an_empty_output_folder_is_refused(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(capsys, "run", "--n-gen", "2", "-q", "-o", "")
    assert code == 2 and "output folder must not be empty" in err
    assert not any(tmp_path.iterdir())


def test_a_bug_is_not_disguised_as_a_user_error(capsys, monkeypatch):
    """Only package errors (and OS errors) become one line; a plain ValueError is a bug."""
    from pymoo_hmobbpso.app import commands

    def broken(args):
        raise ValueError("internal inconsistency")

    monkeypatch.setattr(commands, "cmd_scenarios", broken)
    with pytest.raises(ValueError, match="internal inconsistency"):
        cli.main(["scenarios"])


def test_help_and_version_compile_nothing():
    """--help and --version answer without compiling a kernel."""
    code = ("import sys\nfrom pymoo_hmobbpso.app.cli import main\n"
            "for argv in (['--version'], ['--help'], ['run', '--help'], ['study', '--help']):\n"
            "    try:\n        main(argv)\n    except SystemExit:\n        pass\n"
            "g = sys.modules.get('pymoo_hmobbpso.geometry')\n"
            "kernels = [v for v in vars(g).values() if hasattr(v, 'signatures')] if g else []\n"
            "print(any(k.signatures for k in kernels))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=_env(), timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "False"
