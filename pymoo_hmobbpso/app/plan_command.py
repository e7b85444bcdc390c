"""The ``plan`` subcommand: :func:`pymoo_hmobbpso.plan` on a map, with ``run``'s outputs."""

from __future__ import annotations

import argparse

from pymoo_hmobbpso.app.arguments import EXIT_USAGE, CLIError, _float_in, _int_at_least

__all__ = ["add_command", "cmd_plan"]


def add_command(subparsers: argparse._SubParsersAction) -> None:
    """Register ``hmobbpso plan`` on an argparse ``subparsers``."""
    p = subparsers.add_parser(
        "plan", help="plan the best verified front of paths (the package's best setup)",
        description="Plan paths with the package's best configuration (encoding chosen "
        "automatically, the best swarm, exact planner seeds, then refine_front); print the "
        "front and how far its shortest path is from the true shortest path, and write "
        "paths.png, front.png, front.json and front.geojson to OUTDIR.")
    p.add_argument("scenario", metavar="MAP-OR-FILE", help="built-in name or JSON file")
    p.add_argument("--start", type=float, nargs=2, metavar=("X", "Y"), default=None,
                   help="start point (default: the map's)")
    p.add_argument("--target", type=float, nargs=2, metavar=("X", "Y"), default=None,
                   help="target point (default: the map's)")
    p.add_argument("-o", "--out", default="hmobbpso-plan", metavar="OUTDIR",
                   help="output folder (default hmobbpso-plan)")
    p.add_argument("--seed", type=_int_at_least(0), default=1, metavar="SEED",
                   help="random seed (default 1)")
    p.add_argument("--time-limit", type=_float_in(0.0, low_open=True), default=None,
                   metavar="SECONDS",
                   help="seconds for the swarm runs (default: a fixed number of evaluations, "
                   "so the result repeats exactly)")
    p.set_defaults(func=cmd_plan)


def _scenario(spec: str, start, target):
    from pymoo_hmobbpso.errors import ScenarioError
    from pymoo_hmobbpso.scenario import Scenario

    try:
        scenario = Scenario.load(spec)
        if start is not None or target is not None:
            data = scenario.to_dict()
            if start is not None:
                data["start"] = list(start)
            if target is not None:
                data["target"] = list(target)
            scenario = Scenario.from_dict(data, source=spec)
    except ScenarioError as exc:  # bad input: a usage error
        raise CLIError(str(exc), EXIT_USAGE) from None
    return scenario


def cmd_plan(args: argparse.Namespace) -> int:
    """Plan, print the front and the limits, write the outputs."""
    from pymoo_hmobbpso.app.arguments import EXIT_NO_PATH
    from pymoo_hmobbpso.app.commands import _prepare_out
    from pymoo_hmobbpso.app.output import _plural, _write_path_outputs, front_table
    from pymoo_hmobbpso.errors import NoPathError
    from pymoo_hmobbpso.planning import plan

    scenario = _scenario(args.scenario, args.start, args.target)
    outdir = _prepare_out(args.out)
    try:
        result = plan(scenario, seed=args.seed, time_limit=args.time_limit)
    except NoPathError as exc:
        raise CLIError(str(exc), EXIT_NO_PATH) from None
    name = scenario.name or "scenario"
    print(f"plan on {name}, seed {args.seed}: {_plural(len(result), 'collision-free path')} "
          f"(sorted by length), {result.algorithm}, {result.n_eval} evaluations, "
          f"{result.wall_time:.1f} s")
    print(front_table(result.F, result.alpha, result.clearance))
    print(f"shortest path {result.best_length:.4f}, true shortest path "
          f"{result.shortest_length:.4f} (+{100 * result.gap:.4f} %)")
    st = result.encoding["st"]
    settings = {"command": "plan", "algorithm": result.algorithm, "seed": args.seed,
                "time_limit": args.time_limit, "n_eval": result.n_eval,
                "encoding": result.encoding, "shortest_length": result.shortest_length,
                "wall_time": result.wall_time, "alpha": result.alpha,
                "n_lines": st["n_lines"], "robot_radius": scenario.robot_radius}
    written = _write_path_outputs(scenario, result.paths, result.F, result.clearance, outdir,
                                  f"plan on {name}", settings)
    print("wrote " + ", ".join(str(p) for p in written))
    return 0
