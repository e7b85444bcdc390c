"""The study folder on disk: bounded reads that stay inside it, atomic writes, run files.

A study folder is untrusted input. Every path taken from one of its files must name a
regular file inside the folder (no ``..``, no absolute path, no symbolic link), every file
is read with a size cap, and every problem is a :class:`StudyError` that names the file.
The program writes only where its caller said: inside the chosen folder, through
:func:`write_atomic`, which never follows a symbolic link planted there.
"""

from __future__ import annotations

import json
import os
import stat
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pymoo_hmobbpso.errors import CorruptRunFile, StudyError
from pymoo_hmobbpso.scenario import Scenario
from pymoo_hmobbpso.study.schema import (
    MANIFEST_LIMIT,
    RUN_FORMAT,
    RUN_LIMIT,
    RUN_VERSION,
    STUDY_FORMAT,
    STUDY_VERSION,
    _canonical,
    _sha256,
    check_manifest,
    check_name,
    check_run_document,
)

__all__ = ["load_run", "load_manifest", "write_run", "scenario_digest", "read_json",
           "inside", "real_folder", "write_atomic", "RUN_FORMAT", "RUN_VERSION",
           "STUDY_FORMAT", "STUDY_VERSION"]

#: Deepest nesting of lists and objects accepted in a study file (ours need 4).
MAX_DEPTH = 32
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_NONBLOCK = getattr(os, "O_NONBLOCK", 0)  # a FIFO planted in the folder must not block


def scenario_digest(scenario: Scenario) -> str:
    """SHA-256 of the scenario's canonical JSON (a changed map invalidates its runs)."""
    return _sha256(_canonical(scenario.to_dict()))


# --------------------------------------------------------------------------- reading
def inside(out: Path, rel: Any, source: str) -> Path:
    """``out / rel`` for a relative path read from ``source``, or :class:`StudyError`.

    ``rel`` must be a ``/``-separated relative path of valid names (no ``..``, no empty or
    hidden component) that contains no symbolic link below ``out``.
    """
    if not isinstance(rel, str) or not rel or rel.startswith("/"):
        raise StudyError(f"{source}: {rel!r} is not a relative path inside the study folder")
    parts = rel.split("/")
    for part in parts:
        check_name(part, f"{source}: path component of {rel[:80]!r}")
    path = out.joinpath(*parts)
    try:
        real = path.resolve()
        expected = out.resolve().joinpath(*parts)
    except (OSError, RuntimeError) as exc:  # RuntimeError: a symlink loop (Python < 3.13)
        raise StudyError(f"{source}: cannot resolve {rel!r} ({exc})") from None
    if real != expected:
        raise StudyError(f"{path}: a symbolic link in the study folder; "
                         "its files must be regular files inside it")
    return path


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number JSON allows")


def _finite_float(text: str) -> float:
    x = float(text)
    if x in (float("inf"), float("-inf")):
        raise ValueError(f"number {text[:40]} is out of range")
    return x


def _bounded_int(text: str) -> int:
    if len(text.lstrip("-")) > 18:
        raise ValueError(f"integer {text[:40]}... is too large")
    return int(text)


def _depth_ok(doc: Any) -> bool:
    stack = [(doc, 1)]
    while stack:
        obj, depth = stack.pop()
        if isinstance(obj, (dict, list)):
            if depth > MAX_DEPTH:
                return False
            stack.extend((v, depth + 1) for v in (obj.values() if isinstance(obj, dict) else obj))
    return True


def read_json(path: Path, limit: int, error: type[StudyError] = StudyError) -> Any:
    """The JSON document in the regular file ``path``, of at most ``limit`` bytes.

    Raises ``FileNotFoundError`` if it is absent and ``error`` (naming the file) if it is a
    symbolic link or not a regular file, too large, not UTF-8, not JSON, holds NaN,
    infinite or huge numbers, or nests deeper than :data:`MAX_DEPTH`.
    """
    try:
        fd = os.open(path, os.O_RDONLY | _NOFOLLOW | _NONBLOCK)
    except FileNotFoundError:
        raise
    except OSError as exc:
        why = "a symbolic link" if os.path.islink(path) else exc.strerror
        raise error(f"{path}: cannot read it ({why})") from None
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{path}: not a regular file")
        if st.st_size > limit:
            raise error(f"{path}: {st.st_size} bytes, more than the limit of {limit}")
        try:
            data = fh.read(limit + 1)
        except OSError as exc:
            raise error(f"{path}: cannot read it ({exc.strerror})") from None
    if len(data) > limit:
        raise error(f"{path}: more than the limit of {limit} bytes")
    try:
        doc = json.loads(data.decode("utf-8"), parse_constant=_reject_constant,
                         parse_float=_finite_float, parse_int=_bounded_int)
    except UnicodeDecodeError:
        raise error(f"{path}: not UTF-8 text") from None
    except RecursionError:
        raise error(f"{path}: nested too deeply") from None
    except ValueError as exc:  # json.JSONDecodeError is one
        raise error(f"{path}: not valid JSON ({exc})") from None
    if not _depth_ok(doc):
        raise error(f"{path}: nested deeper than {MAX_DEPTH} levels")
    return doc


