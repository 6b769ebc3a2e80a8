"""The benchmark's results as Markdown: the tables, the targets, results.md."""

from __future__ import annotations

import datetime
import importlib.metadata
import os
import platform

from drake_osprey.bench.summary import (
    AGREEMENT_RTOL,
    COMPILED,
    EXACT,
    FLATNESS_RTOL,
    PYTHON_CONTROL,
    BenchmarkReport,
)

__all__ = ["format_report", "machine_info", "results_markdown"]


def _version(distribution: str) -> str:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def machine_info() -> dict:
    """CPU model, cores, load, Python and library versions, date."""
    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            for line in handle:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        load = "unknown"
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load average (1, 5, 15 min) at the end": load,
        "python": platform.python_version(),
        "pydrake (drake)": _version("drake"),
        "python-control (control)": _version("control"),
        "scipy": _version("scipy"),
        "numpy": _version("numpy"),
        "platform": platform.platform(),
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
    }


def _pct(value: float) -> str:
    return f"{100 * value:.3f}%"


def format_report(report: BenchmarkReport) -> str:
    """The results as Markdown (printed and written to results.md)."""
    ours = report.ours
    outputs = list(ours.first.rms)
    lines = []
    head = (
        ["contender", "median wall (s)", "min wall (s)", "median sim (s)", "RHS evals"]
        + ["steps", "rejected"]
        + ["us/eval", "ratio"]
        + [f"RMS {k}" for k in outputs]
        + ["max RMS diff", "agree"]
    )
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    for name, s in report.summaries.items():
        diff = max(report.agreement(name).values())
        row = [
            name,
            f"{s.wall_s:.3f}",
            f"{s.min_wall_s:.3f}",
            f"{s.sim_wall_s:.3f}",
            f"{s.evaluations}",
            "-" if s.first.steps is None else f"{s.first.steps}",
            _or_dash(s.first.notes.get("rejected_steps")),
            f"{s.us_per_evaluation:.1f}",
            f"{s.wall_s / ours.wall_s:.2f}",
        ]
        row += [f"{s.first.rms[k]:.6g}" for k in outputs]
        row += [_pct(diff), "PASS" if report.agrees(name) else "FAIL"]
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    lines.append(
        f"Final time {report.final_time:g} s, {report.repeats} repetitions alternating the "
        "contenders, medians. 'wall' includes building the system, 'sim' is the simulation "
        "only (ours: `SimulationResult.wall_time_s`; the others: the solver call, including "
        "python-control's output evaluation on the grid). 'ratio' = median wall / ours "
        "(default) median wall; 'us/eval' = median sim / RHS evals. 'agree': every output's "
        "RMS error within "
        f"{100 * AGREEMENT_RTOL:g}% of ours (default)."
    )
    compiled = report.summaries.get(COMPILED)
    if compiled is not None:
        lines.append(
            "The compiled engine logs its step ends and integrates e e^T and u u^T on every "
            "step's interpolant (3-point Gauss-Legendre): its RMS, MSE and J are those "
            "integrals, the others' are trapezoids over their samples. The default Drake "
            "path's simulation takes "
            f"{report.ours.sim_wall_s / compiled.sim_wall_s:.0f}x the engine's."
        )
    pc = report.summaries.get(PYTHON_CONTROL)
    if pc is not None and pc.first.callbacks is not None:
        per = pc.first.callbacks / max(pc.evaluations, 1)
        lines.append(
            f"python-control RHS evaluations = calls of the plant block's update function (one "
            f"per closed-loop RHS); all block-function calls: {pc.first.callbacks} "
            f"({per:.1f} per RHS evaluation, including the outputs on the grid)."
        )
    lines.append("")
    lines.append("Cost per simulated second (ours, default settings):")
    lines.append("")
    lines.append(
        "| final time (s) | median sim (s) | sim s per simulated s | vs first "
        "| RHS evals | evals per simulated s | vs first |"
    )
    lines.append("|---|---|---|---|---|---|---|")
    costs = report.scaling_costs()
    first = next(iter(costs.values()))
    evals = report.scaling_evaluation_rates()
    first_evals = next(iter(evals.values()))
    for T, s in report.scaling.items():
        lines.append(
            f"| {T:g} | {s.sim_wall_s:.3f} | {costs[T]:.4f} | {costs[T] / first:.2f} "
            f"| {s.evaluations} | {evals[T]:.0f} | {evals[T] / first_evals:.2f} |"
        )
    lines.append("")
    lines.append(
        "RHS evaluations per simulated second do not depend on the machine's load: a "
        "noise-free proxy for the wall-time cost."
    )
    lines.append("")
    lines += _engine_section(report)
    lines.append("Targets:")
    lines.append("")
    for line in _targets(report) + _engine_targets(report):
        lines.append(f"- {line}")
    lines.append("")
    return "\n".join(lines)


def _or_dash(value) -> str:
    return "-" if value is None else f"{value}"


