"""The package's errors: every one derives from :class:`HMOBBPSOError`.

A ``HMOBBPSOError`` is a problem the user can fix (bad input, a map without a path, an
unusable study folder); the command line prints it as one line. Any other exception is a bug.
"""

from __future__ import annotations

__all__ = [
    "HMOBBPSOError",
    "ScenarioError",
    "NoPathError",
    "StudyError",
    "CorruptRunFile",
    "ReportError",
]


class HMOBBPSOError(ValueError):
    """Base of the package's errors: bad input or a state the user can fix."""


class ScenarioError(HMOBBPSOError):
    """Invalid scenario input; the message names the offending item."""


class NoPathError(HMOBBPSOError):
    """No collision-free path exists (within the encoding, or at all)."""


class StudyError(HMOBBPSOError):
    """Bad study input or a study folder that cannot be used; the message says which."""


class CorruptRunFile(StudyError):
    """A run file that is unreadable, partial, fails its checksum or its schema."""


class ReportError(StudyError):
    """A study folder whose runs cannot be reported."""
