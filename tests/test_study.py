"""The study runner: design, atomic resumable storage, kill/resume, backends, command line."""

from __future__ import annotations

import importlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _signals import default_sigint

from pymoo_hmobbpso import Scenario, run_study
from pymoo_hmobbpso.app.cli import main
from pymoo_hmobbpso.registry import make_algorithm
from pymoo_hmobbpso.study import (
    CorruptRunFile,
    RunSpec,
    StudyError,
    StudyInterrupted,
    load_run,
    plan_study,
    write_run,
)
from pymoo_hmobbpso.study import runner as runner_mod
from pymoo_hmobbpso.study.progress import Progress

optimise_mod = importlib.import_module("pymoo_hmobbpso.optimise")

TINY = dict(maps=["paper-exp1"], algorithms=["hmobbpso", "nsga2"], variants=["rand/1"],
            runs=2, n_gen=4, pop_size=12, progress=False)


def stored(out: Path) -> dict[str, dict]:
    """Run files of a study folder: relpath -> the backend-independent part of the run."""
    return {str(p.relative_to(out)): {k: v for k, v in load_run(p).items() if k != "meta"}
            for p in sorted(out.glob("runs/*/*.json"))}


def stamps(out: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(out)): (p.stat().st_ino, p.stat().st_mtime_ns)
            for p in out.glob("runs/*/*.json")}


# --------------------------------------------------------------------------- design
def test_default_design_is_the_papers():
    specs, scenarios, manifest = plan_study()
    assert len(specs) == 2 * (4 * 3 + 1) * 30 == 780
    assert list(scenarios) == ["paper-exp1", "paper-exp2"]
    assert {s.F for s in specs if s.map == "paper-exp1" and s.variant} == {0.5}
    assert {s.F for s in specs if s.map == "paper-exp2" and s.variant} == {0.7}
    nsga = [s for s in specs if s.algorithm == "nsga2"]
    assert len(nsga) == 60 and all(s.variant is None and s.F is None for s in nsga)
    assert {s.seed for s in specs} == set(range(1, 31))
    assert {(s.n_gen, s.pop_size, s.n_lines) for s in specs} == {(200, 50, 8)}
    assert len({s.relpath for s in specs}) == 780  # one file per run
    assert manifest["seeds"] == list(range(1, 31))


def test_design_options_and_validation(tmp_path):
    specs, _, _ = plan_study(maps="paper-exp1,paper-exp2", algorithms="MOLPSO",
                             variants=["rand/2"], runs=3, F=0.9)
    assert {(s.algorithm, s.variant, s.F) for s in specs} == {("molpso", "rand/2", 0.9)}
    specs, _, _ = plan_study(maps=["paper-exp2"], algorithms=["nsga2"], variants=[], runs=1)
    assert len(specs) == 1
    specs, _, _ = plan_study(maps=["paper-exp1"], F={"paper-exp1": 0.3}, runs=1)
    assert {s.F for s in specs if s.variant} == {0.3}
    same_name = Scenario.builtin("paper-exp1").to_file(tmp_path / "copy.json")  # "paper-exp1"
    bad = [(dict(maps=["no-such-map"]), "'no-such-map' is neither a built-in scenario nor"),
           (dict(algorithms=["pso"]), "unknown algorithm 'pso'"),
           (dict(variants=["best/1"]), "unknown DE variant 'best/1'"),
           (dict(runs=0), r"runs must be an integer >= 1, got 0"),
           (dict(n_gen=0), r"n_gen must be an integer >= 1, got 0"),
           (dict(pop_size=1), r"pop_size must be an integer >= 2, got 1"),
           (dict(F=0.0), r"F must be a number in \(0, 2\], got 0.0"),
           (dict(F=float("nan")), r"F must be a number in \(0, 2\], got nan"),
           (dict(maps=[]), "no maps given"),
           (dict(algorithms=["hmobbpso"], variants=[]), "no DE variants given for the swarms"),
           (dict(maps=["paper-exp1", str(same_name)]), "two maps are named 'paper-exp1'")]
    for kw, message in bad:
        with pytest.raises(StudyError, match=message):
            plan_study(**kw)
    (tmp_path / "x.json").write_text("{")
    with pytest.raises(StudyError, match="not valid JSON"):
        plan_study(maps=[str(tmp_path / "x.json")])


