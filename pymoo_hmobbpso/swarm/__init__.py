"""The swarms: one engine, the four public algorithms, their operators.

The paper's method and its baselines (section IV, Table 1) as pymoo algorithms.
"""

from pymoo_hmobbpso.swarm.algorithms import HMOBBPSO, MOCPSO, MOLPSO, MOLTPSO
from pymoo_hmobbpso.swarm.archives import FeasibleArchive, InfeasibleArchive
from pymoo_hmobbpso.swarm.engine import MultiObjectiveSwarm, NoFeasibleSolutionWarning
from pymoo_hmobbpso.swarm.repair import DERepair
from pymoo_hmobbpso.swarm.updates import (
    BareBonesUpdate,
    ConstrictionUpdate,
    LinearInertiaUpdate,
    PositionUpdate,
    TimeVaryingUpdate,
)

__all__ = [
    "HMOBBPSO", "MOCPSO", "MOLPSO", "MOLTPSO", "MultiObjectiveSwarm",
    "NoFeasibleSolutionWarning", "FeasibleArchive", "InfeasibleArchive", "DERepair",
    "PositionUpdate", "BareBonesUpdate", "ConstrictionUpdate", "LinearInertiaUpdate",
    "TimeVaryingUpdate",
]
