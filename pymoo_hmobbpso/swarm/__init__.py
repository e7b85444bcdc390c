"""The swarms: one engine, the four public algorithms, their operators.

The paper's method and its baselines (section IV, Table 1) as pymoo algorithms. The names are
imported on first use, so a module that needs one operator (the registry reads the DE
variants) does not load pymoo's whole algorithm machinery.
"""

from __future__ import annotations

from pymoo_hmobbpso.lazy import lazy_exports

_EXPORTS = {
    "HMOBBPSO": "algorithms", "MOCPSO": "algorithms", "MOLPSO": "algorithms",
    "MOLTPSO": "algorithms", "MultiObjectiveSwarm": "engine",
    "NoFeasibleSolutionWarning": "engine", "FeasibleArchive": "archives",
    "InfeasibleArchive": "archives", "DERepair": "repair", "PositionUpdate": "updates",
    "BareBonesUpdate": "updates", "ConstrictionUpdate": "updates",
    "LinearInertiaUpdate": "updates", "TimeVaryingUpdate": "updates",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
