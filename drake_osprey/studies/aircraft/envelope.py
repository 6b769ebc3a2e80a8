"""The envelope rows on the nonlinear 6-DOF plant: the minimum sample rate, the maximum
true input delay (sampled and continuous controller) and the maximum turbulence intensity
for which the tracking specification holds, by bisection.

The specification (:data:`TAIL_TOLERANCE`): the run completes and max |e_i| over the
scenario's steady-state window stays within 0.01 rad/s for the rates and 0.1 m/s for the
airspeed. The sample rate f_s is bisected on a log scale in [``low_rate``, ``high_rate``] Hz;
the input delay, in whole samples at ``delay_rate`` Hz
(:class:`~drake_osprey.systems.sampled_delay.SampledDelay` after the sampled controller: n
samples apply u_k at t_(k+n), a true delay at the samples), in [0, ``max_samples``]; with
the continuous controller, a true transport delay
(:class:`~drake_osprey.systems.transport_delay.TransportDelay`, output(t) = u(t - T)) in
[0, ``high``] s, bisected on a linear scale; the turbulence intensity
(``plant.turbulence_intensity``, the factor on the sigmas of one Dryden ``level``, one
seed), on a log scale in [``low``, ``high``].
Bisection assumes one boundary (the specification holds on one side of it); the rows say
the bracket it ends in.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from drake_osprey.scenario import load_scenario

__all__ = [
    "TAIL_TOLERANCE",
    "EnvelopeRow",
    "geometric_bisection",
    "holds",
    "input_delay_row",
    "sample_rate_row",
    "transport_delay_row",
    "turbulence_intensity_row",
]

#: max |e| over the steady-state window per output: q (rad/s), Va (m/s), p, r (rad/s)
TAIL_TOLERANCE = (0.01, 0.1, 0.01, 0.01)


class EnvelopeRow(NamedTuple):
    """One row: ``passing`` the last value where the specification held, ``failing`` the
    first where it did not (None: never / always held in the searched range), with units."""

    controller: str
    quantity: str
    unit: str
    passing: float | None
    failing: float | None
    runs: int


def holds(scenario) -> bool:
    """Whether ``scenario`` completes and meets :data:`TAIL_TOLERANCE`."""
    from drake_osprey.simulation import SimulationError, simulate

    try:
        result = simulate(scenario)
    except SimulationError:
        return False
    tail = result.max_steady_state_error()
    return all(
        value is not None and value <= tol for value, tol in zip(tail.values(), TAIL_TOLERANCE)
    )


def _scenario(base_file: str, controller: str, overrides):
    return load_scenario(base_file, overrides=(f"controller.kind={controller}", *overrides))


def geometric_bisection(ok, good: float, bad: float, iterations: int) -> tuple[float, float]:
    """(good, bad) after ``iterations`` halvings of the bracket on a log scale: ``ok(good)``
    holds and ``ok(bad)`` does not (both positive; either may be the larger); each step
    evaluates ``ok`` at sqrt(good bad) and keeps the half where the boundary lies."""
    for _ in range(iterations):
        middle = math.sqrt(good * bad)
        if ok(middle):
            good = middle
        else:
            bad = middle
    return good, bad


def sample_rate_row(
    base_file, controller, low_rate=5.0, high_rate=1000.0, iterations=6, progress=print
) -> EnvelopeRow:
    """The minimum sample rate (Hz) at which the specification holds."""
    runs = 0

    def ok(rate):
        nonlocal runs
        runs += 1
        progress(f"{controller}: sample rate {rate:.4g} Hz")
        return holds(_scenario(base_file, controller, (f"controller.sample_rate={rate:.6g}",)))

    if not ok(high_rate):
        return EnvelopeRow(controller, "minimum sample rate", "Hz", None, high_rate, runs)
    if ok(low_rate):
        return EnvelopeRow(controller, "minimum sample rate", "Hz", low_rate, None, runs)
    good, bad = geometric_bisection(ok, high_rate, low_rate, iterations)
    return EnvelopeRow(controller, "minimum sample rate", "Hz", good, bad, runs)


def input_delay_row(
    base_file, controller, delay_rate=200.0, max_samples=64, progress=print
) -> EnvelopeRow:
    """The maximum input delay (s, whole samples at ``delay_rate`` Hz, the sampled
    controller's) that still holds."""
    runs = 0
    h = 1.0 / delay_rate

    def ok(samples):
        nonlocal runs
        runs += 1
        progress(f"{controller}: input delay {samples} samples at {delay_rate:g} Hz")
        overrides = (f"controller.sample_rate={delay_rate:g}",)
        if samples:
            overrides += (f"imperfections.input_delay={samples * h:.9g}",)
        return holds(_scenario(base_file, controller, overrides))

    quantity = f"maximum input delay (controller sampled at {delay_rate:g} Hz)"
    if not ok(0):
        return EnvelopeRow(controller, quantity, "s", None, 0.0, runs)
    if ok(max_samples):
        return EnvelopeRow(controller, quantity, "s", max_samples * h, None, runs)
    good, bad = 0, max_samples
    while bad - good > 1:
        middle = (good + bad) // 2
        if ok(middle):
            good = middle
        else:
            bad = middle
    return EnvelopeRow(controller, quantity, "s", good * h, bad * h, runs)


def transport_delay_row(base_file, controller, high=0.1, iterations=7, progress=print):
    """The maximum true input delay T (s) of the continuous controller
    (``imperfections.input_delay`` with ``delay_model: transport``) that still holds,
    searched in [0, ``high``] s."""
    runs = 0
    quantity = "maximum input delay (continuous controller, transport delay)"

    def ok(delay):
        nonlocal runs
        runs += 1
        progress(f"{controller}: transport delay {delay:.4g} s")
        overrides = ("imperfections.delay_model=transport",)
        if delay > 0:
            overrides += (f"imperfections.input_delay={delay:.9g}",)
        return holds(_scenario(base_file, controller, overrides))

    if not ok(0.0):
        return EnvelopeRow(controller, quantity, "s", None, 0.0, runs)
    if ok(high):
        return EnvelopeRow(controller, quantity, "s", high, None, runs)
    good, bad = 0.0, float(high)
    for _ in range(iterations):
        middle = 0.5 * (good + bad)
        if ok(middle):
            good = middle
        else:
            bad = middle
    return EnvelopeRow(controller, quantity, "s", good, bad, runs)


def turbulence_intensity_row(
    base_file, controller, level="moderate", low=0.01, high=4.0, iterations=6, progress=print
) -> EnvelopeRow:
    """The maximum ``plant.turbulence_intensity`` (the factor on the Dryden ``level``'s
    sigmas, dimensionless) at which the specification holds, searched in [``low``, ``high``]."""
    runs = 0
    quantity = f"maximum turbulence intensity (x {level} Dryden sigmas)"

    def ok(intensity):
        nonlocal runs
        runs += 1
        progress(f"{controller}: turbulence intensity {intensity:.4g} x {level}")
        overrides = (f"plant.turbulence={level}", f"plant.turbulence_intensity={intensity:.6g}")
        return holds(_scenario(base_file, controller, overrides))

    if not ok(low):
        return EnvelopeRow(controller, quantity, "", None, low, runs)
    if ok(high):
        return EnvelopeRow(controller, quantity, "", high, None, runs)
    good, bad = geometric_bisection(ok, low, high, iterations)
    return EnvelopeRow(controller, quantity, "", good, bad, runs)
