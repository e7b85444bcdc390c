"""The progress bar of a study: runs done out of all, failures, elapsed time and an ETA."""

from __future__ import annotations

from typing import TextIO

from pymoo_hmobbpso.progress import ProgressBar, clock

__all__ = ["Progress"]


class Progress:
    """A study's one-line progress bar on a stream (stderr by default): a line every 5 %
    when not a terminal. The ETA extrapolates the rate of the runs finished in this session.
    """

    def __init__(self, total: int, already_done: int, stream: TextIO | None = None,
                 enabled: bool = True, width: int = 24) -> None:
        self.total, self.base = total, already_done
        self.enabled = enabled and total > 0
        self.bar = ProgressBar(total, label="study", stream=stream, width=width, steps=20,
                               empty=".", clear_line=True, min_interval=0.2)
        self.new = self.failed = 0
        self.draw(force=True)

    @property
    def done(self) -> int:
        return self.base + self.new + self.failed

    def line(self) -> str:
        """The bar's text now."""
        return self.bar.text(self.done, self._tail())

    def _tail(self) -> str:
        done, elapsed = self.done, self.bar.elapsed
        left = self.total - done
        if self.new + self.failed and left:
            eta = clock(elapsed / (self.new + self.failed) * left)
        else:
            eta = "0:00" if not left else "?"
        failed = f"  {self.failed} failed" if self.failed else ""
        frac = done / self.total if self.total else 1.0
        return (f" {done}/{self.total} {100 * frac:3.0f}%{failed}  elapsed {clock(elapsed)}  "
                f"ETA {eta}")

    def draw(self, force: bool = False) -> None:
        if self.enabled:
            self.bar.show(self.done, self._tail(), force=force)

    def update(self, ok: bool) -> None:
        if ok:
            self.new += 1
        else:
            self.failed += 1
        self.draw()

    def close(self) -> None:
        if self.enabled:
            self.bar.close()
