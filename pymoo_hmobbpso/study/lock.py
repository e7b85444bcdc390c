"""``OUT/.lock``: one study at a time per folder, also on a file system shared by hosts.

The owner record (host, pid, the process's start time, a nonce) is written to a temporary
file, flushed, and hard-linked into place with ``os.link``, which fails if a lock exists:
so the lock file, when it exists, is always complete. A lock counts as stale, and is taken
over, only when it was made on this host and its process is gone (dead, or its pid now
belongs to a process started later, or the machine has rebooted since). A lock of another
host, or one that cannot be read, is held: the message says how to clear it.
"""

from __future__ import annotations

import json
import os
import socket
import stat
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from pymoo_hmobbpso.errors import StudyError

LOCK_LIMIT = 4096


def _read(path: str) -> str | None:
    """The text of a small file, never following a link or waiting on a FIFO; None if unusable."""
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags)
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None
        return os.read(fd, LOCK_LIMIT).decode("utf-8").strip()
    except (OSError, UnicodeDecodeError):
        return None
    finally:
        os.close(fd)


def _boot_id() -> str | None:
    return _read("/proc/sys/kernel/random/boot_id")


def _process_start(pid: int) -> str | None:
    """The start time of ``pid`` in clock ticks since boot (Linux), else None."""
    stat = _read(f"/proc/{pid}/stat")
    if not stat or ")" not in stat:
        return None
    fields = stat.rsplit(")", 1)[1].split()
    return fields[19] if len(fields) > 19 else None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except (OverflowError, ValueError):
        return False
    return True


def owner_record() -> dict[str, Any]:
    """Who holds a lock: this host and process."""
    pid = os.getpid()
    return {"host": socket.gethostname(), "pid": pid, "boot": _boot_id(),
            "process_start": _process_start(pid), "nonce": os.urandom(8).hex(),
            "started": datetime.now(timezone.utc).isoformat(timespec="seconds")}


def _parse(text: str | None) -> dict[str, Any] | None:
    """The owner record of a lock file's text; an old lock holds only a pid."""
    if text is None:
        return None
    if text.isdigit() and len(text) < 12:
        return {"host": socket.gethostname(), "pid": int(text)}
    try:
        rec = json.loads(text)
    except (ValueError, RecursionError):
        return None
    ok = isinstance(rec, dict) and isinstance(rec.get("host"), str) and \
        isinstance(rec.get("pid"), int) and not isinstance(rec.get("pid"), bool)
    return rec if ok else None


def stale_reason(rec: dict[str, Any] | None) -> str | None:
    """Why a lock is stale (it may be taken over), or None when it is held."""
    if rec is None or rec["host"] != socket.gethostname():
        return None
    pid, boot = rec["pid"], rec.get("boot")
    if boot and _boot_id() and boot != _boot_id():
        return "the machine has restarted since"
    if not _alive(pid):
        return f"process {pid} has ended"
    start = rec.get("process_start")
    if start and _process_start(pid) not in (None, start):
        return f"pid {pid} now belongs to another process"
    return None


def _held_message(path: Path, rec: dict[str, Any] | None) -> str:
    hint = (f"if no study is running in {path.parent}, delete {path} after checking "
            "and start again")
    if rec is None:
        return f"{path} exists but cannot be read as a lock; {hint}"
    where = "this host" if rec["host"] == socket.gethostname() else f"host {rec['host']!r:.80}"
    since = f", started {rec['started']}" if isinstance(rec.get("started"), str) else ""
    return (f"another study (pid {rec['pid']} on {where}{since}) holds {path}; {hint}")


class StudyLock:
    """A context manager holding ``OUT/.lock``; raises :class:`StudyError` if it is held."""

    def __init__(self, out: Path) -> None:
        self.path = Path(out) / ".lock"
        self.text: str | None = None

    def __enter__(self) -> StudyLock:
        rec = owner_record()
        text = json.dumps(rec)
        tmp = self.path.with_name(f".lock.{rec['pid']}.{rec['nonce']}.tmp")
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        try:
            for _ in range(3):
                if self._link(tmp, text):
                    self.text = text
                    return self
                seen = _read(str(self.path))
                if seen is None and not os.path.lexists(self.path):
                    continue  # released meanwhile
                held = _parse(seen)
                if stale_reason(held) is None:
                    raise StudyError(_held_message(self.path, held))
                self._break(seen or "", rec["nonce"])
            raise StudyError(f"cannot take {self.path}: other studies are starting in "
                             f"{self.path.parent}; if none is running, delete {self.path} "
                             "after checking and start again")
        finally:
            tmp.unlink(missing_ok=True)

    def _link(self, tmp: Path, text: str) -> bool:
        try:
            os.link(tmp, self.path)
            return True
        except FileExistsError:
            return False
        except OSError:  # a file system without hard links: exclusive create instead
            try:
                fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                return False
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)  # a reader seeing it empty meanwhile counts it as held
            return True

    def _break(self, seen: str, nonce: str) -> None:
        """Remove a stale lock, unless another study took the lock since we read it."""
        grave = self.path.with_name(f".lock.stale.{os.getpid()}.{nonce}")
        try:
            os.rename(self.path, grave)
        except FileNotFoundError:
            return
        try:
            if (_read(str(grave)) or "") != seen:  # a fresh lock: put it back
                try:
                    os.link(grave, self.path)
                except FileExistsError:
                    pass
                raise StudyError(_held_message(self.path, _parse(_read(str(grave)))))
        finally:
            grave.unlink(missing_ok=True)

    def __exit__(self, *exc: object) -> None:
        if self.text is not None and _read(str(self.path)) == self.text:
            self.path.unlink(missing_ok=True)
        self.text = None
