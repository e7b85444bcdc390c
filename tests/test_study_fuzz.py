"""Property-based fuzzing of the study's file readers and of `study` / `report` arguments.

The contract: a :class:`StudyError` from the API, or exit code 2 with one line on stderr
from the command line; never another exception, never a write outside the chosen folder.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pymoo_hmobbpso import run_study
from pymoo_hmobbpso.app.cli import main
from pymoo_hmobbpso.study import StudyError, load_manifest, load_run
from pymoo_hmobbpso.study.report import ReportError, make_report

report_mod = importlib.import_module("pymoo_hmobbpso.study.report")
runner_mod = importlib.import_module("pymoo_hmobbpso.study.runner")

FUZZ = settings(max_examples=12, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])
KW = dict(maps=["cluttered"], algorithms=["hmobbpso", "nsga2"], variants=["rand/1"],
          runs=2, n_gen=10, pop_size=20, progress=False)


@pytest.fixture(scope="module")
def template(tmp_path_factory) -> dict[str, Any]:
    """A real study's files: study.json and its run files, as bytes by relative path."""
    out = tmp_path_factory.mktemp("fuzz") / "s"
    run_study(out, jobs=1, **KW)
    return {str(p.relative_to(out)): p.read_bytes()
            for p in [out / "study.json", *sorted(out.glob("runs/*/*.json"))]}


# --------------------------------------------------------------------------- documents
leaves = (st.none() | st.booleans() | st.integers(-2**70, 2**70)
          | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=12))
values = st.recursive(leaves, lambda c: st.lists(c, max_size=4)
                      | st.dictionaries(st.text(max_size=6), c, max_size=4), max_leaves=10)


def _paths(doc: Any, prefix: tuple = ()) -> list[tuple]:
    out = [prefix]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:3]):
            out += _paths(v, prefix + (i,))
    return out


def _resign(doc: Any) -> None:
    """Recompute a run file's checksum, so that the schema checks are reached."""
    if isinstance(doc, dict) and "sha256" in doc and "run" in doc:
        try:
            body = json.dumps(doc["run"], sort_keys=True, separators=(",", ":"), allow_nan=False)
        except (TypeError, ValueError):
            return
        doc["sha256"] = hashlib.sha256(body.encode()).hexdigest()


@st.composite
def mutated(draw, original: bytes) -> bytes:
    """A valid, truncated, edited, deep, huge or non-UTF-8 version of a JSON document."""
    kind = draw(st.sampled_from(["valid", "replace", "replace", "delete", "truncate", "deep",
                                 "number", "bytes", "wrap"]))
    if kind == "valid":
        return original
    if kind == "truncate":
        return original[:draw(st.integers(0, max(0, len(original) - 1)))]
    if kind == "deep":
        depth = draw(st.sampled_from([40, 1000, 100_000]))
        return b"[" * depth + b"]" * depth
    if kind == "number":
        return original.replace(b'"n_gen": ', b'"n_gen": ' + draw(st.sampled_from(
            [b"1e999", b"-1e999", b"9" * 5000, b"NaN", b"Infinity", b"1" + b"0" * 300 + b".5"])),
            1)
    if kind == "bytes":
        return draw(st.binary(max_size=64)) + original[:draw(st.integers(0, 200))]
    doc = json.loads(original)
    if kind == "wrap":
        return json.dumps(draw(values)).encode()
    target = draw(st.sampled_from(_paths(doc)[1:]))
    parent = doc
    for key in target[:-1]:
        parent = parent[key]
    if kind == "delete" and isinstance(parent, dict):
        del parent[target[-1]]
    else:
        parent[target[-1]] = draw(values | st.sampled_from(
            ["/dev/zero", "../../x.json", "/etc/passwd", "runs/cluttered/../../../x.json",
             "a\x00b", "x" * 300, 1e300, -1, 2**62]))
    _resign(doc)
    return json.dumps(doc).encode()


def _snapshot(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() if p.is_file() else b"<dir>"
            for p in root.rglob("*") if not p.is_symlink()}


def _outside(before: dict[str, bytes], after: dict[str, bytes], inner: str) -> dict:
    """Entries of the parent folder that changed, other than inside ``inner``."""
    keep = lambda d: {k: v for k, v in d.items()  # noqa: E731
                      if k != inner and not k.startswith(inner + "/")}
    b, a = keep(before), keep(after)
    return {k for k in b.keys() | a.keys() if b.get(k) != a.get(k)}


