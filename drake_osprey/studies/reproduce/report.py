"""The command: runs the study, writes the tables and figures, fills report.md's templates
(:mod:`drake_osprey.studies.reproduce.sections` words the report).
"""

from __future__ import annotations

import os
import re
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from drake_osprey.io.atomic import write_text
from drake_osprey.io.figures import DEFAULT_FIGURE_STYLE, FIGURE_STYLES
from drake_osprey.scenario import Scenario, paper_scenario
from drake_osprey.studies.reproduce import analysis
from drake_osprey.studies.reproduce.parameters import (
    ReproductionParameters,
    paper_tables,
    parameters_yaml,
)
from drake_osprey.studies.reproduce.sections import assumptions, differences, render, sections
from drake_osprey.studies.reproduce.study import (
    base_scenario,
    build_variations,
    reproduction_metrics,
)
from drake_osprey.studies.reproduce.tables import Table, compute_tables
from drake_osprey.studies.runner import run_study

__all__ = ["Reproduction", "reproduce", "write_docs_copy"]


@dataclass
class Reproduction:
    """What :func:`reproduce` produced."""

    out_dir: Path
    tables: dict[str, Table]
    trends: dict
    study: object  # StudyResult
    report: Path
    wall_time_s: float


def reproduce(
    out_dir: str | os.PathLike,
    params: ReproductionParameters | None = None,
    *,
    scenario: Scenario | None = None,
    executor=None,
    max_workers: int | None = None,
    resume: bool = True,
    progress: bool | None = None,
    figures: bool = True,
    figure_style: str = DEFAULT_FIGURE_STYLE,
) -> Reproduction:
    """Runs the study, writes tables, figures and ``report.md`` into ``out_dir``.

    ``scenario``: the base scenario (default the paper's); ``executor``/``max_workers``:
    see :func:`drake_osprey.studies.runner.run_study`; ``resume``: reuse finished runs found in
    ``out_dir/runs``; ``figures``: draw Figures 1-6 of the paper run, in ``figure_style``
    "panels" (one panel per channel, switching times marked) or "paper" (one axis each, as
    in the paper; :mod:`drake_osprey.io.figures`).
    """
    from drake_osprey.io.files import format_summary, write_run
    from drake_osprey.simulation import SimulationError, simulate

    start = time.perf_counter()
    params = ReproductionParameters() if params is None else params
    scenario = paper_scenario() if scenario is None else scenario
    params.validate(scenario)
    if figure_style not in FIGURE_STYLES:  # before any run
        raise ValueError(
            f"figure_style: must be one of {', '.join(FIGURE_STYLES)}, got {figure_style!r}"
        )
    paper = paper_tables()
    variations = build_variations(scenario, params, paper)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)

    study = run_study(
        variations,
        out / "runs",
        executor=executor,
        max_workers=max_workers,
        metrics=reproduction_metrics,
        resume=resume,
        progress=progress,
        label="reproduce",
    )
    records = {r.name: r for r in study.records}

    base = base_scenario(scenario, params)
    figure_text = None
    if figures:
        try:
            result = simulate(base, backend=params.backend)
        except SimulationError as err:
            result = err.result
        summary = write_run(result, out / "paper_run", figures=True, figure_style=figure_style)
        figure_text = format_summary(summary)

    tables = compute_tables(records, paper, params)
    tables["table_1_window_sensitivity"] = analysis.window_table(
        records, paper, params, base.final_time
    )
    for table in tables.values():
        write_text(out / "tables" / f"{table.key}.md", f"{table.title}\n\n{table.to_markdown()}\n")
        write_text(out / "tables" / f"{table.key}.csv", table.to_csv())
    trends = analysis.check_trends(tables, records, params)

    text_sections = sections(tables, study, figure_text, figure_style)
    t4 = analysis.table_4_analysis(tables)
    wall = time.perf_counter() - start
    text = render(
        "report",
        source=paper.source,
        tracking_tolerance=f"{params.tracking_tolerance:g}",
        **{key: "yes" if ok else "**no**" for key, ok in trends.items() if isinstance(ok, bool)},
        sections=text_sections,
        t4_mean_larger=t4["mean_larger"],
        t4_sum_larger=t4["sum_larger"],
        t4_rows=t4["rows"],
        assumptions=assumptions(base, params),
        parameters_yaml=parameters_yaml(params).rstrip(),
        differences=differences(tables, records, paper, params, trends, base),
        runs=len(study.records),
        wall_time=f"{wall:.1f}",
        reused=len(study.resumed),
        failed=len(study.failed),
        workers=study.workers or "executor-managed",
        cores=os.cpu_count(),
    )
    report = out / "report.md"
    write_text(report, text + "\n")
    return Reproduction(out, tables, trends, study, report, wall)


def write_docs_copy(out_dir: str | os.PathLike, target: str | os.PathLike) -> Path:
    """Copies ``out_dir/report.md`` to ``target`` (e.g. docs/reproduction.md).

    The figures and table files it links are copied to a folder named after ``target``
    (docs/reproduction/) and the links rewritten relative to ``target``.
    """
    out = Path(out_dir)
    target = Path(target)
    assets = target.with_suffix("")
    text = (out / "report.md").read_text(encoding="utf-8")
    for folder, pattern in (("paper_run", "*.png"), ("tables", "*")):
        if (out / folder).is_dir():
            (assets / folder).mkdir(parents=True, exist_ok=True)
            for path in sorted((out / folder).glob(pattern)):
                shutil.copy2(path, assets / folder / path.name)
    prefix = assets.name
    text = re.sub(r"\]\((paper_run|tables)/", lambda m: f"]({prefix}/{m.group(1)}/", text)
    note = render("docs_copy_note")
    text = text.replace("\n## Study\n", f"\n## Study\n\n{note}\n", 1)
    write_text(target, text)
    return target
