"""One progress bar for everything that takes a while: a study's runs, a run's generations.

On a terminal the line is redrawn in place and fitted to its width; on a pipe or a log file a
line is printed at every ``1/steps`` of the way, and at the end.
"""

from __future__ import annotations

import shutil
import sys
import time
from typing import TextIO

__all__ = ["ProgressBar", "clock"]


def clock(seconds: float) -> str:
    """``m:ss``, or ``h:mm:ss`` from one hour on (negative times count as 0)."""
    s = int(round(max(0.0, seconds)))
    h, rem = divmod(s, 3600)
    return f"{h}:{rem // 60:02d}:{rem % 60:02d}" if h else f"{rem // 60}:{rem % 60:02d}"


class ProgressBar:
    """``label [####----]tail`` on ``stream`` (stderr by default).

    ``total`` is the count at which the bar is full; ``steps`` how many lines a non-terminal
    stream gets over the whole way; ``fill``/``empty`` the bar's characters; ``clear_line``
    erases the rest of a terminal line; ``min_interval`` throttles terminal redraws.
    """

    def __init__(self, total: int, label: str = "", stream: TextIO | None = None,
                 width: int = 28, steps: int = 10, fill: str = "#", empty: str = "-",
                 clear_line: bool = False, min_interval: float = 0.0) -> None:
        self.total = max(int(total), 1)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.width, self.steps = width, steps
        self.fill, self.empty = fill, empty
        self.clear_line = clear_line
        self.min_interval = min_interval  # seconds between two redraws on a terminal
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.started = time.perf_counter()
        self._last_step = -1
        self._last_draw = 0.0
        self._open = False  # a terminal line is drawn and not yet ended

    @property
    def elapsed(self) -> float:
        """Seconds since the bar was made (or :meth:`restart`)."""
        return time.perf_counter() - self.started

    def restart(self) -> None:
        self.started = time.perf_counter()

    def text(self, done: int, tail: str) -> str:
        """The line for ``done`` of ``total``: the label shortened to fit a terminal."""
        label, width = self.label, self.width
        if self.tty:  # one terminal line, or the carriage return would not redraw it
            room = shutil.get_terminal_size((100, 24)).columns - 1 - len(tail) - 3
            width = max(min(width, room - len(label)), 8)
            if len(label) + width > room:
                label = label[:max(room - width - 1, 0)] + "…"
        filled = int(round(min(done / self.total, 1.0) * width))
        return f"{label} [{self.fill * filled}{self.empty * (width - filled)}]{tail}"

    def show(self, done: int, tail: str, force: bool = False) -> None:
        """Draw the bar at ``done`` (a new line on a pipe only at the next step or ``force``)."""
        finished = done >= self.total
        if self.tty:
            now = time.perf_counter()
            if not (force or finished or now - self._last_draw >= self.min_interval):
                return
            self.stream.write("\r" + self.text(done, tail) + ("\x1b[K" if self.clear_line else ""))
            self._open = not finished
            if finished:
                self.stream.write("\n")
            self._last_draw = now
        else:
            step = int(self.steps * min(done / self.total, 1.0))
            if not (force or finished or step > self._last_step):
                return
            self.stream.write(self.text(done, tail) + "\n")
            self._last_step = step
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line on a terminal (after an interrupted or unfinished run)."""
        if self.tty and self._open:
            self.stream.write("\n")
            self.stream.flush()
            self._open = False
