"""The subcommands demo, run, scenarios, show and gui: each reads its arguments, calls the
library and prints or writes what it got."""

from __future__ import annotations

import argparse
import os
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pymoo_hmobbpso.app.arguments import EXIT_NO_PATH, EXIT_USAGE, CLIError
from pymoo_hmobbpso.app.output import (
    _clearance,
    _plural,
    _save,
    _write_outputs,
    front_table,
    reference_table,
)
from pymoo_hmobbpso.app.progress import Progress
from pymoo_hmobbpso.checks import writable_folder
from pymoo_hmobbpso.optimise import optimise
from pymoo_hmobbpso.registry import (
    check_algorithm,
    display_name,
    make_algorithm,
    uses_variant,
)
from pymoo_hmobbpso.scenario import Scenario

__all__ = ["cmd_demo", "cmd_run", "cmd_scenarios", "cmd_show", "cmd_gui"]


def _image_file(name: str, option: str) -> Path:
    """``name`` as the path of an image to write: a file in an existing folder, not a folder."""
    path = Path(name)
    if not name.strip() or name.endswith(("/", os.sep)) or path.is_dir() or \
            path.name in ("", ".", ".."):
        raise CLIError(f"{option} must name an image file such as map.png, got {name!r}",
                       EXIT_USAGE)
    if path.parent != Path("") and not path.parent.is_dir():
        raise CLIError(f"cannot write {name!r}: folder {str(path.parent)!r} does not exist")
    return path


def _prepare_out(out: str) -> Path:
    if not out.strip():
        raise CLIError("the output folder must not be empty; give one with -o OUTDIR", EXIT_USAGE)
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


def cmd_demo(args: argparse.Namespace) -> int:
    """HMOBBPSO on paper-exp1: progress, the front table, paths.png and front.png; then the
    package at its best (plan()) beside it, with how far each front is from the limits."""
    scenario = _load_scenario(args.scenario)
    code = _run_and_report(scenario, "hmobbpso", None, 0.5, args.n_gen, 50, args.seed, 8, 1.0,
                           args.out, quiet=args.quiet)
    if code == 0:
        _demo_compare(scenario, args.n_gen, args.seed, Path(args.out))
    return code


def _demo_compare(scenario: Scenario, n_gen: int, seed: int, out: Path) -> None:
    """The paper's HMOBBPSO front, plan()'s front and (when the problem offers one) the
    reference front: a table against the limits and ``compare.png``."""
    from matplotlib.figure import Figure

    from pymoo_hmobbpso.app.output import draw_paths
    from pymoo_hmobbpso.indicators import front_quality
    from pymoo_hmobbpso.planners import shortest_encoded_path, shortest_path
    from pymoo_hmobbpso.planning import plan
    from pymoo_hmobbpso.postprocess import path_objectives

    problem = _problem(scenario, 8, 1.0)
    paper = optimise(problem, "hmobbpso", termination=("n_gen", n_gen), seed=seed)
    best = plan(scenario, seed=seed)
    true = shortest_path(scenario).length
    encoded = shortest_encoded_path(problem).length
    fronts = {"HMOBBPSO (paper)": (paper.F, list(problem.waypoints(paper.X))),
              f"plan() ({best.algorithm} + refine_front)": (best.F, best.paths)}
    R = np.atleast_2d(problem.pareto_front())  # the exact front of the 8-line encoding
    fronts["reference (problem.pareto_front())"] = (R, None)
    print(f"\nhow far from the limits on {scenario.name or 'the scenario'} (true shortest path "
          f"{true:.4f}, optimum of the 8-line encoding {encoded:.4f}; HV ratio and IGD+ "
          f"against the encoding's exact front):")
    print(f"{'front':<44} {'paths':>5} {'best length':>11} {'vs true':>9} {'vs encoded':>10} "
          f"{'HV ratio':>8} {'IGD+':>7}")
    for name, (F, _) in fronts.items():
        b = float(F[:, 0].min())
        q = front_quality(F, R)
        print(f"{name:<44} {len(F):>5} {b:>11.4f} {100 * (b / true - 1):>8.4f}% "
              f"{100 * (b / encoded - 1):>9.4f}% {q['hv_ratio']:>8.3f} {q['igd_plus']:>7.4f}")

    fig = Figure(figsize=(18, 5.4))
    axes = fig.subplots(1, 3)
    for ax, (name, (F, paths)) in zip(axes[:2], list(fronts.items())[:2], strict=True):
        draw_paths(ax, scenario, paths, F, title=f"{name.split(' (')[0]}: {len(paths)} paths")
    ax = axes[2]
    styles = {0: ("o", "#7f7f7f"), 1: ("s", "#d95f02"), 2: ("x", "black")}
    for k, (name, (F, paths)) in enumerate(fronts.items()):
        d = -np.log(np.maximum(F[:, 2], 1e-300))
        if paths is not None:
            d = path_objectives(problem, paths)[2]
        marker, color = styles[k]
        ax.scatter(F[:, 0], d, marker=marker, color=color, s=18, label=name)
    ax.axvline(true, color="#1b9e77", ls="--", lw=1, label=f"true shortest path {true:.2f}")
    ax.axvline(encoded, color="#7570b3", ls=":", lw=1, label=f"encoded optimum {encoded:.2f}")
    ax.set_xlabel("length")
    ax.set_ylabel("clearance d")
    ax.set_title("length against clearance")
    ax.legend(fontsize=8, loc="lower right")
    print(f"wrote {_save(fig, out / 'compare.png')}")


def cmd_run(args: argparse.Namespace) -> int:
    """One optimisation with every setting on the command line."""
    scenario = _load_scenario(args.scenario, args.robot_radius, args.start, args.target)
    return _run_and_report(scenario, args.algorithm, args.variant, args.F, args.n_gen,
                           args.pop_size, args.seed, args.n_lines, args.alpha, args.out,
                           quiet=args.quiet, reference=args.reference)


def cmd_scenarios(args: argparse.Namespace) -> int:
    """List the built-in maps, the occupancy-grid ones (e.g. floor-plan) included."""
    names = Scenario.builtin_names(grids=True)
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

    out = _image_file(args.output, "-o")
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
        snapshot = _image_file(args.snapshot, "--snapshot")
        from matplotlib.figure import Figure

        window = PlannerWindow(scenario, fig=Figure(figsize=PlannerWindow.FIGSIZE), **options)
        if args.run:
            window.run()
        print(f"wrote {_save(window.fig, snapshot, dpi=100)}")
        return 0
    if not _interactive_backend():
        raise CLIError("no display available for the planner window; use --snapshot FILE.png "
                       "to render it to an image")
    window = PlannerWindow(scenario, **options)
    if args.run:
        window.run()
    window.show()
    return 0