def test_registry_names():
    assert type(make_algorithm("nsga2", pop_size=20)).__name__ == "NSGA2"
    assert type(make_algorithm("HMOBBPSO", "rand/2", F=0.7)).__name__ == "HMOBBPSO"
    with pytest.raises(ValueError, match="no DE variant"):
        make_algorithm("nsga2", "rand/1")
    with pytest.raises(ValueError, match="known"):
        make_algorithm("spea2")
    with pytest.raises(ValueError, match="variant"):
        make_algorithm("molpso", "best/2")


# --------------------------------------------------------------------------- storage
def test_study_stores_every_run_and_resume_skips_them(tmp_path):
    out = tmp_path / "s"
    first = run_study(out, jobs=1, **TINY)
    assert first.complete and len(first.executed) == 4 and not first.skipped
    runs = stored(out)
    assert len(runs) == 4
    for rel, run in runs.items():
        spec = RunSpec(**run["spec"])
        assert spec.relpath == rel
        F, X, G = run["result"]["F"], run["result"]["X"], run["result"]["G"]
        assert len(F) == len(X) == len(G) == run["result"]["n_front"]
        assert all(g[0] <= 0 for g in G)  # only collision-free paths are stored
        assert run["result"]["n_eval"] >= spec.pop_size * spec.n_gen
    meta = load_run(out / first.executed[0])["meta"]
    assert {"wall_s", "cpu_s", "versions", "backend"} <= set(meta)
    assert meta["versions"]["pymoo"].startswith("0.6")

    before = stamps(out)
    again = run_study(out, jobs=1, **TINY)
    assert again.executed == [] and sorted(again.skipped) == sorted(before)
    assert stamps(out) == before  # nothing rewritten
    sessions = json.loads((out / "study.json").read_text())["sessions"]
    assert [s["executed"] for s in sessions] == [4, 0]


