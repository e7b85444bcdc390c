"""The four public swarms: one engine, four position updates (paper IV and Table 1).

Each is a drop-in for pymoo's ``NSGA2()``::

    from pymoo.optimize import minimize
    res = minimize(problem, HMOBBPSO(), ("n_gen", 200), seed=1, verbose=True)
    res.X, res.F            # the feasible archive (None if nothing feasible was found)
    res.algorithm.infeasible_archive

All keyword arguments of :class:`~pymoo_hmobbpso.swarm.engine.MultiObjectiveSwarm` are accepted
(``pop_size``, ``archive_size``, ``infeasible_archive_size``, ``variant``, ``F``,
``infeasible_leader_probability``, ...). The DE repair runs in all four, as in the paper.
"""

from __future__ import annotations

from typing import Any

from pymoo_hmobbpso.swarm.engine import MultiObjectiveSwarm
from pymoo_hmobbpso.swarm.updates import (
    BareBonesUpdate,
    ConstrictionUpdate,
    LinearInertiaUpdate,
    PositionUpdate,
    TimeVaryingUpdate,
)

__all__ = ["HMOBBPSO", "MOCPSO", "MOLPSO", "MOLTPSO"]


class HMOBBPSO(MultiObjectiveSwarm):
    """Hybrid multi-objective bare-bones PSO with DE repair: the paper's method (eq. 13)."""

    def __init__(self, update: PositionUpdate | None = None, **kwargs: Any) -> None:
        super().__init__(update=update or BareBonesUpdate(), **kwargs)


class MOCPSO(MultiObjectiveSwarm):
    """Baseline: velocity PSO with constriction, w = 0.729, c1 = c2 = 1.49."""

    def __init__(self, update: PositionUpdate | None = None, **kwargs: Any) -> None:
        super().__init__(update=update or ConstrictionUpdate(), **kwargs)


class MOLPSO(MultiObjectiveSwarm):
    """Baseline: velocity PSO, w 0.9 -> 0.4 linearly over the run, c1 = c2 = 2."""

    def __init__(self, update: PositionUpdate | None = None, **kwargs: Any) -> None:
        super().__init__(update=update or LinearInertiaUpdate(), **kwargs)


class MOLTPSO(MultiObjectiveSwarm):
    """Baseline: velocity PSO, w 0.9 -> 0.4, c1 2.5 -> 0.5, c2 0.5 -> 2.5 (time-varying)."""

    def __init__(self, update: PositionUpdate | None = None, **kwargs: Any) -> None:
        super().__init__(update=update or TimeVaryingUpdate(), **kwargs)
