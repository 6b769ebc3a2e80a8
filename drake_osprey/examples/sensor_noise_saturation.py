"""Example: the closed loop with sensor noise on y and actuator saturation on u.

The paper's blocks (C++ fast path, :mod:`drake_osprey.loop.compiled`) are wired by hand into a
new ``DiagramBuilder`` with two Drake primitives in the loop: a ``RandomSource`` (Gaussian,
sampled every ``noise_period`` s, scaled per output by ``noise_std``) added to the measured
output y before the controller, and a ``Saturation`` clipping the control to
``control_limits`` before the plant. The printed bound is max |e_i| of the true tracking
error e = y - y_m (not the noisy measurement) over the scenario's steady-state window,
next to the same loop without noise and saturation.

Run: ``python -m drake_osprey.examples.sensor_noise_saturation``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    Gain,
    LogVectorOutput,
    MatrixGain,
    RandomSource,
    Saturation,
)

from drake_osprey.lemma1 import sdu_factorize
from drake_osprey.loop.compiled import (
    compiled_controller,
    compiled_gust,
    compiled_plant,
    compiled_reference_command,
    compiled_reference_model,
)
from drake_osprey.metrics import max_steady_state_error
from drake_osprey.scenario import Scenario, paper_scenario

__all__ = ["NoiseSaturationParameters", "NoiseSaturationResult", "run", "main"]


@dataclass(frozen=True)
class NoiseSaturationParameters:
    """The example's choices (none come from the paper).

    ``noise_std``: standard deviation of the sensor noise per output y = [q, v, p, r]
    (rad/s, m/s, rad/s, rad/s); ``noise_period``: the RandomSource's sampling interval (s),
    the noise is held between samples; ``control_limits``: symmetric limits |u_i| <= limit
    on [elevator, thrust, aileron, rudder] (the noise-free paper run peaks at about
    2.1, 86, 1.5, 10.3 and holds about 0.55, 82, 0.1, 10 at the end, so the default
    limits bind in the transients of elevator and aileron but leave a trim that holds);
    ``seed``: the random generator's seed.
    """

    noise_std: tuple[float, ...] = (0.002, 0.01, 0.002, 0.002)
    noise_period: float = 0.01
    control_limits: tuple[float, ...] = (1.0, 100.0, 1.0, 14.0)
    seed: int = 0

    def validate(self, m: int, path: str = "example") -> None:
        for name in ("noise_std", "control_limits"):
            values = getattr(self, name)
            if len(values) != m:
                raise ValueError(f"{path}.{name}: must have {m} entries, got {len(values)}")
        if any(not np.isfinite(s) or s < 0 for s in self.noise_std):
            raise ValueError(f"{path}.noise_std: must be non-negative, got {self.noise_std}")
        if any(not np.isfinite(c) or c <= 0 for c in self.control_limits):
            raise ValueError(f"{path}.control_limits: must be positive, got {self.control_limits}")
        if not (np.isfinite(self.noise_period) and self.noise_period > 0):
            raise ValueError(f"{path}.noise_period: must be positive, got {self.noise_period}")


@dataclass
class NoiseSaturationResult:
    """Logged signals (time-major) and the steady-state bound per output."""

    t: np.ndarray
    e: np.ndarray  # true tracking error y - y_m
    u: np.ndarray  # applied (saturated) control
    max_steady_state_error: np.ndarray
    wall_time_s: float
    limits: np.ndarray | None = None  # the saturation limits, None without saturation

    def time_saturated(self) -> np.ndarray:
        """Per input: seconds with |u_i| at its limit (sample-and-hold on the log)."""
        if self.limits is None:
            return np.zeros(self.u.shape[1])
        at_limit = np.abs(self.u[:-1]) >= self.limits * (1 - 1e-12)
        return (np.diff(self.t)[:, None] * at_limit).sum(axis=0)


def run(
    parameters: NoiseSaturationParameters | None = None,
    scenario: Scenario | None = None,
    *,
    noise: bool = True,
    saturation: bool = True,
) -> NoiseSaturationResult:
    """Simulates the hand-wired loop (with or without the noise and the saturation)."""
    parameters = NoiseSaturationParameters() if parameters is None else parameters
    scenario = (paper_scenario() if scenario is None else scenario).validate()
    model = scenario.model
    n, m = model.n, model.m
    parameters.validate(m)
    _, D, _ = sdu_factorize(model.C_matrix @ model.B_matrix)

    builder = DiagramBuilder()
    add = builder.AddNamedSystem
    plant = add("plant", compiled_plant(model))
    reference_model = add(
        "reference_model", compiled_reference_model(scenario.reference_model, model.C_matrix)
    )
    command = add("reference_command", compiled_reference_command(scenario.reference_command))
    controller = add("controller", compiled_controller(D, scenario.controller, scenario.weights))
    gust = add("gust", compiled_gust(scenario.gust, n))
    selector = np.zeros((1, n))
    selector[0, scenario.gust.velocity_index] = 1.0
    velocity = add("velocity_selector", MatrixGain(selector))
    connect = builder.Connect
    connect(
        command.GetOutputPort("reference_command"),
        reference_model.GetInputPort("reference_command"),
    )
    connect(
        reference_model.GetOutputPort("reference_output"),
        controller.GetInputPort("reference_output"),
    )
    connect(plant.GetOutputPort("state"), velocity.get_input_port())
    connect(velocity.get_output_port(), gust.GetInputPort("velocity"))
    connect(gust.GetOutputPort("disturbance"), plant.GetInputPort("disturbance"))

    measured = plant.GetOutputPort("output")
    if noise:
        source = add(
            "sensor_noise",
            RandomSource(RandomDistribution.kGaussian, m, parameters.noise_period),
        )
        scale = add("noise_std", Gain(np.array(parameters.noise_std, dtype=float)))
        adder = add("noisy_output", Adder(2, m))
        connect(source.get_output_port(), scale.get_input_port())
        connect(measured, adder.get_input_port(0))
        connect(scale.get_output_port(), adder.get_input_port(1))
        measured = adder.get_output_port()
    connect(measured, controller.GetInputPort("output"))
    control = controller.GetOutputPort("control")
    if saturation:
        limits = np.array(parameters.control_limits, dtype=float)
        clip = add("actuator_saturation", Saturation(-limits, limits))
        connect(control, clip.get_input_port())
        control = clip.get_output_port()
    connect(control, plant.GetInputPort("control"))

    y_log = LogVectorOutput(plant.GetOutputPort("output"), builder)
    y_m_log = LogVectorOutput(reference_model.GetOutputPort("reference_output"), builder)
    u_log = LogVectorOutput(control, builder)
    diagram = builder.Build()

    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    context.SetAccuracy(scenario.simulator.accuracy)
    # SetRandomContext first: it resets every state, so x(0), x_m(0) are written after it.
    diagram.SetRandomContext(context, RandomGenerator(parameters.seed))
    context.SetTime(0.0)
    plant.GetMyMutableContextFromRoot(context).SetContinuousState(scenario.initial_state_vector)
    reference_model.GetMyMutableContextFromRoot(context).SetContinuousState(
        scenario.reference_model.initial_state_vector(n)
    )
    gust.GetMyMutableContextFromRoot(context).SetContinuousState(np.zeros(1))
    controller.GetMyMutableContextFromRoot(context).SetContinuousState(np.zeros(2 * m))
    start = time.perf_counter()
    simulator.Initialize()
    simulator.AdvanceTo(scenario.final_time)
    wall = time.perf_counter() - start

    t = y_log.FindLog(context).sample_times().copy()
    e = (y_log.FindLog(context).data() - y_m_log.FindLog(context).data()).T
    u = u_log.FindLog(context).data().T.copy()
    bound = max_steady_state_error(t, e, scenario.metrics.steady_state_window)
    limits = np.array(parameters.control_limits, dtype=float) if saturation else None
    return NoiseSaturationResult(t, e, u, np.asarray(bound, dtype=float), wall, limits)


def main() -> int:
    scenario = paper_scenario()
    parameters = NoiseSaturationParameters()
    model = scenario.model
    noisy = run(parameters, scenario)
    saturated = run(parameters, scenario, noise=False)
    clean = run(parameters, scenario, noise=False, saturation=False)
    window = scenario.metrics.steady_state_window
    print(
        f"sensor noise std {parameters.noise_std} held {parameters.noise_period} s, "
        f"|u| <= {parameters.control_limits}, seed {parameters.seed}"
    )
    print(f"max |e| over the last {window:g} s (true error y - y_m):")
    print(f"  {'output':>10}  {'noise+sat':>10}  {'sat only':>10}  {'neither':>10}")
    for i in range(model.m):
        print(
            f"  {model.output_label(i):>10}  {noisy.max_steady_state_error[i]:10.3e}  "
            f"{saturated.max_steady_state_error[i]:10.3e}  "
            f"{clean.max_steady_state_error[i]:10.3e}  {model.output_units[i]}"
        )
    print("seconds at the saturation limit (noise+sat / sat only):")
    for i in range(model.m):
        print(
            f"  {model.input_label(i):>10}  {noisy.time_saturated()[i]:6.3f}"
            f"  {saturated.time_saturated()[i]:6.3f}"
        )
    print(f"wall time {noisy.wall_time_s:.2f} s (noise+sat), {clean.wall_time_s:.2f} s (neither)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
