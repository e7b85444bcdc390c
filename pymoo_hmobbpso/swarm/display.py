"""The verbose table of the swarms: what a run is doing, one line per generation.

Columns: ``n_gen``, ``n_eval`` (the DE repair's evaluations included), ``n_feas`` (feasible
particles in the swarm), ``n_arch`` / ``n_iarch`` (feasible / infeasible archive sizes),
``cv_min`` (least constraint degree in the swarm) and ``f1_min``, ``f2_min``, ... (best
value of each objective in the feasible archive; "-" while it is empty).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pymoo.util.display.column import Column
from pymoo.util.display.output import Output

__all__ = ["SwarmOutput"]


class SwarmOutput(Output):
    """pymoo ``Output`` for :class:`~pymoo_hmobbpso.swarm.engine.MultiObjectiveSwarm`."""

    def __init__(self) -> None:
        super().__init__()
        self.n_feas = Column("n_feas", width=6)
        self.n_arch = Column("n_arch", width=6)
        self.n_iarch = Column("n_iarch", width=7)
        self.cv_min = Column("cv_min", width=12)
        self.f_min: list[Column] = []

    def initialize(self, algorithm: Any) -> None:
        """Add the columns; the objective columns depend on the problem's ``n_obj``."""
        self.f_min = [Column(f"f{k + 1}_min", width=12) for k in range(algorithm.problem.n_obj)]
        self.columns += [self.n_feas, self.n_arch, self.n_iarch, self.cv_min, *self.f_min]

    def update(self, algorithm: Any) -> None:
        """Read the swarm state after a generation."""
        super().update(algorithm)
        cv = algorithm.pop.get("CV")[:, 0]
        self.n_feas.set(int(np.sum(cv <= 0.0)))
        self.n_arch.set(len(algorithm.feasible_archive))
        self.n_iarch.set(len(algorithm.infeasible_archive))
        self.cv_min.set(float(cv.min()))
        archive = algorithm.feasible_archive
        best = archive.get("F").min(axis=0) if len(archive) > 0 else [None] * len(self.f_min)
        for column, value in zip(self.f_min, best, strict=True):
            column.set(None if value is None else float(value))
