"""The reference of every scenario field: its dotted path, type, unit, default and meaning.

The paths and types are read from the schema (the frozen dataclasses of
:class:`~drake_osprey.scenario.Scenario`, recursively, and Drake's ``SimulatorConfig``
fields that a scenario keeps), the defaults from the shipped paper scenario; only the unit
and a few words of meaning are written here, in :data:`FIELD_UNITS`, one entry per field
(``tests/test_field_reference.py`` fails when a field has none or an entry has no field).
The user guide's scenario page is this table (``docs/conf.py`` inserts it).
"""

from __future__ import annotations

import dataclasses
import sys
import typing
from typing import NamedTuple

__all__ = ["FIELD_UNITS", "FieldInfo", "field_reference_markdown", "scenario_fields"]

#: dotted path ([i]: any item of a list) -> (unit, meaning)
FIELD_UNITS: dict[str, tuple[str, str]] = {
    "model.A": ("state units/s per state unit", "A of eq. (1), n x n"),
    "model.B": ("state units/s per input unit", "B of eq. (1), n x m"),
    "model.C": ("output units per state unit", "C of eq. (2), m x n"),
    "model.disturbance_terms[i].row": ("index", "the row of xdot the term of eq. (50) adds to"),
    "model.disturbance_terms[i].state_index": ("index", "the state whose sine it is"),
    "model.disturbance_terms[i].coefficient": ("state units/s", "its amplitude"),
    "model.state_names": ("-", "names of x's entries (CSV columns, messages)"),
    "model.input_names": ("-", "names of u's entries"),
    "model.output_names": ("-", "names of y's entries"),
    "model.output_units": ("-", "the unit of each output, for figures"),
    "gust.design_gust_velocity": ("m/s", "U_ds of eq. (51)"),
    "gust.gust_length": ("m", "H of eq. (51)"),
    "gust.entry_velocity": ("m/s", "V0 of eq. (51)"),
    "gust.direction": ("state units/s per m/s", "the n-vector g multiplies"),
    "gust.velocity_index": ("index", "the state that is the forward velocity v"),
    "gust.onset_time": ("s", "t1, when the gust starts"),
    "gust.distance_rate": ("-", "what d_g integrates: velocity_state or airspeed"),
    "gust.enabled": ("-", "false: no gust"),
    "reference_model.A_m": ("1/s", "A_m of eq. (3), Hurwitz"),
    "reference_model.B_m": ("state units/s per input unit", "B_m of eq. (3)"),
    "reference_model.initial_state": ("state units", "x_m(0)"),
    "reference_command.channels[i][j].start": ("s", "a segment of eq. (53) starts"),
    "reference_command.channels[i][j].end": ("s", "and ends (.inf: never)"),
    "reference_command.channels[i][j].offset": ("input units", "its constant part"),
    "reference_command.channels[i][j].amplitude": ("input units", "its sinusoid's amplitude"),
    "reference_command.channels[i][j].frequency": ("rad/s", "its sinusoid's frequency"),
    "reference_command.channels[i][j].phase": ("rad", "its sinusoid's phase"),
    "controller.K": ("input units per output unit", "K of eq. (23), positive diagonal"),
    "controller.beta": ("input units/s", "beta of eq. (24), positive diagonal"),
    "controller.Lambda": ("1/s", "Lambda of eq. (24), positive diagonal"),
    "controller.kind": ("-", "robust_optimal, robust, analytic, lqr or self_tuning"),
    "controller.sign": ("-", "Sgn of eq. (24): boundary_layer (tanh) or exact"),
    "controller.boundary_layer_width": ("output units", "eps of tanh(e / eps)"),
    "controller.sample_rate": ("Hz", "null: continuous; else a sampled controller"),
    "controller.self_tuning.gamma_K": ("1/(s (units of e)^2)", "K's adaptation rate"),
    "controller.self_tuning.gamma_beta": ("1/(s unit of e)", "beta's adaptation rate"),
    "controller.self_tuning.gamma_Lambda": ("1/(s (units of e)^2)", "0: Lambda fixed"),
    "controller.self_tuning.dead_zone": ("output units", "no adaptation for |e_i| below"),
    "controller.self_tuning.sigma": ("1/s", "leakage to the lower bound; 0: none"),
    "controller.self_tuning.K_bounds": ("as K", "the projection's (lower, upper)"),
    "controller.self_tuning.beta_bounds": ("as beta", "the projection's (lower, upper)"),
    "controller.self_tuning.Lambda_bounds": ("1/s", "the projection's (lower, upper)"),
    "controller.self_tuning.adapt": ("-", "false: gains frozen at the initial ones"),
    "controller.self_tuning.convergence_window": ("s", "self-tune's convergence window"),
    "controller.self_tuning.convergence_tolerance": ("1/s", "max |g_dot| / g to converge"),
    "weights.Q": ("-", "Q of eq. (11)-(12), symmetric positive definite"),
    "weights.R": ("-", "R of eq. (11)-(12), symmetric positive definite"),
    "initial_state": ("state units", "x(0)"),
    "final_time": ("s", "the run's end, and J's horizon"),
    "metrics.steady_state_window": ("s", "null: the last quarter of the run, at most 5 s"),
    "metrics.J_input": ("-", "J of eq. (12) with u_bar (eq. 19) or u"),
    "simulator.integration_scheme": ("-", "Drake's integrator (runge_kutta3, ...)"),
    "simulator.max_step_size": ("s", "the largest step"),
    "simulator.accuracy": ("dimensionless", "the error control's target"),
    "simulator.use_error_control": ("-", "false: fixed steps of max_step_size"),
    "simulator.start_time": ("s", "t at the start"),
    "simulator.target_realtime_rate": ("dimensionless", "0: as fast as possible"),
    "simulator.publish_every_time_step": ("-", "Drake's publish on every step"),
    "divergence_bound": ("state units", "a run stops when a state exceeds this"),
    "seed": ("-", "the run's random seed"),
    "minimum_step_size": ("s", "0: derived; smaller steps fail the run"),
    "wall_clock_limit": ("s", "a run that takes longer stops (failed)"),
    "max_logged_steps": ("-", "a run that logs more steps stops (failed)"),
    "imperfections.measurement_delay": ("s", "delay of y before the controller"),
    "imperfections.input_delay": ("s", "delay of u before the plant"),
    "imperfections.delay_model": ("-", "continuous delays: transport (true) or pade"),
    "imperfections.noise_std": ("output units", "per output; empty: no noise"),
    "imperfections.noise_rate": ("Hz", "new noise samples per second (held)"),
    "imperfections.noise_seed": ("-", "the noise's seed"),
    "imperfections.saturation": ("input units", "per input, |u_i| limit; empty: none"),
    "imperfections.rate_limit": ("input units/s", "per input; empty: none"),
    "imperfections.actuator_time_constant": ("s", "tau of the actuator lag; 0: none"),
    "imperfections.rate_limit_time_constant": ("s", "tau used with a rate limit and tau 0"),
    "imperfections.parameter_uncertainty": ("dimensionless", "p: A, B entries times U[1-p, 1+p]"),
    "imperfections.parameter_seed": ("-", "the draw's seed"),
    "imperfections.gust_factor": ("dimensionless", "U_ds multiplied by this"),
    "plant.kind": ("-", "linear (eq. 1-2) or fixed_wing_6dof (the nonlinear aircraft)"),
    "plant.aircraft": ("-", "the 6-DOF aircraft's parameter file; empty: Aerosonde"),
    "plant.airspeed": ("m/s", "the 6-DOF trim's airspeed"),
    "plant.altitude": ("m", "the 6-DOF trim's altitude (Dryden's scales)"),
    "plant.steady_wind": ("m/s", "steady wind (north, east, down)"),
    "plant.gust_direction": ("-", "the 1-cos gust's direction in body axes"),
    "plant.turbulence": ("-", "Dryden: none, light, moderate or severe"),
    "plant.turbulence_seed": ("-", "the turbulence's seed"),
    "plant.turbulence_sample_period": ("s", "the turbulence's white noise is held this long"),
    "plant.actuator_limits": ("-", "the aircraft's deflection and rate limits"),
    "plant.actuator_time_constant": ("s", "tau of the 6-DOF actuators"),
    "plant.trim_feedforward": ("-", "add the trim inputs to u (false: integral action)"),
    "lqr.state_weight": ("-", "the LQR baseline's Q on x"),
    "lqr.integral_weight": ("-", "its Q on int e"),
    "lqr.input_weight": ("-", "its R"),
}


