"""The `study` and `report` subcommands of the command line."""

from __future__ import annotations

import argparse
import signal
import sys
from typing import Any

from pymoo_hmobbpso.errors import ScenarioError, StudyError
from pymoo_hmobbpso.progress import clock as _clock
from pymoo_hmobbpso.registry import (
    ALGORITHMS,
    PAPER_ALGORITHMS,
    VARIANTS,
)
from pymoo_hmobbpso.study.design import DEFAULT_MAPS
from pymoo_hmobbpso.study.runner import StudyInterrupted, default_jobs, run_study


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``study`` and ``report`` subcommands on an argparse ``subparsers``.

    Each sets ``func`` (``args.func(args) -> int``, an exit code) as a parser default.
    """
    p = subparsers.add_parser(
        "study", help="run or resume the paper's experiment: algorithms x variants x maps x seeds",
        description="Run or resume a study; finished runs are kept, so rerunning the same "
                    "command resumes it. Defaults: the paper's design.")
    p.add_argument("--maps", nargs="+", default=list(DEFAULT_MAPS), metavar="MAP",
                   help="built-in map names or scenario files, comma or space separated "
                        f"(default: {','.join(DEFAULT_MAPS)})")
    p.add_argument("--algorithms", nargs="+", default=list(PAPER_ALGORITHMS),
                   metavar="NAME", help=f"of {','.join(ALGORITHMS)} "
                   f"(default: the paper's {','.join(PAPER_ALGORITHMS)})")
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), metavar="VARIANT",
                   help=f"DE variants of the swarms, of {','.join(VARIANTS)} (default: all)")
    p.add_argument("--runs", type=int, default=30, help="seeds 1..RUNS (default: 30)")
    p.add_argument("--n-gen", type=int, default=200, help="generations (default: 200)")
    p.add_argument("--pop-size", type=int, default=50, help="population size N (default: 50)")
    p.add_argument("--F", type=float, default=None, dest="F",
                   help="DE scale factor for every map (default: the paper's, 0.5 on "
                        "paper-exp1 and 0.7 on paper-exp2; 0.5 on other maps)")
    p.add_argument("--jobs", type=int, default=None,
                   help=f"local worker processes (default: all cores, {default_jobs()} here)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on a dask.distributed scheduler, e.g. tcp://host:8786")
    p.add_argument("--out", default="study-out", metavar="DIR",
                   help="study folder (default: %(default)s)")
    p.add_argument("--no-report", action="store_true", help="do not write the report at the end")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_study)

    r = subparsers.add_parser(
        "report", help="tables and figures of a study folder (report.md, tables/, figures/)",
        description="Write report.md, CSV/Markdown tables and PNG figures from stored runs.")
    r.add_argument("--out", default="study-out", metavar="DIR",
                   help="study folder (default: %(default)s)")
    r.set_defaults(func=_cmd_report)


def _error(cmd: str, message: str) -> int:
    print(f"hmobbpso {cmd}: error: {message}", file=sys.stderr)
    return 2


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def _cmd_study(args: argparse.Namespace) -> int:
    previous = signal.getsignal(signal.SIGTERM)
    try:
        signal.signal(signal.SIGTERM, _raise_interrupt)
    except ValueError:  # not the main thread
        previous = None
    try:
        summary = run_study(out=args.out, maps=args.maps, algorithms=args.algorithms,
                            variants=args.variants, runs=args.runs, n_gen=args.n_gen,
                            pop_size=args.pop_size, F=args.F, jobs=args.jobs,
                            scheduler=args.scheduler, progress=not args.quiet)
    except StudyInterrupted as exc:
        s = exc.summary
        done = len(s.skipped) + len(s.executed)
        print(f"hmobbpso study: interrupted; {done}/{s.total} runs are stored in {s.out} "
              f"({len(s.executed)} new). Rerun the same command to resume.", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("hmobbpso study: interrupted", file=sys.stderr)
        return 130
    except (StudyError, ScenarioError) as exc:
        return _error("study", str(exc))
    except OSError as exc:
        return _error("study", f"{exc.filename or ''}: {exc.strerror or exc}".lstrip(": "))
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    done = len(summary.skipped) + len(summary.executed)
    print(f"study: {done}/{summary.total} runs stored in {summary.out} "
          f"({len(summary.executed)} new, {len(summary.skipped)} already done, "
          f"{len(summary.redone)} redone) in {_clock(summary.wall_s)} "
          f"[{summary.backend}{f', {summary.jobs} jobs' if summary.jobs else ''}]",
          file=sys.stderr)
    if summary.failed:
        first = next(iter(summary.failed.items()))
        print(f"hmobbpso study: error: {len(summary.failed)} runs failed; first: {first[0]}: "
              f"{first[1]}", file=sys.stderr)
        return 1
    if args.no_report:
        return 0
    return _cmd_report(args)


def _cmd_report(args: argparse.Namespace) -> int:
    from pymoo_hmobbpso.study.report import ReportError, make_report

    try:
        path = make_report(args.out)
    except (ReportError, StudyError) as exc:
        return _error("report", str(exc))
    except KeyboardInterrupt:
        print("hmobbpso report: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:
        return _error("report", f"{exc.filename or ''}: {exc.strerror or exc}".lstrip(": "))
    print(f"report: {path}", file=sys.stderr)
    return 0
