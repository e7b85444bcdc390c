"""pymoo-hmobbpso: multi-objective particle swarms for mobile-robot path planning.

The public names are imported lazily so that ``import pymoo_hmobbpso`` stays cheap
and the geometry kernels are compiled only when a problem is first evaluated.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_EXPORTS = {
    "Scenario": "scenario",
    "ScenarioError": "errors",
    "HMOBBPSOError": "errors",
    "StudyError": "errors",
    "PathPlanning": "problem",
    "HMOBBPSO": "swarm",
    "MOCPSO": "swarm",
    "MOLPSO": "swarm",
    "MOLTPSO": "swarm",
    "optimise": "optimise",
    "Front": "optimise",
    "Spacing": "indicators",
    "Coverage": "indicators",
    "run_study": "study",
    "shortest_encoded_path": "planners",
    "safest_encoded_path": "planners",
    "shortest_path": "planners",
    "PlannerSampling": "planners",
    "NoPathError": "errors",
    "tradeoff_encoded_paths": "planners",
    "plan": "plan",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'pymoo_hmobbpso' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
