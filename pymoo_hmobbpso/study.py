"""The resumable, parallel study runner: algorithms x DE variants x maps x seeds.

Layout of a study folder ``OUT``::

    OUT/study.json                  the design (maps with their data, algorithms, seeds, ...)
    OUT/runs/<map>/<run>.json       one file per finished run, written atomically
    OUT/report.md, tables/, figures/   written by :mod:`pymoo_hmobbpso.report`

A run file holds ``{"format", "version", "sha256", "run"}``; ``sha256`` is the digest of the
canonical JSON of ``run``, so a truncated or edited file is detected and the run is redone.
``run`` has ``spec`` (what defines the run), ``scenario`` (map name and digest), ``result``
(front ``F``, decision vectors ``X``, constraints ``G``, ``n_eval``) and ``meta`` (timing,
backend, host, package versions). ``spec``, ``scenario`` and ``result`` are the same whichever
backend ran the run; only ``meta`` differs.

Seeds are 1..runs, the same for every algorithm, variant and map, so run k of every
algorithm starts from its own generator seeded with k.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import platform
import signal
import socket
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone
from functools import lru_cache
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from pymoo_hmobbpso.folders import writable_folder
from pymoo_hmobbpso.registry import (
    ALGORITHMS,
    VARIANTS,
    check_algorithm,
    check_variant,
    make_algorithm,
    uses_variant,
)
from pymoo_hmobbpso.scenario import Scenario, ScenarioError

__all__ = [
    "run_study", "RunSpec", "StudySummary", "StudyError", "StudyInterrupted", "plan_study",
    "execute_run", "load_run", "load_manifest", "add_commands", "main",
    "DEFAULT_MAPS", "PAPER_F", "DEFAULT_F",
]

#: The paper's two experiments (section V.A, V.B).
DEFAULT_MAPS = ("paper-exp1", "paper-exp2")
#: The DE scale factor F the paper uses on each of its maps; other maps get DEFAULT_F.
PAPER_F = {"paper-exp1": 0.5, "paper-exp2": 0.7}
DEFAULT_F = 0.5

#: How long to try to reach a dask scheduler.
SCHEDULER_TIMEOUT = "10s"

RUN_FORMAT, RUN_VERSION = "pymoo-hmobbpso-run", 1
STUDY_FORMAT, STUDY_VERSION = "pymoo-hmobbpso-study", 1


class StudyError(ValueError):
    """Bad study input or a study folder that cannot be used; the message says which."""


class StudyInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) stopped a study; finished runs are on disk. ``.summary`` says more."""

    def __init__(self, summary: StudySummary) -> None:
        super().__init__(f"study interrupted after {len(summary.executed)} new runs")
        self.summary = summary


# --------------------------------------------------------------------------- runs
def variant_slug(variant: str | None) -> str:
    """A DE variant in file names: ``current-to-best/1`` -> ``currenttobest1``, None -> ``none``."""
    return (variant or "none").replace("/", "").replace("-", "")


@dataclass(frozen=True)
class RunSpec:
    """Everything that defines one run; two runs with equal specs give equal results."""

    map: str
    algorithm: str
    variant: str | None
    F: float | None
    seed: int
    n_gen: int
    pop_size: int
    n_lines: int = 8

    @property
    def filename(self) -> str:
        """``<algorithm>_<variant>_F<F>_N<pop>_G<gen>_m<lines>_s<seed>.json``."""
        f = "none" if self.F is None else f"{self.F:g}"
        return (f"{self.algorithm}_{variant_slug(self.variant)}_F{f}_N{self.pop_size}"
                f"_G{self.n_gen}_m{self.n_lines}_s{self.seed:03d}.json")

    @property
    def relpath(self) -> str:
        """Path of the run file inside the study folder."""
        return f"runs/{self.map}/{self.filename}"

    @property
    def label(self) -> str:
        v = f" {self.variant} F={self.F:g}" if self.variant else ""
        return f"{self.algorithm}{v} seed {self.seed} on {self.map}"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def scenario_digest(scenario: Scenario) -> str:
    """SHA-256 of the scenario's canonical JSON (a changed map invalidates its runs)."""
    return _sha256(_canonical(scenario.to_dict()))


