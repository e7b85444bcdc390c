"""The schema of a study's files (``study.json`` and run files) and of the names in them.

Every check raises :class:`StudyError` (:class:`CorruptRunFile` for a run file) whose
message starts with the file it is about, so that a report can list the bad file and go on.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Mapping
from typing import Any

from pymoo_hmobbpso.errors import CorruptRunFile, StudyError
from pymoo_hmobbpso.registry import ALGORITHMS, SWARMS, VARIANTS

RUN_FORMAT, RUN_VERSION = "pymoo-hmobbpso-run", 1
STUDY_FORMAT, STUDY_VERSION = "pymoo-hmobbpso-study", 1
#: Size caps of the files a study reads (bytes).
RUN_LIMIT = 16 * 2**20
MANIFEST_LIMIT = 64 * 2**20
#: Longest map name in bytes: it becomes part of file names of up to 255 bytes.
MAX_NAME_BYTES = 200
#: Largest magnitude of a stored objective or variable value.
MAX_VALUE = 1e100
_HEX64 = re.compile(r"[0-9a-f]{64}")
_SPEC_FIELDS = ("map", "algorithm", "variant", "F", "seed", "n_gen", "pop_size", "n_lines")


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def check_name(value: Any, what: str, error: type[StudyError] = StudyError) -> str:
    """``value`` if it can be one file-name component: a non-empty string of at most
    :data:`MAX_NAME_BYTES` UTF-8 bytes, without ``/``, ``\\``, control characters, or a
    leading dot."""
    if not isinstance(value, str) or not value:
        raise error(f"{what} must be a non-empty string, got {value!r:.80}")
    bad = next((c for c in value if c in "/\\" or ord(c) < 32 or ord(c) == 127), None)
    if bad is not None or value.startswith("."):
        why = f"it contains {bad!r}" if bad is not None else "it starts with a dot"
        raise error(f"{what} {value!r:.80} cannot be used as a file name ({why})")
    try:
        size = len(value.encode("utf-8"))
    except UnicodeEncodeError:
        raise error(f"{what} {value!r:.80} is not valid Unicode text") from None
    if size > MAX_NAME_BYTES:
        raise error(f"{what} {value[:40]!r}... is {size} bytes long; at most {MAX_NAME_BYTES} "
                    "bytes, as it becomes part of file names")
    return value


# --------------------------------------------------------------------------- field checks
def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) \
        and abs(v) <= MAX_VALUE


def _get(d: Mapping[str, Any], key: str, kind: type | tuple[type, ...], where: str,
         error: type[StudyError]) -> Any:
    if key not in d:
        raise error(f"{where}: '{key}' is missing")
    v = d[key]
    if not isinstance(v, kind) or isinstance(v, bool) and kind is not bool:
        names = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__ for k in kind)
        raise error(f"{where}: '{key}' must be {_KINDS.get(names, names)}, got {v!r:.80}")
    return v


_KINDS = {"dict": "an object", "list": "a list", "str": "a string", "int": "an integer",
          "bool": "true or false", "int or float": "a number"}


def _int(d: Mapping[str, Any], key: str, minimum: int, where: str,
         error: type[StudyError]) -> int:
    v = _get(d, key, int, where, error)
    if v < minimum:
        raise error(f"{where}: '{key}' must be an integer >= {minimum}, got {v!r}")
    return v


def _number(d: Mapping[str, Any], key: str, low: float, where: str,
            error: type[StudyError]) -> float:
    v = _get(d, key, (int, float), where, error)
    if not _is_num(v) or v < low:
        raise error(f"{where}: '{key}' must be a finite number >= {low:g}, got {v!r}")
    return v


def _factor(v: Any, where: str, error: type[StudyError]) -> float:
    if not _is_num(v) or not 0.0 < v <= 2.0:
        raise error(f"{where}: 'F' must be a number in (0, 2], got {v!r:.80}")
    return v


def _digest(d: Mapping[str, Any], where: str, error: type[StudyError]) -> str:
    v = _get(d, "sha256", str, where, error)
    if not _HEX64.fullmatch(v):
        raise error(f"{where}: 'sha256' must be 64 hexadecimal digits, got {v!r:.80}")
    return v


def _matrix(value: Any, cols: int | None, where: str, error: type[StudyError]) -> int:
    """Check a list of rows of finite numbers, all of ``cols`` columns (any if None, >= 1)."""
    if not isinstance(value, list):
        raise error(f"{where} must be a list of rows, got {value!r:.80}")
    for i, row in enumerate(value):
        if not isinstance(row, list) or (cols is not None and len(row) != cols) or not row:
            want = f"{cols} numbers" if cols is not None else "numbers"
            raise error(f"{where} row {i} must be a list of {want}, got {row!r:.80}")
        if cols is None:
            cols = len(row)
        if not all(_is_num(x) for x in row):
            raise error(f"{where} row {i} must hold finite numbers of magnitude at most "
                        f"{MAX_VALUE:g}, got {row!r:.80}")
    return len(value)


# --------------------------------------------------------------------------- run files
def check_spec(spec: Any, where: str, error: type[StudyError] = CorruptRunFile) -> dict:
    """A run spec dict with valid fields (the keys of :class:`~.design.RunSpec`)."""
    if not isinstance(spec, dict) or set(spec) != set(_SPEC_FIELDS):
        raise error(f"{where}: 'spec' must be an object with the keys {', '.join(_SPEC_FIELDS)}")
    check_name(spec["map"], f"{where}: spec.map", error)
    if spec["algorithm"] not in ALGORITHMS:
        raise error(f"{where}: unknown algorithm {spec['algorithm']!r:.80}")
    variant = spec["variant"]
    if spec["algorithm"] in SWARMS:
        if variant not in VARIANTS:
            raise error(f"{where}: unknown DE variant {variant!r:.80}")
        _factor(spec["F"], f"{where}: spec", error)
    elif variant is not None or spec["F"] is not None:
        raise error(f"{where}: {spec['algorithm']} takes no DE variant or F")
    for key, minimum in (("seed", 1), ("n_gen", 1), ("pop_size", 2), ("n_lines", 1)):
        _int(spec, key, minimum, f"{where}: spec", error)
    return spec


def _check_result(result: Any, n_lines: int, where: str) -> None:
    err = CorruptRunFile
    if not isinstance(result, dict):
        raise err(f"{where}: 'result' must be an object")
    n = _matrix(_get(result, "F", list, f"{where}: result", err), 3, f"{where}: result.F", err)
    nx = _matrix(_get(result, "X", list, f"{where}: result", err), n_lines,
                 f"{where}: result.X", err)
    ng = _matrix(_get(result, "G", list, f"{where}: result", err), None, f"{where}: result.G",
                 err)
    n_front = _int(result, "n_front", 0, f"{where}: result", err)
    if not n == nx == ng == n_front:
        raise err(f"{where}: result has {n} rows in F, {nx} in X, {ng} in G and n_front "
                  f"{n_front}; they must be equal")
    _int(result, "n_eval", 0, f"{where}: result", err)


def check_run_document(doc: Any, where: str) -> dict[str, Any]:
    """The ``run`` of a run file's document after checking its schema (not its checksum)."""
    err = CorruptRunFile
    if not isinstance(doc, dict) or doc.get("format") != RUN_FORMAT:
        raise err(f"{where}: not a run file (no 'format': {RUN_FORMAT!r})")
    if doc.get("version") != RUN_VERSION:
        raise err(f"{where}: run file version {doc.get('version')!r:.40} is not supported "
                  f"(this program reads version {RUN_VERSION})")
    _digest(doc, where, err)
    run = _get(doc, "run", dict, where, err)
    spec = check_spec(run.get("spec"), where)
    scenario = _get(run, "scenario", dict, where, err)
    if scenario.get("name") != spec["map"]:
        raise err(f"{where}: scenario.name {scenario.get('name')!r:.80} is not the spec's map")
    _digest(scenario, f"{where}: scenario", err)
    _check_result(run.get("result"), spec["n_lines"], where)
    meta = _get(run, "meta", dict, where, err)
    for key in ("wall_s", "cpu_s"):
        _number(meta, key, 0.0, f"{where}: meta", err)
    return run


