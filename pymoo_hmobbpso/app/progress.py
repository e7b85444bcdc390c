"""The progress bar of one run: a pymoo callback drawing one line per generation."""

from __future__ import annotations

from typing import IO, Any

import numpy as np

from pymoo_hmobbpso.progress import ProgressBar

__all__ = ["Progress"]


class Progress:
    """A pymoo callback drawing a one-line progress bar (a line per 10 % when not a TTY).

    Shows generation, evaluations, the size of the current front and the elapsed time.
    """

    def __init__(self, n_gen: int, label: str = "", stream: IO[str] | None = None,
                 width: int = 28) -> None:
        self.n_gen = max(int(n_gen), 1)
        self.bar = ProgressBar(self.n_gen, label=label, stream=stream, width=width, steps=10)

    def begin(self) -> None:
        """Show the empty bar before the first generation (which also compiles the kernels)."""
        self.bar.restart()
        self._show(0, 0, 0)

    # pymoo's minimize calls ``callback(algorithm)`` after every generation
    def __call__(self, algorithm: Any) -> None:
        self._show(int(algorithm.n_gen or 0), int(algorithm.evaluator.n_eval),
                   _front_size(algorithm))

    def _show(self, gen: int, n_eval: int, front: int) -> None:
        tail = (f" {gen:>{len(str(self.n_gen))}}/{self.n_gen} gen  {n_eval:>6} evals  "
                f"front {front:>3}  {self.bar.elapsed:6.1f} s")
        self.bar.show(gen, tail, force=gen == 0)

    def close(self) -> None:
        """End the bar's line (after an interrupted run)."""
        self.bar.close()


def _front_size(algorithm: Any) -> int:
    opt = getattr(algorithm, "opt", None)
    if opt is None or len(opt) == 0:
        return 0
    feas = opt.get("feas")
    return int(np.sum(feas)) if feas is not None else len(opt)
