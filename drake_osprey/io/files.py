"""Writing a run to disk: figures, ``trajectory.csv``, ``summary.json``.

Nothing is ever written over something that is not a regular file or a run's folder:

- a file is written atomically (a temporary file in the same folder, then a rename), and
  only where nothing exists yet or a regular file does (never over a symlink, FIFO,
  device node or folder: :func:`check_output_file`);
- a run (:func:`write_run`) is written into a fresh staging folder beside its target and
  published as a whole, by an atomic exchange (Linux ``renameat2(RENAME_EXCHANGE)``) with
  the previous run's folder, which is then removed. The target therefore always holds one
  complete run or the previous one, never a mix. An existing target folder is replaced only
  when it holds nothing but a run's files (:func:`check_output_dir`).

Errors: a target that may not be written is a ``ValueError`` (bad input, found before a run
starts when the caller checks first); an OS error while writing is an :class:`OutputError`
naming the path.
"""

from __future__ import annotations

import ctypes
import errno
import json
import math
import os
import re
import shutil
import stat
import tempfile
from pathlib import Path

import numpy as np

__all__ = [
    "OutputError",
    "RUN_FILE",
    "atomic_write",
    "check_output_dir",
    "check_output_file",
    "format_csv_rows",
    "format_summary",
    "trajectory_columns",
    "write_csv",
    "write_run",
]

#: the names a run folder holds (write_run replaces a folder only if all its entries match)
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


def write_text(path, text: str) -> None:
    """UTF-8 ``text`` written atomically, only over nothing or a regular file."""
    atomic_write(Path(path), lambda f: f.write(text.encode("utf-8")))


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


def atomic_write(path: Path, write) -> None:
    """Calls ``write(file_object)`` on a temporary file, then renames it to ``path``.

    ``path`` must not exist or be a regular file (ValueError otherwise, nothing written);
    an OS error is raised as :class:`OutputError` naming ``path``.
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
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; give the usual file mode
        check_output_file(path)  # again: something may have appeared meanwhile
        os.replace(tmp, path)
    except OSError as err:
        _unlink_quietly(tmp)
        raise OutputError(path, err) from None
    except BaseException:
        _unlink_quietly(tmp)
        raise


def _unlink_quietly(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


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


def trajectory_columns(result) -> tuple[list[str], np.ndarray]:
    """Header and data of ``trajectory.csv`` (see README for the columns)."""
    outputs = result.output_names
    inputs = result.input_names
    header = ["t"] + list(outputs) + [f"{n}_ref" for n in outputs] + [f"e_{n}" for n in outputs]
    header += [f"u_{n}" for n in inputs] + [f"w_hat_{n}" for n in outputs]
    header += [f"w_{n}" for n in outputs] + [f"u_star_{n}" for n in inputs]
    data = np.column_stack(
        [result.t, result.y, result.y_m, result.e, result.u, result.w_hat, result.w, result.u_star]
    )
    return header, data


#: rows formatted per ``%`` operation by :func:`format_csv_rows` (a few MB of text at most)
CSV_CHUNK_ROWS = 4096


def format_csv_rows(data, fmt: str = "%.10g") -> str:
    """The rows of ``data`` (rows x columns) as CSV text, each value formatted with ``fmt``
    (printf style), comma separated, one ``\n`` per row: the same text as
    ``np.savetxt(f, data, delimiter=",", fmt=fmt)``, in about two thirds of its time
    (one ``%`` on a whole chunk of Python floats instead of one per numpy row)."""
    data = np.asarray(data, dtype=float)
    if data.ndim != 2:
        raise ValueError(f"data: must be a 2-D array (rows x columns), got shape {data.shape}")
    rows, columns = data.shape
    if rows == 0 or columns == 0:
        return "\n" * rows if columns == 0 else ""
    line = ",".join([fmt] * columns) + "\n"
    parts = []
    for start in range(0, rows, CSV_CHUNK_ROWS):
        chunk = data[start : start + CSV_CHUNK_ROWS]
        parts.append((line * chunk.shape[0]) % tuple(chunk.ravel().tolist()))
    return "".join(parts)


def write_csv(path: Path, header, data) -> None:
    """Writes a CSV file atomically: one header line of column names, then ``data`` (rows x
    columns) with 10 significant digits (``%.10g``, the text ``np.savetxt`` would write:
    :func:`format_csv_rows`).
    """
    text = ",".join(header) + "\n" + format_csv_rows(data)
    atomic_write(path, lambda f: f.write(text.encode()))


def _finite_or_none(value, nonfinite=lambda v: None):
    """Strict JSON: NaN and infinities (a diverged run's metrics) become null, or what
    ``nonfinite`` makes of them."""
    if isinstance(value, dict):
        return {k: _finite_or_none(v, nonfinite) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v, nonfinite) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return nonfinite(value)
    return value


def _yaml_special(value: float) -> str:
    """inf -> ".inf" (as YAML writes it; the strict loader reads it back as a number)."""
    return ".nan" if math.isnan(value) else (".inf" if value > 0 else "-.inf")


def write_json(path: Path, payload) -> None:
    """Writes ``payload`` as strict JSON (non-finite numbers as null), atomically."""
    text = json.dumps(_finite_or_none(payload), indent=2, allow_nan=False) + "\n"
    atomic_write(path, lambda f: f.write(text.encode()))


def write_run(
    result,
    out_dir,
    *,
    figures: bool = True,
    sample_period: float | None = None,
    figure_style: str = "panels",  # drake_osprey.io.figures.DEFAULT_FIGURE_STYLE
) -> dict:
    """Writes figures, trajectory.csv and summary.json as the folder ``out_dir`` and returns
    the summary. The folder is built in a staging folder beside it and published whole
    (module docstring): ``out_dir`` holds this run or, if writing fails, the previous one.

    ``sample_period`` (s): trajectory.csv on that uniform grid (linear interpolation of the
    step log, see ``SimulationResult.resample``) instead of at the integrator's steps; the
    summary's metrics stay those of the step log. ``figure_style``: "panels" (one panel
    per channel) or "paper" (one axis per figure, as in the paper).
    """
    from drake_osprey.io.figures import FIGURE_STYLES  # no matplotlib import

    if figure_style not in FIGURE_STYLES:
        raise ValueError(
            f"figure_style: must be one of {', '.join(FIGURE_STYLES)}, got {figure_style!r}"
        )
    out = check_output_dir(out_dir)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.staging."))
    except OSError as err:
        raise OutputError(out, err) from None
    try:
        summary = _write_run_files(result, staging, figures, sample_period, figure_style)
        os.chmod(staging, 0o777 & ~_umask())
        publish_folder(staging, out)
    except OSError as err:
        shutil.rmtree(staging, ignore_errors=True)
        where = out
        if isinstance(err, OutputError) and err.path.startswith(str(staging)):
            where = out / os.path.relpath(err.path, staging)  # name the target, not the stage
        raise OutputError(where, err) from None
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return summary


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def _scenario_data(scenario) -> dict:
    """The scenario as plain data with sorted keys: what loading its YAML gives
    (``yaml_load_data(data=scenario.to_yaml())``), without the text round trip through
    pydrake's pure-Python YAML (about 0.14 s of a ``simulate`` process)."""
    from drake_osprey.scenario.yaml_io import _plain

    def ordered(value):
        if isinstance(value, dict):
            return {key: ordered(value[key]) for key in sorted(value)}
        if isinstance(value, list):
            return [ordered(v) for v in value]
        return value

    return ordered(_plain(scenario))