# --------------------------------------------------------------------------- study.json
def _check_maps(maps: dict[str, Any], where: str) -> None:
    from pymoo_hmobbpso.scenario import Scenario

    if not maps:
        raise StudyError(f"{where}: 'maps' is empty")
    for name, entry in maps.items():
        check_name(name, f"{where}: map name")
        at = f"{where}: maps[{name!r}]"
        if not isinstance(entry, dict):
            raise StudyError(f"{at} must be an object")
        _factor(entry.get("F"), at, StudyError)
        digest = _digest(entry, at, StudyError)
        data = _get(entry, "scenario", dict, at, StudyError)
        try:
            sc = Scenario.from_dict(data, source=f"{at}.scenario")
        except (ValueError, TypeError, KeyError, IndexError, AttributeError) as exc:
            raise StudyError(f"{at}: invalid scenario ({exc})") from None
        if _sha256(_canonical(sc.to_dict())) != digest:
            raise StudyError(f"{at}: the scenario does not match its sha256")


def _check_runs(runs: list[Any], maps: Mapping[str, Any], where: str) -> None:
    for rel in runs:
        parts = rel.split("/") if isinstance(rel, str) else []
        if len(parts) != 3 or parts[0] != "runs" or parts[1] not in maps \
                or not parts[2].endswith(".json"):
            raise StudyError(f"{where}: run path {rel!r:.120} is not runs/<map>/<run>.json of "
                             "a map of the study")
        check_name(parts[2], f"{where}: run file name")
    if len(set(runs)) != len(runs):
        raise StudyError(f"{where}: 'runs' lists a run file twice")