@lru_cache(maxsize=1)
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


@lru_cache(maxsize=16)
def _problem(scenario_json: str, n_lines: int):
    from pymoo_hmobbpso.problem import PathPlanning

    return PathPlanning(Scenario.from_dict(json.loads(scenario_json)), n_lines=n_lines)


def execute_run(spec: Mapping[str, Any], scenario: Mapping[str, Any],
                backend: str = "serial") -> dict[str, Any]:
    """Run one spec on one scenario (both as dicts, so any worker can take them).

    Returns the ``run`` part of a run file. The stored front is the feasible part of pymoo's
    ``res.opt`` (the feasible archive of the swarms, the feasible first front of NSGA-II).
    """
    from pymoo.optimize import minimize

    s = RunSpec(**spec)
    scenario_json = _canonical(dict(scenario))
    problem = _problem(scenario_json, s.n_lines)
    algorithm = make_algorithm(s.algorithm, variant=s.variant,
                               F=0.5 if s.F is None else s.F, pop_size=s.pop_size)
    started = datetime.now(timezone.utc)
    t0, c0 = time.perf_counter(), time.process_time()
    # "no feasible solution" and the like: an empty front is stored and reported instead
    if threading.current_thread() is threading.main_thread():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(problem, algorithm, ("n_gen", s.n_gen), seed=s.seed, verbose=False)
    else:  # catch_warnings is not thread-safe: a worker thread (dask) filters for good
        warnings.filterwarnings("ignore", message=".*no collision-free")
        res = minimize(problem, algorithm, ("n_gen", s.n_gen), seed=s.seed, verbose=False)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0

    n_var = problem.n_var
    if res.X is None:
        X, F, G = np.empty((0, n_var)), np.empty((0, 3)), np.empty((0, 1))
    else:
        X = np.atleast_2d(np.asarray(res.X, dtype=float))
        F = np.atleast_2d(np.asarray(res.F, dtype=float))
        G = np.atleast_2d(np.asarray(res.G, dtype=float)).reshape(len(X), -1)
        keep = np.all(G <= 0.0, axis=1)
        X, F, G = X[keep], F[keep], G[keep]
    return {
        "spec": s.to_dict(),
        "scenario": {"name": s.map, "sha256": _sha256(scenario_json)},
        "result": {"X": X.tolist(), "F": F.tolist(), "G": G.tolist(),
                   "n_front": int(len(F)), "n_eval": int(res.algorithm.evaluator.n_eval)},
        "meta": {"wall_s": wall, "cpu_s": cpu, "started": started.isoformat(),
                 "backend": backend, "host": socket.gethostname(), "pid": os.getpid(),
                 "versions": dict(_versions())},
    }


