"""Real maps in: occupancy grids (ROS map_server YAML, PGM/PNG), GeoJSON, WKT, and a
floor-plan generator. The readers return what a :class:`~pymoo_hmobbpso.Scenario` is built
from (``Scenario.from_occupancy_grid``, ``from_geojson`` and ``from_wkt`` call them) and raise
:class:`~pymoo_hmobbpso.errors.ScenarioError` naming the file and item. See
``docs/real-maps.md``."""

from pymoo_hmobbpso.importers.floorplan import floor_plan
from pymoo_hmobbpso.importers.grid import (
    OccupancyGrid,
    grid_polygons,
    read_occupancy_grid,
    scenario_args_from_grid,
    write_occupancy_grid,
)
from pymoo_hmobbpso.importers.vector import scenario_args_from_geojson, scenario_args_from_wkt

__all__ = ["OccupancyGrid", "read_occupancy_grid", "grid_polygons", "scenario_args_from_grid",
           "write_occupancy_grid", "scenario_args_from_geojson",
           "scenario_args_from_wkt", "floor_plan"]
