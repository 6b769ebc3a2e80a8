"""The report's words: ``templates/*.md`` (``string.Template`` fields) filled with the
numbers of the study, section by section (figures, tables, the assumptions, where and why
our numbers differ from the paper's).

The text lives in the templates; the code here only formats the numbers that fill them
(:mod:`drake_osprey.studies.reproduce.analysis` computes them).
"""

from __future__ import annotations

import functools
import importlib.resources
import math
from string import Template

from drake_osprey.scenario import Scenario
from drake_osprey.studies.reproduce import analysis
from drake_osprey.studies.reproduce.parameters import PaperTables, ReproductionParameters
from drake_osprey.studies.reproduce.tables import Table, monte_carlo_records

__all__ = [
    "FIGURE_CAPTIONS",
    "FIGURE_LAYOUTS",
    "TABLE_HEADINGS",
    "assumptions",
    "differences",
    "render",
    "sections",
]

FIGURE_CAPTIONS = {
    "figure_1_velocity.png": "Figure 1: the reference velocity (dashed) and the actual (solid)",
    "figure_2_pitch_rate.png": "Figure 2: the reference pitch rate (dashed) and the actual",
    "figure_3_roll_rate.png": "Figure 3: the reference roll rate (dashed) and the actual",
    "figure_4_yaw_rate.png": "Figure 4: the reference yaw rate (dashed) and the actual",
    "figure_5_tracking_error.png": "Figure 5: the output tracking error e(t)",
    "figure_6_control_input.png": "Figure 6: the control input u(t)",
}

#: the figures' layout, said above them in the report (``figure_style``)
FIGURE_LAYOUTS = {
    "panels": (
        "One panel per channel with its unit, on a shared time axis; dotted vertical lines "
        "mark the reference command's switching times (eq. 53). Figure 5's panels have a "
        "symmetric-log axis, so the steady-state errors stay visible beside e(0); the paper "
        "gives no unit for Figure 6's inputs. `--figure-style paper` draws the paper's "
        "layout."
    ),
    "paper": "The paper's layout: every channel of a figure on one axis (`--figure-style paper`).",
}

#: the report's tables in order, with their headings (absent tables are skipped)
TABLE_HEADINGS = {
    "table_1": "## Table 1",
    "table_2": "## Table 2",
    "monte_carlo_runs": "### The Monte Carlo runs of Tables 1-2",
    "table_1_window_sensitivity": "### Table 1 against the steady-state window",
    "table_3": "## Table 3",
    "table_3_normalized": "### Table 3 normalized by the Q = R = I value",
    "table_4": "## Table 4",
}

DISTRIBUTION_RANGES = {"uniform": "on [-h, h]", "normal": "with standard deviation h"}


@functools.cache
def _template(name: str) -> Template:
    text = (
        importlib.resources.files("drake_osprey.studies.reproduce")
        .joinpath(f"templates/{name}.md")
        .read_text(encoding="utf-8")
    )
    return Template(text.removesuffix("\n"))


def render(name: str, /, **fields) -> str:
    """``templates/<name>.md`` (without its final newline) with ``fields`` filled in."""
    return _template(name).substitute(fields)


def _fmt(value: float, spec: str = ".3g") -> str:
    return "n/a" if not math.isfinite(value) else format(value, spec)


def _fmt_list(values, spec: str = ".3g") -> str:
    return ", ".join(_fmt(v, spec) for v in values)


def _factor_range(ratios) -> str:
    """'a to b times the paper's' for ours/paper ratios."""
    span = analysis.ratio_range(ratios)
    if span is None:
        return "not available"
    return render("factor_range", low=_fmt(span[0]), high=_fmt(span[1]))