def _write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, flush it to disk, then rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    try:  # make the rename itself durable
        fd = os.open(path.parent, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. a platform without directory handles
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def write_run(path: Path, run: Mapping[str, Any]) -> None:
    """Store a run atomically with its checksum."""
    body = _canonical(run)
    doc = {"format": RUN_FORMAT, "version": RUN_VERSION, "sha256": _sha256(body), "run": run}
    _write_atomic(path, json.dumps(doc, allow_nan=False) + "\n")


class CorruptRunFile(ValueError):
    """A run file that is unreadable, partial or fails its checksum."""


def load_run(path: str | Path) -> dict[str, Any]:
    """The ``run`` dict of a run file, after checking its format and checksum."""
    p = Path(path)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CorruptRunFile(f"{p}: unreadable ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != RUN_FORMAT or "run" not in doc:
        raise CorruptRunFile(f"{p}: not a run file")
    if doc.get("version") != RUN_VERSION:
        raise CorruptRunFile(f"{p}: run file version {doc.get('version')!r} is not supported")
    try:
        ok = doc.get("sha256") == _sha256(_canonical(doc["run"]))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise CorruptRunFile(f"{p}: checksum mismatch")
    return doc["run"]


def _run_state(path: Path, spec: RunSpec, digest: str) -> str:
    """'done', 'missing', 'corrupt' or 'stale' (another spec or another map version)."""
    if not path.exists():
        return "missing"
    try:
        run = load_run(path)
    except CorruptRunFile:
        return "corrupt"
    if run.get("spec") != spec.to_dict() or run.get("scenario", {}).get("sha256") != digest:
        return "stale"
    return "done"


# --------------------------------------------------------------------------- design
def _split(values: str | Iterable[str] | None) -> list[str]:
    if values is None:
        return []
    if isinstance(values, str):
        values = [values]
    out: list[str] = []
    for v in values:
        out.extend(x.strip() for x in str(v).split(",") if x.strip())
    return list(dict.fromkeys(out))  # unique, in order


def _positive_int(value: Any, what: str, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise StudyError(f"{what} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _scale_factor(value: Any, what: str) -> float:
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise StudyError(f"{what} must be a number, got {value!r}") from None
    if not (math.isfinite(f) and 0.0 < f <= 2.0):
        raise StudyError(f"{what} must be in (0, 2], got {value!r}")
    return f


def plan_study(maps: str | Iterable[str] = DEFAULT_MAPS,
               algorithms: str | Iterable[str] = ALGORITHMS,
               variants: str | Iterable[str] = VARIANTS, runs: int = 30, n_gen: int = 200,
               pop_size: int = 50, F: float | Mapping[str, float] | None = None,
               n_lines: int = 8) -> tuple[list[RunSpec], dict[str, Scenario], dict[str, Any]]:
    """Validate a design and expand it: (run specs, scenarios by map name, manifest dict).

    ``F`` is the DE scale factor: None uses :data:`PAPER_F` (0.5 on other maps), a number
    applies to every map, a mapping gives it per map name. Raises :class:`StudyError`.
    """
    runs = _positive_int(runs, "runs")
    n_gen = _positive_int(n_gen, "n_gen")
    pop_size = _positive_int(pop_size, "pop_size", 2)
    n_lines = _positive_int(n_lines, "n_lines")
    map_names, algo_names, var_names = _split(maps), _split(algorithms), _split(variants)
    if not map_names:
        raise StudyError("no maps given")
    if not algo_names:
        raise StudyError("no algorithms given")
    try:
        algo_names = list(dict.fromkeys(check_algorithm(a) for a in algo_names))
        var_names = [check_variant(v) for v in var_names]
    except ValueError as exc:
        raise StudyError(str(exc)) from None
    swarms = [a for a in algo_names if uses_variant(a)]
    if swarms and not var_names:
        raise StudyError("no DE variants given for the swarms")

    scenarios: dict[str, Scenario] = {}
    for m in map_names:
        try:
            sc = Scenario.load(m)
        except ScenarioError as exc:
            raise StudyError(str(exc)) from None
        name = sc.name or Path(m).stem
        if name in scenarios:
            raise StudyError(f"two maps are named {name!r}; give each map a distinct name")
        if "/" in name or name.startswith("."):
            raise StudyError(f"map name {name!r} cannot be used as a folder name")
        scenarios[name] = sc

    factors: dict[str, float] = {}
    for name in scenarios:
        if F is None:
            factors[name] = PAPER_F.get(name, DEFAULT_F)
        elif isinstance(F, Mapping):
            factors[name] = _scale_factor(F.get(name, PAPER_F.get(name, DEFAULT_F)), f"F[{name}]")
        else:
            factors[name] = _scale_factor(F, "F")

    specs: list[RunSpec] = []
    for name in scenarios:
        for algo in algo_names:
            for variant in (var_names if uses_variant(algo) else [None]):
                for seed in range(1, runs + 1):
                    specs.append(RunSpec(name, algo, variant,
                                         factors[name] if variant else None,
                                         seed, n_gen, pop_size, n_lines))
    manifest = {
        "format": STUDY_FORMAT, "version": STUDY_VERSION,
        "maps": {n: {"F": factors[n], "sha256": scenario_digest(sc), "scenario": sc.to_dict()}
                 for n, sc in scenarios.items()},
        "algorithms": algo_names, "variants": var_names if swarms else [],
        "seeds": list(range(1, runs + 1)), "n_gen": n_gen, "pop_size": pop_size,
        "n_lines": n_lines, "runs": [s.relpath for s in specs],
    }
    return specs, scenarios, manifest


def load_manifest(out: str | Path) -> dict[str, Any]:
    """The ``study.json`` of a study folder; :class:`StudyError` if there is none."""
    p = Path(out) / "study.json"
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise StudyError(f"{out}: no study.json here; run 'hmobbpso study --out {out}' first") \
            from None
    except (OSError, json.JSONDecodeError) as exc:
        raise StudyError(f"{p}: unreadable ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != STUDY_FORMAT:
        raise StudyError(f"{p}: not a study manifest")
    return doc


def _write_manifest(out: Path, manifest: Mapping[str, Any],
                    sessions: Sequence[Mapping[str, Any]]) -> None:
    """Store ``study.json``: the design and the sessions so far."""
    _write_atomic(out / "study.json",
                  json.dumps({**manifest, "sessions": list(sessions)}, indent=1) + "\n")


def _design(manifest: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in manifest.items() if k != "sessions"}


# --------------------------------------------------------------------------- progress
def _clock(seconds: float) -> str:
    s = int(round(max(0.0, seconds)))
    h, rem = divmod(s, 3600)
    return f"{h}:{rem // 60:02d}:{rem % 60:02d}" if h else f"{rem // 60}:{rem % 60:02d}"


class Progress:
    """A one-line progress bar with an ETA on a stream (stderr by default).

    On a terminal the line is redrawn in place; otherwise a line is printed every 5 %.
    The ETA extrapolates the rate of the runs finished in this session.
    """

    def __init__(self, total: int, already_done: int, stream: TextIO | None = None,
                 enabled: bool = True, width: int = 24) -> None:
        self.total, self.base = total, already_done
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled and total > 0
        self.width = width
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self.new = self.failed = 0
        self._last_draw = 0.0
        self._last_step = -1
        self.draw(force=True)

    def line(self) -> str:
        done = self.base + self.new + self.failed
        frac = done / self.total if self.total else 1.0
        fill = int(round(frac * self.width))
        elapsed = time.perf_counter() - self.t0
        left = self.total - done
        if self.new + self.failed and left:
            eta = _clock(elapsed / (self.new + self.failed) * left)
        else:
            eta = "0:00" if not left else "?"
        failed = f"  {self.failed} failed" if self.failed else ""
        return (f"study [{'#' * fill}{'.' * (self.width - fill)}] {done}/{self.total} "
                f"{100 * frac:3.0f}%{failed}  elapsed {_clock(elapsed)}  ETA {eta}")

    def draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if self.tty:
            if force or now - self._last_draw > 0.2:
                self.stream.write("\r" + self.line() + "\x1b[K")
                self.stream.flush()
                self._last_draw = now
        else:
            done = self.base + self.new + self.failed
            step = int(20 * done / self.total)
            if force or step != self._last_step:
                self.stream.write(self.line() + "\n")
                self.stream.flush()
                self._last_step = step

    def update(self, ok: bool) -> None:
        if ok:
            self.new += 1
        else:
            self.failed += 1
        self.draw(force=self.base + self.new + self.failed == self.total)

    def close(self) -> None:
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()


# --------------------------------------------------------------------------- backends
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


def _ignore_sigint() -> None:  # pool workers: only the parent handles Ctrl-C
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_pool(tasks: Sequence[Task], jobs: int, on_done: OnDone) -> None:
    pool = ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), initializer=_ignore_sigint)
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


# --------------------------------------------------------------------------- the study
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


class _Lock:
    """``OUT/.lock`` with the owner's pid: one study at a time per folder."""

    def __init__(self, out: Path) -> None:
        self.path = out / ".lock"

    def __enter__(self) -> _Lock:
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                try:
                    pid = int(self.path.read_text().strip() or "0")
                except (OSError, ValueError):
                    pid = 0
                if pid and pid != os.getpid() and _alive(pid):
                    raise StudyError(f"another study (pid {pid}) is running in "
                                     f"{self.path.parent}") from None
                self.path.unlink(missing_ok=True)  # left by a killed study
                continue
            with os.fdopen(fd, "w") as fh:
                fh.write(str(os.getpid()))
            return self
        raise StudyError(f"cannot lock {self.path}")

    def __exit__(self, *exc: object) -> None:
        self.path.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def default_jobs() -> int:
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def run_study(out: str | Path = "study-out", maps: str | Iterable[str] = DEFAULT_MAPS,
              algorithms: str | Iterable[str] = ALGORITHMS,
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
    if scheduler is None:
        jobs = default_jobs() if jobs is None else _positive_int(jobs, "jobs")
        backend = "serial" if jobs == 1 else "local"
    else:
        backend, jobs = "dask", 0
    out = writable_folder(out, "the study folder", StudyError)

    summary = StudySummary(out=out, total=len(specs), backend=backend, jobs=jobs)
    t0 = time.perf_counter()
    started = datetime.now(timezone.utc).isoformat()
    with _Lock(out):
        for tmp in out.glob("runs/*/.*.tmp"):  # left by a killed study
            tmp.unlink(missing_ok=True)
        sessions: list[dict[str, Any]] = []
        if (out / "study.json").exists():
            try:
                old = load_manifest(out)
            except StudyError:
                old = {}
            if _design(old) == manifest:
                sessions = list(old.get("sessions", []))
        _write_manifest(out, manifest, sessions)

        digests = {n: m["sha256"] for n, m in manifest["maps"].items()}
        scen_dicts = {n: sc.to_dict() for n, sc in scenarios.items()}
        tasks: list[Task] = []
        for spec in specs:
            state = _run_state(out / spec.relpath, spec, digests[spec.map])
            if state == "done":
                summary.skipped.append(spec.relpath)
            else:
                if state != "missing":
                    summary.redone[spec.relpath] = state
                tasks.append((spec, scen_dicts[spec.map]))

        bar = Progress(len(specs), len(summary.skipped), enabled=progress)

        def on_done(spec: RunSpec, outcome: dict[str, Any] | BaseException) -> None:
            if isinstance(outcome, BaseException):
                summary.failed[spec.relpath] = f"{type(outcome).__name__}: {outcome}"
                bar.update(ok=False)
                return
            try:
                write_run(out / spec.relpath, outcome)
            except (OSError, ValueError) as exc:
                summary.failed[spec.relpath] = f"cannot store the run: {exc}"
                bar.update(ok=False)
                return
            summary.executed.append(spec.relpath)
            bar.update(ok=True)

        try:
            if not tasks:
                pass
            elif backend == "dask":
                _run_dask(tasks, scheduler, on_done)
            elif backend == "local" and len(tasks) > 1:
                _run_pool(tasks, jobs, on_done)
            else:
                _run_serial(tasks, on_done)
        except KeyboardInterrupt:
            summary.interrupted = True
            # a Ctrl-C may land between storing a run and counting it: count what is on disk
            counted = set(summary.executed)
            for spec, _ in tasks:
                if spec.relpath not in counted and spec.relpath not in summary.failed and \
                        _run_state(out / spec.relpath, spec, digests[spec.map]) == "done":
                    summary.executed.append(spec.relpath)
        finally:
            bar.close()
            summary.wall_s = time.perf_counter() - t0
            sessions.append({"started": started, "wall_s": round(summary.wall_s, 3),
                             "backend": backend, "jobs": jobs, "host": socket.gethostname(),
                             "executed": len(summary.executed), "skipped": len(summary.skipped),
                             "failed": len(summary.failed), "interrupted": summary.interrupted})
            _write_manifest(out, manifest, sessions)
    if summary.interrupted:
        raise StudyInterrupted(summary)
    if report and summary.complete:
        from pymoo_hmobbpso.report import make_report

        make_report(out)
    return summary


# --------------------------------------------------------------------------- command line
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
    p.add_argument("--algorithms", nargs="+", default=list(ALGORITHMS), metavar="NAME",
                   help=f"of {','.join(ALGORITHMS)} (default: all)")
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
    from pymoo_hmobbpso.report import ReportError, make_report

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


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m pymoo_hmobbpso.study {study,report} ...`` (the same as ``hmobbpso``)."""
    parser = argparse.ArgumentParser(prog="hmobbpso")
    add_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
