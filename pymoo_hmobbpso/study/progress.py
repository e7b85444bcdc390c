"""A one-line progress bar with an ETA for a study's runs."""

from __future__ import annotations

import sys
import time
from typing import TextIO


def _clock(seconds: float) -> str:
    s = int(round(max(0.0, seconds)))
    h, rem = divmod(s, 3600)
    return f"{h}:{rem // 60:02d}:{rem % 60:02d}" if h else f"{rem // 60}:{rem % 60:02d}"


class Progress:
    """A one-line progress bar with an ETA on a stream (stderr by default).

    On a terminal the line is redrawn in place; otherwise a line is printed every 5 %.
    The ETA extrapolates the rate of the runs finished in this session.
    """

    def __init__(self, total: int, already_done: int, stream: TextIO | None = None,
                 enabled: bool = True, width: int = 24) -> None:
        self.total, self.base = total, already_done
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled and total > 0
        self.width = width
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self.new = self.failed = 0
        self._last_draw = 0.0
        self._last_step = -1
        self.draw(force=True)

    def line(self) -> str:
        done = self.base + self.new + self.failed
        frac = done / self.total if self.total else 1.0
        fill = int(round(frac * self.width))
        elapsed = time.perf_counter() - self.t0
        left = self.total - done
        if self.new + self.failed and left:
            eta = _clock(elapsed / (self.new + self.failed) * left)
        else:
            eta = "0:00" if not left else "?"
        failed = f"  {self.failed} failed" if self.failed else ""
        return (f"study [{'#' * fill}{'.' * (self.width - fill)}] {done}/{self.total} "
                f"{100 * frac:3.0f}%{failed}  elapsed {_clock(elapsed)}  ETA {eta}")

    def draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if self.tty:
            if force or now - self._last_draw > 0.2:
                self.stream.write("\r" + self.line() + "\x1b[K")
                self.stream.flush()
                self._last_draw = now
        else:
            done = self.base + self.new + self.failed
            step = int(20 * done / self.total)
            if force or step != self._last_step:
                self.stream.write(self.line() + "\n")
                self.stream.flush()
                self._last_step = step

    def update(self, ok: bool) -> None:
        if ok:
            self.new += 1
        else:
            self.failed += 1
        self.draw(force=self.base + self.new + self.failed == self.total)

    def close(self) -> None:
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()

