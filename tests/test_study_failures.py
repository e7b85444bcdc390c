"""Study failure paths: Ctrl-C and kill -9 with worker processes, a corrupt study.json on
resume, an unsupported run-file version, failing runs on the command line."""

from __future__ import annotations

import importlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _signals import default_sigint

from pymoo_hmobbpso import run_study
from pymoo_hmobbpso.app.cli import main
from pymoo_hmobbpso.study import CorruptRunFile, load_manifest, load_run
from pymoo_hmobbpso.study.report import load_study

optimise_mod = importlib.import_module("pymoo_hmobbpso.optimise")

KW = dict(maps=["paper-exp1"], algorithms=["hmobbpso", "nsga2"], variants=["rand/1"],
          runs=2, n_gen=3, pop_size=10, progress=False)


def _cli(out: Path, runs: int, n_gen: int, jobs: int) -> list[str]:
    return [sys.executable, "-m", "pymoo_hmobbpso", "study", "--maps", "paper-exp1",
            "--algorithms", "hmobbpso,nsga2", "--variants", "rand/1", "--runs", str(runs),
            "--n-gen", str(n_gen), "--pop-size", "20", "--jobs", str(jobs), "--no-report",
            "--quiet", "--out", str(out)]


def _state(pid: int) -> str | None:
    """The /proc state letter of a process, None once it is gone."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[0]


def _descendants(pid: int) -> list[int]:
    parent: dict[int, int] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                parent[int(d.name)] = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        todo += kids
    return out


def _alive(pids: list[int]) -> list[int]:
    return [p for p in pids if _state(p) not in (None, "Z")]


def _wait(predicate, timeout: float, what: str) -> None:
    t0 = time.monotonic()
    while not predicate():
        assert time.monotonic() - t0 < timeout, what
        time.sleep(0.05)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_workers_end_when_the_study_is_killed(tmp_path):
    proc = subprocess.Popen(_cli(tmp_path / "s", 4, 5000, 2), stderr=subprocess.DEVNULL)
    workers: list[int] = []
    try:
        def started() -> bool:
            assert proc.poll() is None, "the study ended early"
            workers[:] = _alive(_descendants(proc.pid))
            return len(workers) >= 2
        _wait(started, 60, "the workers did not start")
        time.sleep(0.5)  # let them reach their first run
        proc.kill()      # SIGKILL: the study cannot stop its workers
        proc.wait(10)
        _wait(lambda: not _alive(workers), 15, f"workers {_alive(workers)} outlived the study")
    finally:
        proc.kill()
        for pid in _alive(workers):  # only if the test failed: our own processes
            os.kill(pid, signal.SIGKILL)


def test_ctrl_c_with_two_jobs_keeps_results_and_resume_completes(tmp_path):
    out = tmp_path / "s"
    proc = subprocess.Popen(_cli(out, 3, 20, 2), stderr=subprocess.PIPE, text=True,
                            preexec_fn=default_sigint)
    try:
        _wait(lambda: proc.poll() is not None or len(list(out.glob("runs/*/*.json"))) >= 2,
              60, "no run finished")
        assert proc.poll() is None, proc.communicate()
        children = _descendants(proc.pid)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "Rerun the same command to resume" in err
    kept = sorted(str(p.relative_to(out)) for p in out.glob("runs/*/*.json"))
    for rel in kept:
        load_run(out / rel)
    assert len(kept) >= 2 and not (out / ".lock").exists()
    _wait(lambda: not _alive(children), 15, "workers outlived Ctrl-C")
    session = load_manifest(out)["sessions"][-1]
    assert session["interrupted"] and session["jobs"] == 2

    resumed = run_study(out, jobs=1, maps=["paper-exp1"], algorithms=["hmobbpso", "nsga2"],
                        variants=["rand/1"], runs=3, n_gen=20, pop_size=20, progress=False)
    assert sorted(resumed.skipped) == kept and resumed.complete
    assert len(resumed.executed) == 6 - len(kept)


def test_a_corrupt_study_json_is_replaced_on_resume(tmp_path):
    out = tmp_path / "s"
    run_study(out, jobs=1, **KW)
    (out / "study.json").write_text('{"format": "pymoo-hmobbpso-study", "maps": [')
    again = run_study(out, jobs=1, **KW)
    assert len(again.skipped) == 4 and not again.executed and not again.redone
    manifest = load_manifest(out)  # valid again
    assert len(manifest["sessions"]) == 1 and manifest["sessions"][0]["skipped"] == 4


def test_an_unsupported_run_file_version_is_named_and_redone(tmp_path):
    out = tmp_path / "s"
    run_study(out, jobs=1, **KW)
    victim = sorted(out.glob("runs/*/*.json"))[0]
    doc = json.loads(victim.read_text())
    doc["version"] = 2
    victim.write_text(json.dumps(doc))
    with pytest.raises(CorruptRunFile, match=rf"{victim.name}: run file version 2 is not "
                                             r"supported \(this program reads version 1\)"):
        load_run(victim)
    rel = str(victim.relative_to(out))
    assert "version 2" in load_study(out).problems[rel]
    assert run_study(out, jobs=1, **KW).redone == {rel: "corrupt"}


def test_failed_runs_give_exit_code_1(tmp_path, capsys, monkeypatch):
    real = optimise_mod.make_algorithm

    def broken(name, **kw):
        if name == "hmobbpso":
            raise RuntimeError("boom")
        return real(name, **kw)

    monkeypatch.setattr(optimise_mod, "make_algorithm", broken)
    code = main(["study", "--maps", "paper-exp1", "--algorithms", "hmobbpso,nsga2",
                 "--variants", "rand/1", "--runs", "2", "--n-gen", "2", "--pop-size", "10",
                 "--jobs", "1", "--quiet", "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err
    assert code == 1
    assert "hmobbpso study: error: 2 runs failed; first: runs/paper-exp1/hmobbpso_" in err
    assert "RuntimeError: boom" in err and "Traceback" not in err
    assert not (tmp_path / "s" / "report.md").exists()  # no report of an incomplete study


def test_a_worker_stopped_by_the_study_prints_no_traceback():
    """The study stops runs in flight with SIGTERM; a forked worker inherited the study
    command's SIGTERM handler (KeyboardInterrupt), so an idle one printed its traceback."""
    code = (
        "import os, signal, sys, time\n"
        "from concurrent.futures import ProcessPoolExecutor\n"
        "from pymoo_hmobbpso.study import runner\n"
        "def stop(*a):\n"
        "    raise KeyboardInterrupt\n"
        "signal.signal(signal.SIGTERM, stop)\n"
        "pool = ProcessPoolExecutor(2, initializer=runner._worker_init, initargs=(os.getpid(),))\n"
        "pool.submit(time.sleep, 0.01).result()\n"
        "time.sleep(0.2)\n"
        "procs = list(pool._processes.values())\n"
        "for p in procs:\n"
        "    p.terminate()\n"
        "time.sleep(1.0)  # the pool's own thread reaps them; their stderr is written by now\n"
        "print(len(procs))\n"
        "pool.shutdown(wait=False, cancel_futures=True)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.stdout.strip() == "2"  # both workers were started and stopped
    assert "Traceback" not in out.stderr, out.stderr