def _write_run_files(
    result, out: Path, figures: bool, sample_period: float | None, figure_style: str
) -> dict:
    summary = result.summary()
    # The effective scenario, loadable with yaml_io.from_data(Scenario, summary["scenario"])
    # (infinite segment ends are written ".inf", as in YAML).
    summary["scenario"] = _finite_or_none(_scenario_data(result.scenario), _yaml_special)
    summary["trajectory_sample_period"] = sample_period
    table = result if sample_period is None else result.resample(sample_period)
    header, data = trajectory_columns(table)
    write_csv(out / "trajectory.csv", header, data)
    if figures:
        from drake_osprey.io.figures import paper_figures  # matplotlib only when drawing

        for name, fig in paper_figures(result, style=figure_style).items():
            atomic_write(out / name, lambda f, fig=fig: fig.savefig(f, format="png", dpi=120))
    write_json(out / "summary.json", summary)
    return summary


def _fmt(value, spec: str) -> str:
    return "n/a" if value is None else format(value, spec)


def format_summary(summary: dict) -> str:
    """The summary as a small text table (n/a for metrics a failed run could not give)."""
    names = list(summary["rms_error"])
    width = max(len(n) for n in names + ["output"])
    lines = [f"{'output':<{width}}  {'RMS error':>12}  {'max steady-state error':>22}"]
    for n in names:
        lines.append(
            f"{n:<{width}}  {_fmt(summary['rms_error'][n], '>12.6g')}  "
            f"{_fmt(summary['max_steady_state_error'][n], '>22.3e')}"
        )
    integ = summary["integrator"]
    lines += [
        f"J ({summary['J_input']}, eq. 11-12 over [0, {summary['final_time']:g}] s): "
        f"{_fmt(summary['J'], '.6g')}   J with u: {_fmt(summary['J_with_u'], '.6g')}",
        f"mean squared error: {_fmt(summary['mean_squared_error'], '.6g')}",
        f"integrator: {integ['scheme']}, accuracy {integ['accuracy']:g}, "
        f"{summary['steps']} steps, {summary['derivative_evaluations']} derivative evaluations",
        f"simulation wall time: {summary['wall_time_s']:.3f} s ({summary['backend']} backend)",
    ]
    steps = summary.get("step_response") or []
    if steps:  # issue 11: per step segment of the reference
        header = f"{'step segment':<24}  {'rise time s':>11}  {'overshoot %':>11}"
        lines.append(f"{header}  {'settling 2% s':>13}")
        for entry in steps:
            label = f"{entry['output']} {entry['start']:g}-{entry['end']:g} s"
            lines.append(
                f"{label:<24}  {_fmt(entry['rise_time'], '>11.4g')}  "
                f"{_fmt(entry['overshoot'], '>11.4g')}  {_fmt(entry['settling_time'], '>13.4g')}"
            )
    if summary.get("failed"):
        lines.append(f"FAILED: {summary['failure']}")
    return "\n".join(lines)