# --------------------------------------------------------------------------- the readers
@FUZZ
@given(data=st.data())
def test_run_file_reader(template, data):
    rel = data.draw(st.sampled_from(sorted(k for k in template if k.startswith("runs/"))))
    text = data.draw(mutated(template[rel]))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.json"
        path.write_bytes(text)
        try:
            run = load_run(path)
        except StudyError as exc:
            assert str(exc).startswith(str(path))
        else:
            assert set(run) >= {"spec", "scenario", "result", "meta"}


@FUZZ
@given(data=st.data())
def test_manifest_reader(template, data):
    text = data.draw(mutated(template["study.json"]))
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "study.json").write_bytes(text)
        try:
            load_manifest(tmp)
        except StudyError as exc:
            assert "study.json" in str(exc)


def _folder(tmp: Path, template: dict[str, Any], data: st.DataObject) -> Path:
    out = tmp / "parent" / "s"
    for rel, text in template.items():
        path = out / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data.draw(mutated(text)) if data.draw(st.booleans()) else text)
    (tmp / "parent" / "sibling.json").write_bytes(template["study.json"])
    return out


@FUZZ
@given(data=st.data())
def test_report_api(template, data):
    with tempfile.TemporaryDirectory() as tmp:
        out = _folder(Path(tmp), template, data)
        before = _snapshot(Path(tmp))
        try:
            path = make_report(out, figures=False)
        except ReportError:
            pass
        else:
            assert path == out / "report.md" and path.is_file()
        assert not _outside(before, _snapshot(Path(tmp)), "parent/s")


@pytest.fixture
def no_figures(monkeypatch):
    """Figures as placeholders written the same way (the fuzz is about the files)."""
    def placeholder(*args):
        report_mod.write_atomic(args[-1], b"png")
    for name in ("_figure_paths", "_figure_fronts", "_figure_box"):
        monkeypatch.setattr(report_mod, name, placeholder)


def _one_line_exit(argv: list[str], capsys) -> int:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    err = capsys.readouterr().err
    if code == 2:
        assert len(err.strip().splitlines()) == 1, err
        assert "Traceback" not in err
    return code


@FUZZ
@given(data=st.data())
def test_report_command(template, data, no_figures, capsys):
    with tempfile.TemporaryDirectory() as tmp:
        out = _folder(Path(tmp), template, data)
        before = _snapshot(Path(tmp))
        assert _one_line_exit(["report", "--out", str(out)], capsys) in (0, 2)
        assert not _outside(before, _snapshot(Path(tmp)), "parent/s")


# --------------------------------------------------------------------------- study arguments
def _value(choices: list[str]) -> st.SearchStrategy[str]:
    return st.sampled_from(choices) | st.text(max_size=12) | \
        st.integers(-10**30, 10**30).map(str) | st.sampled_from(["", "1e999", "nan", "x" * 300])


OPTIONS = {
    "--maps": _value(["cluttered", "paper-exp1,paper-exp1", "atlantis", "/dev/zero", "."]),
    "--algorithms": _value(["nsga2", "hmobbpso,nsga2", "pso"]),
    "--variants": _value(["rand/1", "best/1"]),
    "--runs": _value(["1", "0", "1000000000"]),
    "--n-gen": _value(["1", "0", "1" + "0" * 220]),
    "--pop-size": _value(["2", "1"]),
    "--F": _value(["0.5", "0", "3", "inf"]),
    "--jobs": _value(["1", "2", "0"]),
}
names = st.text(st.characters(blacklist_characters="/"), min_size=1, max_size=300).filter(
    lambda s: s not in (".", ".."))


@FUZZ
@given(options=st.dictionaries(st.sampled_from(sorted(OPTIONS)), st.just(None), max_size=5),
       data=st.data(), name=names)
def test_study_command_arguments(options, data, name, capsys, monkeypatch):
    executed = []
    monkeypatch.setattr(runner_mod, "_execute", lambda tasks, *a: executed.append(len(tasks)))
    argv = ["study", "--quiet", "--no-report", "--maps", "cluttered", "--algorithms", "nsga2",
            "--runs", "1", "--n-gen", "1"]
    for opt in options:
        argv += [opt, data.draw(OPTIONS[opt])]
    with tempfile.TemporaryDirectory() as tmp:
        parent = Path(tmp) / "parent"
        parent.mkdir()
        before = _snapshot(Path(tmp))
        code = _one_line_exit([*argv, "--out", str(parent / name)], capsys)
        assert code in (0, 2)
        changed = _outside(before, _snapshot(Path(tmp)), f"parent/{name}")
        assert changed <= {"parent"}, changed
