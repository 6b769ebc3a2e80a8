"""What decides the generated code: :func:`structure_key`, and the loaded loops.

A structure is everything about a scenario but the run-time inputs of its code: x(0), the
final time, the simulator settings, ... and the magnitudes of the imperfections (which are
numeric parameters of the blocks, inputs p of the code). A sweep of magnitudes is then one
structure, compiled once.
"""

from __future__ import annotations

import dataclasses
import math

from drake_osprey.engine.cache import load
from drake_osprey.engine.costs import remember
from drake_osprey.engine.imperfect_source import imperfect_loop_source
from drake_osprey.engine.sixdof_source import sixdof_loop_source
from drake_osprey.engine.source import loop_source
from drake_osprey.loop.imperfect import needs_wiring
from drake_osprey.scenario import RUN_SETTINGS, Scenario
from drake_osprey.scenario.imperfections import delay_samples
from drake_osprey.symbolic.codegen import Untranslatable

__all__ = [
    "EngineUnsupported",
    "RUN_TIME_FIELDS",
    "compiled_loop",
    "loaded_structures",
    "structural_imperfections",
    "gains_are_run_time_inputs",
    "structure_key",
]


class EngineUnsupported(ValueError):
    """The compiled engine cannot run this case (the caller falls back to Drake)."""


#: Scenario fields that are run-time inputs of the generated code, not part of it: the
#: scenario's run settings
RUN_TIME_FIELDS = RUN_SETTINGS


def _placeholder(values) -> tuple:
    """Per channel: 1.0 where ``values`` has a finite entry, inf where not (which channels a
    block limits is structure; the magnitudes are run-time parameters)."""
    return tuple(1.0 if math.isfinite(v) else math.inf for v in values)


def structural_imperfections(scenario: Scenario):
    """``scenario.imperfections`` with every magnitude that is a run-time parameter of the
    generated code (:func:`run_parameters`) replaced by a placeholder: the noise level (the
    held samples are scaled at run time), the saturation, rate-limit, lag and continuous
    input-delay magnitudes, a continuous transport measurement delay, the parameter-uncertainty
    level and its seed, the gust factor. What stays: which imperfections are on, the noise
    rate, the delay model, a Pade measurement delay (its initial state, from x(0), is part of
    the code) and, with a discrete-time controller, the delays in whole samples."""
    imp = scenario.imperfections
    rate = scenario.controller.sample_rate
    changes = dict(noise_seed=0, parameter_seed=0)
    if any(imp.noise_std):
        changes["noise_std"] = tuple(1.0 for _ in imp.noise_std)
    if imp.saturation:
        changes["saturation"] = _placeholder(imp.saturation)
    if imp.rate_limit:
        changes["rate_limit"] = _placeholder(imp.rate_limit)
    if imp.rate_limit or imp.actuator_time_constant:
        changes["actuator_time_constant"] = 1.0 if imp.actuator_time_constant else 0.0
        changes["rate_limit_time_constant"] = 1.0
    if imp.input_delay:
        samples = delay_samples(imp.input_delay, rate) if rate is not None else 1
        changes["input_delay"] = float(samples)
    if imp.measurement_delay and rate is not None:
        changes["measurement_delay"] = float(delay_samples(imp.measurement_delay, rate))
    elif imp.measurement_delay and imp.delay_model == "transport":
        changes["measurement_delay"] = 1.0  # T and y(0) are run-time inputs
    if imp.parameter_uncertainty:
        changes["parameter_uncertainty"] = 0.5
    if imp.gust_factor not in (0.0, 1.0):
        changes["gust_factor"] = 2.0
    return dataclasses.replace(imp, **changes)


def gains_are_run_time_inputs(scenario: Scenario) -> bool:
    """True when K, beta, Lambda, the boundary-layer width and R^-1 are run-time inputs p of
    the generated code, not part of it: the loop with imperfections or a sampled controller
    (its code keeps the blocks' numeric parameters as inputs) with a robust controller of
    fixed gains (``robust_optimal`` or ``robust``, no self-tuning)."""
    controller = scenario.controller
    return (
        needs_wiring(scenario)
        and controller.kind in ("robust_optimal", "robust")
        and controller.self_tuning is None
    )


