"""The closed loop with real-world imperfections: :func:`add_imperfect_loop`.

The paper's loop (either backend, so the fused C++ system keeps plant, reference model,
gust and continuous controller) is added with the ``control`` and ``output_feedback``
connections open, and the imperfections of ``scenario.imperfections`` and the
discrete-time controller (``controller.sample_rate``) go between them, as Drake
primitives or our LeafSystems:

    y -> [+ noise: RandomSource -> Gain, Adder] -> [measurement delay] -> controller
    controller u -> [input delay] -> [saturation] -> [Actuator: lag, rate limit] -> plant

With ``controller.sample_rate`` the discrete-time controller is
:class:`~drake_osprey.systems.discrete_controller.DiscreteRobustController` (robust_optimal,
robust) or :class:`~drake_osprey.systems.lqr_controller.DiscreteLqrController` (lqr; it also
reads the true plant state, sampled). Delays are
:class:`~drake_osprey.systems.sampled_delay.SampledDelay` (n whole samples at f_s: u_k
reaches the plant at t_(k+n), the controller reads y(t_(k-n)) at t_k) with the discrete-time
controller; with the continuous one, ``imperfections.delay_model`` chooses a true transport
delay (:class:`~drake_osprey.systems.transport_delay.TransportDelay`, default) or a
first-order Pade approximation (:class:`~drake_osprey.systems.pade_delay.PadeDelay`). The
discrete controller reads the (measured) y and y_m; the continuous controller inside the
loop still runs on the measured y but drives nothing. Parametric uncertainty and the gust
factor change the loop's plant (:func:`loop_scenario`); the controllers keep the nominal
model. The logs record the applied u (at the plant), the true e = y - y_m and the driving
controller's w_hat. :func:`~drake_osprey.loop.build.add_closed_loop` builds this loop for
every scenario that :func:`needs_wiring`, so the loop a user composes is the one the
package simulates.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    Gain,
    MatrixGain,
    Multiplexer,
    RandomSource,
)

from drake_osprey.lemma1 import sdu_factorize
from drake_osprey.loop.ideal import add_ideal_loop
from drake_osprey.loop.ports import ClosedLoop
from drake_osprey.scenario import Scenario
from drake_osprey.scenario.imperfections import delay_samples
from drake_osprey.systems.controllers import CONTROLLER_BLOCKS, make_discrete_controller

__all__ = [
    "add_imperfect_loop",
    "loop_scenario",
    "make_delay",
    "needs_wiring",
    "perturbed_model",
]


def needs_wiring(scenario: Scenario) -> bool:
    """True when the scenario has an imperfection or a discrete-time controller."""
    return scenario.imperfections.any or scenario.controller.sample_rate is not None


def perturbed_model(scenario: Scenario):
    """(model, sign_pattern_changed): A and B with every nonzero entry times an independent
    factor uniform in [1 - p, 1 + p] (numpy generator seeded with parameter_seed; A's
    factors drawn first, row-major, then B's), and whether Lemma 1's D of the perturbed
    C B differs from the nominal D (the theory then no longer applies)."""
    imperfections = scenario.imperfections
    p = imperfections.parameter_uncertainty
    model = scenario.model
    if not p:
        return model, False
    rng = np.random.default_rng(imperfections.parameter_seed)
    A, B = model.A_matrix, model.B_matrix
    A = A * rng.uniform(1.0 - p, 1.0 + p, size=A.shape)
    B = B * rng.uniform(1.0 - p, 1.0 + p, size=B.shape)
    new = dataclasses.replace(
        model, A=tuple(map(tuple, A.tolist())), B=tuple(map(tuple, B.tolist()))
    )
    try:
        _, D, _ = sdu_factorize(new.C_matrix @ new.B_matrix)
        changed = not np.array_equal(np.diag(D), np.diag(scenario.lemma1.D))
    except ValueError:  # a vanishing leading minor: no factorisation at all
        changed = True
    return new, changed


def loop_scenario(scenario: Scenario) -> tuple[Scenario, dict]:
    """The scenario the loop's plant runs (perturbed A, B; U_ds x gust_factor) and a dict
    of what was changed (``sign_pattern_changed``). The controllers are designed on the
    nominal ``scenario`` (``add_closed_loop(..., design=scenario)``)."""
    imperfections = scenario.imperfections
    model, changed = perturbed_model(scenario)
    gust = scenario.gust
    factor = imperfections.gust_factor
    if factor != 1.0:
        if factor == 0.0:
            gust = dataclasses.replace(gust, enabled=False)
        else:
            gust = dataclasses.replace(
                gust, design_gust_velocity=gust.design_gust_velocity * factor
            )
    info = {"sign_pattern_changed": bool(changed), "gust_factor": factor}
    if model is scenario.model and gust is scenario.gust:
        return scenario, info
    return dataclasses.replace(scenario, model=model, gust=gust), info


def make_delay(seconds: float, sample_rate: float | None, before, model: str = "transport"):
    """A delay of ``seconds`` (s) on len(before) channels (the signal was ``before`` before
    t = 0): a :class:`~drake_osprey.systems.sampled_delay.SampledDelay` of whole samples at
    ``sample_rate`` (Hz), exact in a loop whose controller samples at that rate, or (None)
    ``model``: a true transport delay (``transport``) or a first-order Pade approximation
    (``pade``)."""
    if sample_rate is not None:
        from drake_osprey.systems.sampled_delay import SampledDelay

        return SampledDelay(sample_rate, delay_samples(seconds, sample_rate), before)
    if model == "transport":
        from drake_osprey.systems.transport_delay import TransportDelay

        return TransportDelay(seconds, before)
    from drake_osprey.systems.pade_delay import PadeDelay

    return PadeDelay(seconds, before)


def add_imperfect_loop(
    builder: DiagramBuilder,
    scenario: Scenario,
    connections: dict,
    *,
    backend: str = "fused",
    initial_state_distribution=None,
    prefix: str = "",
) -> ClosedLoop:
    """Adds the loop with ``scenario.imperfections`` and the discrete-time controller
    (module docstring) and returns its handle. ``connections`` (name -> connected) may leave
    other connections open, not ``control`` or ``output_feedback`` (the imperfections use
    them)."""
    taken = sorted(c for c in ("control", "output_feedback") if not connections[c])
    if taken:
        raise ValueError(
            f"connect: {taken} carry the imperfections of this scenario; leave them connected"
        )
    inner = dict(connections, control=False, output_feedback=False)
    plant_scenario, info = loop_scenario(scenario)
    loop = add_ideal_loop(
        builder,
        plant_scenario,
        inner,
        backend=backend,
        distribution=initial_state_distribution,
        design=scenario,  # the controllers know the nominal model only
        prefix=prefix,
    )
    imp = scenario.imperfections
    m = scenario.model.m
    rate = scenario.controller.sample_rate
    internals = loop.internals
    internals.imperfections = info

    def add(label, system):
        system = builder.AddNamedSystem(f"{prefix}{label}", system)
        loop.blocks[label] = system
        return system

    def delay(label, seconds, before):
        return add(label, make_delay(seconds, rate, before, imp.delay_model))

    # measurement chain
    y = loop.get_plant_output_port()
    y_m = loop.get_reference_output_port()
    measured = y
    if any(imp.noise_std):
        source = add(
            "sensor_noise",
            RandomSource(RandomDistribution.kGaussian, m, 1.0 / imp.noise_rate),
        )
        internals.noise_sources.append(source)
        scale = add("sensor_noise_std", Gain(np.array(imp.noise_std, dtype=float)))
        adder = add("sensor_noise_adder", Adder(2, m))
        builder.Connect(source.get_output_port(), scale.get_input_port())
        builder.Connect(measured, adder.get_input_port(0))
        builder.Connect(scale.get_output_port(), adder.get_input_port(1))
        measured = adder.get_output_port()
    if imp.measurement_delay:
        y0 = scenario.model.C_matrix @ scenario.initial_state_vector
        block = delay("measurement_delay", imp.measurement_delay, y0)
        builder.Connect(measured, block.get_input_port())
        measured = block.get_output_port()
    builder.Connect(measured, loop.get_controller_output_input_port())

    # controller: the sampled one (designed on the nominal scenario) drives the plant
    w_hat = None
    if rate is not None:
        controller = add("discrete_controller", make_discrete_controller(scenario))
        if CONTROLLER_BLOCKS[scenario.controller.kind].reads_plant_state:
            builder.Connect(loop.get_state_output_port(), controller.GetInputPort("state"))
        builder.Connect(measured, controller.GetInputPort("output"))
        builder.Connect(y_m, controller.GetInputPort("reference_output"))
        command = controller.GetOutputPort("control")
        w_hat = controller.GetOutputPort("w_hat")
    else:
        command = loop.get_control_output_port()

    # input chain
    if imp.input_delay:
        block = delay("input_delay", imp.input_delay, np.zeros(m))
        builder.Connect(command, block.get_input_port())
        command = block.get_output_port()
    if imp.saturation:
        from drake_osprey.systems.saturation import SymmetricSaturation

        # Drake's Saturation(-L, L), with L a numeric parameter (the engine's run-time input)
        block = add("actuator_saturation", SymmetricSaturation(imp.saturation))
        builder.Connect(command, block.get_input_port())
        command = block.get_output_port()
    if imp.rate_limit or imp.actuator_time_constant:
        from drake_osprey.systems.actuator import Actuator

        tau = imp.actuator_time_constant or imp.rate_limit_time_constant
        rates = imp.rate_limit or (np.inf,) * m
        block = add("actuator", Actuator(tau, rates))
        builder.Connect(command, block.get_input_port())
        command = block.get_output_port()
    builder.Connect(command, loop.get_plant_control_input_port())

    # the signals: the applied u, the true e = y - y_m, the driving controller's w_hat
    mux = add("true_error_inputs", Multiplexer([m, m]))
    builder.Connect(y, mux.get_input_port(0))
    builder.Connect(y_m, mux.get_input_port(1))
    error = add("true_error", MatrixGain(np.hstack([np.eye(m), -np.eye(m)])))
    builder.Connect(mux.get_output_port(), error.get_input_port())
    signals = {"control": command, "tracking_error": error.get_output_port()}
    if w_hat is not None:
        signals["w_hat"] = w_hat
    for signal, port in signals.items():
        internals.outputs[signal] = port
        internals.log_sources.append((port, {signal: slice(None)}))
    for connection in ("control", "output_feedback"):
        del internals.inputs[connection]
    loop.connections = dict(connections)
    return loop
