"""Running a study: one run (:func:`execute_run`), the backends, :func:`run_study`."""

from __future__ import annotations

import ctypes
import os
import platform
import signal
import socket
import stat
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from pymoo_hmobbpso.checks import check_int, writable_folder
from pymoo_hmobbpso.errors import CorruptRunFile, StudyError
from pymoo_hmobbpso.optimise import optimise
from pymoo_hmobbpso.registry import (
    PAPER_ALGORITHMS,
    VARIANTS,
)
from pymoo_hmobbpso.scenario import Scenario
from pymoo_hmobbpso.study.design import DEFAULT_MAPS, RunSpec, plan_study, problem_of
from pymoo_hmobbpso.study.lock import StudyLock
from pymoo_hmobbpso.study.progress import Progress
from pymoo_hmobbpso.study.store import (
    _canonical,
    _design,
    _sha256,
    _write_manifest,
    load_manifest,
    load_run,
    real_folder,
    remove_temporaries,
    write_run,
)

#: How long to try to reach a dask scheduler.
SCHEDULER_TIMEOUT = "10s"


class StudyInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) stopped a study; finished runs are on disk. ``.summary`` says more."""

    def __init__(self, summary: StudySummary) -> None:
        super().__init__(f"study interrupted after {len(summary.executed)} new runs")
        self.summary = summary



def _versions() -> dict[str, str]:
    """Versions of Python and the packages a run depends on (fixed for a process's life)."""
    from importlib.metadata import PackageNotFoundError, version

    import pymoo_hmobbpso

    out = {"python": platform.python_version(), "pymoo_hmobbpso": pymoo_hmobbpso.__version__}
    for pkg in ("pymoo", "numpy", "scipy", "numba", "moocore", "shapely"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:  # pragma: no cover - all are dependencies
            out[pkg] = "absent"
    return out


def execute_run(spec: Mapping[str, Any], scenario: Mapping[str, Any],
                backend: str = "serial") -> dict[str, Any]:
    """Run one spec on one scenario (both as dicts, so any worker can take them).

    Returns the ``run`` part of a run file. The stored front is the feasible part of pymoo's
    ``res.opt`` (the feasible archive of the swarms, the feasible first front of NSGA-II).
    """
    s = RunSpec(**spec)
    scenario_json = _canonical(dict(scenario))
    problem = problem_of(scenario, s.n_lines)
    started = datetime.now(timezone.utc)
    t0, c0 = time.perf_counter(), time.process_time()
    front = optimise(problem, s.algorithm, variant=s.variant,
                     scale_factor=0.5 if s.F is None else s.F, pop_size=s.pop_size,
                     termination=("n_gen", s.n_gen), seed=s.seed, unique=False)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    X, F, G = front.X, front.F, front.G
    return {
        "spec": s.to_dict(),
        "scenario": {"name": s.map, "sha256": _sha256(scenario_json)},
        "result": {"X": X.tolist(), "F": F.tolist(), "G": G.tolist(),
                   "n_front": int(len(F)), "n_eval": front.n_eval},
        "meta": {"wall_s": wall, "cpu_s": cpu, "started": started.isoformat(),
                 "backend": backend, "host": socket.gethostname(), "pid": os.getpid(),
                 "versions": dict(_versions())},
    }


def _run_state(path: Path, spec: RunSpec, digest: str) -> str:
    """'done', 'missing', 'corrupt' or 'stale' (another spec or another map version)."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return "missing"
    if stat.S_ISDIR(mode):  # os.replace cannot put the run there: say so before any work
        raise StudyError(f"{path} is a folder, where the run file belongs; move it away")
    try:
        run = load_run(path)
    except (CorruptRunFile, FileNotFoundError):
        return "corrupt"
    if run["spec"] != spec.to_dict() or run["scenario"]["sha256"] != digest:
        return "stale"
    return "done"



Task = tuple[RunSpec, dict[str, Any]]
OnDone = Callable[[RunSpec, "dict[str, Any] | BaseException"], None]


def _run_serial(tasks: Sequence[Task], on_done: OnDone) -> None:
    for spec, scenario in tasks:
        try:
            run = execute_run(spec.to_dict(), scenario, backend="serial")
        except Exception as exc:  # one failing run must not stop the others
            on_done(spec, exc)
        else:
            on_done(spec, run)


#: How often a pool worker checks that the study process still lives (seconds).
WATCHDOG_INTERVAL = 0.5
_PR_SET_PDEATHSIG = 1


def _parent_gone(ppid: int, study_pid: int) -> bool:
    return os.getppid() != ppid or not _pid_exists(study_pid)


def _pid_exists(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - another user's process
        return True
    return True


def _watch_parent(ppid: int, study_pid: int) -> None:
    while not _parent_gone(ppid, study_pid):
        time.sleep(WATCHDOG_INTERVAL)
    os._exit(1)


def _worker_init(study_pid: int) -> None:
    """Pool workers: only the study handles Ctrl-C, and a worker dies with the study.

    SIGTERM, which the study sends to stop runs in flight, gets its default action again:
    a forked worker inherits the command's handler that turns it into KeyboardInterrupt,
    and an idle worker would print that traceback. On Linux the kernel kills the worker
    when its parent ends (``PR_SET_PDEATHSIG``); everywhere a daemon thread ends it once
    the parent is gone (``kill -9`` included).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no usable libc
            pass
    ppid = os.getppid()
    if ppid != study_pid and not _pid_exists(study_pid):
        os._exit(1)  # the study ended before this worker started
    threading.Thread(target=_watch_parent, args=(ppid, study_pid), daemon=True,
                     name="hmobbpso-parent-watchdog").start()


def _run_pool(tasks: Sequence[Task], jobs: int, on_done: OnDone) -> None:
    pool = ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), initializer=_worker_init,
                               initargs=(os.getpid(),))
    futures = {pool.submit(execute_run, spec.to_dict(), scenario, "local"): spec
               for spec, scenario in tasks}
    pending = set(futures)
    try:
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                exc = fut.exception()
                on_done(futures[fut], exc if exc is not None else fut.result())
    except BaseException:
        for fut in pending:
            fut.cancel()
        for proc in list(getattr(pool, "_processes", {}).values()):
            proc.terminate()  # runs in flight are not finished; they are redone on resume
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _run_dask(tasks: Sequence[Task], scheduler: Any, on_done: OnDone) -> None:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise StudyError("--scheduler needs dask.distributed: "
                         "pip install 'pymoo-hmobbpso[distributed]'") from None
    own = not isinstance(scheduler, Client)
    if own:
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as exc:
            raise StudyError(f"cannot connect to the dask scheduler {scheduler!r}: {exc}") \
                from None
    else:
        client = scheduler
    futures = []
    by_key: dict[str, RunSpec] = {}
    try:
        for spec, scenario in tasks:
            key = f"hmobbpso-{spec.map}-{spec.filename[:-5]}-{os.urandom(4).hex()}"
            futures.append(client.submit(execute_run, spec.to_dict(), scenario, "dask",
                                         pure=False, key=key))
            by_key[key] = spec
        for fut in as_completed(futures):
            try:
                run = fut.result()
            except Exception as exc:
                on_done(by_key[fut.key], exc)
            else:
                on_done(by_key[fut.key], run)
            fut.release()
    except BaseException:
        client.cancel(futures)
        raise
    finally:
        if own:
            client.close()


