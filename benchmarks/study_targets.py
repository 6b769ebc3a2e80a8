"""The study commands' time targets, side by side in one run: the ``tune --help`` 200 Hz
example, ``tune --quick`` and the full ``robustness`` study.

``python -m benchmarks.study_targets [--skip-robustness] [--workers N] [--timeout S]`` runs
each command as the user types it, in a subprocess, first with empty caches
(``DRAKE_OSPREY_CACHE`` and ``NUMBA_CACHE_DIR`` new temporary folders: nothing compiled on
this machine, the engine's own numba functions included) and then again with the caches
that run left (warm). It prints one line per command and cache state: wall time, the CPU
time of the command and its workers (user + system, from
``resource.getrusage(RUSAGE_CHILDREN)``), the exit status, how many generated loop modules
the cache holds after it, and the target with met or missed. Every command has a time
limit (``--timeout``, default 900 s); a command that exceeds it is reported as timed out
and the others still run. The study folders and caches are written under a temporary
folder and removed.
"""

from __future__ import annotations

import argparse
import os
import resource
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def help_example(marker: str = "controller.sample_rate=200") -> list[str]:
    """The ``tune --help`` example that contains ``marker``, as the arguments after
    ``drake-osprey`` with its ``--out`` folder replaced by ``{out}``: the benchmark times the
    command the help shows, not a copy of it."""
    from drake_osprey.cli.tune import DESCRIPTION

    text = DESCRIPTION.replace("\\\n", " ")  # a trailing backslash continues the line
    line = next(
        line for line in text.splitlines() if "drake-osprey tune" in line and marker in line
    )
    args = shlex.split(line[line.index("drake-osprey tune") :])[1:]
    args[args.index("--out") + 1] = "{out}"
    return args


#: the commands (their arguments after ``drake-osprey``; ``{out}``: a new folder) and their
#: wall-time targets (s)
COMMANDS = (
    ("tune --help 200 Hz example", help_example(), 90.0),
    ("tune --quick", ["tune", "--quick", "--out", "{out}"], 20.0),
    ("robustness (full)", ["robustness", "--out", "{out}", "--workers", "{workers}"], 120.0),
)


def _cpu_of_children() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_command(args, cache: Path, timeout: float) -> tuple[float, float, str]:
    """Runs ``drake-osprey args`` with ``DRAKE_OSPREY_CACHE=cache`` and ``NUMBA_CACHE_DIR``
    a folder next to it: (wall s, CPU s, status)."""
    numba_cache = cache.with_name(cache.name + "-numba")
    env = dict(os.environ, DRAKE_OSPREY_CACHE=str(cache), NUMBA_CACHE_DIR=str(numba_cache))
    command = [sys.executable, "-m", "drake_osprey.cli", *args]
    cpu, start = _cpu_of_children(), time.perf_counter()
    try:
        done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=timeout)
        status = "exit 0" if done.returncode == 0 else f"exit {done.returncode}"
        if done.returncode:
            last = (done.stderr.strip().splitlines() or ["(no output)"])[-1]
            status += f": {last[:120]}"
    except subprocess.TimeoutExpired:
        status = f"timed out after {timeout:g} s"
    return time.perf_counter() - start, _cpu_of_children() - cpu, status


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skip-robustness", action="store_true", help="only the tune commands")
    parser.add_argument("--workers", type=int, default=2, help="robustness --workers (2)")
    parser.add_argument("--timeout", type=float, default=900.0, help="per command, s (900)")
    options = parser.parse_args(argv)
    if options.workers < 1:
        parser.error(f"--workers: must be at least 1, got {options.workers}")
    if options.timeout <= 0:
        parser.error(f"--timeout: must be positive, got {options.timeout:g}")
    print(f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.2f} at the start")
    work = Path(tempfile.mkdtemp(prefix="study-targets-"))
    try:
        for k, (label, args, target) in enumerate(COMMANDS):
            if options.skip_robustness and args[0] == "robustness":
                continue
            cache = work / f"cache-{k}"
            for state in ("empty cache", "warm cache"):
                out = work / f"out-{k}-{state.split()[0]}"
                filled = [a.format(out=out, workers=options.workers) for a in args]
                wall, cpu, status = run_command(filled, cache, options.timeout)
                verdict = "met" if wall <= target and status == "exit 0" else "missed"
                modules = len(list(cache.glob("osprey_loop_*.py")))
                print(
                    f"{label}, {state}: {wall:.1f} s wall, {cpu:.1f} s CPU, {status}, "
                    f"{modules} generated loop modules in the cache; "
                    f"target <= {target:g} s: {verdict}",
                    flush=True,
                )
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
