"""The robustness study's outputs: envelope.csv, envelope.md, report.md (the
``templates/report.md`` text filled with the sweeps' boundaries and the maps' cells),
maps.csv and the figures (:mod:`drake_osprey.studies.robustness.figures`)."""

from __future__ import annotations

import csv
import importlib.resources
import io
import string
from pathlib import Path

from drake_osprey.io.atomic import write_text
from drake_osprey.studies.progress import announce
from drake_osprey.studies.robustness.parameters import IMPERFECTIONS, NOT_APPLICABLE

__all__ = ["FIGURE_DPI", "VERBS", "draw_figure", "draw_figures", "write_envelope", "write_maps"]


def write_maps(out, p, cells, figures) -> None:
    """maps.csv (one row per map cell and controller); returns the :func:`draw_figures`
    jobs of map_<name>.png (none without ``figures``)."""
    fields = ["map", "controller", "x", "y", "passed", "worst_max_tail", "failed_runs", "runs"]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    for cell in cells:
        writer.writerow({k: (_g(v) if isinstance(v, float) else v) for k, v in cell.items()})
    write_text(out / "maps.csv", buffer.getvalue())
    if not figures:
        return []
    jobs = []
    for name in p.maps:
        mine = [c for c in cells if c["map"] == name]
        if mine:
            jobs.append((out / f"map_{name}.png", "map_figure", (name, p.grid(name), mine, p)))
    return jobs


#: the resolution of the study's PNG figures (dots per inch)
FIGURE_DPI = 90


def draw_figure(path, function: str, args) -> str:
    """Draws ``function`` (a name in :mod:`drake_osprey.studies.robustness.figures`) of
    ``args`` into the PNG ``path`` (written atomically); returns the file's name. Runs in
    a worker process too."""
    from drake_osprey.io.atomic import atomic_write
    from drake_osprey.studies.robustness import figures

    figure = getattr(figures, function)(*args)
    atomic_write(path, lambda f: figure.savefig(f, format="png", dpi=FIGURE_DPI))
    return Path(path).name


def draw_figures(jobs, workers: int = 1) -> None:
    """Draws every (path, function, args) of ``jobs``: in ``workers`` local processes
    when more than one (matplotlib's layout of a figure takes seconds, and the figures
    are independent), else here; a line per figure as it is written."""
    if workers <= 1 or len(jobs) <= 1:
        for job in jobs:
            announce(f"drawing {Path(job[0]).name}")
            draw_figure(*job)
        return
    from drake_osprey.studies.pool import completed

    announce(f"drawing {len(jobs)} figures in {workers} processes")
    for future in completed(draw_figure, jobs, workers):
        announce(f"drew {future.result()}")


def _g(value) -> str:
    return "n/a" if value is None else f"{value:.4g}"


def write_envelope(out, p, rows, point_runs, nominal_ok, total_runs, figures, nominal, cells):
    """envelope.csv, envelope.md and report.md (the sweeps' boundaries as a table and in
    sentences, the maps' sentences); returns the jobs of :func:`draw_figures` that draw
    curves_<imperfection>.png (none without ``figures``)."""
    fields = ["controller", "imperfection", "unit", "status", "boundary", "passing",
              "failing", "runs", "sign_pattern_changes"]  # fmt: skip
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=fields, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (_g(v) if isinstance(v, float) else v) for k, v in row.items()})
    write_text(out / "envelope.csv", buffer.getvalue())
    lines = [
        "| controller | imperfection | boundary | bracket [passes, fails] | unit | runs |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['controller']} | {r['imperfection']} | {_g(r['boundary'])} "
            f"({r['status']}) | [{_g(r['passing'])}, {_g(r['failing'])}] | {r['unit']} "
            f"| {r['runs']} |"
        )
    table = "\n".join(lines) + "\n"
    write_text(out / "envelope.md", table)
    sentences = _sentences(p, rows)
    skipped = [
        f"- {c} x {i}: {why}" for (c, i), why in NOT_APPLICABLE.items()
        if c in p.controllers and i in p.imperfections
    ]  # fmt: skip
    template = string.Template(
        importlib.resources.files("drake_osprey.studies.robustness")
        .joinpath("templates/report.md")
        .read_text(encoding="utf-8")
    )
    spec = p.specification
    report = template.substitute(
        draws=p.draws,
        spread=f"{p.initial_state_spread:g}",
        iterations=p.iterations,
        final_time=f"{p.final_time:g}",
        window=f"{spec.window:g}",
        max_error=f"{spec.max_error:g}",
        rms_factor=f"{spec.rms_factor:g}",
        total_runs=total_runs,
        nominal="holds" if nominal_ok else "does NOT hold (see runs/)",
        table=table,
        sentences=sentences,
        screening=(
            f"In the sweeps of {', '.join(p.screened)}, draw 0 of every point runs first and "
            "the other draws only where it passed (a point fails when any draw fails, so a "
            "failing point there may count fewer runs)."
            if p.first_draw_screens and p.screened
            else "Every draw of every point runs."
        ),
        maps=_map_sentences(p, cells),
        skipped="\n".join(skipped) or "- none",
    )
    from drake_osprey.studies.engines import mismatch_text

    mismatches = mismatch_text()
    if mismatches:
        report += f"\nEngines: the study ran on the compiled engine and Drake{mismatches}.\n"
    write_text(out / "report.md", report)
    if not figures:
        return []
    jobs = []
    for name in dict.fromkeys(r["imperfection"] for r in rows):
        mine = [r for r in rows if r["imperfection"] == name]
        runs = {key: value for key, value in point_runs.items() if key[0][1] == name}
        args = (name, mine, runs, nominal, p)
        jobs.append((out / f"curves_{name}.png", "curves_figure", args))
    return jobs