_SESSION = {"started": str, "wall_s": (int, float), "backend": str, "jobs": int,
            "executed": int, "skipped": int, "failed": int, "interrupted": bool}


def _check_sessions(sessions: Any, where: str) -> None:
    if not isinstance(sessions, list):
        raise StudyError(f"{where}: 'sessions' must be a list")
    for i, s in enumerate(sessions):
        at = f"{where}: sessions[{i}]"
        if not isinstance(s, dict):
            raise StudyError(f"{at} must be an object")
        for key, kind in _SESSION.items():
            _get(s, key, kind, at, StudyError)
        _number(s, "wall_s", 0.0, at, StudyError)


def check_manifest(doc: Any, where: str) -> dict[str, Any]:
    """``doc`` if it is a valid ``study.json`` document, else :class:`StudyError`."""
    if not isinstance(doc, dict) or doc.get("format") != STUDY_FORMAT:
        raise StudyError(f"{where}: not a study manifest (no 'format': {STUDY_FORMAT!r})")
    if doc.get("version") != STUDY_VERSION:
        raise StudyError(f"{where}: study version {doc.get('version')!r:.40} is not supported")
    maps = _get(doc, "maps", dict, where, StudyError)
    _check_maps(maps, where)
    for key, known in (("algorithms", ALGORITHMS), ("variants", VARIANTS)):
        for v in _get(doc, key, list, where, StudyError):
            if v not in known:
                raise StudyError(f"{where}: unknown entry {v!r:.80} in '{key}'")
    if not doc["algorithms"]:
        raise StudyError(f"{where}: 'algorithms' is empty")
    seeds = _get(doc, "seeds", list, where, StudyError)
    if not seeds or not all(_is_int(s) and s >= 1 for s in seeds):
        raise StudyError(f"{where}: 'seeds' must be a non-empty list of integers >= 1")
    for key, minimum in (("n_gen", 1), ("pop_size", 2), ("n_lines", 1)):
        _int(doc, key, minimum, where, StudyError)
    _check_runs(_get(doc, "runs", list, where, StudyError), maps, where)
    _check_sessions(doc.get("sessions", []), where)
    return doc
