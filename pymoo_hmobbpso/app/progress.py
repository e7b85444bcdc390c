"""The progress bar of one run: a pymoo callback drawing one line per generation."""

from __future__ import annotations

import shutil
import sys
import time
from typing import IO, Any

import numpy as np

__all__ = ["Progress"]


class Progress:
    """A pymoo callback drawing a one-line progress bar (a line per 10 % when not a TTY).

    Shows generation, evaluations, the size of the current front and the elapsed time.
    """

    def __init__(self, n_gen: int, label: str = "", stream: IO[str] | None = None,
                 width: int = 28) -> None:
        self.n_gen = max(int(n_gen), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start = time.perf_counter()
        self._next_report = 0

    def begin(self) -> None:
        """Show the empty bar before the first generation (which also compiles the kernels)."""
        self.start = time.perf_counter()
        self._show(0, 0, 0)

    # pymoo's minimize calls ``callback(algorithm)`` after every generation
    def __call__(self, algorithm: Any) -> None:
        self._show(int(algorithm.n_gen or 0), int(algorithm.evaluator.n_eval),
                   _front_size(algorithm))

    def _show(self, gen: int, n_eval: int, front: int) -> None:
        done = min(gen / self.n_gen, 1.0)
        elapsed = time.perf_counter() - self.start
        tail = (f" {gen:>{len(str(self.n_gen))}}/{self.n_gen} gen  {n_eval:>6} evals  "
                f"front {front:>3}  {elapsed:6.1f} s")
        label, width = self.label, self.width
        if self.tty:  # one terminal line, or the carriage return would not redraw it
            room = shutil.get_terminal_size((100, 24)).columns - 1 - len(tail) - 3
            width = max(min(width, room - len(label)), 8)
            if len(label) + width > room:
                label = label[:max(room - width - 1, 0)] + "…"
        filled = int(round(done * width))
        text = f"{label} [{'#' * filled}{'-' * (width - filled)}]{tail}"
        if self.tty:
            self.stream.write("\r" + text)
            if gen >= self.n_gen:
                self.stream.write("\n")
        elif gen >= self._next_report or gen >= self.n_gen:
            self.stream.write(text + "\n")
            self._next_report = gen + max(self.n_gen // 10, 1)
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line (after an interrupted run)."""
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _front_size(algorithm: Any) -> int:
    opt = getattr(algorithm, "opt", None)
    if opt is None or len(opt) == 0:
        return 0
    feas = opt.get("feas")
    return int(np.sum(feas)) if feas is not None else len(opt)
