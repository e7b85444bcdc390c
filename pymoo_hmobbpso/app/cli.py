"""The ``hmobbpso`` command line (also ``python -m pymoo_hmobbpso``).

Subcommands: ``demo``, ``scenarios``, ``show``, ``run``, ``gui``, and ``study`` / ``report``
(in :mod:`pymoo_hmobbpso.app.study_commands`). Bad input ends with one line on stderr and a
non-zero exit code, Ctrl-C with code 130. ``HMOBBPSO_DEBUG=1`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Callable, Sequence

from pymoo_hmobbpso import __version__
from pymoo_hmobbpso.app.arguments import (
    ALGORITHM_CHOICES,
    EXIT_INTERRUPTED,
    EXIT_USAGE,
    VARIANT_CHOICES,
    CLIError,
    _float_in,
    _int_at_least,
    _Parser,
)
from pymoo_hmobbpso.errors import HMOBBPSOError

__all__ = ["main", "build_parser"]


def _command(name: str) -> Callable[[argparse.Namespace], int]:
    """The subcommand ``name`` of :mod:`pymoo_hmobbpso.app.commands`, imported when it runs:
    ``--help`` and ``--version`` load no optimiser and compile no kernel."""
    def run(args: argparse.Namespace) -> int:
        from pymoo_hmobbpso.app import commands

        return getattr(commands, name)(args)

    run.__name__ = name
    return run


def _add_budget(p: argparse.ArgumentParser, n_gen: int = 200) -> None:
    p.add_argument("--n-gen", type=_int_at_least(1), default=n_gen, metavar="N",
                   help=f"generations (default {n_gen})")
    p.add_argument("--seed", type=_int_at_least(0), default=1, metavar="SEED",
                   help="random seed (default 1)")


def _add_algorithm(p: argparse.ArgumentParser) -> None:
    p.add_argument("--algorithm", "-a", choices=ALGORITHM_CHOICES, default="hmobbpso",
                   metavar="NAME",
                   help=f"one of {', '.join(ALGORITHM_CHOICES)} (default hmobbpso)")
    p.add_argument("--variant", choices=VARIANT_CHOICES, default=None, metavar="VARIANT",
                   help=f"DE mutation of the swarms, one of {', '.join(VARIANT_CHOICES)} "
                   "(default rand/1; not for nsga2)")


def _add_demo(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="plan paths on paper-exp1 with HMOBBPSO and plot them",
                       description="HMOBBPSO on the paper's first map (200 generations, seed 1): "
                       "prints the front and writes paths.png, front.png, front.json and "
                       "front.geojson.")
    p.add_argument("--out", "-o", default="demo-out", metavar="OUTDIR",
                   help="output folder (default demo-out)")
    p.add_argument("--scenario", default="paper-exp1", metavar="MAP-OR-FILE",
                   help="map (default paper-exp1)")
    _add_budget(p)
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    p.set_defaults(func=_command("cmd_demo"))


def _add_scenarios(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("scenarios", help="list the built-in maps",
                       description="List the built-in maps with their start, target and size.")
    p.add_argument("--long", "-l", action="store_true", help="full descriptions")
    p.set_defaults(func=_command("cmd_scenarios"))


def _add_endpoints(p: argparse.ArgumentParser) -> None:
    for key in ("start", "target"):
        p.add_argument(f"--{key}", nargs=2, type=_float_in(-math.inf), default=None,
                       metavar=("X", "Y"), help=f"{key} (replaces the map's; needed for a grid, "
                       f"GeoJSON or WKT file without one)")


def _add_show(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("show", help="draw a map",
                       description="Draw a built-in map or a scenario file.")
    p.add_argument("scenario", metavar="MAP-OR-FILE", help="built-in name or JSON file")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="image file (.png, .pdf, .svg); a window when omitted")
    p.add_argument("--lines", action="store_true", help="also draw ST and the encoding lines")
    p.add_argument("--n-lines", type=_int_at_least(1), default=8, metavar="M",
                   help="encoding lines for --lines and --reference (default 8)")
    p.add_argument("--reference", action="store_true",
                   help="also draw the exact shortest and safest encoded paths and the true "
                   "shortest path")
    p.add_argument("--robot-radius", type=_float_in(0.0), default=None, metavar="R",
                   help="robot radius (default: the map's)")
    _add_endpoints(p)
    p.set_defaults(func=_command("cmd_show"))


def _add_run(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run one optimisation",
                       description="Run one optimisation, print the front and write paths.png, "
                       "front.png, front.json and front.geojson to OUTDIR.")
    p.add_argument("--scenario", "-s", default="paper-exp1", metavar="MAP-OR-FILE",
                   help="built-in name or JSON file (default paper-exp1)")
    _add_algorithm(p)
    p.add_argument("--F", "-F", dest="F", type=_float_in(0.0, 2.0, low_open=True), default=0.5,
                   metavar="F", help="DE scale factor in (0, 2] (default 0.5)")
    _add_budget(p)
    p.add_argument("--pop-size", type=_int_at_least(2), default=50, metavar="N",
                   help="swarm / population size (default 50)")
    p.add_argument("--n-lines", type=_int_at_least(1), default=8, metavar="M",
                   help="encoding lines m, the decision variables (default 8)")
    p.add_argument("--alpha", type=_float_in(0.0, low_open=True), default=1.0, metavar="A",
                   help="safety degree exp(-A d) parameter (default 1)")
    p.add_argument("--robot-radius", type=_float_in(0.0), default=None, metavar="R",
                   help="inflate the obstacles by R (default: the map's radius)")
    _add_endpoints(p)
    p.add_argument("--reference", action="store_true",
                   help="also compute the exact shortest and safest encoded paths and the true "
                   "shortest path, print and draw them")
    p.add_argument("-o", "--out", default="hmobbpso-out", metavar="OUTDIR",
                   help="output folder (default hmobbpso-out)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    p.set_defaults(func=_command("cmd_run"))


def _add_gui(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("gui", help="open the interactive planner window",
                       description="The planner window: pick a map, an algorithm and a "
                       "variant, press Run, click a front point to see its path; hold 's' or "
                       "'t' and click the map to move the start or the target.")
    p.add_argument("scenario", nargs="?", metavar="MAP-OR-FILE",
                   help="map to open (default paper-exp1)")
    _add_algorithm(p)
    _add_budget(p, n_gen=100)
    p.add_argument("--pop-size", type=_int_at_least(2), default=50, metavar="N",
                   help="swarm / population size (default 50)")
    p.add_argument("--run", action="store_true", help="run once at start")
    p.add_argument("--reference", action="store_true",
                   help="show the exact reference paths from the start")
    p.add_argument("--snapshot", metavar="FILE",
                   help="render the window to an image file instead of opening it")
    p.set_defaults(func=_command("cmd_gui"))


def build_parser() -> argparse.ArgumentParser:
    """The ``hmobbpso`` parser with every subcommand."""
    parser = _Parser(
        prog="hmobbpso",
        description="Multi-objective robot path planning with particle swarms (HMOBBPSO).",
        epilog="Run 'hmobbpso COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    _add_demo(sub)
    _add_scenarios(sub)
    _add_show(sub)
    _add_run(sub)
    _add_gui(sub)

    from pymoo_hmobbpso.app.study_commands import add_commands

    add_commands(sub)
    from pymoo_hmobbpso.app import import_command, plan_command

    import_command.add_command(sub)
    plan_command.add_command(sub)
    return parser


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``hmobbpso``; returns the exit code."""
    debug = os.environ.get("HMOBBPSO_DEBUG", "") not in ("", "0")
    prog = "hmobbpso"
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if getattr(args, "func", None) is None:
            parser.print_help()
            return EXIT_USAGE
        prog = f"hmobbpso {args.command}"
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"\n{prog}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # e.g. piped into `head`
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the final flush
        except OSError:
            pass
        return 1
    except CLIError as exc:
        if debug:
            raise
        print(f"{prog}: error: {_one_line(exc)}", file=sys.stderr)
        return exc.code
    except (HMOBBPSOError, OSError) as exc:  # anything else is a bug: its traceback shows
        if debug:
            raise
        print(f"{prog}: error: {_one_line(exc)}", file=sys.stderr)
        return 1
