"""pymoo-hmobbpso: multi-objective particle swarms for mobile-robot path planning.

The public names are imported lazily so that ``import pymoo_hmobbpso`` stays cheap
and the geometry kernels are compiled only when a problem is first evaluated.
"""

from __future__ import annotations

from pymoo_hmobbpso.lazy import lazy_exports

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
    "plan": "planning",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