def test_corrupt_partial_and_stale_files_are_redone(tmp_path):
    out = tmp_path / "s"
    run_study(out, jobs=1, **TINY)
    good = stored(out)
    files = sorted(out.glob("runs/*/*.json"))
    text = files[0].read_text()
    files[0].write_text(text[: len(text) // 2])  # a partial write
    doc = json.loads(files[1].read_text())
    doc["run"]["result"]["n_eval"] += 1  # an edit the checksum catches
    files[1].write_text(json.dumps(doc))
    doc = json.loads(files[2].read_text())
    doc["run"]["spec"]["seed"] = 99  # a file of another run, with a valid checksum
    run = doc["run"]
    files[2].unlink()
    write_run(files[2], run)
    (files[3].parent / f".{files[3].name}.123.tmp").write_text("junk")  # left by a kill
    for f in files[:2]:
        with pytest.raises(CorruptRunFile):
            load_run(f)

    again = run_study(out, jobs=1, **TINY)
    rel = [str(f.relative_to(out)) for f in files]
    assert again.redone == {rel[0]: "corrupt", rel[1]: "corrupt", rel[2]: "stale"}
    assert sorted(again.executed) == rel[:3] and again.skipped == [rel[3]]
    assert stored(out) == good  # the same seeds give the same results
    assert not list(out.glob("runs/*/.*.tmp"))


def test_changing_a_map_file_invalidates_its_runs(tmp_path):
    sc = Scenario.builtin("paper-exp1")
    path = sc.to_file(tmp_path / "mymap.json")
    kw = {**TINY, "maps": [str(path)], "algorithms": ["nsga2"], "runs": 1}
    run_study(tmp_path / "s", jobs=1, **kw)
    assert run_study(tmp_path / "s", jobs=1, **kw).skipped
    moved = Scenario(sc.start, sc.target, [o + 0.5 for o in sc.obstacles], name=sc.name)
    moved.to_file(path)
    again = run_study(tmp_path / "s", jobs=1, **kw)
    assert list(again.redone.values()) == ["stale"] and len(again.executed) == 1


def test_a_failing_run_is_reported_and_the_others_are_kept(tmp_path, monkeypatch):
    real = optimise_mod.make_algorithm

    def broken(name, **kw):
        if name == "hmobbpso":
            raise RuntimeError("boom")
        return real(name, **kw)

    monkeypatch.setattr(optimise_mod, "make_algorithm", broken)
    s = run_study(tmp_path / "s", jobs=1, **TINY)
    assert len(s.failed) == 2 and all("boom" in m for m in s.failed.values())
    assert len(s.executed) == 2 and not s.complete
    assert len(stored(tmp_path / "s")) == 2


def test_one_study_per_folder(tmp_path):
    out = tmp_path / "s"
    out.mkdir()
    (out / ".lock").write_text(str(os.getppid()))  # a live process holds it
    with pytest.raises(StudyError, match="another study"):
        run_study(out, jobs=1, **TINY)
    (out / ".lock").write_text("999999999")  # a dead one: taken over
    assert run_study(out, jobs=1, **TINY).complete
    assert not (out / ".lock").exists()


# --------------------------------------------------------------------------- kill and resume
def _cli(out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "pymoo_hmobbpso", "study", "--maps", "paper-exp1",
            "--algorithms", "hmobbpso,nsga2", "--variants", "rand/1", "--runs", "6",
            "--n-gen", "30", "--pop-size", "20", "--jobs", "1", "--no-report", "--out",
            str(out), *extra]


def _wait_for_files(out: Path, proc: subprocess.Popen, n: int, timeout: float = 60.0) -> None:
    t0 = time.time()
    while len(list(out.glob("runs/*/*.json"))) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.time() - t0 < timeout, "the study did not start"
        time.sleep(0.02)


def test_a_killed_study_resumes_without_repeating_or_losing_runs(tmp_path):
    out = tmp_path / "s"
    proc = subprocess.Popen(_cli(out, "--quiet"), stderr=subprocess.PIPE)
    _wait_for_files(out, proc, 3)
    proc.kill()  # SIGKILL: no chance to clean up
    proc.wait()
    done = stamps(out)
    assert 3 <= len(done) < 12
    for rel in done:
        load_run(out / rel)  # every file that exists is complete

    kw = dict(maps=["paper-exp1"], algorithms=["hmobbpso", "nsga2"], variants=["rand/1"],
              runs=6, n_gen=30, pop_size=20, progress=False)
    resumed = run_study(out, jobs=1, **kw)
    assert sorted(resumed.skipped) == sorted(done)  # none repeated
    assert len(resumed.executed) == 12 - len(done) and not set(resumed.executed) & set(done)
    assert len(stored(out)) == 12 and resumed.complete  # none lost
    assert {k: v for k, v in stamps(out).items() if k in done} == done


def test_ctrl_c_stops_cleanly_and_keeps_finished_runs(tmp_path):
    out = tmp_path / "s"
    proc = subprocess.Popen(_cli(out), stderr=subprocess.PIPE, text=True,
                            preexec_fn=default_sigint)
    _wait_for_files(out, proc, 2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert "Traceback" not in err and "Rerun the same command to resume" in err
    kept = stamps(out)
    assert len(kept) >= 2 and not (out / ".lock").exists()
    session = json.loads((out / "study.json").read_text())["sessions"][-1]
    assert session["interrupted"] and session["executed"] == len(kept)


def test_interrupt_in_python_raises_study_interrupted(tmp_path, monkeypatch):
    real, calls = runner_mod.execute_run, []

    def interrupt_second(*a, **k):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(runner_mod, "execute_run", interrupt_second)
    with pytest.raises(StudyInterrupted) as info:
        run_study(tmp_path / "s", jobs=1, **TINY)
    assert info.value.summary.interrupted and len(info.value.summary.executed) == 1
    assert isinstance(info.value, KeyboardInterrupt)
    assert len(stored(tmp_path / "s")) == 1


# --------------------------------------------------------------------------- backends
@pytest.fixture(scope="module")
def serial_results(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    run_study(out, jobs=1, **TINY)
    return stored(out)


def test_process_pool_gives_the_same_stored_results(tmp_path, serial_results):
    s = run_study(tmp_path / "pool", jobs=2, **TINY)
    assert s.backend == "local" and s.complete
    assert stored(tmp_path / "pool") == serial_results
    assert {load_run(p)["meta"]["backend"] for p in (tmp_path / "pool").glob("runs/*/*.json")} \
        == {"local"}


def test_dask_local_cluster_gives_the_same_stored_results(tmp_path, serial_results):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        s = run_study(tmp_path / "dask", scheduler=cluster.scheduler_address, **TINY)
        assert s.backend == "dask" and s.complete
        with distributed.Client(cluster) as client:  # an existing Client works as well
            again = run_study(tmp_path / "dask", scheduler=client, **TINY)
            assert len(again.skipped) == 4 and not again.executed
    assert stored(tmp_path / "dask") == serial_results
    metas = [load_run(p)["meta"] for p in (tmp_path / "dask").glob("runs/*/*.json")]
    assert {m["backend"] for m in metas} == {"dask"}


def test_unreachable_scheduler_is_a_clear_error(tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(runner_mod, "SCHEDULER_TIMEOUT", "1s")
    code = main(["study", "--maps", "paper-exp1", "--algorithms", "nsga2", "--runs", "1",
                 "--n-gen", "2", "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "s"),
                 "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "cannot connect to the dask scheduler" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


# --------------------------------------------------------------------------- command line
@pytest.mark.parametrize("args, message", [
    (["--maps", "atlantis"], "atlantis"),
    (["--algorithms", "pso"], "unknown algorithm 'pso'"),
    (["--variants", "best/1"], "unknown DE variant"),
    (["--runs", "0"], "runs must be"),
    (["--jobs", "0"], "jobs must be"),
    (["--F", "3"], "F must be a number in (0, 2]"),
])
def test_bad_input_is_one_line_and_a_nonzero_exit(tmp_path, capsys, args, message):
    code = main(["study", "--out", str(tmp_path / "s"), "--quiet", *args])
    err = capsys.readouterr().err
    assert code == 2 and message in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_cli_study_runs_and_reports(tmp_path, capsys):
    out = tmp_path / "s"
    code = main(["study", "--maps", "paper-exp1", "--algorithms", "hmobbpso", "nsga2",
                 "--variants", "rand/1", "--runs", "2", "--n-gen", "3", "--pop-size", "10",
                 "--jobs", "1", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "4/4 runs stored" in err and (out / "report.md").exists()
    assert main(["report", "--out", str(tmp_path / "nothing-here")]) == 2
    assert "no study.json" in capsys.readouterr().err


def test_progress_bar_has_an_eta():
    buf = io.StringIO()
    bar = Progress(4, already_done=1, stream=buf)
    for _ in range(3):
        bar.update(ok=True)
    bar.close()
    lines = buf.getvalue().splitlines()
    assert lines[0].startswith("study [") and "1/4" in lines[0] and "ETA ?" in lines[0]
    assert "4/4 100%" in lines[-1] and "ETA 0:00" in lines[-1]
    assert any("ETA" in ln for ln in lines[1:])


def test_study_folder_that_cannot_be_created_is_a_study_error(tmp_path):
    from pymoo_hmobbpso.study import StudyError, run_study

    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(StudyError, match=r"cannot create the study folder '.*file/sub'"):
        run_study(blocker / "sub", maps=["paper-exp1"], algorithms=["nsga2"], runs=1, n_gen=2,
                  jobs=1, progress=False, report=False)
