"""Writing a margins study: ``margins.md``, ``margins.csv`` and the Bode and Nyquist figures.

:func:`write_margins` builds the folder in a staging folder beside the target and moves it
into place whole, so the target holds one study's files or the previous study's, never a
mix. An existing target is replaced only when it holds nothing but a margins study's files
(:data:`MARGINS_FILE`); anything else there is refused before anything runs
(:func:`check_margins_dir`).
"""

from __future__ import annotations

import math
import os
import re
import shutil
import tempfile
from pathlib import Path

from drake_osprey.analysis.study import MarginRow, MarginsStudy
from drake_osprey.io.atomic import atomic_write, with_umask, write_text

__all__ = ["MARGINS_FILE", "check_margins_dir", "margins_markdown", "write_margins"]

#: the names a margins folder holds
MARGINS_FILE = re.compile(r"^(?:margins\.md|margins\.csv|(?:bode|nyquist)_[a-z_]+\.png)$")

_COLUMNS = (
    ("kind", "controller", "{}"),
    ("time", "t [s]", "{:g}"),
    ("break_at", "break", "{}"),
    ("channel", "loop", "{}"),
    ("gain_margin_db", "GM [dB]", "{:.2f}"),
    ("phase_margin_deg", "PM [deg]", "{:.2f}"),
    ("gain_crossover", "w_c [rad/s]", "{:.4g}"),
    ("delay_margin", "delay margin [ms]", "ms"),
    ("disk_margin", "disk alpha", "{:.3f}"),
    ("disk_gain_margin_db", "disk GM [dB]", "{:.2f}"),
    ("disk_phase_margin_deg", "disk PM [deg]", "{:.2f}"),
)


def check_margins_dir(path) -> Path:
    """``path`` as a Path if it does not exist or is a real folder holding only a margins
    study's files; ValueError naming it otherwise."""
    path = Path(path)
    if not os.path.lexists(path):
        return path
    if path.is_symlink() or not path.is_dir():
        raise ValueError(f"--out {path}: is not a folder")
    for entry in os.scandir(path):
        if not (MARGINS_FILE.match(entry.name) and entry.is_file(follow_symlinks=False)):
            raise ValueError(
                f"--out {path}: holds {entry.name!r}, which is not a file of a margins study; "
                "only a folder holding a previous study (or nothing) is replaced"
            )
    return path


def _cell(row: MarginRow, key: str, fmt: str) -> str:
    value = getattr(row, key)
    if isinstance(value, float) and not math.isfinite(value):
        return "inf" if value > 0 else ("-inf" if value < 0 else "nan")
    if fmt == "ms":
        return f"{1e3 * value:.3f}"
    return fmt.format(value)


def margins_markdown(study: MarginsStudy) -> str:
    """The table of every row of ``study`` as Markdown, with a line on the units."""
    header = [title for _, title, _ in _COLUMNS] + ["closed loop"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in study.rows:
        cells = [_cell(row, key, fmt) for key, _, fmt in _COLUMNS]
        cells.append("stable" if row.stable else "UNSTABLE")
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "Loop at a time (the other channels closed); `all`: the multi-loop disk margin "
        "(skew 0, every channel varying at once) with the smallest GM, PM and delay margin "
        "over the loops. GM inf: no phase crossover. Delay margin = PM [rad] / w_c.",
    ]
    return "\n".join(lines) + "\n"


def _csv(study: MarginsStudy) -> str:
    keys = list(study.rows[0].as_dict()) if study.rows else []
    lines = [",".join(keys)]
    for row in study.rows:
        values = row.as_dict()
        lines.append(",".join(_csv_value(values[k]) for k in keys))
    return "\n".join(lines) + "\n"


def _csv_value(value) -> str:
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    return str(value)


def _write_figures(study: MarginsStudy, folder: Path) -> list[str]:
    from drake_osprey.analysis.figures import bode_figure, nyquist_figure

    names = []
    for (kind, break_at), model in study.models.items():
        for what, draw in (("bode", bode_figure), ("nyquist", nyquist_figure)):
            name = f"{what}_{kind}_{break_at}.png"
            fig = draw(model)
            atomic_write(folder / name, lambda f, fig=fig: fig.savefig(f, format="png", dpi=110))
            names.append(name)
    return names


def write_margins(study: MarginsStudy, out_dir, *, figures: bool = True) -> list[str]:
    """Writes ``margins.md``, ``margins.csv`` and (``figures``) ``bode_<kind>_<break>.png``
    and ``nyquist_<kind>_<break>.png`` as the folder ``out_dir`` (module docstring);
    returns the file names."""
    out = check_margins_dir(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.staging."))
    try:
        write_text(staging / "margins.md", margins_markdown(study))
        write_text(staging / "margins.csv", _csv(study))
        names = ["margins.md", "margins.csv"]
        if figures:
            names += _write_figures(study, staging)
        os.chmod(staging, with_umask(0o777))  # mkdtemp creates 0700
        if os.path.lexists(out):
            check_margins_dir(out)
            old = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.old."))
            os.rename(out, old / "study")
            os.rename(staging, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return names
