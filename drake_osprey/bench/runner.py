"""Runs the benchmark: repetitions alternating the contenders, medians, checks, tables.

One repetition runs, in this order: ours (default), ours (exact signum, accuracy 1e-4),
python-control, SciPy, then ours at the longer final times of the scaling study. Wall
times are medians over the repetitions; RMS errors are deterministic and taken from the
first repetition. One untimed warm-up (1 s of simulated time per contender) runs first so
imports and first-call costs do not land in repetition 1.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import importlib.metadata
import os
import platform
import statistics
import sys
import time
from dataclasses import dataclass, field

from drake_osprey.bench.contenders import (
    PYTHON_TOLERANCES,
    ContenderRun,
    exact_sign_scenario,
    run_drake,
    run_python_control,
    run_scipy,
)
from drake_osprey.scenario import Scenario, paper_scenario

__all__ = [
    "AGREEMENT_RTOL",
    "BenchmarkReport",
    "add_arguments",
    "format_report",
    "machine_info",
    "main",
    "run",
    "run_benchmark",
    "study_scaling",
]

#: contenders must agree with ours (default) on every output's RMS error within this.
AGREEMENT_RTOL = 0.005
#: the scaling study's flatness target: cost per simulated second within 20% of the first.
FLATNESS_RTOL = 0.20

DEFAULT = "drake_osprey (default)"
EXACT = "drake_osprey (exact sign, accuracy 1e-4)"
PYTHON_CONTROL = "python-control"
SCIPY = "scipy solve_ivp"


def with_final_time(scenario: Scenario, final_time: float) -> Scenario:
    """The scenario with another final time (steady-state window clipped to fit)."""
    window = min(scenario.metrics.steady_state_window, final_time)
    metrics = dataclasses.replace(scenario.metrics, steady_state_window=window)
    return scenario.replace(final_time=float(final_time), metrics=metrics).validate()


def _contenders(scenario: Scenario, exact_accuracy: float):
    """(name, zero-argument function) per contender, in the alternation order."""
    exact = exact_sign_scenario(scenario, exact_accuracy)
    return [
        (DEFAULT, lambda: run_drake(scenario, DEFAULT)),
        (EXACT, lambda: run_drake(exact, EXACT)),
        (PYTHON_CONTROL, lambda: run_python_control(scenario, tolerances={"rtol": 1e-6})),
        (SCIPY, lambda: run_scipy(scenario, tolerances=PYTHON_TOLERANCES)),
    ]


@dataclass
class Summary:
    """Medians over repetitions of one contender."""

    name: str
    runs: list[ContenderRun]

    @property
    def first(self) -> ContenderRun:
        return self.runs[0]

    @property
    def wall_s(self) -> float:
        return statistics.median(r.wall_s for r in self.runs)

    @property
    def sim_wall_s(self) -> float:
        return statistics.median(r.sim_wall_s for r in self.runs)

    @property
    def min_wall_s(self) -> float:
        """Best of the repetitions (the least disturbed by other load on the machine)."""
        return min(r.wall_s for r in self.runs)

    @property
    def evaluations(self) -> int:
        return self.first.evaluations

    @property
    def us_per_evaluation(self) -> float:
        return 1e6 * self.sim_wall_s / max(self.evaluations, 1)


@dataclass
class BenchmarkReport:
    repeats: int
    final_time: float
    summaries: dict[str, Summary]
    scaling: dict[float, Summary]
    study: dict | None = None
    command: str = ""
    machine: dict = field(default_factory=dict)

    @property
    def ours(self) -> Summary:
        return self.summaries[DEFAULT]

    def agreement(self, name: str) -> dict[str, float]:
        """Per output: |RMS_contender - RMS_ours| / RMS_ours."""
        ours = self.ours.first.rms
        theirs = self.summaries[name].first.rms
        return {k: abs(theirs[k] - ours[k]) / abs(ours[k]) for k in ours}

    def agrees(self, name: str) -> bool:
        return all(v <= AGREEMENT_RTOL for v in self.agreement(name).values())

    @property
    def all_agree(self) -> bool:
        return all(self.agrees(name) for name in self.summaries)

    def scaling_costs(self) -> dict[float, float]:
        """Final time -> median simulation wall time per simulated second."""
        return {T: s.sim_wall_s / T for T, s in self.scaling.items()}

    def scaling_evaluation_rates(self) -> dict[float, float]:
        """Final time -> RHS evaluations per simulated second (load-independent)."""
        return {T: s.evaluations / T for T, s in self.scaling.items()}

    def scaling_flat(self) -> bool:
        costs = list(self.scaling_costs().values())
        return all(abs(c / costs[0] - 1.0) <= FLATNESS_RTOL for c in costs)


def run_benchmark(
    repeats: int = 5,
    *,
    final_time: float | None = None,
    scaling_times=(20.0, 40.0, 80.0),
    exact_accuracy: float = 1e-4,
    study: bool = True,
    warmup: bool = True,
    progress=None,
) -> BenchmarkReport:
    """Runs every contender ``repeats`` times, alternating, and returns the report."""
    if repeats < 1:
        raise ValueError(f"repeats: must be at least 1, got {repeats}")
    scenario = paper_scenario()
    if final_time is not None:
        scenario = with_final_time(scenario, final_time)
    scaling_times = tuple(float(T) for T in scaling_times)
    for T in scaling_times:
        if not T > 0:
            raise ValueError(f"scaling_times: must be positive, got {T}")
    say = progress or (lambda message: None)
    contenders = _contenders(scenario, exact_accuracy)
    # The scaling study reuses contender 1 when its final time is the scenario's.
    extra_times = [T for T in scaling_times if T != scenario.final_time]
    scaling_runs = [
        (T, (lambda T=T: run_drake(with_final_time(scenario, T), f"drake_osprey T={T:g}s")))
        for T in extra_times
    ]
    if warmup:
        short = with_final_time(scenario, min(1.0, scenario.final_time))
        say("warm-up (1 s of simulated time per contender, untimed)")
        for _, function in _contenders(short, exact_accuracy):
            function()
    runs: dict[str, list[ContenderRun]] = {name: [] for name, _ in contenders}
    scaled: dict[float, list[ContenderRun]] = {T: [] for T, _ in scaling_runs}
    for rep in range(repeats):
        for name, function in contenders:
            result = function()
            runs[name].append(result)
            say(f"[{rep + 1}/{repeats}] {name}: {result.wall_s:.3f} s")
        for T, function in scaling_runs:
            result = function()
            scaled[T].append(result)
            say(f"[{rep + 1}/{repeats}] {result.name}: {result.wall_s:.3f} s")
    summaries = {name: Summary(name, r) for name, r in runs.items()}
    scaling = {}
    for T in scaling_times:
        if T == scenario.final_time:
            scaling[T] = summaries[DEFAULT]
        else:
            scaling[T] = Summary(f"drake_osprey T={T:g}s", scaled[T])
    report = BenchmarkReport(repeats, scenario.final_time, summaries, scaling)
    if study:
        say("study runner scaling (20 runs, 1 and 2 workers)")
        report.study = study_scaling(scenario)
    return report


def study_scaling(scenario: Scenario, runs: int = 20, workers=(1, 2)) -> dict:
    """Target: 2 workers at least 1.7 times faster than 1 worker on ``runs`` runs.

    Each count runs the same ``runs`` variations (the paper scenario with different
    seeds) through :func:`drake_osprey.studies.runner.run_study`, without a study folder; the wall
    time includes starting the worker processes.
    """
    from drake_osprey.studies.runner import Variation, run_study

    variations = [
        Variation(name=f"run_{i:02d}", scenario=scenario.replace(seed=i)) for i in range(runs)
    ]
    walls = {}
    for count in workers:
        start = time.perf_counter()
        result = run_study(variations, max_workers=count, progress=False)
        walls[count] = time.perf_counter() - start
        if result.failed:
            return {"available": False, "reason": f"{len(result.failed)} runs failed"}
    speedup = walls[workers[0]] / walls[workers[-1]]
    return {
        "available": True,
        "runs": runs,
        "wall_s": walls,
        "speedup": speedup,
        "target_met": speedup >= 1.7,
    }


# ---------------------------------------------------------------- reporting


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


# ---------------------------------------------------------------- command line


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--repeats", type=int, default=5, help="repetitions per contender (default 5)"
    )
    parser.add_argument(
        "--final-time",
        type=float,
        default=None,
        help="final time of contenders 1-4, s (default: the scenario's, 20)",
    )
    parser.add_argument(
        "--scaling-times",
        type=float,
        nargs="+",
        default=[20.0, 40.0, 80.0],
        help="final times of the cost-growth study, s (default 20 40 80)",
    )
    parser.add_argument(
        "--write",
        nargs="?",
        const="benchmarks/results.md",
        default=None,
        metavar="PATH",
        help="write the results as Markdown (default path: benchmarks/results.md)",
    )
    parser.add_argument(
        "--skip-study", action="store_true", help="skip the study-runner scaling test"
    )
    parser.add_argument("--no-warmup", action="store_true", help="skip the untimed warm-up")


def run(args, command: str | None = None) -> int:
    """Runs the benchmark from parsed arguments. Exit 1 when a contender disagrees."""
    missing = [name for name in ("control", "scipy") if not _importable(name)]
    if missing:
        print(
            f"error: the benchmark needs {', '.join(missing)}: "
            'pip install -e ".[bench]" (from the repository root)',
            file=sys.stderr,
        )
        return 2
    if args.repeats < 1:
        raise ValueError(f"--repeats: must be at least 1, got {args.repeats}")
    report = run_benchmark(
        args.repeats,
        final_time=args.final_time,
        scaling_times=args.scaling_times,
        study=not args.skip_study,
        warmup=not args.no_warmup,
        progress=lambda message: print(message, file=sys.stderr, flush=True),
    )
    report.command = command or "python -m benchmarks"
    report.machine = machine_info()
    print(format_report(report))
    if args.write:
        directory = os.path.dirname(args.write)
        if directory:
            os.makedirs(directory, exist_ok=True)
        with open(args.write, "w", encoding="utf-8") as handle:
            handle.write(results_markdown(report))
        print(f"wrote {args.write}")
    if not report.all_agree:
        failing = [name for name in report.summaries if not report.agrees(name)]
        print(f"FAIL: RMS disagreement for {', '.join(failing)}", file=sys.stderr)
        return 1
    return 0


def _importable(name: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(name) is not None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks",
        description=__import__("drake_osprey.bench", fromlist=["__doc__"]).__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_arguments(parser)
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(argv)
    try:
        return run(args, " ".join(["python -m benchmarks"] + argv))
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