def structure_key(scenario: Scenario):
    """What decides the generated code: every Scenario field but :data:`RUN_TIME_FIELDS`
    (x(0), final time, simulator settings, divergence bound, ...) and the run-time
    magnitudes of :func:`structural_imperfections` (the sample rate too: only whether the
    controller is discrete) and, when :func:`gains_are_run_time_inputs`, the gains and
    weights. x(0) is part of it with a Pade measurement delay (its initial state is the
    steady state of y(0) = C x(0), written into the block's default state; a sampled
    delay's buffer of y(0) and a transport delay's y(0) are set per run)."""
    if scenario.plant.is_6dof:  # its code keeps every magnitude but the gains as a constant
        return _sixdof_key(scenario)
    imperfections = scenario.imperfections
    gains_are_inputs = gains_are_run_time_inputs(scenario)
    key = []
    for f in dataclasses.fields(scenario):
        if f.name in RUN_TIME_FIELDS:
            continue
        value = getattr(scenario, f.name)
        if f.name == "imperfections":
            value = structural_imperfections(scenario)
        elif f.name == "controller":
            if value.sample_rate is not None:
                value = dataclasses.replace(value, sample_rate=1.0)
            if gains_are_inputs:
                value = dataclasses.replace(
                    value, K=(), beta=(), Lambda=(), boundary_layer_width=1.0
                )
        elif f.name == "weights" and gains_are_inputs:
            value = None  # R^-1 is a run-time input; Q enters only the metrics
        key.append((f.name, value))
    pade = imperfections.delay_model == "pade"
    if imperfections.measurement_delay and scenario.controller.sample_rate is None and pade:
        key.append(("initial_state", scenario.initial_state))
    return tuple(key)


def _sixdof_key(scenario: Scenario) -> tuple:
    """The 6-DOF loop's structure: every field but the run settings and, for a robust
    controller of fixed gains, K, beta, Lambda, the boundary-layer width and R (its code
    reads them as inputs p, :func:`~drake_osprey.engine.sixdof_source.controller_parameters`)."""
    controller = scenario.controller
    gains_are_inputs = controller.kind in ("robust_optimal", "robust")
    gains_are_inputs = gains_are_inputs and controller.self_tuning is None
    key = []
    for f in dataclasses.fields(scenario):
        if f.name in RUN_TIME_FIELDS:
            continue
        value = getattr(scenario, f.name)
        if f.name == "controller" and gains_are_inputs:
            value = dataclasses.replace(value, K=(), beta=(), Lambda=(), boundary_layer_width=1.0)
        elif f.name == "weights" and gains_are_inputs:
            value = None
        key.append((f.name, value))
    return tuple(key)


_SOURCES: dict = {}
_SCENARIOS: list = []  # one scenario per loaded structure


def loaded_structures() -> list:
    """A scenario of every structure whose compiled code this process has loaded."""
    return list(_SCENARIOS)


def compiled_loop(scenario: Scenario):
    """The :class:`~drake_osprey.engine.cache.CompiledLoop` of ``scenario``'s structure
    (generated once per process and structure, compiled once per machine): the loop with
    imperfections when the scenario :func:`~drake_osprey.loop.imperfect.needs_wiring`."""
    key = structure_key(scenario)
    try:
        hash(key)
    except TypeError:
        key = scenario.replace(initial_state=tuple(0.0 for _ in scenario.initial_state))
        key = key.to_yaml()
    if key not in _SOURCES:
        try:
            if scenario.plant.is_6dof:
                source = sixdof_loop_source(scenario)
            elif needs_wiring(scenario):
                source = imperfect_loop_source(scenario)
            else:
                source = loop_source(scenario)
            _SOURCES[key] = load(source)
            _SCENARIOS.append(scenario)
            loaded = _SOURCES[key]
            remember(key, loaded.path.stem, loaded.path.parent)
        except Untranslatable as err:
            raise EngineUnsupported(f"not expressible: {err}") from None
    return _SOURCES[key]