def _engine_section(report: BenchmarkReport) -> list[str]:
    lines = []
    callbacks = report.engine.get("callbacks")
    if callbacks:
        lines += [
            "Python callbacks per run (the paper run, counted once, untimed, with "
            "`drake_osprey.bench.callbacks.count_python_callbacks`: calls from C++ into "
            "Python during the integration):",
            "",
            "| engine | callbacks | steps | per step | rejected steps | RHS evals | by callee |",
            "|---|---|---|---|---|---|---|",
        ]
        for engine, c in callbacks.items():
            callees = ", ".join(f"{k}: {v}" for k, v in c["by_callee"].items()) or "-"
            lines.append(
                f"| {engine} | {c['callbacks']} | {c['steps']} | {c['per_step']:.2f} | "
                f"{_or_dash(c['rejected_steps'])} | {c['evaluations']} | {callees} |"
            )
        lines.append("")
    mc = report.engine.get("monte_carlo")
    if mc:
        lines += [
            f"Monte Carlo: {mc['runs']} runs of {mc['final_time']:g} s, x(0) uniform within "
            "+-0.05 of the paper's per state, `run_study` (engine `compiled` or `drake`, "
            "wall time including the pool, the first-run cross-check and the records), and a "
            "plain loop calling the compiled `integrate` directly:",
            "",
            "| what | workers | wall (s) | per run (ms) |",
            "|---|---|---|---|",
            f"| plain loop over the compiled RHS | 1 | {mc['plain_loop_s']:.3f} | "
            f"{1e3 * mc['plain_loop_s'] / mc['runs']:.2f} |",
        ]
        for engine in ("compiled", "drake"):
            for workers, wall in mc.get(f"{engine}_s", {}).items():
                lines.append(
                    f"| run_study, engine {engine} | {workers} | {wall:.3f} | "
                    f"{1e3 * wall / mc['runs']:.2f} |"
                )
        cache = "loaded from numba's cache" if mc["compiled_from_cache"] else "compiled"
        lines += [
            "",
            f"One-time cost of the generated code ({cache}): {mc['compile_time_s']:.2f} s "
            "(not in the times above).",
            "",
        ]
    process = report.engine.get("process")
    if process:
        lines += [
            f"Whole processes (median of {process.get('repeats', 3)}, alternating): "
            "`drake-osprey simulate --out DIR "
            f'--no-figures` {process["simulate"]:.2f} s, `python -c "import '
            f'pydrake.systems.analysis"` {process["import pydrake.systems.analysis"]:.2f} s '
            f"(ratio {process['ratio']:.2f}).",
            "",
        ]
    return lines


#: the most Python callbacks per integrator step on the default Drake run ("about one":
#: the monitor once per step, the witness guards only near an event)
CALLBACKS_PER_STEP_TARGET = 1.2


def engine_targets(report: BenchmarkReport) -> list[tuple[str, bool, str]]:
    """The engine's targets the report holds (the Drake path against the compiled engine,
    callbacks per step, the Monte Carlo ratios, engine agreement, the whole ``simulate``
    process against the pydrake import): [(name, met, sentence)], for ``--check``
    (:func:`drake_osprey.bench.runner.check_targets`) and the report's target list."""
    out = []

    def met(flag) -> str:
        return "met" if flag else "NOT met"

    compiled = report.summaries.get(COMPILED)
    if compiled is not None:
        ratio = report.ours.sim_wall_s / compiled.sim_wall_s
        diff = max(report.agreement(COMPILED).values())
        out.append(
            (
                "default Drake path <= 50x the compiled engine",
                ratio <= 50,
                f"default Drake path vs the compiled engine, simulation only: {ratio:.0f}x, "
                f"target <= 50x: {met(ratio <= 50)} (stretch 35x: "
                f"{'met' if ratio <= 35 else 'not met'}); RMS differs by {_pct(diff)}",
            )
        )

        out.append(
            (
                "engines agree within 0.1% on the paper run",
                diff <= 1e-3,
                f"engines on the paper run: RMS differs by {_pct(diff)}, target 0.1%: "
                f"{met(diff <= 1e-3)}",
            )
        )
    callbacks = (report.engine.get("callbacks") or {}).get("drake")
    if callbacks:
        per_step = callbacks["per_step"]
        ok = per_step <= CALLBACKS_PER_STEP_TARGET
        out.append(
            (
                f"Drake path Python callbacks per step <= {CALLBACKS_PER_STEP_TARGET:g}",
                ok,
                f"Drake path: {per_step:.2f} Python callbacks per integrator step, target "
                f"about one (<= {CALLBACKS_PER_STEP_TARGET:g}): {met(ok)}",
            )
        )
    mc = report.engine.get("monte_carlo")
    if mc and mc.get("drake_s"):
        for workers, wall in mc["compiled_s"].items():
            drake = mc["drake_s"].get(workers)
            if drake:
                speedup = drake / wall
                out.append(
                    (
                        f"Monte Carlo {workers} worker(s): compiled >= 30x the Drake runner",
                        speedup >= 30,
                        f"Monte Carlo, {workers} worker(s): compiled {speedup:.1f}x faster than "
                        f"the Drake study runner, target >= 30x: {met(speedup >= 30)}",
                    )
                )
    if mc:
        for workers, wall in mc["compiled_s"].items():
            ratio = wall / mc["plain_loop_s"]
            out.append(
                (
                    f"Monte Carlo {workers} worker(s): compiled run_study <= 3x the plain loop",
                    ratio <= 3,
                    f"Monte Carlo, {workers} worker(s): run_study on the compiled engine "
                    f"{ratio:.1f}x the plain loop, target <= 3x: {met(ratio <= 3)}",
                )
            )
        walls = mc["compiled_s"]
        if 1 in walls and 2 in walls:
            speedup = walls[1] / walls[2]
            out.append(
                (
                    "Monte Carlo compiled: 2 workers >= 1.7x faster than 1",
                    speedup >= 1.7,
                    f"Monte Carlo on the compiled engine, 2 workers vs 1: {speedup:.2f}x, "
                    f"target >= 1.7x: {met(speedup >= 1.7)} (see the load average above)",
                )
            )
        if "max_rms_difference" in mc:
            worst = mc["max_rms_difference"]
            out.append(
                (
                    "engines agree within 0.1% on the random initial states",
                    worst <= 1e-3,
                    f"engines on {mc['runs']} random initial states: largest RMS difference "
                    f"{_pct(worst)}, target 0.1%: {met(worst <= 1e-3)}",
                )
            )
    process = report.engine.get("process")
    if process:
        ratio = process["ratio"]
        out.append(
            (
                "simulate --no-figures process <= 2.5x the pydrake import",
                ratio <= 2.5,
                f"whole `drake-osprey simulate --no-figures` process: {ratio:.2f}x the "
                f"pydrake import, target <= 2.5x: {met(ratio <= 2.5)}",
            )
        )
    return out


