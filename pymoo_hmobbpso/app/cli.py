"""The ``hmobbpso`` command line (also ``python -m pymoo_hmobbpso``).

Subcommands: ``demo``, ``scenarios``, ``show``, ``run``, ``gui``, and ``study`` / ``report``
(in :mod:`pymoo_hmobbpso.app.study_commands`). Bad input ends with one line on stderr and a
non-zero exit code, Ctrl-C with code 130. ``HMOBBPSO_DEBUG=1`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, Any, NoReturn

import numpy as np

from pymoo_hmobbpso import __version__
from pymoo_hmobbpso.checks import writable_folder
from pymoo_hmobbpso.optimise import optimise
from pymoo_hmobbpso.registry import (
    ALGORITHMS,
    VARIANTS,
    check_algorithm,
    display_name,
    make_algorithm,
    uses_variant,
)
from pymoo_hmobbpso.scenario import Scenario, ScenarioError

__all__ = ["main", "build_parser", "CLIError", "front_table", "reference_table", "front_json",
           "front_geojson", "Progress", "EXIT_INTERRUPTED"]

#: Exit code after Ctrl-C (128 + SIGINT), as shells report it.
EXIT_INTERRUPTED = 130
#: Exit code for bad input (argparse's convention).
EXIT_USAGE = 2
#: Exit code of a run that found no collision-free path.
EXIT_NO_PATH = 3

ALGORITHM_CHOICES = ALGORITHMS  # the one registry of names
VARIANT_CHOICES = VARIANTS


class CLIError(Exception):
    """An error the user can fix; printed as one line, exit code ``code``."""

    def __init__(self, message: str, code: int = 1) -> None:
        super().__init__(message)
        self.code = code


# ---------------------------------------------------------------------- argument types
def _int_at_least(minimum: int) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {text!r}")
        return value

    parse.__name__ = f"integer >= {minimum}"
    return parse


def _float_in(low: float, high: float = math.inf, low_open: bool = False,
              high_open: bool = False) -> Callable[[str], float]:
    lo, hi = ("(" if low_open else "["), (")" if high_open or math.isinf(high) else "]")
    interval = f"{lo}{low:g}, {'inf' if math.isinf(high) else f'{high:g}'}{hi}"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        ok = math.isfinite(value)
        ok = ok and (value > low if low_open else value >= low)
        ok = ok and (value < high if high_open else value <= high)
        if not ok:
            raise argparse.ArgumentTypeError(f"must be a number in {interval}, got {text!r}")
        return value

    parse.__name__ = f"number in {interval}"
    return parse


class _Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line: what is wrong and where to look."""

    def error(self, message: str) -> NoReturn:
        message = " ".join(message.split())
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


