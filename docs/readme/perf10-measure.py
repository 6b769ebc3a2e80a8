"""Measurements behind docs/readme/perf10.md (issue 10, targets A and B).

    python docs/readme/perf10-measure.py callbacks
        the paper run's Python callbacks per step, steps, evaluations, simulation time and
        the RMS errors against an accuracy-1e-8 run, lazily armed gust-end witness against
        the witness offered on every step (7 alternations, medians)
    python docs/readme/perf10-measure.py process BEFORE_TREE AFTER_TREE [REPEATS]
        whole processes, alternating: ``drake-osprey simulate --out DIR --no-figures`` from
        two source trees (e.g. ``git archive 43ffd69 | tar -x -C /tmp/p10_base``) and
        ``python -c "import pydrake.systems.analysis"``; wall and CPU medians and minima;
        run from a folder holding no ``drake_osprey`` (cwd is /tmp), bytecode warm

Run with the project's Python and PYTHONPATH set to the tree to measure (callbacks).
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import time


def callbacks() -> None:
    """Target A: callbacks per step and the RMS errors, lazy against eager witness."""
    from drake_osprey.loop.simulate import simulate

    from drake_osprey import paper_scenario
    from drake_osprey.bench.callbacks import count_python_callbacks

    module = sys.modules["drake_osprey.loop.simulate"]
    lazy_watch = module.watch_gust_end
    paper = paper_scenario()
    reference = simulate(paper.with_simulator(accuracy=1e-8))
    variants = {"lazy (perf10)": lazy_watch, "eager (witness on every step)": None}
    times: dict = {name: [] for name in variants}
    runs: dict = {}
    for _ in range(7):
        for name, watch in variants.items():
            module.watch_gust_end = watch or (lambda diagram, loop: None)
            runs[name] = simulate(paper)
            times[name].append(runs[name].wall_time_s)
    for name, watch in variants.items():
        module.watch_gust_end = watch or (lambda diagram, loop: None)
        _, count, by_callee = count_python_callbacks(simulate, paper)
        run = runs[name]
        worst = max(abs(run.rms_error()[k] / v - 1.0) for k, v in reference.rms_error().items())
        print(
            f"{name}: sim median {statistics.median(times[name]) * 1e3:.1f} ms, steps "
            f"{run.steps}, evaluations {run.derivative_evaluations}, rejected "
            f"{run.rejected_steps}, callbacks {count} = {count / run.steps:.3f} per step "
            f"{by_callee}, largest RMS change against accuracy 1e-8: {worst * 100:.4f}%"
        )
    module.watch_gust_end = lazy_watch
    print("load average", os.getloadavg())


def process(before: str, after: str, repeats: int = 15) -> None:
    """Target B: whole-process wall and CPU times, alternating the three commands."""
    base = dict(os.environ)
    base.pop("PYTHONDONTWRITEBYTECODE", None)
    python = sys.executable

    def env(path):
        return {**base, "PYTHONPATH": path}

    commands = {
        "simulate (before)": (
            [
                python,
                "-m",
                "drake_osprey.cli",
                "simulate",
                "--out",
                "/tmp/p10_run_before",
                "--no-figures",
            ],
            env(before),
        ),
        "simulate (after)": (
            [
                python,
                "-m",
                "drake_osprey.cli",
                "simulate",
                "--out",
                "/tmp/p10_run_after",
                "--no-figures",
            ],
            env(after),
        ),
        "import pydrake.systems.analysis": (
            [python, "-c", "import pydrake.systems.analysis"],
            env(after),
        ),
    }
    for command, environment in commands.values():  # bytecode written and warm
        subprocess.run(command, check=True, capture_output=True, env=environment, cwd="/tmp")
    walls: dict = {k: [] for k in commands}
    cpus: dict = {k: [] for k in commands}
    print("load average before", os.getloadavg())
    for _ in range(repeats):
        for name, (command, environment) in commands.items():
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            subprocess.run(
                command, check=True, capture_output=True, env=environment, timeout=120, cwd="/tmp"
            )
            walls[name].append(time.perf_counter() - start)
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpus[name].append(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
    imp = "import pydrake.systems.analysis"
    for name in commands:
        ratio = statistics.median(walls[name]) / statistics.median(walls[imp])
        print(
            f"{name}: wall median {statistics.median(walls[name]):.3f} s, min "
            f"{min(walls[name]):.3f} s; CPU median {statistics.median(cpus[name]):.3f} s; "
            f"ratio to the import {ratio:.2f}"
            f" (min/min {min(walls[name]) / min(walls[imp]):.2f})"
        )
    print("load average after", os.getloadavg())


if __name__ == "__main__":
    if sys.argv[1:2] == ["callbacks"]:
        callbacks()
    elif sys.argv[1:2] == ["process"] and len(sys.argv) >= 4:
        process(sys.argv[2], sys.argv[3], *(int(a) for a in sys.argv[4:5]))
    else:
        sys.exit("usage: perf10-measure.py callbacks | process BEFORE_TREE AFTER_TREE [N]")
