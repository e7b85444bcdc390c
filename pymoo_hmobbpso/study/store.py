"""The study folder on disk: run files with checksums, the manifest, the lock."""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pymoo_hmobbpso.errors import CorruptRunFile, StudyError
from pymoo_hmobbpso.scenario import Scenario

RUN_FORMAT, RUN_VERSION = "pymoo-hmobbpso-run", 1
STUDY_FORMAT, STUDY_VERSION = "pymoo-hmobbpso-study", 1


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def scenario_digest(scenario: Scenario) -> str:
    """SHA-256 of the scenario's canonical JSON (a changed map invalidates its runs)."""
    return _sha256(_canonical(scenario.to_dict()))



def _write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, flush it to disk, then rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    try:  # make the rename itself durable
        fd = os.open(path.parent, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. a platform without directory handles
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def write_run(path: Path, run: Mapping[str, Any]) -> None:
    """Store a run atomically with its checksum."""
    body = _canonical(run)
    doc = {"format": RUN_FORMAT, "version": RUN_VERSION, "sha256": _sha256(body), "run": run}
    _write_atomic(path, json.dumps(doc, allow_nan=False) + "\n")



def load_run(path: str | Path) -> dict[str, Any]:
    """The ``run`` dict of a run file, after checking its format and checksum."""
    p = Path(path)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CorruptRunFile(f"{p}: unreadable ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != RUN_FORMAT or "run" not in doc:
        raise CorruptRunFile(f"{p}: not a run file")
    if doc.get("version") != RUN_VERSION:
        raise CorruptRunFile(f"{p}: run file version {doc.get('version')!r} is not supported")
    try:
        ok = doc.get("sha256") == _sha256(_canonical(doc["run"]))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise CorruptRunFile(f"{p}: checksum mismatch")
    return doc["run"]




def load_manifest(out: str | Path) -> dict[str, Any]:
    """The ``study.json`` of a study folder; :class:`StudyError` if there is none."""
    p = Path(out) / "study.json"
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise StudyError(f"{out}: no study.json here; run 'hmobbpso study --out {out}' first") \
            from None
    except (OSError, json.JSONDecodeError) as exc:
        raise StudyError(f"{p}: unreadable ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != STUDY_FORMAT:
        raise StudyError(f"{p}: not a study manifest")
    return doc


def _write_manifest(out: Path, manifest: Mapping[str, Any],
                    sessions: Sequence[Mapping[str, Any]]) -> None:
    """Store ``study.json``: the design and the sessions so far."""
    _write_atomic(out / "study.json",
                  json.dumps({**manifest, "sessions": list(sessions)}, indent=1) + "\n")


def _design(manifest: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in manifest.items() if k != "sessions"}



class _Lock:
    """``OUT/.lock`` with the owner's pid: one study at a time per folder."""

    def __init__(self, out: Path) -> None:
        self.path = out / ".lock"

    def __enter__(self) -> _Lock:
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                try:
                    pid = int(self.path.read_text().strip() or "0")
                except (OSError, ValueError):
                    pid = 0
                if pid and pid != os.getpid() and _alive(pid):
                    raise StudyError(f"another study (pid {pid}) is running in "
                                     f"{self.path.parent}") from None
                self.path.unlink(missing_ok=True)  # left by a killed study
                continue
            with os.fdopen(fd, "w") as fh:
                fh.write(str(os.getpid()))
            return self
        raise StudyError(f"cannot lock {self.path}")

    def __exit__(self, *exc: object) -> None:
        self.path.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
