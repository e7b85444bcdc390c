"""The swarms: one engine, the four public algorithms, their operators.

The paper's method and its baselines (section IV, Table 1) as pymoo algorithms. The names are
imported on first use, so a module that needs one operator (the registry reads the DE
variants) does not load pymoo's whole algorithm machinery.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "HMOBBPSO": "algorithms", "MOCPSO": "algorithms", "MOLPSO": "algorithms",
    "MOLTPSO": "algorithms", "MultiObjectiveSwarm": "engine",
    "NoFeasibleSolutionWarning": "engine", "FeasibleArchive": "archives",
    "InfeasibleArchive": "archives", "DERepair": "repair", "PositionUpdate": "updates",
    "BareBonesUpdate": "updates", "ConstrictionUpdate": "updates",
    "LinearInertiaUpdate": "updates", "TimeVaryingUpdate": "updates",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'pymoo_hmobbpso.swarm' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