@dataclass
class StudySummary:
    """What one call of :func:`run_study` did (paths are relative to ``out``)."""

    out: Path
    total: int
    skipped: list[str] = field(default_factory=list)
    executed: list[str] = field(default_factory=list)
    redone: dict[str, str] = field(default_factory=dict)  # relpath -> 'corrupt' / 'stale'
    failed: dict[str, str] = field(default_factory=dict)  # relpath -> error message
    wall_s: float = 0.0
    backend: str = "serial"
    jobs: int = 1
    interrupted: bool = False

    @property
    def complete(self) -> bool:
        return not self.failed and not self.interrupted and \
            len(self.skipped) + len(self.executed) == self.total



def default_jobs() -> int:
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _backend(jobs: int | None, scheduler: Any) -> tuple[str, int]:
    if scheduler is not None:
        return "dask", 0
    jobs = default_jobs() if jobs is None else check_int(jobs, "jobs", 1, StudyError)
    return ("serial" if jobs == 1 else "local"), jobs


def _study_folder(out: str | Path) -> Path:
    if not isinstance(out, (str, Path)) or "\0" in str(out) or not str(out):
        raise StudyError(f"the study folder must be a path, got {out!r:.80}")
    return writable_folder(out, "the study folder", StudyError)


def _prepare(out: Path, manifest: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Make runs/<map>/ (real folders), clear temporaries, store the design; its sessions.

    The sessions of the previous call are kept when its design was the same; a
    ``study.json`` that cannot be read is replaced.
    """
    for name in manifest["maps"]:
        real_folder(out, "runs", name)
    remove_temporaries(out)
    sessions: list[dict[str, Any]] = []
    if os.path.lexists(out / "study.json"):
        try:
            old = load_manifest(out)
        except StudyError:
            old = {}
        if _design(old) == manifest:
            sessions = list(old.get("sessions", []))
    _write_manifest(out, manifest, sessions)
    return sessions


def _pending(out: Path, specs: Sequence[RunSpec], scenarios: Mapping[str, Scenario],
             manifest: Mapping[str, Any], summary: StudySummary) -> list[Task]:
    """The runs to execute; intact ones are counted as skipped, bad ones as redone."""
    digests = {n: m["sha256"] for n, m in manifest["maps"].items()}
    scen_dicts = {n: sc.to_dict() for n, sc in scenarios.items()}
    tasks: list[Task] = []
    for spec in specs:
        state = _run_state(out / spec.relpath, spec, digests[spec.map])
        if state == "done":
            summary.skipped.append(spec.relpath)
            continue
        if state != "missing":
            summary.redone[spec.relpath] = state
        tasks.append((spec, scen_dicts[spec.map]))
    return tasks


def _storer(out: Path, summary: StudySummary, bar: Progress) -> OnDone:
    """The callback that stores each finished run (or records its failure)."""
    def on_done(spec: RunSpec, outcome: dict[str, Any] | BaseException) -> None:
        error = f"{type(outcome).__name__}: {outcome}" if isinstance(outcome, BaseException) \
            else None
        if error is None:
            try:
                write_run(out / spec.relpath, outcome)
            except (OSError, ValueError) as exc:
                error = f"cannot store the run: {exc}"
        if error is not None:
            summary.failed[spec.relpath] = error
            bar.update(ok=False)
            return
        summary.executed.append(spec.relpath)
        bar.update(ok=True)
    return on_done


def _execute(tasks: Sequence[Task], backend: str, jobs: int, scheduler: Any,
             on_done: OnDone) -> None:
    if backend == "dask":
        _run_dask(tasks, scheduler, on_done)
    elif backend == "local" and len(tasks) > 1:
        _run_pool(tasks, jobs, on_done)
    elif tasks:
        _run_serial(tasks, on_done)


def _count_stored(out: Path, tasks: Sequence[Task], manifest: Mapping[str, Any],
                  summary: StudySummary) -> None:
    """After Ctrl-C: count the runs on disk (a Ctrl-C may land between storing and counting)."""
    counted = set(summary.executed) | set(summary.failed)
    for spec, _ in tasks:
        if spec.relpath not in counted and _run_state(
                out / spec.relpath, spec, manifest["maps"][spec.map]["sha256"]) == "done":
            summary.executed.append(spec.relpath)


def _session(summary: StudySummary, started: str) -> dict[str, Any]:
    return {"started": started, "wall_s": round(summary.wall_s, 3), "backend": summary.backend,
            "jobs": summary.jobs, "host": socket.gethostname(),
            "executed": len(summary.executed), "skipped": len(summary.skipped),
            "failed": len(summary.failed), "interrupted": summary.interrupted}


def run_study(out: str | Path = "study-out", maps: str | Iterable[str] = DEFAULT_MAPS,
              algorithms: str | Iterable[str] = PAPER_ALGORITHMS,
              variants: str | Iterable[str] = VARIANTS, runs: int = 30, n_gen: int = 200,
              pop_size: int = 50, F: float | Mapping[str, float] | None = None,
              jobs: int | None = None, scheduler: Any = None, progress: bool = True,
              n_lines: int = 8, report: bool = False) -> StudySummary:
    """Run (or resume) a study into the folder ``out`` and return what was done.

    Defaults are the paper's design: paper-exp1 (F = 0.5) and paper-exp2 (F = 0.7), the
    four swarms x rand/1, rand/2, current-to-best/1, plus NSGA-II, seeds 1..30, N = 50,
    200 generations. Finished runs whose file is intact are skipped; corrupt files and runs
    of a changed map are redone.

    ``jobs``: local worker processes (default: all cores; 1 runs in this process).
    ``scheduler``: a ``dask.distributed`` scheduler address or ``Client``; then ``jobs`` is
    ignored. ``report=True`` writes the report when every run is done.

    Ctrl-C raises :class:`StudyInterrupted` (a ``KeyboardInterrupt``) after the runs that
    finished are stored. Raises :class:`StudyError` on bad input.
    """
    specs, scenarios, manifest = plan_study(maps, algorithms, variants, runs, n_gen, pop_size,
                                            F, n_lines)
    backend, jobs = _backend(jobs, scheduler)
    out = _study_folder(out)
    summary = StudySummary(out=out, total=len(specs), backend=backend, jobs=jobs)
    t0, started = time.perf_counter(), datetime.now(timezone.utc).isoformat()
    with StudyLock(out):
        sessions = _prepare(out, manifest)
        tasks = _pending(out, specs, scenarios, manifest, summary)
        bar = Progress(len(specs), len(summary.skipped), enabled=progress)
        try:
            _execute(tasks, backend, jobs, scheduler, _storer(out, summary, bar))
        except KeyboardInterrupt:
            summary.interrupted = True
            _count_stored(out, tasks, manifest, summary)
        finally:
            bar.close()
            summary.wall_s = time.perf_counter() - t0
            _write_manifest(out, manifest, [*sessions, _session(summary, started)])
    if summary.interrupted:
        raise StudyInterrupted(summary)
    if report and summary.complete:
        from pymoo_hmobbpso.study.report import make_report

        make_report(out)
    return summary