def sections(tables: dict[str, Table], study, figure_text: str | None, figure_style: str) -> str:
    """Failed runs, figures (when ``figure_text`` is not None, drawn in ``figure_style``) and
    tables, each ending in a blank line."""
    blocks = []
    if study.failed:
        runs = [
            render("failed_run", name=r.name, error=r.error.splitlines()[0]) for r in study.failed
        ]
        blocks.append(render("failed_runs", runs="\n".join(runs)))
    if figure_text is not None:
        figures = [render("figure", caption=c, name=n) for n, c in FIGURE_CAPTIONS.items()]
        blocks.append(
            render(
                "figures",
                figures="\n\n".join(figures),
                layout=FIGURE_LAYOUTS[figure_style],
                paper_run=f"```\n{figure_text}\n```",
            )
        )
    for key, heading in TABLE_HEADINGS.items():
        if key in tables:
            table = tables[key]
            notes = "".join(f"*{note}*\n" for note in table.notes)
            blocks.append(
                render(
                    "table",
                    heading=heading,
                    title=table.title,
                    markdown=table.to_markdown(),
                    notes=notes,
                    key=key,
                )
            )
    return "".join(block + "\n\n" for block in blocks)


def assumptions(scenario: Scenario, params: ReproductionParameters) -> str:
    """Every choice the paper leaves open, as used in this reproduction."""
    sim = scenario.simulator
    ctrl = scenario.controller
    gust = scenario.gust
    mc = params.monte_carlo
    names = [scenario.model.state_label(i) for i in range(scenario.model.n)]
    x_m0 = scenario.reference_model.initial_state_vector(scenario.model.n)
    sign_detail = ""
    if ctrl.sign == "boundary_layer":
        sign_detail = render("boundary_layer", width=f"{ctrl.boundary_layer_width:g}")
    return render(
        "assumptions",
        final_time=f"{scenario.final_time:g}",
        runs=mc.runs,
        distribution=mc.distribution,
        distribution_range=DISTRIBUTION_RANGES[mc.distribution],
        half_widths=", ".join(f"{n} {h:g}" for n, h in zip(names, mc.half_widths)),
        seed=mc.seed,
        decimals=mc.decimals,
        steady_state_window=f"{mc.steady_state_window:g}",
        sign=ctrl.sign,
        sign_detail=sign_detail,
        gust_onset=f"{gust.onset_time:g}",
        gust_distance=(
            "the velocity state v" if gust.distance_rate == "velocity_state" else "V0 + v"
        ),
        reference_initial_state=", ".join(f"{v:g}" for v in x_m0),
        integration_scheme=sim.integration_scheme,
        error_control="on" if sim.use_error_control else "off",
        accuracy=f"{sim.accuracy:g}",
        max_step=f"{sim.max_step_size:g}",
        backend=params.backend,
    )


def _exact_sign_sentence(records, params: ReproductionParameters, paper_values) -> str:
    """The report's sentences on the exact-signum run, from its record."""
    exact = analysis.exact_sign_comparison(records)
    if exact is None:
        return render("exact_sign_failed")
    steady = exact["steady"]
    return render(
        "exact_sign",
        accuracy=f"{params.exact_sign_accuracy:g}",
        steps=f"{exact['steps']:,}",
        wall_time=f"{exact['wall_time_s']:.1f}",
        ours_low=_fmt(min(steady)),
        ours_high=_fmt(max(steady)),
        paper_low=_fmt(min(paper_values)),
        paper_high=_fmt(max(paper_values)),
        rms_gap=f"{100 * exact['rms_gap']:.2g}",
    )


#: Table 1 converges only at tight accuracy; it is checked against a tenfold tighter run
CONVERGENCE_FACTOR = 10.0


def _table_1_convergence(base: Scenario, params: ReproductionParameters) -> str:
    """Table 1's max steady-state errors of the paper scenario at the study's accuracy, a
    tenfold tighter one and the scenario's default (three short runs)."""
    from drake_osprey.scenario import default_simulator_config
    from drake_osprey.simulation import SimulationError, simulate

    default = default_simulator_config().accuracy
    accuracy = base.simulator.accuracy
    values = {}
    for acc in (accuracy, accuracy / CONVERGENCE_FACTOR, default):
        try:
            result = simulate(base.with_simulator(accuracy=acc), backend=params.backend)
        except SimulationError:
            return ""
        values[acc] = result.summary()["max_steady_state_error"]
    at, tighter = values[accuracy], values[accuracy / CONVERGENCE_FACTOR]
    change = {k: abs(at[k] / tighter[k] - 1.0) for k in at if tighter[k]}
    worst = max(change, key=change.get)
    ripple = max(at, key=lambda k: values[default][k] / at[k] if at[k] else 0.0)
    return render(
        "table_1_convergence",
        accuracy=f"{accuracy:g}",
        tighter=f"{accuracy / CONVERGENCE_FACTOR:g}",
        change=_fmt(100 * change[worst], ".2g"),
        worst_output=worst,
        value_at=_fmt(at[worst]),
        value_tighter=_fmt(tighter[worst]),
        default_accuracy=f"{default:g}",
        ripple_output=ripple,
        value_default=_fmt(values[default][ripple]),
    )


