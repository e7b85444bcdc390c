"""A study folder is untrusted input: reads stay inside it, are bounded and checked; writes
go only into the chosen folder; names are checked before any work; the lock is atomic."""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import threading
from pathlib import Path

import pytest

from pymoo_hmobbpso import Scenario, run_study
from pymoo_hmobbpso.app.cli import main
from pymoo_hmobbpso.study import StudyError, load_manifest, load_run, plan_study, write_run
from pymoo_hmobbpso.study.lock import StudyLock
from pymoo_hmobbpso.study.report import ReportError, load_study, make_report

KW = dict(maps=["cluttered"], algorithms=["hmobbpso", "nsga2"], variants=["rand/1"],
          runs=2, n_gen=10, pop_size=20, progress=False)


@pytest.fixture(scope="module")
def master(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("master") / "s"
    assert run_study(out, jobs=1, **KW).complete
    return out


@pytest.fixture
def study(master, tmp_path) -> Path:
    """A fresh copy of a finished study, two levels below tmp_path."""
    out = tmp_path / "a" / "b" / "s"
    shutil.copytree(master, out)
    return out


def edit_manifest(out: Path, change) -> None:
    doc = json.loads((out / "study.json").read_text())
    change(doc)
    (out / "study.json").write_text(json.dumps(doc))


def files_under(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def run_files(out: Path) -> list[Path]:
    return sorted(out.glob("runs/*/*.json"))


# ---------------------------------------------------------------- 1, 7: no writes outside
def test_a_map_name_from_study_json_cannot_write_outside(study, tmp_path):
    def add(doc):
        doc["maps"]["/../../../../PWNED"] = doc["maps"]["cluttered"]
    edit_manifest(study, add)
    (study / "tables").mkdir()
    (study / "tables" / "hv-sp-").mkdir()
    before = files_under(tmp_path)
    with pytest.raises(ReportError, match=r"study\.json: map name '/\.\./.*' cannot be used"):
        make_report(study)
    assert files_under(tmp_path) == before
    assert main(["report", "--out", str(study)]) == 2


def test_report_does_not_write_through_links(study, tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    victim = outside / "victim.csv"
    victim.write_text("keep")
    (study / "tables").mkdir()
    (study / "tables" / "runs.csv").symlink_to(victim)
    (study / "report.md").symlink_to(outside / "report.md")
    make_report(study, figures=False)
    assert victim.read_text() == "keep" and not (outside / "report.md").exists()
    assert not (study / "tables" / "runs.csv").is_symlink()
    shutil.rmtree(study / "tables")
    (study / "tables").symlink_to(outside)
    with pytest.raises(ReportError, match="tables is in the way"):
        make_report(study, figures=False)
    assert files_under(outside) == {"victim.csv"}


def test_runs_folder_of_a_map_that_is_a_file_or_a_link_is_bad_input(tmp_path, capsys):
    out = tmp_path / "s"
    (out / "runs").mkdir(parents=True)
    (out / "runs" / "cluttered").write_text("")
    with pytest.raises(StudyError, match=r"runs/cluttered is in the way"):
        run_study(out, jobs=1, **KW)
    (out / "runs" / "cluttered").unlink()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (out / "runs" / "cluttered").symlink_to(elsewhere)
    code = main(["study", "--maps", "cluttered", "--algorithms", "nsga2", "--runs", "1",
                 "--n-gen", "2", "--jobs", "1", "--quiet", "--out", str(out)])
    assert code == 2 and "is in the way" in capsys.readouterr().err
    assert not list(elsewhere.iterdir())


def test_a_run_file_that_is_a_link_is_redone_without_touching_its_target(study, tmp_path):
    target = tmp_path / "target.json"
    first = run_files(study)[0]
    shutil.copy(first, target)
    first.unlink()
    first.symlink_to(target)
    before = target.read_bytes()
    again = run_study(study, jobs=1, **KW)
    assert again.redone == {str(first.relative_to(study)): "corrupt"}
    assert target.read_bytes() == before and not first.is_symlink()


# --------------------------------------------------------------------------- 2: reads stay inside
@pytest.mark.parametrize("entry", ["/dev/zero", "../../outside.json",
                                   "runs/cluttered/../../../outside.json", "runs/x/y.json",
                                   "study.json", 7])
def test_run_paths_in_study_json_must_stay_inside(study, tmp_path, entry):
    outside = tmp_path / "a" / "outside.json"
    shutil.copy(run_files(study)[0], outside)
    edit_manifest(study, lambda d: d["runs"].append(entry))
    with pytest.raises(ReportError, match=r"study\.json: run path .* is not runs/<map>/"):
        make_report(study, figures=False)


def test_links_fifos_and_huge_files_among_the_runs_are_listed_not_followed(study, tmp_path):
    files = run_files(study)
    outside = tmp_path / "outside.json"
    shutil.copy(files[0], outside)
    files[0].unlink()
    files[0].symlink_to(outside)           # a link to a valid run outside
    files[1].unlink()
    os.mkfifo(files[1])                    # would block a plain open()
    with open(files[2], "r+b") as fh:      # 20 MB, sparse
        fh.truncate(20 * 2**20)
    data = load_study(study)
    rel = [str(f.relative_to(study)) for f in files]
    assert sorted(data.corrupt) == sorted(rel[:3])
    assert "symbolic link" in data.problems[rel[0]]
    assert "not a regular file" in data.problems[rel[1]]
    assert "more than the limit" in data.problems[rel[2]]
    md = make_report(study, figures=False).read_text()
    assert all(f"`{r}`" in md for r in rel[:3])


def test_a_symlinked_folder_inside_the_study_is_not_followed(study, tmp_path):
    outside = tmp_path / "mirror"
    shutil.copytree(study / "runs" / "cluttered", outside)
    shutil.rmtree(study / "runs" / "cluttered")
    (study / "runs" / "cluttered").symlink_to(outside)
    with pytest.raises(ReportError, match="no finished runs"):
        make_report(study, figures=False)


# --------------------------------------------------------------------------- 4: schema
def _rewrite(path: Path, change) -> None:
    run = load_run(path)
    change(run)
    write_run(path, run)  # a valid checksum over the malformed content


@pytest.mark.parametrize("change, message", [
    (lambda r: r["result"].update(F=[[1, 2]]), r"result\.F row 0 must be a list of 3 numbers"),
    (lambda r: r.pop("scenario"), "'scenario' is missing"),
    (lambda r: r["result"].update(X=[]), "rows in F, 0 in X"),
    (lambda r: r["result"]["F"][0].__setitem__(0, 1e300), "magnitude at most"),
    (lambda r: r["spec"].update(seed="1"), "'seed' must be an integer"),
    (lambda r: r["meta"].update(wall_s=-1), "'wall_s' must be a finite number >= 0"),
])
def test_malformed_runs_with_a_valid_checksum_are_skipped_and_named(study, change, message):
    victim = max(run_files(study), key=lambda p: len(load_run(p)["result"]["F"]))
    assert load_run(victim)["result"]["F"], "the test needs a run with a front"
    _rewrite(victim, change)
    rel = str(victim.relative_to(study))
    data = load_study(study)
    assert data.corrupt == [rel]
    assert data.problems[rel].startswith(str(victim))
    assert re.search(message, data.problems[rel]), data.problems[rel]
    make_report(study, figures=False)
    assert f"`{rel}`" in (study / "report.md").read_text()
    assert rel in run_study(study, jobs=1, **KW).redone  # and redone on resume


@pytest.mark.parametrize("change, message", [
    (lambda d: d.pop("runs"), "'runs' is missing"),
    (lambda d: d.update(seeds=[]), "'seeds' must be"),
    (lambda d: d["maps"]["cluttered"].update(F="0.5"), "'F' must be a number"),
    (lambda d: d["maps"]["cluttered"]["scenario"].update(start=[0, 0]),
     "does not match its sha256|invalid scenario"),
    (lambda d: d.update(algorithms=["spea2"]), "unknown entry 'spea2'"),
    (lambda d: d["sessions"][0].pop("wall_s"), r"sessions\[0\]: 'wall_s' is missing"),
])
def test_a_malformed_study_json_is_a_report_error_naming_it(study, change, message):
    edit_manifest(study, change)
    with pytest.raises(ReportError, match=rf"study\.json: .*({message})"):
        make_report(study, figures=False)


@pytest.mark.parametrize("text, message", [
    (b"\xff\xfe{}", "not UTF-8"),
    (b"[" * 100_000 + b"]" * 100_000, "nested"),
    (b'{"format": 1e999}', "not valid JSON"),
    (b'{"format": NaN}', "not valid JSON"),
    (b'{"n_gen": 1' + b"0" * 5000 + b"}", "not valid JSON"),
])
def test_hostile_json_in_study_json(study, text, message):
    (study / "study.json").write_bytes(text)
    with pytest.raises(ReportError, match=message):
        make_report(study, figures=False)
    with pytest.raises(StudyError, match="study.json"):
        load_manifest(study)


# --------------------------------------------------------------------------- 5: names first
@pytest.mark.parametrize("name, message", [("a\x00b", "contains '\\\\x00'"),
                                           ("x" * 256, "256 bytes long"),
                                           ("é" * 101, "202 bytes long"),
                                           ("back\\slash", "contains")])
def test_bad_map_names_are_found_before_any_work(tmp_path, capsys, name, message):
    sc = Scenario.builtin("cluttered")
    path = tmp_path / "map.json"
    sc.to_file(path)
    doc = json.loads(path.read_text())
    doc["name"] = name
    path.write_text(json.dumps(doc))
    with pytest.raises(StudyError, match="map name"):
        plan_study(maps=[str(path)], algorithms=["nsga2"], runs=1)
    code = main(["study", "--maps", str(path), "--algorithms", "nsga2", "--runs", "1",
                 "--n-gen", "2", "--jobs", "1", "--quiet", "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err
    assert code == 2 and "map name" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "s" / "runs").exists()


def test_a_run_file_name_too_long_is_bad_input():
    with pytest.raises(StudyError, match="run file name .* is too long"):
        plan_study(maps=["cluttered"], algorithms=["nsga2"], runs=1, n_gen=10 ** 210)


# --------------------------------------------------------------------------- 6: the lock
def _race(out: Path, n: int = 8) -> int:
    barrier, won = threading.Barrier(n), []

    def take():
        barrier.wait()
        try:
            lock = StudyLock(out)
            lock.__enter__()
            won.append(lock)
        except StudyError:
            pass
    threads = [threading.Thread(target=take) for _ in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(10)
    for lock in won:
        lock.__exit__(None, None, None)
    return len(won)


def test_lock_acquisition_is_atomic(tmp_path):
    for _ in range(5):
        assert _race(tmp_path) == 1
    assert not (tmp_path / ".lock").exists()


def test_an_empty_or_garbled_lock_is_held_and_says_how_to_clear_it(tmp_path):
    for text in ("", "{not json", "\x00\x01"):
        (tmp_path / ".lock").write_text(text)
        with pytest.raises(StudyError, match=r"cannot be read as a lock; .*delete .*\.lock"):
            StudyLock(tmp_path).__enter__()
        assert (tmp_path / ".lock").read_text() == text


def test_lock_of_another_host_is_held(tmp_path):
    rec = {"host": "elsewhere.example", "pid": 1, "started": "2024-01-01T00:00:00+00:00"}
    (tmp_path / ".lock").write_text(json.dumps(rec))
    with pytest.raises(StudyError, match=r"pid 1 on host 'elsewhere\.example', started "
                                         r"2024.*delete .*\.lock after checking"):
        run_study(tmp_path, jobs=1, **KW)


def test_a_live_lock_says_how_to_clear_it_and_a_reused_pid_is_stale(tmp_path):
    host, ppid = socket.gethostname(), os.getppid()
    (tmp_path / ".lock").write_text(json.dumps({"host": host, "pid": ppid}))
    with pytest.raises(StudyError, match=rf"pid {ppid} on this host.*delete .*\.lock"):
        StudyLock(tmp_path).__enter__()
    # the same pid, but the lock was made by a process that started at another time
    (tmp_path / ".lock").write_text(json.dumps({"host": host, "pid": ppid,
                                                "process_start": "1"}))
    with StudyLock(tmp_path):
        assert json.loads((tmp_path / ".lock").read_text())["pid"] == os.getpid()
    assert not (tmp_path / ".lock").exists()
