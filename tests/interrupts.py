"""Starting a child process that a test interrupts with SIGINT (not a test module: pytest
puts this folder on sys.path, tests import it).

A shell starts background jobs with SIGINT ignored (POSIX, job control off), and an ignored
signal stays ignored across exec: a suite run as ``pytest &`` would start every child with
Ctrl-C ignored, and the command under test would rightly keep ignoring it. The children of
these tests stand for a command typed at a terminal, so they start with SIGINT's default
disposition and unblocked (Python then installs its ``KeyboardInterrupt`` handler).
"""

from __future__ import annotations

import signal
import subprocess

__all__ = ["popen_interruptible"]


def _terminal_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def popen_interruptible(args, **kwargs) -> subprocess.Popen:
    """``subprocess.Popen(args, **kwargs)`` whose child receives SIGINT as at a terminal."""
    return subprocess.Popen(args, preexec_fn=_terminal_sigint, **kwargs)