#: what the boundary of each sweep is, in a sentence
VERBS = {
    "sample_rate": "minimum sample rate",
    "input_delay": "maximum input delay",
    "noise": "maximum sensor noise standard deviation",
    "parameter_uncertainty": "maximum parametric uncertainty p",
    "actuator_lag": "maximum actuator time constant",
    "saturation": "smallest saturation scale",
    "rate_limit": "smallest rate-limit scale",
    "gust_factor": "largest gust factor",
}


def _sentence(r) -> str:
    """One row of the envelope as a sentence, with its bracket [passes, fails]."""
    what = VERBS[r["imperfection"]]
    if r["status"] == "bracketed":
        text = (
            f"{what} the specification survives: {_g(r['passing'])} {r['unit']} "
            f"(bracket [{_g(r['passing'])}, {_g(r['failing'])}]: it holds at "
            f"{_g(r['passing'])} and fails at {_g(r['failing'])}; {r['runs']} runs)."
        )
    elif r["status"] == "holds everywhere":
        text = (
            f"{what}: the specification holds over the whole range swept, as far as its "
            f"severe end {_g(r['passing'])} {r['unit']}, so the boundary lies beyond it "
            f"({r['runs']} runs)."
        )
    else:
        text = (
            f"{what}: the specification fails already at the mildest magnitude swept, "
            f"{_g(r['good_end'])} {r['unit']}, so the boundary lies before it ({r['runs']} "
            f"runs)."
        )
    if r["sign_pattern_changes"]:
        text += (
            f" {r['sign_pattern_changes']} of its parameter draws changed Lemma 1's D: "
            f"the theory does not cover them."
        )
    return text[0].upper() + text[1:]


def _sentences(p, rows) -> str:
    """The report's per-controller paragraphs: minimum sample rate, maximum delay, maximum
    noise and maximum parametric uncertainty first, then the other sweeps; a quantity not
    swept is said to be so."""
    first = ("sample_rate", "input_delay", "noise", "parameter_uncertainty")
    lines = []
    for c in p.controllers:
        mine = {r["imperfection"]: r for r in rows if r["controller"] == c}
        lines.append(f"### {c}\n")
        for name in first + tuple(n for n in VERBS if n not in first):
            if name in mine:
                lines.append(f"- {_sentence(mine[name])}")
            elif name in first:
                lines.append(
                    f"- {VERBS[name][0].upper()}{VERBS[name][1:]}: not swept in this run."
                )
        lines.append("")
    return "\n".join(lines).rstrip()


def _axis_text(axis: str, value: float) -> str:
    if axis == "delay_samples":
        return f"input delay {value:g} samples"
    return f"{axis.replace('_', ' ')} {value:g} {IMPERFECTIONS[axis][3]}"


def _map_sentences(p, cells) -> str:
    """Per map and controller: how many cells pass, and which."""
    lines = []
    for name in p.maps:
        grid = p.grid(name)
        lines.append(f"### {name} (`map_{name}.png`, `maps.csv`)\n")
        for c in p.controllers:
            mine = [x for x in cells if x["map"] == name and x["controller"] == c]
            passing = [x for x in mine if x["passed"]]
            where = "; ".join(
                f"{_axis_text(grid.x, x['x'])} with {_axis_text(grid.y, x['y'])}" for x in passing
            )
            lines.append(
                f"- {c}: the specification holds in {len(passing)} of {len(mine)} cells"
                + (f" ({where})." if passing else ".")
            )
        lines.append("")
    return "\n".join(lines).rstrip() or "No maps in this run."
