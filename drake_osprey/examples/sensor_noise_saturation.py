"""Example: the closed loop with sensor noise on y and actuator saturation on u.

``add_closed_loop`` leaves two connections open (``connect=``) and two Drake primitives go
into them: a ``RandomSource`` (Gaussian,
sampled every ``noise_period`` s, scaled per output by ``noise_std``) added to the measured
output y before the controller, and a ``Saturation`` clipping the control to
``control_limits`` before the plant. The printed bound is max |e_i| of the true tracking
error e = y - y_m (not the noisy measurement) over the scenario's steady-state window,
next to the same loop without noise and saturation.

Run: ``python -m drake_osprey.examples.sensor_noise_saturation``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, Gain, LogVectorOutput, RandomSource, Saturation

from drake_osprey.loop import add_closed_loop
from drake_osprey.loop.backends import DEFAULT_BACKEND
from drake_osprey.loop.run import simulate_diagram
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
        """Checks m entries of noise_std (>= 0, output units) and control_limits (> 0, input units)
        and a positive noise_period in s; ValueError naming the field otherwise.
        """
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
    backend: str = DEFAULT_BACKEND,
) -> NoiseSaturationResult:
    """Simulates the loop with noise between plant and controller and saturation between
    controller and plant (each optional), put into ``add_closed_loop``'s open connections."""
    parameters = NoiseSaturationParameters() if parameters is None else parameters
    scenario = paper_scenario() if scenario is None else scenario
    model = scenario.model
    m = model.m
    parameters.validate(m)

    builder = DiagramBuilder()
    add = builder.AddNamedSystem
    open_loop = {"output_feedback": not noise, "control": not saturation}
    loop = add_closed_loop(builder, scenario, backend=backend, connect=open_loop)
    if noise:
        source = add(
            "sensor_noise",
            RandomSource(RandomDistribution.kGaussian, m, parameters.noise_period),
        )
        scale = add("noise_std", Gain(np.array(parameters.noise_std, dtype=float)))
        adder = add("noisy_output", Adder(2, m))
        builder.Connect(source.get_output_port(), scale.get_input_port())
        builder.Connect(loop.get_plant_output_port(), adder.get_input_port(0))
        builder.Connect(scale.get_output_port(), adder.get_input_port(1))
        builder.Connect(adder.get_output_port(), loop.get_controller_output_input_port())
    control = loop.get_control_output_port()
    if saturation:
        limits = np.array(parameters.control_limits, dtype=float)
        clip = add("actuator_saturation", Saturation(-limits, limits))
        builder.Connect(control, clip.get_input_port())
        builder.Connect(clip.get_output_port(), loop.get_plant_control_input_port())
        control = clip.get_output_port()
    loop.add_loggers(builder)
    u_log = LogVectorOutput(control, builder)
    diagram = builder.Build()

    simulator = Simulator(diagram)
    # draws the noise; the loop's own states keep their (scenario) defaults
    diagram.SetRandomContext(simulator.get_mutable_context(), RandomGenerator(parameters.seed))
    result = simulate_diagram(diagram, loop, simulator=simulator)
    t = result.t
    e = result.y - result.y_m  # the true tracking error, not the noisy one the controller sees
    u = u_log.FindLog(simulator.get_context()).data().T.copy()
    wall = result.wall_time_s
    bound = max_steady_state_error(t, e, scenario.steady_state_window)
    limits = np.array(parameters.control_limits, dtype=float) if saturation else None
    return NoiseSaturationResult(t, e, u, np.asarray(bound, dtype=float), wall, limits)


def main() -> int:
    """Runs the paper scenario with noise and saturation, saturation only and neither, and prints
    the steady-state errors (output units) and the seconds at the limit; returns the exit code 0
    (``python -m drake_osprey.examples.sensor_noise_saturation``).
    """
    scenario = paper_scenario()
    parameters = NoiseSaturationParameters()
    model = scenario.model
    noisy = run(parameters, scenario)
    saturated = run(parameters, scenario, noise=False)
    clean = run(parameters, scenario, noise=False, saturation=False)
    window = scenario.steady_state_window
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