class FieldInfo(NamedTuple):
    """One scenario field: ``path`` (dotted, ``[i]`` for any item), ``type`` (as the schema
    annotates it), ``unit``, ``default`` (the paper scenario's value, short), ``meaning``."""

    path: str
    type: str
    unit: str
    default: str
    meaning: str


def _hints(cls) -> dict:
    return typing.get_type_hints(cls, vars(sys.modules[cls.__module__]))


def _leaves(cls, prefix: str):
    """(path, type text, dataclass path of getattr names) of every leaf field of ``cls``."""
    hints = _hints(cls)
    for f in dataclasses.fields(cls):
        if f.name.startswith("_"):
            continue
        hint, path = hints[f.name], f"{prefix}{f.name}"
        inner = [a for a in typing.get_args(hint) if dataclasses.is_dataclass(a)]
        if dataclasses.is_dataclass(hint):
            yield from _leaves(hint, path + ".")
        elif f.name == "simulator":
            from pydrake.systems.analysis import SimulatorConfig

            from drake_osprey.scenario.simulator import SIMULATOR_CONFIG_FIELDS

            for name in SIMULATOR_CONFIG_FIELDS:
                yield f"{path}.{name}", type(getattr(SimulatorConfig(), name)).__name__
        elif inner and typing.get_origin(hint) is tuple:
            yield from _leaves(inner[0], path + "[i].")
        elif inner:  # an optional part (None: off)
            yield from _leaves(inner[0], path + ".")
        elif f.name == "channels":  # tuple[tuple[Segment, ...], ...]
            from drake_osprey.scenario.reference import Segment

            yield from _leaves(Segment, path + "[i][j].")
        else:
            yield path, str(f.type)


