"""The command line's argument types, its one-line errors and its exit codes."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import NoReturn

from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.registry import (
    ALGORITHMS,
    VARIANTS,
)

__all__ = ["CLIError", "EXIT_INTERRUPTED", "EXIT_USAGE", "EXIT_NO_PATH"]


#: Exit code after Ctrl-C (128 + SIGINT), as shells report it.
EXIT_INTERRUPTED = 130
#: Exit code for bad input (argparse's convention).
EXIT_USAGE = 2
#: Exit code of a run that found no collision-free path.
EXIT_NO_PATH = 3

ALGORITHM_CHOICES = ALGORITHMS  # the one registry of names
VARIANT_CHOICES = VARIANTS


class CLIError(HMOBBPSOError):
    """An error the user can fix; printed as one line, exit code ``code``."""

    def __init__(self, message: str, code: int = 1) -> None:
        super().__init__(message)
        self.code = code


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
