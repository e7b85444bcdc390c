"""Argument checks with one message style: ``<what> must be <rule>, got <value>``.

Every check raises the error class it is given (default
:class:`~pymoo_hmobbpso.errors.HMOBBPSOError`), so each module raises its own error type with
the same wording everywhere.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from pymoo_hmobbpso.errors import HMOBBPSOError

__all__ = ["check_int", "int_range", "check_float", "check_choice", "check_probability",
           "writable_folder"]

Error = type[Exception]


def check_int(value: Any, what: str, minimum: int | None = None,
              error: Error = HMOBBPSOError, *, maximum: int | None = None) -> int:
    """``value`` as an ``int`` (a bool is not an integer); at least ``minimum`` and at most
    ``maximum`` if given."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        rule = "an integer" if minimum is None else f"an integer >= {minimum}"
        raise error(f"{what} must be {rule}, got {value!r}")
    if minimum is not None and value < minimum:
        raise error(f"{what} must be an integer >= {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise error(f"{what} must be at most {maximum}, got {value!r}")
    return int(value)


def int_range(value: Any, what: str, minimum: int | None = None,
              maximum: int | None = None, error: Error = HMOBBPSOError) -> tuple[int, int]:
    """``value`` (an integer, or a pair lo <= hi of them) as the pair (lo, hi); each at
    least ``minimum`` and at most ``maximum`` if given."""
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise error(f"{what} must be an integer or a pair (lo, hi) of them, got {value!r}")
        pair = tuple(check_int(v, what, minimum, error, maximum=maximum) for v in value)
        if pair[0] > pair[1]:
            raise error(f"{what} must be a pair (lo, hi) with lo <= hi, got {value!r}")
    elif isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise error(f"{what} must be an integer or a pair (lo, hi) of them, got {value!r}")
    else:
        pair = (check_int(value, what, minimum, error, maximum=maximum),) * 2
    return pair[0], pair[1]


def _interval(low: float, high: float, low_open: bool, high_open: bool) -> str:
    lo = "(" if low_open or math.isinf(low) else "["
    hi = ")" if high_open or math.isinf(high) else "]"
    fmt = lambda x: ("-inf" if x < 0 else "inf") if math.isinf(x) else f"{x:g}"  # noqa: E731
    return f"{lo}{fmt(low)}, {fmt(high)}{hi}"


def check_float(value: Any, what: str, low: float = -math.inf, high: float = math.inf,
                low_open: bool = False, high_open: bool = False,
                error: Error = HMOBBPSOError) -> float:
    """``value`` as a finite ``float`` in the interval given by the bounds."""
    interval = _interval(low, high, low_open, high_open)
    if isinstance(value, (bool, np.bool_, str, bytes)):  # "0.5" is text, not a number
        raise error(f"{what} must be a number in {interval}, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{what} must be a number in {interval}, got {value!r}") from None
    ok = math.isfinite(x) and (x > low if low_open else x >= low) and \
        (x < high if high_open else x <= high)
    if not ok:
        raise error(f"{what} must be a number in {interval}, got {value!r}")
    return x


def check_probability(value: Any, what: str, error: Error = HMOBBPSOError) -> float:
    """A number in [0, 1]."""
    return check_float(value, what, 0.0, 1.0, error=error)


def check_choice(value: Any, what: str, choices: Iterable[str], normalise: bool = False,
                 error: Error = HMOBBPSOError) -> str:
    """``value`` if it is one of ``choices`` (lower-cased and stripped when ``normalise``)."""
    choices = tuple(choices)
    if not isinstance(value, str):
        raise error(f"{what} must be one of {', '.join(choices)}, got {value!r}")
    key = value.strip().lower() if normalise else value.strip()
    if key not in choices:
        raise error(f"unknown {what} {value!r}; known: {', '.join(choices)}")
    return key


def writable_folder(path: str | Path, what: str, error: Error = HMOBBPSOError) -> Path:
    """Create ``path`` (with parents) and check it is writable, else raise ``error``."""
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise error(f"cannot create {what} {str(path)!r}: {exc.strerror}") from None
    if not os.access(folder, os.W_OK):
        raise error(f"{what} {str(path)!r} is not writable")
    return folder
