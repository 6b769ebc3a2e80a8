"""Writes the outputs of ``drake-osprey tune``: tuned_gains.yaml (a ``controller:``
fragment), tuned_scenario.yaml (a full scenario for ``--scenario``), tuning.md (from
``templates/tuning.md``), objective_history.png, tuning.json."""

from __future__ import annotations

from pathlib import Path

from drake_osprey.studies.engines import engine_mismatches, mismatch_text
from drake_osprey.studies.tuning.common import fmt, gains_fragment, markdown_table, render
from drake_osprey.studies.tuning.gain_search import VALIDATION_SEED_OFFSET, TuneResult
from drake_osprey.studies.tuning.scoring import CONSTRAINTS, score

__all__ = ["write_tune"]


def _gain_rows(tuned, base):
    m = tuned.model.m
    names = [tuned.model.output_label(i) for i in range(m)]
    rows = []
    for gain in ("K", "beta", "Lambda"):
        for i in range(m):
            rows.append(
                [
                    f"{gain} ({names[i]})",
                    fmt(getattr(tuned.controller, gain)[i][i]),
                    fmt(getattr(base.controller, gain)[i][i]),
                ]
            )
    rows.append(
        [
            "boundary-layer width",
            fmt(tuned.controller.boundary_layer_width),
            fmt(base.controller.boundary_layer_width),
        ]
    )
    return rows


def _constraint_text(params) -> str:
    parts = ["the run finishes"]
    for field in CONSTRAINTS:
        limit = getattr(params, field)
        if limit is not None:
            parts.append(f"{field} = {limit:g}")
    return ", ".join(parts)


def implementation_text(scenario) -> str:
    """The implementation the search ran, and which peak |du/dt| it measures."""
    from drake_osprey.studies.tuning.runs import du_dt_definition

    rate = scenario.controller.sample_rate
    if rate is None:
        text = "continuous-time controller"
    else:
        text = (
            f"discrete-time controller at f_s = {rate:g} Hz (eq. 23-24 sampled, zero-order "
            "hold, drake_osprey.systems.discrete_controller)"
        )
    imperfections = scenario.imperfections
    if imperfections.any:
        names = (
            "measurement_delay",
            "input_delay",
            "noise_std",
            "saturation",
            "rate_limit",
            "actuator_time_constant",
            "parameter_uncertainty",
        )
        on = [f"{n} {getattr(imperfections, n)}" for n in names if getattr(imperfections, n)]
        on = [o for o in on if not o.startswith("noise_std") or any(imperfections.noise_std)]
        if imperfections.gust_factor != 1.0:
            on.append(f"gust_factor {imperfections.gust_factor:g}")
        text += ", with imperfections " + ", ".join(on)
    du = {
        "exact": "peak |du/dt| exact, from eq. (23)-(24) differentiated on the logged signals",
        "sampled": "peak |du/dt| = f_s x the largest change of the applied u over one sample "
        "period (for a zero-order hold: the largest sample-to-sample jump x f_s)",
        None: "peak |du/dt| not defined (continuous controller with imperfections)",
    }[du_dt_definition(scenario)]
    return f"{text}; {du}"


