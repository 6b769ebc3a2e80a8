"""Which cache folders may hold code this process runs: :func:`private_folder`.

A cache of generated code is code: Python runs a matching ``.pyc`` from ``__pycache__``
and numba unpickles the ``.nbi``/``.nbc`` files it finds there. A folder is trusted only
when it is a real folder owned by the current user that neither group nor others can
write (as pip and Python's own caches reason); the engine's cache folder is created with
mode 0700. An untrusted folder is not used: a one-line warning, then a private folder
for this process (removed when it exits).
"""

from __future__ import annotations

import atexit
import os
import shutil
import stat
import sys
import tempfile
from pathlib import Path

__all__ = ["FOLDER_MODE", "numba_cache_reason", "private_folder", "untrusted_reason"]

#: the mode of a cache folder the package creates (owner only)
FOLDER_MODE = 0o700

_PRIVATE: dict[str, Path] = {}


def untrusted_reason(path: Path) -> str | None:
    """Why the existing folder ``path`` may hold code written by someone else (None: it is
    a folder of the current user that neither group nor others can write)."""
    try:
        info = os.stat(path)  # a link is judged by its target
    except OSError as error:
        return f"cannot be read ({error.strerror})"
    if not stat.S_ISDIR(info.st_mode):
        return "is not a folder"
    if hasattr(os, "getuid") and info.st_uid != os.getuid():
        return f"is owned by uid {info.st_uid}, not by this user (uid {os.getuid()})"
    if info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"can be written by group or others (mode {stat.S_IMODE(info.st_mode):04o})"
    return None


def _checked(path: Path) -> str | None:
    """Creates ``path`` (mode 0700) when missing; why it cannot be trusted, or None.
    The folder's ``__pycache__`` (where Python and numba look) must be trusted too."""
    try:
        path.mkdir(mode=FOLDER_MODE, parents=True, exist_ok=True)
    except OSError as error:
        return f"cannot be created ({error.strerror})"
    reason = untrusted_reason(path)
    if reason is None and os.path.lexists(path / "__pycache__"):
        inner = untrusted_reason(path / "__pycache__")
        if inner is not None:
            return f"has a __pycache__ that {inner}"
    return reason


def private_folder(path: Path, what: str = "engine cache") -> Path:
    """``path`` when it can be trusted (created 0700 when missing), else (with a
    one-line warning on stderr naming the folder and why) a fresh private folder for
    the rest of this process."""
    path = Path(path)
    reason = _checked(path)
    if reason is None:
        return path
    key = str(path)
    if key not in _PRIVATE:
        folder = Path(tempfile.mkdtemp(prefix="drake_osprey_engine_"))  # mode 0700
        atexit.register(shutil.rmtree, folder, ignore_errors=True)
        _PRIVATE[key] = folder
        print(
            f"warning: {what} {path} {reason}: not used; a private cache for this run "
            f"instead ({folder})",
            file=sys.stderr,
        )
    return _PRIVATE[key]


def _user_wide_numba_folder() -> Path:
    """Where numba caches a function whose own ``__pycache__`` it cannot write (its
    user-wide cache: ``$XDG_CACHE_HOME/numba``, default ``~/.cache/numba``)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "numba"


def numba_cache_reason() -> str | None:
    """Why numba's own cache folder cannot be trusted, or None. With ``$NUMBA_CACHE_DIR``
    set numba keeps every cached function there (the engine's integrator too); unset, it
    keeps the integrator in the package's ``__pycache__``, or, when that cannot be
    written, in its user-wide folder (``$XDG_CACHE_HOME/numba``), whose trust then counts
    (the generated loops always cache in the trusted engine folder's ``__pycache__``)."""
    folder = os.environ.get("NUMBA_CACHE_DIR")
    if folder:
        reason = _checked(Path(folder))
        return None if reason is None else f"NUMBA_CACHE_DIR {folder} {reason}"
    package = Path(__file__).resolve().parent
    own = package / "__pycache__"
    if os.access(own if own.is_dir() else package, os.W_OK):
        return None
    wide = _user_wide_numba_folder()
    where = wide if os.path.lexists(wide) else wide.parent
    if not os.path.lexists(where):
        return None
    reason = untrusted_reason(where)
    return None if reason is None else f"numba's user-wide cache folder {where} {reason}"
