"""Real maps in: occupancy grids (ROS map_server YAML, PGM/PNG), GeoJSON, WKT, and a
floor-plan generator. Every reader returns a :class:`~pymoo_hmobbpso.Scenario` (or the
grid) and raises :class:`~pymoo_hmobbpso.errors.ScenarioError` naming the file and item.
See ``docs/real-maps.md``."""

from pymoo_hmobbpso.importers.floorplan import floor_plan
from pymoo_hmobbpso.importers.grid import (
    OccupancyGrid,
    grid_polygons,
    read_occupancy_grid,
    scenario_from_grid,
    write_occupancy_grid,
)
from pymoo_hmobbpso.importers.vector import scenario_from_geojson, scenario_from_wkt

__all__ = ["OccupancyGrid", "read_occupancy_grid", "grid_polygons", "scenario_from_grid",
           "write_occupancy_grid", "scenario_from_geojson", "scenario_from_wkt", "floor_plan"]
