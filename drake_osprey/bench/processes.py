"""Wall and CPU times of whole Python processes, the commands alternating.

Shared by the benchmark's whole-process row
(:func:`drake_osprey.bench.engine_bench.process_times`) and ``python -m benchmarks.startup``
(several source trees side by side). The commands of one round run one after the other, so
a change in the machine's load reaches every command alike; the medians and minima are over
the rounds.
"""

from __future__ import annotations

import compileall
import resource
import statistics
import subprocess
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Command", "ProcessTimes", "compile_bytecode", "time_processes"]


@dataclass(frozen=True)
class Command:
    """One process to time: ``argv``, run with the environment ``env`` (None: this
    process's) in the folder ``cwd`` (None: this process's)."""

    name: str
    argv: tuple[str, ...]
    env: Mapping[str, str] | None = None
    cwd: str | None = None


@dataclass(frozen=True)
class ProcessTimes:
    """The times of one command over the rounds, in s: wall clock (``walls``) and the
    process's user + system CPU time (``cpus``)."""

    walls: tuple[float, ...]
    cpus: tuple[float, ...]

    @property
    def median_wall(self) -> float:
        """Median wall time over the rounds, s."""
        return statistics.median(self.walls)

    @property
    def min_wall(self) -> float:
        """Shortest wall time of the rounds (the least disturbed by other load), s."""
        return min(self.walls)

    @property
    def median_cpu(self) -> float:
        """Median user + system CPU time over the rounds, s."""
        return statistics.median(self.cpus)


def compile_bytecode(package_dir: str | Path) -> None:
    """Writes the ``.pyc`` files of the package in ``package_dir`` (``compileall``; under
    ``sys.pycache_prefix`` when one is set), as pip does at install for every package,
    pydrake included. A checkout run with ``PYTHONDONTWRITEBYTECODE`` set would otherwise
    compile its modules from source in every timed process, while the pydrake import it is
    compared with reads ``.pyc`` files. A read-only package is left as it is."""
    compileall.compile_dir(str(package_dir), quiet=2)


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def time_processes(
    commands: Sequence[Command], rounds: int, *, timeout: float, rotate: bool = False
) -> dict[str, ProcessTimes]:
    """Runs every command once per round, ``rounds`` times, and returns its times by name.

    Each process must exit 0 within ``timeout`` s (``subprocess.CalledProcessError`` or
    ``subprocess.TimeoutExpired`` otherwise); its output is captured and dropped.
    ``rotate``: round r starts at command r (mod the number of commands), so that no
    command always runs right after the same one.
    """
    if rounds < 1:
        raise ValueError(f"rounds: must be at least 1, got {rounds}")
    walls: dict[str, list[float]] = {c.name: [] for c in commands}
    cpus: dict[str, list[float]] = {c.name: [] for c in commands}
    for r in range(rounds):
        shift = r % len(commands) if rotate else 0
        for command in list(commands[shift:]) + list(commands[:shift]):
            cpu = _children_cpu()
            start = time.perf_counter()
            subprocess.run(
                list(command.argv),
                check=True,
                capture_output=True,
                timeout=timeout,
                env=None if command.env is None else dict(command.env),
                cwd=command.cwd,
            )
            walls[command.name].append(time.perf_counter() - start)
            cpus[command.name].append(_children_cpu() - cpu)
    return {name: ProcessTimes(tuple(walls[name]), tuple(cpus[name])) for name in walls}