def load_run(path: str | Path) -> dict[str, Any]:
    """The ``run`` dict of a run file, after checking its size, format, checksum and schema.

    Raises :class:`CorruptRunFile` naming the file (``FileNotFoundError`` if it is absent).
    """
    p = Path(path)
    doc = read_json(p, RUN_LIMIT, CorruptRunFile)
    run = check_run_document(doc, str(p))
    if doc["sha256"] != _sha256(_canonical(run)):
        raise CorruptRunFile(f"{p}: checksum mismatch")
    return run


def load_manifest(out: str | Path) -> dict[str, Any]:
    """The checked ``study.json`` of a study folder; :class:`StudyError` naming what is wrong."""
    p = Path(out) / "study.json"
    try:
        doc = read_json(p, MANIFEST_LIMIT)
    except FileNotFoundError:
        raise StudyError(f"{out}: no study.json here; run 'hmobbpso study --out {out}' first") \
            from None
    return check_manifest(doc, str(p))


# --------------------------------------------------------------------------- writing
def real_folder(out: Path, *parts: str) -> Path:
    """``out/parts...``, created if absent; :class:`StudyError` if a file or link is in the way."""
    folder = out
    for part in parts:
        folder = folder / part
        try:
            folder.mkdir()
        except FileExistsError:
            pass
        except OSError as exc:
            raise StudyError(f"cannot create {folder}: {exc.strerror}") from None
        if not stat.S_ISDIR(os.lstat(folder).st_mode):  # a file, or a symlink to anywhere
            raise StudyError(f"{folder} is in the way: it must be a folder, not a file or a "
                             "symbolic link; move it away")
    return folder


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write ``data`` to a fresh temporary file beside ``path``, flush it, rename it over.

    The rename replaces whatever ``path`` was (a symbolic link included) and never writes
    through a link; a reader sees the old file or the complete new one.
    """
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    if os.path.lexists(tmp):
        os.unlink(tmp)
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW, 0o644)
    with os.fdopen(fd, "wb") as fh:
        fh.write(data.encode("utf-8") if isinstance(data, str) else data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    try:  # make the rename itself durable
        dfd = os.open(path.parent, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. a platform without directory handles
        return
    try:
        os.fsync(dfd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(dfd)


def write_run(path: str | Path, run: Mapping[str, Any]) -> None:
    """Store a run atomically with its checksum (creating its folder)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    body = _canonical(run)
    doc = {"format": RUN_FORMAT, "version": RUN_VERSION, "sha256": _sha256(body), "run": run}
    write_atomic(path, json.dumps(doc, allow_nan=False) + "\n")


def _write_manifest(out: Path, manifest: Mapping[str, Any],
                    sessions: Sequence[Mapping[str, Any]]) -> None:
    """Store ``study.json``: the design and the sessions so far."""
    write_atomic(out / "study.json",
                 json.dumps({**manifest, "sessions": list(sessions)}, indent=1) + "\n")


def _design(manifest: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in manifest.items() if k != "sessions"}


def remove_temporaries(out: Path) -> None:
    """Delete ``runs/*/.*.tmp`` left by a killed study, in real folders only."""
    try:
        maps = list(os.scandir(out / "runs"))
    except (FileNotFoundError, NotADirectoryError):
        return
    for entry in maps:
        if not entry.is_dir(follow_symlinks=False):
            continue
        for f in os.scandir(entry.path):
            if f.name.startswith(".") and f.name.endswith(".tmp") and \
                    not f.is_dir(follow_symlinks=False):
                os.unlink(f.path)