def _value(scenario, path: str):
    """The scenario's value at ``path`` (the first item for ``[i]``; None when an optional
    part is off)."""
    value = scenario
    for part in path.replace("[i]", ".0").replace("[j]", ".0").split("."):
        if value is None:
            return None
        value = value[int(part)] if part.isdigit() else getattr(value, part)
    return value


def _short(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, tuple) and value and isinstance(value[0], tuple):
        return f"{len(value)} x {len(value[0])} matrix"
    if isinstance(value, tuple) and len(value) > 4:
        return f"{len(value)} entries"
    text = str(value.name if hasattr(value, "name") else value)
    return text if len(text) <= 40 else text[:37] + "..."


def scenario_fields() -> list[FieldInfo]:
    """Every leaf field of the scenario schema with its unit, meaning and the paper
    scenario's value; KeyError naming a field that :data:`FIELD_UNITS` lacks."""
    from drake_osprey.scenario.schema import Scenario, paper_scenario
    from drake_osprey.scenario.tuning import SelfTuningParameters

    paper = paper_scenario()
    # optional parts the paper leaves off (null): their fields' defaults when set
    optional = {"controller.self_tuning.": SelfTuningParameters()}
    rows = []
    for path, type_text in _leaves(Scenario, ""):
        unit, meaning = FIELD_UNITS[path]
        part = next((p for p in optional if path.startswith(p)), None)
        if part is None:
            default = _short(_value(paper, path))
        else:
            default = _short(_value(optional[part], path[len(part) :]))
        rows.append(FieldInfo(path, type_text, unit, default, meaning))
    return rows


def field_reference_markdown() -> str:
    """:func:`scenario_fields` as a Markdown table (path, type, unit, paper default,
    meaning)."""
    lines = ["| field | type | unit | default (paper) | meaning |", "|---|---|---|---|---|"]
    for row in scenario_fields():
        cells = [f"`{row.path}`", f"`{row.type}`", row.unit, f"`{row.default}`", row.meaning]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"
