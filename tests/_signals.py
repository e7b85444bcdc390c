"""Ctrl-C tests: the child must get Python's KeyboardInterrupt whatever the parent ignores."""

from __future__ import annotations

import signal


def default_sigint() -> None:
    """``preexec_fn`` that gives the child SIGINT's default disposition.

    A shell starts background jobs with SIGINT ignored, the ignore is inherited, and Python
    then installs no KeyboardInterrupt handler: without this, a test suite started in the
    background would see the child run on after Ctrl-C.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
