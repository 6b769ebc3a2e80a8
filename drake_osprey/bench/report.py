"""The benchmark's results as Markdown: the tables, the targets, results.md."""

from __future__ import annotations

import datetime
import importlib.metadata
import os
import platform

from drake_osprey.bench.summary import (
    AGREEMENT_RTOL,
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
    lines.append("Targets:")
    lines.append("")
    for line in _targets(report):
        lines.append(f"- {line}")
    lines.append("")
    return "\n".join(lines)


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
