"""``hmobbpso import``: an occupancy grid, GeoJSON or WKT file to a scenario JSON file."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from pymoo_hmobbpso.scenario import Scenario

__all__ = ["add_command", "cmd_import", "import_options"]


def import_options(args: argparse.Namespace) -> dict[str, Any]:
    """The importer options given on the command line (only those given)."""
    opts: dict[str, Any] = {}
    for key in ("resolution", "tolerance", "min_speck_area", "robot_radius"):
        value = getattr(args, key, None)
        if value is not None:
            opts[key] = value
    if getattr(args, "origin", None) is not None:
        opts["origin"] = tuple(args.origin)
    if getattr(args, "unknown_free", False):
        opts["unknown"] = "free"
    if getattr(args, "planar", False):
        opts["coordinates"] = "planar"
    return opts


def cmd_import(args: argparse.Namespace) -> int:
    """Read MAP, validate it, write the scenario file."""
    from pymoo_hmobbpso.app.arguments import CLIError

    opts = import_options(args)
    suffix = Path(args.map).suffix.lower()
    if suffix in Scenario.GEOJSON_SUFFIXES + (".json",):
        opts.pop("resolution", None)
        opts.pop("tolerance", None)
        opts.pop("min_speck_area", None)
        opts.pop("origin", None)
        opts.pop("unknown", None)
    elif suffix in Scenario.GRID_SUFFIXES:
        opts.pop("coordinates", None)
    else:
        for key in ("resolution", "tolerance", "min_speck_area", "origin", "unknown",
                    "coordinates"):
            opts.pop(key, None)
    sc = Scenario.load(args.map, start=args.start, target=args.target, **opts)
    if args.name:
        sc.name = args.name
    out = Path(args.output)
    if out.parent != Path("") and not out.parent.is_dir():
        raise CLIError(f"cannot write {args.output!r}: folder {str(out.parent)!r} does not exist")
    sc.to_file(out)
    n_v = sum(len(v) + sum(len(h) for h in hs) for v, hs in zip(sc.obstacles, sc.holes,
                                                              strict=True))
    n_h = sum(len(hs) for hs in sc.holes)
    print(f"wrote {out}: {sc.n_obstacles} obstacles ({n_h} holes, {n_v} vertices), bounds "
          f"{tuple(sc.bounds)}, start {tuple(sc.start.tolist())}, target "
          f"{tuple(sc.target.tolist())}")
    return 0


def _point(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def add_command(subparsers: Any) -> None:
    """Register ``hmobbpso import`` on the main parser's subparsers."""
    p = subparsers.add_parser(
        "import", help="turn an occupancy grid, GeoJSON or WKT map into a scenario file",
        description="Read a ROS map_server YAML (or a PGM/PNG image), a GeoJSON or a WKT file, "
        "validate it and write a scenario JSON file (docs/real-maps.md).")
    p.add_argument("map", metavar="MAP", help="MAP.yaml, IMAGE.pgm/.png, FILE.geojson or FILE.wkt")
    p.add_argument("--start", nargs=2, type=_point, metavar=("X", "Y"),
                   help="start (world coordinates); needed unless the file has one")
    p.add_argument("--target", nargs=2, type=_point, metavar=("X", "Y"),
                   help="target (world coordinates); needed unless the file has one")
    p.add_argument("-o", "--output", default="scenario.json", metavar="FILE",
                   help="scenario file to write (default scenario.json)")
    p.add_argument("--name", default=None, help="scenario name (default: the file's stem)")
    p.add_argument("--robot-radius", type=_point, default=None, metavar="R",
                   help="inflate the obstacles by R")
    g = p.add_argument_group("occupancy grids")
    g.add_argument("--resolution", type=_point, default=None, metavar="M",
                   help="cell size of a bare image (default 1; a YAML gives its own)")
    g.add_argument("--origin", nargs=2, type=_point, default=None, metavar=("X", "Y"),
                   help="world position of the image's lower-left corner (default 0 0)")
    g.add_argument("--unknown-free", action="store_true",
                   help="treat unknown cells as free (default: occupied)")
    g.add_argument("--tolerance", type=_point, default=None, metavar="T",
                   help="simplification tolerance in world units (default half a cell; 0 "
                   "keeps the exact cells)")
    g.add_argument("--min-speck-area", type=_point, default=None, metavar="A",
                   help="drop blocked regions smaller than A (world units^2; default: keep "
                   "all)")
    g = p.add_argument_group("GeoJSON")
    g.add_argument("--planar", action="store_true",
                   help="the coordinates are planar even if they look like longitude/latitude")
    p.set_defaults(func=cmd_import)
