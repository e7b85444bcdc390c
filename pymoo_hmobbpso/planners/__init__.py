"""Exact reference planners: the best paths the encoding can express, and the true shortest path.

How they work is in ``docs/planners.md``.
"""

from pymoo_hmobbpso.planners.base import (
    DEFAULT_RESOLUTION,
    NoPathError,
    PlannedPath,
    PlannerSeedingWarning,
)
from pymoo_hmobbpso.planners.encoded import (
    safest_encoded_path,
    shortest_encoded_path,
    tradeoff_encoded_paths,
)
from pymoo_hmobbpso.planners.front import (
    FRONT_RESOLUTION,
    ParetoFront,
    front_cache_dir,
    pareto_front_of,
)
from pymoo_hmobbpso.planners.sampling import PlannerSampling, resolve_sampling
from pymoo_hmobbpso.planners.visibility import shortest_path

__all__ = [
    "DEFAULT_RESOLUTION",
    "FRONT_RESOLUTION",
    "NoPathError",
    "ParetoFront",
    "PlannedPath",
    "PlannerSampling",
    "PlannerSeedingWarning",
    "front_cache_dir",
    "pareto_front_of",
    "resolve_sampling",
    "safest_encoded_path",
    "shortest_encoded_path",
    "shortest_path",
    "tradeoff_encoded_paths",
]
