"""Writing outputs whole, and never over something that is not an output.

- a file is written atomically (a temporary file in the same folder, then ``os.replace``),
  and only where nothing exists yet or a regular file does (never over a symlink, FIFO,
  device node or folder: :func:`check_output_file`); on any failure the temporary file is
  removed and the previous file, if any, is left as it was;
- a folder (a run, :func:`~drake_osprey.io.files.write_run`) is built in a fresh staging
  folder beside its target and published as a whole (:func:`publish_folder`), by an atomic
  exchange (Linux ``renameat2(RENAME_EXCHANGE)``) with the previous run's folder, which is
  then removed. The target therefore always holds one complete run or the previous one,
  never a mix. An existing target folder is replaced only when it holds nothing but a
  run's files (:func:`check_output_dir`).

Errors: a target that may not be written is a ``ValueError`` (bad input, found before a run
starts when the caller checks first); an OS error while writing is an :class:`OutputError`
naming the path.

Standard library only, so any part of the package (the compiled engine's code cache too)
can write through it without importing numpy, matplotlib or the scenario package.
"""

from __future__ import annotations

import ctypes
import errno
import os
import re
import shutil
import stat
import tempfile
from pathlib import Path

__all__ = [
    "OutputError",
    "RUN_FILE",
    "atomic_write",
    "check_output_dir",
    "check_output_file",
    "check_study_dir",
    "publish_folder",
    "with_umask",
    "write_text",
]

#: the names a run folder holds (a folder is replaced only if all its entries match)
RUN_FILE = re.compile(r"^(?:summary\.json|trajectory\.csv|figure_[A-Za-z0-9_]+\.png)$")


class OutputError(OSError):
    """An output could not be written; ``str()`` is one line naming the path and the cause."""

    def __init__(self, path, err: OSError):
        reason = err.strerror or type(err).__name__
        super().__init__(err.errno, reason, str(path))
        self.path = str(path)

    def __str__(self) -> str:
        return f"{self.path}: cannot write ({self.strerror})"


def _describe(mode: int) -> str:
    for test, what in (
        (stat.S_ISLNK, "a symbolic link"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISREG, "a file"),
    ):
        if test(mode):
            return what
    return "not a regular file"


def check_output_file(path, label: str | None = None) -> Path:
    """Raises ValueError unless ``path`` does not exist or is a regular file (not a symlink);
    returns it as a Path. ``label`` (e.g. "--html") prefixes the message."""
    path = Path(path)
    where = f"{label} {path}" if label else str(path)
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as err:
        raise ValueError(f"{where}: cannot be used as an output ({err.strerror})") from None
    if mode is not None and not stat.S_ISREG(mode):
        raise ValueError(f"{where}: is {_describe(mode)}; only a regular file is replaced")
    _check_parent(path, where)
    return path


def _check_parent(path: Path, where: str) -> None:
    """The nearest existing ancestor of ``path`` must be a folder."""
    parent = path.parent
    while not os.path.lexists(parent) and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"{where}: {parent} is not a folder")


def with_umask(mode: int) -> int:
    """``mode`` with this process's umask applied: the mode ``open`` or ``mkdir`` would
    give (``tempfile`` creates 0600 files and 0700 folders)."""
    umask = os.umask(0)
    os.umask(umask)
    return mode & ~umask


def atomic_write(path, write) -> None:
    """Calls ``write(file_object)`` on a temporary binary file in ``path``'s folder (created
    if needed), then renames it to ``path`` (``os.replace``).

    ``path`` must not exist or be a regular file (ValueError otherwise, nothing written);
    an OS error is raised as :class:`OutputError` naming ``path``; on any failure the
    temporary file is removed and a previous ``path`` is left as it was.
    """
    path = check_output_file(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as err:
        raise OutputError(path, err) from None
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.chmod(tmp, with_umask(0o666))  # mkstemp creates 0600; give the usual file mode
        check_output_file(path)  # again: something may have appeared meanwhile
        os.replace(tmp, path)
    except OSError as err:
        _unlink_quietly(tmp)
        raise OutputError(path, err) from None
    except BaseException:
        _unlink_quietly(tmp)
        raise


def write_text(path, text: str) -> None:
    """UTF-8 ``text`` written to ``path`` by :func:`atomic_write` (same checks, errors and
    clean-up)."""
    atomic_write(Path(path), lambda f: f.write(text.encode("utf-8")))


def _unlink_quietly(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def _existing_folder(path: Path, where: str, why: str = "") -> bool:
    """False when ``path`` does not exist (its nearest existing ancestor a folder), True
    when it is a real folder; else a ValueError (a symlink, file, FIFO or device)."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        _check_parent(path, where)
        return False
    except OSError as err:
        raise ValueError(f"{where}: cannot be used as an output ({err.strerror})") from None
    if not stat.S_ISDIR(mode):
        raise ValueError(f"{where}: is {_describe(mode)}, not a folder{why}")
    return True


def check_study_dir(path, label: str = "--out") -> Path:
    """Raises ValueError unless ``path`` does not exist or is a real folder (not a symlink,
    file, FIFO or device): a study folder is resumed, never replaced; returns it as a Path."""
    path = Path(path)
    _existing_folder(path, f"{label} {path}", " (it is resumed, never replaced)")
    return path


def check_output_dir(path, label: str | None = None) -> Path:
    """Raises ValueError unless ``path`` does not exist, or is a folder (not a symlink, not
    the current folder or one of its ancestors) holding only a run's files (:data:`RUN_FILE`,
    regular files); returns it as a Path."""
    path = Path(path)
    where = f"{label} {path}" if label else str(path)
    if not _existing_folder(path, where):
        return path
    resolved, cwd = path.resolve(), Path.cwd().resolve()
    if resolved == cwd or resolved in cwd.parents:
        raise ValueError(f"{where}: is the current folder or one of its parents")
    for entry in os.scandir(path):
        if not (RUN_FILE.match(entry.name) and entry.is_file(follow_symlinks=False)):
            raise ValueError(
                f"{where}: holds {entry.name!r}, which is not a file of a run; only a folder "
                "holding a previous run (or nothing) is replaced"
            )
    return path


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swaps two existing paths (Linux renameat2); False where unsupported."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p]
    renameat2.argtypes += [ctypes.c_uint]
    result = renameat2(
        _AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), ctypes.c_uint(_RENAME_EXCHANGE)
    )
    if result == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), str(b))


def publish_folder(staging: Path, target: Path) -> None:
    """Moves the complete folder ``staging`` to ``target`` in one step, replacing a previous
    run folder there (checked with :func:`check_output_dir`)."""
    check_output_dir(target)
    if not os.path.lexists(target):
        os.rename(staging, target)
        return
    if not _exchange(staging, target):  # two renames: a short window without a target
        old = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.old."))
        os.rename(target, old / "run")
        os.rename(staging, target)
        shutil.rmtree(old, ignore_errors=True)
        return
    shutil.rmtree(staging, ignore_errors=True)  # now holds the previous run
