"""The bounds of one run's step log: :data:`DEFAULT_MAX_LOGGED_STEPS` and
:func:`check_step_budget`.

Both engines log every accepted integrator step (Drake's ``VectorLogSink``, the compiled
engine's sample arrays), so the log's memory grows with the steps a run takes. A run stops
as a failed run, with its partial result, when it has logged ``max_logged_steps`` steps;
a run that must take more steps than that (at least ``final_time / max_step_size``, and
one per sample of a sampled controller) is refused before it starts.
"""

from __future__ import annotations

import math

__all__ = [
    "BYTES_PER_STEP",
    "DEFAULT_MAX_LOGGED_STEPS",
    "SEED_LIMIT",
    "STUDY_LIMITS",
    "MINIMUM_RUN_STEPS",
    "check_final_time",
    "check_sample_rate",
    "check_step_budget",
    "check_study_size",
    "minimum_steps",
]

#: the default of ``Scenario.max_logged_steps``: about 2 GB of step log on the Drake path
DEFAULT_MAX_LOGGED_STEPS = 1_000_000

#: the memory one logged step takes (bytes, the Drake path's logger and result: the larger
#: of the two engines), for the estimate the refusal quotes
BYTES_PER_STEP = 2200

#: seeds are Drake ``RandomGenerator`` seeds (32-bit): a seed must lie below this
SEED_LIMIT = 2**32


def minimum_steps(final_time: float, max_step_size: float, sample_rate: float | None) -> float:
    """The fewest steps a run can take: ``final_time / max_step_size`` (both s), and with a sampled
    controller (``sample_rate`` Hz) one step per sample (each sample ends a step)."""
    steps = final_time / max_step_size
    if sample_rate:
        steps = max(steps, final_time * sample_rate)
    return steps


def check_step_budget(
    max_logged_steps, final_time: float, max_step_size: float, sample_rate: float | None
) -> None:
    """One-line ValueError when ``max_logged_steps`` is not a positive integer or when the
    run (``final_time`` s, ``max_step_size`` s, ``sample_rate`` Hz or None) needs more
    steps than it (:func:`minimum_steps`)."""
    ok = isinstance(max_logged_steps, int) and not isinstance(max_logged_steps, bool)
    if not ok or max_logged_steps < 1:
        raise ValueError(f"max_logged_steps: must be a positive integer, got {max_logged_steps!r}")
    needed = minimum_steps(final_time, max_step_size, sample_rate)
    if not math.isfinite(needed) or needed > max_logged_steps:
        why = f"final_time / simulator.max_step_size = {final_time:g} / {max_step_size:g}"
        if sample_rate and final_time * sample_rate >= final_time / max_step_size:
            why = f"final_time x controller.sample_rate = {final_time:g} x {sample_rate:g}"
        raise ValueError(
            f"max_logged_steps: the run needs at least {needed:.4g} steps ({why}), more than "
            f"max_logged_steps = {max_logged_steps} (about {BYTES_PER_STEP * needed / 1e9:.3g} "
            "GB of step log); shorten the run, or raise max_logged_steps if the memory is there"
        )


#: the largest study sizes accepted (each a one-line error above it): Monte Carlo draws per
#: point (robustness draws, tuning search and held-out draws), bisection levels (2^-40 of
#: a bracket is below a double's resolution of it), CMA-ES candidates and population, and
#: self-tuning episodes
STUDY_LIMITS = {
    "draws": 10_000,
    "iterations": 40,
    "max_evaluations": 100_000,
    "population": 10_000,
    "max_episodes": 1_000,
}


def check_study_size(value, name: str, path: str, low: int = 1) -> int:
    """``value`` when it is an integer in [low, STUDY_LIMITS[name]], else a one-line
    ValueError naming ``path``."""
    high = STUDY_LIMITS[name]
    ok = isinstance(value, int) and not isinstance(value, bool) and low <= value <= high
    if not ok:
        raise ValueError(f"{path}: must be an integer in [{low}, {high}], got {value!r}")
    return value


def check_sample_rate(final_time: float, sample_rate: float | None) -> None:
    """One-line ValueError when a sampled controller (``sample_rate`` Hz) would not sample
    once in the run (``final_time`` s): its sample period must not exceed the run."""
    if sample_rate and final_time * sample_rate < 1.0:
        raise ValueError(
            f"controller.sample_rate: the sample period 1 / {sample_rate:g} Hz is longer than "
            f"the run (final_time = {final_time:g} s): the controller would never sample"
        )


#: a run must be at least this many derived minimum steps long (max(1e-6 accuracy, 1e-14
#: final_time): a shorter one is below the resolution of its own integrator)
MINIMUM_RUN_STEPS = 100


def check_final_time(final_time: float, minimum_step: float) -> None:
    """One-line ValueError when ``final_time`` (s) is shorter than
    :data:`MINIMUM_RUN_STEPS` derived minimum steps (``minimum_step`` s)."""
    if final_time < MINIMUM_RUN_STEPS * minimum_step:
        raise ValueError(
            f"final_time: must be at least {MINIMUM_RUN_STEPS} derived minimum steps = "
            f"{MINIMUM_RUN_STEPS * minimum_step:g} s, got {final_time:g}"
        )