def differences(
    tables: dict[str, Table],
    records,
    paper: PaperTables,
    params: ReproductionParameters,
    trends: dict,
    base: Scenario,
) -> str:
    """Plain-language paragraphs: where and why our numbers differ from the paper's."""
    mc = params.monte_carlo
    t1 = tables["table_1"]
    details = []
    best = analysis.best_window(monte_carlo_records(records, params, ok=True), paper)
    if best is not None:
        k, ratios = best
        details.append(
            render(
                "best_window",
                start=k,
                final_time=f"{base.final_time:g}",
                ratios=_fmt_list(ratios),
            )
        )
    details.append(_exact_sign_sentence(records, params, t1.column("paper")))

    transient = analysis.rms_transient(records, paper, params, base)
    implied = [
        render(
            "implied_rms",
            output=label.lower(),
            needed=_fmt(needed, ".2g"),
            e0_mean=_fmt(e0_mean, ".2g"),
            scale=_fmt(scale, ".2g"),
        )
        for label, needed, e0_mean, scale in transient["implied"]
    ]
    t3 = analysis.table_3_analysis(tables, records, paper)
    t4 = analysis.table_4_analysis(tables)
    small_R = t3["small_R"]
    not_reproduced = ""
    if small_R:
        not_reproduced = render(
            "table_3_not_reproduced",
            rows=" and ".join(f"R = {r}" for r, _, _ in small_R),
            paper=_fmt_list([p for _, p, _ in small_R]),
            ours=_fmt_list([o for _, _, o in small_R]),
        )
    m = base.model.m
    table_4_sum = render(
        "table_4_sum", m=m, mean_larger=t4["mean_larger"], sum_larger=t4["sum_larger"],
        rows=t4["rows"],
    )  # fmt: skip
    return render(
        "differences",
        table_1_convergence=_table_1_convergence(base, params),
        table_3_not_reproduced=not_reproduced,
        table_4_sum=table_4_sum,
        table_1_range=_factor_range(t1.column("ratio ours/paper")),
        runs_tracking=trends["runs_tracking"],
        runs=mc.runs,
        tracking_tolerance=f"{params.tracking_tolerance:g}",
        steady_state_window=f"{mc.steady_state_window:g}",
        table_1_details=" ".join(details),
        table_2_range=_factor_range(tables["table_2"].column("ratio ours/paper")),
        early_share=_fmt(100 * transient["share"], ".4g"),
        early_seconds=transient["seconds"],
        implied="; ".join(implied),
        ratios_u_bar=_fmt_list(t3["ratios_u_bar"]),
        ratios_u=_fmt_list(t3["ratios_u"]),
        paper_ratios=_fmt_list(t3["paper_ratios"]),
        paper_E_over_U=_fmt(t3["paper_E_over_U"]),
        fit_error=_fmt(100 * t3["fit_error"], ".2g"),
        ours_E_over_U=_fmt(t3["ours_E_over_U"]),
        unit_ratio=_fmt(t3["unit_ratio"]),
        below="below" if trends["optimal_below_robust"] else "NOT below",
        decreases="decreases" if trends["optimal_decreases_with_Q"] else "does NOT decrease",
        table_4_range=_factor_range(tables["table_4"].column("ratio ours/paper")),
        ours_relative=_fmt_list(t4["ours_relative"]),
        paper_relative=_fmt_list(t4["paper_relative"]),
    )
