"""The stop times of a compiled run: reference switches, gust onset, sample and noise
events, and the held sensor noise (:func:`noise_table`)."""

from __future__ import annotations

import math

import numpy as np

from drake_osprey.scenario import Scenario

__all__ = ["event_times", "noise_table", "stop_times"]


def stop_times(scenario: Scenario) -> np.ndarray:
    """0, every reference switching time and the gust onset inside (0, T), and T (all s)."""
    T = scenario.final_time
    times = {0.0, float(T)}
    times.update(float(s) for s in scenario.reference_command.switching_times() if 0 < s < T)
    gust = scenario.gust
    if gust.enabled and 0 < gust.onset_time < T:
        times.add(float(gust.onset_time))
    return np.array(sorted(times))


def _periodic(period: float, final_time: float) -> np.ndarray:
    """Drake's periodic event times in [0, T): k * period (offset 0), as Drake computes
    them (``offset + k * period`` in double; float(k) is exact)."""
    count = int(math.ceil(final_time / period)) + 1
    times = np.arange(count, dtype=float) * period
    return times[times < final_time]


def event_times(
    scenario: Scenario,
    sample_period: float | None,
    noise_period: float | None,
    delays: tuple = (),
) -> tuple[np.ndarray, np.ndarray]:
    """(stops, kinds): :func:`stop_times` plus every time of the periodic discrete update
    (kind bit 1, every ``sample_period`` s: the run's Diagram's, as Drake schedules it) and
    of the held noise (bit 2, every ``noise_period`` s) in [0, T) (``dopri5_template.py``);
    None: no such event. ``delays``: the loop's transport delays T (s); every multiple of
    each is a stop of kind 0 (the Drake path's TransportDelay ends a step there with a
    periodic publish: no step is longer than T)."""
    T = float(scenario.final_time)
    times = [stop_times(scenario)]
    bits = [np.zeros(times[0].size, dtype=np.int64)]
    for delay in delays:
        times.append(_periodic(float(delay), T))
        bits.append(np.zeros(times[-1].size, dtype=np.int64))
    for period, bit in ((sample_period, 1), (noise_period, 2)):
        if period is not None:
            times.append(_periodic(period, T))
            bits.append(np.full(times[-1].size, bit, dtype=np.int64))
    stops, where = np.unique(np.concatenate(times), return_inverse=True)
    kinds = np.zeros(stops.size, dtype=np.int64)
    np.bitwise_or.at(kinds, where, np.concatenate(bits))
    return stops, kinds


def noise_table(
    scenario: Scenario,
    final_time: float | None = None,
    *,
    size: int | None = None,
    period: float | None = None,
    seed: int | None = None,
) -> np.ndarray:
    """The held sensor-noise samples of a run (rows of m, before ``noise_std``): row 0 the
    one drawn by ``SetRandomContext`` (seen at initialization), row j + 1 the one drawn at
    t = j / noise_rate. They come from Drake itself: the same ``RandomSource`` as
    :func:`~drake_osprey.loop.imperfect.add_imperfect_loop`, seeded the same way
    (``RandomGenerator(noise_seed)``), simulated alone (C++ only, a few ms). ``final_time``
    (s) defaults to the scenario's; the samples are dimensionless (unit variance).
    ``size``, ``period`` (s), ``seed``: another source's (default: the sensor noise's m,
    1 / noise_rate, noise_seed; the 6-DOF Dryden noise: 3, turbulence_sample_period,
    turbulence_seed)."""
    from pydrake.common import RandomDistribution, RandomGenerator
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import LogVectorOutput, RandomSource

    imperfections = scenario.imperfections
    T = float(scenario.final_time if final_time is None else final_time)
    m = scenario.model.m if size is None else int(size)
    builder = DiagramBuilder()
    period = 1.0 / imperfections.noise_rate if period is None else float(period)
    seed = imperfections.noise_seed if seed is None else seed
    source = builder.AddSystem(RandomSource(RandomDistribution.kGaussian, m, period))
    logger = LogVectorOutput(source.get_output_port(), builder)  # at every event
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    generator = RandomGenerator(int(seed))
    source.SetRandomContext(source.GetMyMutableContextFromRoot(context), generator)
    simulator.Initialize()
    rows = len(_periodic(period, T)) + 1
    simulator.AdvanceTo(rows * period)
    data = logger.FindLog(context).data().T
    return np.array(data[:rows], dtype=float, order="C")  # a writable copy