def write_tune(result: TuneResult, out_dir, command: str) -> Path:
    """Writes the outputs of ``tune`` (module docstring) into ``out_dir``; ``command``: the
    command line quoted in tuning.md. Returns the path of tuning.md."""
    import cma
    from pydrake.common.yaml import yaml_dump

    from drake_osprey.io.atomic import write_text
    from drake_osprey.io.files import write_json
    from drake_osprey.scenario.yaml_io import dump_yaml
    from drake_osprey.studies.tuning.figures import plot_objective_history

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p = result.params
    model = result.base.model
    plot_objective_history(
        result.history,
        p.objective,
        output_names=model.output_names,
        output_units=model.output_units,
    ).savefig(out / "objective_history.png", dpi=110)
    write_text(out / "tuned_gains.yaml", yaml_dump(gains_fragment(result.best)))
    write_text(out / "tuned_scenario.yaml", dump_yaml(result.best))
    final_time = result.base.final_time
    rows = []
    meets = {}
    for label, key, summary in (
        ("tuned", "tuned", result.validation_tuned),
        ("eq. (54)", "base", result.validation_base),
    ):
        per = [_score_one(r, p, final_time) for r in result.validation_records[key]]
        meets[key] = sum(s.feasible for s in per)
        finished = len(per) - summary.failed_runs
        rows.append(
            [
                label,
                fmt(summary.objective),
                f"{finished}/{len(per)}",
                f"{meets[key]}/{len(per)}",
                *[
                    fmt(summary.worst[metric]) if finished else "-"
                    for metric in CONSTRAINTS.values()
                ],
            ]
        )
    header = [
        "gains",
        f"objective ({p.objective}, mean)",
        "runs finished",
        "draws meeting the spec",
        *[f"worst {metric}" for metric in CONSTRAINTS.values()],
    ]
    n = len(result.validation_records["tuned"])
    if not result.found_feasible:
        verdict = (
            "No candidate met every constraint on the search draws: the gains reported "
            "are the least infeasible found, not a solution."
        )
    else:
        t, b = result.validation_tuned.objective, result.validation_base.objective
        margin = (
            ""
            if (t is None or b is None)
            else (
                f" Objective on the held-out draws: tuned {t:.4g}, eq. (54) {b:.4g} "
                f"(tuned/eq. 54 = {t / b:.3g})."
            )
        )
        verdict = (
            f"Tuned gains meet the specification on {meets['tuned']}/{n} held-out draws, "
            f"eq. (54)'s on {meets['base']}/{n}.{margin}"
        )
    for label, key in (("Tuned gains", "tuned"), ("Eq. (54)'s gains", "base")):
        verdict += _failure_text(label, result.validation_records[key])
    free = [c for c in p.box(result.base.model.m) if c[2] < c[3]]
    objective_text = {
        "ise": "int_0^T e^T Q e dt",
        "J_u": "J of eq. (11)-(12) with the applied u",
        "settling_time": f"the settling time into |e_i| <= {p.settling_band:g}",
    }
    text = render(
        "tuning.md",
        implementation=implementation_text(result.base),
        engines=_engine_text(result.engines) + mismatch_text(),
        validation_backend=result.validation_backend,
        command=command,
        cma_version=cma.__version__,
        dimension=len(free),
        coordinates=", ".join(
            f"{g}{'' if i < 0 else f'[{i}]'} in [{lo:g}, {hi:g}]" for g, i, lo, hi in free
        ),
        seed=p.seed,
        evaluations=len(result.history),
        population=p.population,
        search_draws=p.search_draws,
        objective_text=objective_text[p.objective] + f" over T = {final_time:g} s",
        constraints=_constraint_text(p),
        resumed_text=f"{result.resumed_runs} runs were reused from an earlier invocation."
        if result.resumed_runs
        else "",
        gain_table=markdown_table(
            ["gain", "tuned", "eq. (54)"], _gain_rows(result.best, result.base)
        ),
        validation_draws=n,
        validation_seed=p.seed + VALIDATION_SEED_OFFSET,
        validation_table=markdown_table(header, rows),
        verdict=verdict,
    )
    write_text(out / "tuning.md", text)
    write_json(
        out / "tuning.json",
        {
            "found_feasible": result.found_feasible,
            "best_search": _plain_score(result.best_score),
            "eq54_search": _plain_score(result.baseline_search),
            "held_out": {
                "tuned": _plain_score(result.validation_tuned),
                "eq54": _plain_score(result.validation_base),
                "draws_meeting_spec": meets,
                "draws": n,
            },
            "history": result.history,
            "resumed_runs": result.resumed_runs,
            "wall_time_s": result.wall_time_s,
            "engines": result.engines,
            "engine_mismatches": engine_mismatches(),
        },
    )
    return out / "tuning.md"


def _engine_text(engines: dict) -> str:
    """ "search runs: drake 180, compiled 12; held-out runs: drake 16"."""
    parts = []
    for stage, label in (("search", "search runs"), ("held_out", "held-out runs")):
        counts = engines.get(stage) or {}
        if counts:
            parts.append(f"{label}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    return "; ".join(parts) if parts else "not recorded"


def _failure_text(label: str, records) -> str:
    """ " <label>: k of n held-out runs did not finish; the earliest: <message>." or ""."""
    failed = [r for r in records if not r.ok]
    if not failed:
        return ""

    def reached(record):
        return float((record.metrics or {}).get("final_time") or 0.0)

    first = min(failed, key=reached)
    message = (first.error or "").split("\n")[0].removeprefix("SimulationError: ")
    return (
        f" {label}: {len(failed)} of {len(records)} held-out runs did not finish; the "
        f"earliest: {message}."
    )


def _score_one(record, params, final_time):
    return score([record], params, final_time)


def _plain_score(s) -> dict:
    return {
        "objective": s.objective,
        "violation": s.violation,
        "failed_runs": s.failed_runs,
        "feasible": s.feasible,
        "worst": {k: None if v is None else float(v) for k, v in s.worst.items()},
    }
