"""numba's ``njit`` with an on-disk cache when one can be written, and without it otherwise.

With ``cache=True`` numba refuses to decorate a function when no cache folder is writable
(a read-only package folder and HOME, as in some containers): every command would fail at
import. Here the kernels then compile in memory at first use instead (slower to start,
the same results). ``NUMBA_CACHE_DIR`` chooses the cache folder (see docs/security.md).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from numba import njit

__all__ = ["cached_njit"]


def cached_njit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``@njit(cache=True, **options)``, falling back to ``cache=False`` without a cache folder."""
    def decorate(fn: Callable[..., Any]) -> Any:
        try:
            return njit(cache=True, **options)(fn)
        except RuntimeError as exc:  # "cannot cache function ...: no locator available"
            if "cannot cache" not in str(exc):
                raise
            return njit(cache=False, **options)(fn)

    return decorate