# ---------------------------------------------------------------------- progress
class Progress:
    """A pymoo callback drawing a one-line progress bar (a line per 10 % when not a TTY).

    Shows generation, evaluations, the size of the current front and the elapsed time.
    """

    def __init__(self, n_gen: int, label: str = "", stream: IO[str] | None = None,
                 width: int = 28) -> None:
        self.n_gen = max(int(n_gen), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start = time.perf_counter()
        self._next_report = 0

    def begin(self) -> None:
        """Show the empty bar before the first generation (which also compiles the kernels)."""
        self.start = time.perf_counter()
        self._show(0, 0, 0)

    # pymoo's minimize calls ``callback(algorithm)`` after every generation
    def __call__(self, algorithm: Any) -> None:
        self._show(int(algorithm.n_gen or 0), int(algorithm.evaluator.n_eval),
                   _front_size(algorithm))

    def _show(self, gen: int, n_eval: int, front: int) -> None:
        done = min(gen / self.n_gen, 1.0)
        elapsed = time.perf_counter() - self.start
        tail = (f" {gen:>{len(str(self.n_gen))}}/{self.n_gen} gen  {n_eval:>6} evals  "
                f"front {front:>3}  {elapsed:6.1f} s")
        label, width = self.label, self.width
        if self.tty:  # one terminal line, or the carriage return would not redraw it
            room = shutil.get_terminal_size((100, 24)).columns - 1 - len(tail) - 3
            width = max(min(width, room - len(label)), 8)
            if len(label) + width > room:
                label = label[:max(room - width - 1, 0)] + "…"
        filled = int(round(done * width))
        text = f"{label} [{'#' * filled}{'-' * (width - filled)}]{tail}"
        if self.tty:
            self.stream.write("\r" + text)
            if gen >= self.n_gen:
                self.stream.write("\n")
        elif gen >= self._next_report or gen >= self.n_gen:
            self.stream.write(text + "\n")
            self._next_report = gen + max(self.n_gen // 10, 1)
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line (after an interrupted run)."""
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _front_size(algorithm: Any) -> int:
    opt = getattr(algorithm, "opt", None)
    if opt is None or len(opt) == 0:
        return 0
    feas = opt.get("feas")
    return int(np.sum(feas)) if feas is not None else len(opt)


# ---------------------------------------------------------------------- output formats
def _clearance(problem: Any, X: np.ndarray) -> np.ndarray:
    """Each path's clearance d, measured: inverting the safety degree exp(-alpha d) gives
    inf once it underflows to 0 (a large alpha or clearance), which JSON cannot hold."""
    return problem.collisions_and_clearance(np.atleast_2d(X))[1]


def front_table(F: np.ndarray, alpha: float = 1.0, clearance: np.ndarray | None = None) -> str:
    """The front as a text table: one row per path, length, smoothness (°), safety, clearance.

    ``clearance`` is each path's measured d; when None it is -ln(safety) / alpha.
    """
    F = np.atleast_2d(F)
    if clearance is None:
        with np.errstate(divide="ignore"):
            clearance = -np.log(F[:, 2]) / alpha
    d = np.asarray(clearance, dtype=float)
    rows = [f"{'path':>4}  {'length':>9}  {'smoothness (°)':>14}  {'safety':>10}  "
            f"{'clearance':>9}"]
    for k, (f, dk) in enumerate(zip(F, d, strict=True)):
        rows.append(f"{k:>4}  {f[0]:>9.3f}  {f[1]:>14.2f}  {f[2]:>10.3e}  {dk:>9.3f}")
    return "\n".join(rows)


def reference_table(references: dict[str, Any], alpha: float = 1.0) -> str:
    """The exact reference paths as text rows, aligned with :func:`front_table`."""
    from pymoo_hmobbpso.plotting import REFERENCE_STYLES

    rows = []
    for name, planned in references.items():
        label = REFERENCE_STYLES[name][0]
        if planned.F is not None:
            f = planned.F
            rows.append(f"{'':>4}  {f[0]:>9.3f}  {f[1]:>14.2f}  {f[2]:>10.3e}  "
                        f"{planned.clearance:>9.3f}  {label}")
        else:
            rows.append(f"{'':>4}  {planned.length:>9.3f}  {'-':>14}  "
                        f"{planned.safety(alpha):>10.3e}  {planned.clearance:>9.3f}  {label} "
                        "(not in the encoding)")
    return "\n".join(rows)


def _reference_json(references: dict[str, Any], alpha: float) -> dict[str, Any]:
    from pymoo_hmobbpso.problem import OBJECTIVES

    out = {}
    for name, planned in references.items():
        entry: dict[str, Any] = {"waypoints": np.asarray(planned.waypoints).tolist(),
                                 "length": float(planned.length),
                                 "clearance": float(planned.clearance)}
        if planned.x is not None:
            entry["x"] = [float(v) for v in planned.x]
        if planned.F is not None:
            entry["objectives"] = {o: float(planned.F[j]) for j, o in enumerate(OBJECTIVES)}
        else:
            entry["objectives"] = {"length": float(planned.length),
                                   "safety": planned.safety(alpha)}
        out[name] = entry
    return out


def front_json(problem: Any, X: np.ndarray, F: np.ndarray,
               settings: dict[str, Any] | None = None,
               references: dict[str, Any] | None = None) -> dict[str, Any]:
    """The front as a JSON-ready dict: scenario, settings and, per path, its waypoints and
    objectives (format ``pymoo-hmobbpso-front``, documented in ``docs/cli.md``)."""
    from pymoo_hmobbpso.problem import OBJECTIVES

    W = problem.waypoints(np.atleast_2d(X))
    d = _clearance(problem, X)
    doc = {
        "format": "pymoo-hmobbpso-front",
        "version": 1,
        "scenario": problem.scenario.to_dict(),
        "settings": {"n_lines": problem.n_lines, "alpha": problem.alpha, **(settings or {})},
        "objectives": list(OBJECTIVES),
        "paths": [
            {
                "index": k,
                "x": [float(v) for v in X[k]],
                "waypoints": W[k].tolist(),
                "objectives": {o: float(F[k, j]) for j, o in enumerate(OBJECTIVES)},
                "clearance": float(d[k]),
            }
            for k in range(len(X))
        ],
    }
    if references:
        doc["reference"] = _reference_json(references, problem.alpha)
    return doc


def front_geojson(problem: Any, X: np.ndarray, F: np.ndarray,
                  properties: dict[str, Any] | None = None) -> dict[str, Any]:
    """The front as a GeoJSON FeatureCollection: one LineString per path (the workspace's
    x, y as coordinates) with its objectives as properties."""
    from pymoo_hmobbpso.problem import OBJECTIVES

    W = problem.waypoints(np.atleast_2d(X))
    d = _clearance(problem, X)
    features = []
    for k in range(len(X)):
        props = {"index": k, **{o: float(F[k, j]) for j, o in enumerate(OBJECTIVES)},
                 "clearance": float(d[k]), **(properties or {})}
        features.append({
            "type": "Feature",
            "id": k,
            "geometry": {"type": "LineString", "coordinates": W[k].tolist()},
            "properties": props,
        })
    return {"type": "FeatureCollection", "features": features}


def _plural(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


_NUMBER_LIST = re.compile(r"\[\s*(-?[\d.eE+-]+(?:,\s*-?[\d.eE+-]+)*)\s*\]")


def _write_json(path: Path, data: dict[str, Any]) -> None:
    """Indented JSON with each list of numbers (a point, a decision vector) on one line."""
    text = json.dumps(data, indent=1, allow_nan=False)
    text = _NUMBER_LIST.sub(lambda m: "[" + ", ".join(m.group(1).split()).replace(",,", ",")
                            + "]", text)
    path.write_text(text + "\n", encoding="utf-8")


def _save(fig: Any, path: Path, dpi: int = 130) -> Path:
    """Save ``fig``; returns the file written (matplotlib adds '.png' to a name without an
    extension, so the caller reports the name that really exists)."""
    import matplotlib

    if not os.path.splitext(str(path))[1][1:]:
        path = Path(str(path).rstrip(".") + "." + matplotlib.rcParams["savefig.format"])
    try:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    except ValueError as exc:  # unknown extension
        raise CLIError(f"cannot write {str(path)!r}: {exc}") from None
    return path



def _write_outputs(problem: Any, X: np.ndarray, F: np.ndarray, out: Path, title: str,
                   settings: dict[str, Any], references: dict[str, Any] | None = None,
                   ) -> list[Path]:
    from matplotlib.figure import Figure

    from pymoo_hmobbpso.plotting import plot_front, plot_paths, plot_reference_paths

    written = []
    fig = Figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot()
    plot_paths(problem, X, F, color_by="length", ax=ax,
               title=f"{title}: {_plural(len(X), 'collision-free path')}")
    if references:
        plot_reference_paths(problem, ax=ax, paths=references)
    written.append(out / "paths.png")
    _save(fig, written[-1])

    fig = Figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(projection="3d")
    plot_front(F, ax=ax, title=f"{title}: Pareto front")
    ax.set_box_aspect(None, zoom=0.88)
    written.append(out / "front.png")
    _save(fig, written[-1])

    written.append(out / "front.json")
    _write_json(written[-1], front_json(problem, X, F, settings, references))
    props = {"scenario": problem.scenario.name, "algorithm": settings.get("algorithm")}
    written.append(out / "front.geojson")
    _write_json(written[-1], front_geojson(problem, X, F, props))
    return written


def _prepare_out(out: str) -> Path:
    return writable_folder(out, "output folder", CLIError)


def _load_scenario(spec: str, robot_radius: float | None = None,
                   start: Sequence[float] | None = None,
                   target: Sequence[float] | None = None) -> Scenario:
    scenario = Scenario.load(spec, start=start, target=target)
    if robot_radius is not None and robot_radius != scenario.robot_radius:
        scenario = scenario.with_radius(robot_radius)
    return scenario


def _problem(scenario: Scenario, n_lines: int, alpha: float) -> Any:
    from pymoo_hmobbpso.problem import PathPlanning

    return PathPlanning(scenario, n_lines=n_lines, alpha=alpha)


def _run_and_report(scenario: Scenario, algorithm: str, variant: str | None, F: float,
                    n_gen: int, pop_size: int, seed: int, n_lines: int, alpha: float,
                    out: str, quiet: bool = False, reference: bool = False) -> int:

    algorithm = check_algorithm(algorithm)
    if variant is not None and not uses_variant(algorithm):
        raise CLIError(f"--variant applies to the swarms only; {algorithm} takes no DE variant",
                       EXIT_USAGE)
    outdir = _prepare_out(out)
    problem = _problem(scenario, n_lines, alpha)
    algo = make_algorithm(algorithm, variant=variant, F=F, pop_size=pop_size)
    variant = getattr(algo, "variant", None) if uses_variant(algorithm) else None
    scale = float(algo.F) if uses_variant(algorithm) else None
    title = f"{display_name(algorithm, variant)} on {scenario.name or 'scenario'}"
    progress = None if quiet else Progress(n_gen, label=title)
    if progress is not None:
        progress.begin()
    try:
        front = optimise(problem, algo, termination=("n_gen", n_gen), seed=seed,
                         callback=progress)
    except KeyboardInterrupt:
        if progress is not None:
            progress.close()
        raise
    X, objectives = front.X, front.F
    if not len(front):
        raise CLIError(
            f"no collision-free path found in {_plural(n_gen, 'generation')} on "
            f"{scenario.name or 'the scenario'}; try more generations (--n-gen) or a larger "
            f"swarm (--pop-size)", EXIT_NO_PATH)
    settings = {"algorithm": algorithm, "variant": variant, "F": scale, "n_gen": n_gen,
                "pop_size": pop_size, "seed": seed, "robot_radius": scenario.robot_radius}
    print(f"{title}, {_plural(n_gen, 'generation')}, seed {seed}: "
          f"{_plural(len(X), 'collision-free path')} (sorted by length)")
    print(front_table(objectives, alpha, _clearance(problem, X)))
    references = None
    if reference:
        from pymoo_hmobbpso.plotting import reference_paths

        references = reference_paths(problem)
        print("exact reference paths (pymoo_hmobbpso.planners):")
        print(reference_table(references, alpha))
    written = _write_outputs(problem, X, objectives, outdir, title, settings, references)
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


# ---------------------------------------------------------------------- subcommands
def cmd_demo(args: argparse.Namespace) -> int:
    """HMOBBPSO on paper-exp1: progress, the front table, paths.png and front.png."""
    scenario = _load_scenario(args.scenario)
    return _run_and_report(scenario, "hmobbpso", None, 0.5, args.n_gen, 50, args.seed, 8, 1.0,
                           args.out, quiet=args.quiet)


def cmd_run(args: argparse.Namespace) -> int:
    """One optimisation with every setting on the command line."""
    scenario = _load_scenario(args.scenario, args.robot_radius, args.start, args.target)
    return _run_and_report(scenario, args.algorithm, args.variant, args.F, args.n_gen,
                           args.pop_size, args.seed, args.n_lines, args.alpha, args.out,
                           quiet=args.quiet, reference=args.reference)


def cmd_scenarios(args: argparse.Namespace) -> int:
    """List the built-in maps."""
    names = Scenario.builtin_names()
    if not names:
        print("no built-in scenarios installed")
        return 0
    rows = []
    for name in names:
        sc = Scenario.builtin(name)
        rows.append((name, str(sc.n_obstacles), _fmt_point(sc.start), _fmt_point(sc.target),
                     f"{sc.robot_radius:g}", sc.description or ""))
    header = ("name", "obstacles", "start", "target", "radius", "description")
    widths = [max(len(r[k]) for r in [header, *rows]) for k in range(5)]
    room = max(shutil.get_terminal_size((120, 24)).columns - sum(widths) - 10, 20)
    for r in [header, *rows]:
        cells = [c.ljust(w) if k in (0, 2, 3) else c.rjust(w)
                 for k, (c, w) in enumerate(zip(r[:5], widths, strict=True))]
        text = r[5] if args.long or len(r[5]) <= room else r[5][:room - 1].rstrip() + "…"
        print("  ".join(cells) + "  " + text)
    return 0


def _fmt_point(p: np.ndarray) -> str:
    return f"({p[0]:g}, {p[1]:g})"


def cmd_show(args: argparse.Namespace) -> int:
    """Draw one map (to a file with -o, else in a window)."""
    scenario = _load_scenario(args.scenario, args.robot_radius, args.start, args.target)
    problem = _problem(scenario, args.n_lines, 1.0) if args.lines or args.reference else None

    def draw(ax: Any) -> None:
        from pymoo_hmobbpso.plotting import plot_reference_paths, plot_scenario

        plot_scenario(scenario, ax=ax, lines=args.lines, problem=problem)
        if args.reference:
            plot_reference_paths(problem, ax=ax)

    if args.output is None:
        if not _interactive_backend():
            raise CLIError("no display available to show the map; write it to a file with "
                           "-o map.png")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 7))
        draw(ax)
        plt.show()
        return 0
    from matplotlib.figure import Figure

    out = Path(args.output)
    if out.parent != Path("") and not out.parent.is_dir():
        raise CLIError(f"cannot write {args.output!r}: folder {str(out.parent)!r} does not exist")
    fig = Figure(figsize=(7, 7))
    draw(fig.add_subplot())
    print(f"wrote {_save(fig, out)}")
    return 0


def _interactive_backend() -> bool:
    import matplotlib

    backend = matplotlib.get_backend().lower()
    non_interactive = {"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"}
    try:
        from matplotlib.backends import BackendFilter, backend_registry

        non_interactive |= set(backend_registry.list_builtin(BackendFilter.NON_INTERACTIVE))
    except ImportError:  # matplotlib < 3.9
        pass
    return backend not in non_interactive and "inline" not in backend


def cmd_gui(args: argparse.Namespace) -> int:
    """The interactive planner window (or, with --snapshot, an image of it)."""
    from pymoo_hmobbpso.app.gui import PlannerWindow
    from pymoo_hmobbpso.registry import uses_variant

    scenario = _load_scenario(args.scenario) if args.scenario else None
    if args.variant is not None and not uses_variant(args.algorithm):
        raise CLIError(f"--variant applies to the swarms only; {args.algorithm} takes no DE "
                       f"variant", EXIT_USAGE)
    options = {"algorithm": args.algorithm, "variant": args.variant or "rand/1",
               "n_gen": args.n_gen, "pop_size": args.pop_size, "seed": args.seed,
               "reference": args.reference}
    if args.snapshot is not None:
        from matplotlib.figure import Figure

        window = PlannerWindow(scenario, fig=Figure(figsize=PlannerWindow.FIGSIZE), **options)
        if args.run:
            window.run()
        print(f"wrote {_save(window.fig, Path(args.snapshot), dpi=100)}")
        return 0
    if not _interactive_backend():
        raise CLIError("no display available for the planner window; use --snapshot FILE.png "
                       "to render it to an image")
    window = PlannerWindow(scenario, **options)
    if args.run:
        window.run()
    window.show()
    return 0


# ---------------------------------------------------------------------- parser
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


def _add_endpoints(p: argparse.ArgumentParser) -> None:
    for key in ("start", "target"):
        p.add_argument(f"--{key}", nargs=2, type=_float_in(-math.inf), default=None,
                       metavar=("X", "Y"), help=f"{key} (replaces the map's; needed for a grid, "
                       f"GeoJSON or WKT file without one)")


def build_parser() -> argparse.ArgumentParser:
    """The ``hmobbpso`` parser with every subcommand."""
    parser = _Parser(
        prog="hmobbpso",
        description="Multi-objective robot path planning with particle swarms (HMOBBPSO).",
        epilog="Run 'hmobbpso COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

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
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("scenarios", help="list the built-in maps",
                       description="List the built-in maps with their start, target and size.")
    p.add_argument("--long", "-l", action="store_true", help="full descriptions")
    p.set_defaults(func=cmd_scenarios)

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
    p.set_defaults(func=cmd_show)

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
    p.set_defaults(func=cmd_run)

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
    p.set_defaults(func=cmd_gui)

    from pymoo_hmobbpso.app.study_commands import add_commands

    add_commands(sub)
    from pymoo_hmobbpso.app import import_command

    import_command.add_command(sub)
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
    except (ScenarioError, ValueError, OSError) as exc:
        if debug:
            raise
        print(f"{prog}: error: {_one_line(exc)}", file=sys.stderr)
        return 1
