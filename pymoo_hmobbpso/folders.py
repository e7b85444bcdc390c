"""Output folders: created on demand and checked writable before any work is done."""

from __future__ import annotations

import os
from pathlib import Path


def writable_folder(path: str | Path, what: str, error: type[Exception] = ValueError) -> Path:
    """Create ``path`` (with parents) and check it is writable, else raise ``error``.

    ``what`` names the folder in the message, e.g. ``"output folder"``, so the user learns
    which folder failed and why in one line.
    """
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise error(f"cannot create {what} {str(path)!r}: {exc.strerror}") from None
    if not os.access(folder, os.W_OK):
        raise error(f"{what} {str(path)!r} is not writable")
    return folder