def _engine_targets(report: BenchmarkReport) -> list[str]:
    return [sentence for _, _, sentence in engine_targets(report)]


def _targets(report: BenchmarkReport) -> list[str]:
    out = []
    ours = report.ours
    pc = report.summaries.get(PYTHON_CONTROL)
    if pc is not None:
        speedup = pc.wall_s / ours.wall_s
        sim_speedup = pc.sim_wall_s / ours.sim_wall_s
        diff = max(report.agreement(PYTHON_CONTROL).values())
        out.append(
            f"default vs python-control: {speedup:.1f}x faster by wall time "
            f"({sim_speedup:.1f}x simulation only, {pc.min_wall_s / ours.min_wall_s:.1f}x "
            "best-of-repetitions wall), target >= 10x: "
            f"{'met' if speedup >= 10 else 'NOT met'}; RMS differs by at most {_pct(diff)} "
            f"(target 0.1%: {'met' if diff <= 1e-3 else 'NOT met'})"
        )
    exact = report.summaries.get(EXACT)
    if exact is not None:
        out.append(
            f"exact signum at accuracy 1e-4: {exact.wall_s:.2f} s wall, target <= 3 s: "
            f"{'met' if exact.wall_s <= 3.0 else 'NOT met'}"
        )
    costs = report.scaling_costs()
    if len(costs) > 1:
        spread = max(abs(c / next(iter(costs.values())) - 1) for c in costs.values())
        times = ", ".join(f"{T:g}" for T in costs)
        out.append(
            f"cost per simulated second over final times {times} s: largest change "
            f"{100 * spread:.0f}% from the first, target within {100 * FLATNESS_RTOL:g}%: "
            f"{'met' if report.scaling_flat() else 'NOT met'}"
        )
        rates = list(report.scaling_evaluation_rates().values())
        spread = max(abs(r / rates[0] - 1) for r in rates)
        out.append(
            f"RHS evaluations per simulated second over the same final times: largest change "
            f"{100 * spread:.0f}% from the first (within {100 * FLATNESS_RTOL:g}%: "
            f"{'yes' if spread <= FLATNESS_RTOL else 'no'})"
        )
    study = report.study
    if study is None:
        out.append("study runner: not run (--skip-study)")
    elif not study["available"]:
        out.append(f"study runner: {study['reason']}")
    else:
        walls = study["wall_s"]
        out.append(
            f"study runner, {study['runs']} runs: "
            + ", ".join(f"{k} worker(s) {v:.2f} s" for k, v in walls.items())
            + f"; speedup {study['speedup']:.2f}x, target >= 1.7x: "
            + ("met" if study["target_met"] else "NOT met")
        )
    return out


def results_markdown(report: BenchmarkReport) -> str:
    """results.md: the command, the machine, the tables."""
    lines = [
        "# Benchmark results",
        "",
        "Produced by:",
        "",
        "```bash",
        report.command,
        "```",
        "",
        "Machine (2 cores shared with other engineers' work: timings are noisy):",
        "",
    ]
    lines += [f"- {k}: {v}" for k, v in report.machine.items()]
    lines += ["", format_report(report)]
    return "\n".join(lines)
