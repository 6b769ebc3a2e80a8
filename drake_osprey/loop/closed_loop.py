"""The paper's closed loop as a Drake Diagram (plant, gust, reference, controllers).

:func:`add_closed_loop` adds every block to a caller's ``DiagramBuilder`` and returns the
handles, so another Drake project can wire it into its own diagram;
:func:`build_closed_loop` builds it as a Diagram with exported ports.

Two backends with identical ports and equations: ``"python"`` uses the Python LeafSystems
(scalar-convertible, for Linearize and symbolic introspection); ``"cpp"`` (the default
here) evaluates every block's equations in Drake's C++ (:mod:`drake_osprey.loop.compiled`),
keeping the witness functions in small Python blocks that run only per integrator step.
:func:`drake_osprey.loop.fused.fuse_closed_loop` goes one step further for simulation (the
default of :func:`drake_osprey.loop.simulate.simulate`): the whole loop as one C++ system.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import MatrixGain

from drake_osprey.lemma1 import sdu_factorize
from drake_osprey.loop.compiled import (
    compiled_analytic_controller,
    compiled_controller,
    compiled_gust,
    compiled_plant,
    compiled_reference_command,
    compiled_reference_model,
)
from drake_osprey.scenario import Scenario
from drake_osprey.systems.analytic_controller import AnalyticOptimalController
from drake_osprey.systems.gust import DiscreteGust
from drake_osprey.systems.plant import AircraftPlant
from drake_osprey.systems.reference_command import ReferenceCommand
from drake_osprey.systems.reference_model import ReferenceModel
from drake_osprey.systems.robust_controller import RobustOptimalController

__all__ = ["BACKENDS", "ClosedLoop", "EXPORTED_PORTS", "add_closed_loop", "build_closed_loop"]

BACKENDS = ("cpp", "python")

#: exported port name -> (subsystem attribute, port name on it)
EXPORTED_PORTS = {
    "control": ("applied_control", None),
    "output": ("plant", "output"),
    "state": ("plant", "state"),
    "reference_output": ("reference_model", "reference_output"),
    "reference_state": ("reference_model", "reference_state"),
    "reference_command": ("reference_command", "reference_command"),
    "disturbance": ("gust", "disturbance"),
    "tracking_error": ("controller", "tracking_error"),
    "w_hat": ("controller", "w_hat"),
    "w": ("analytic_controller", "w"),
    "optimal_control": ("analytic_controller", "optimal_control"),
}


@dataclass
class ClosedLoop:
    """Handles to the closed loop's subsystems (all added to one builder)."""

    scenario: Scenario
    backend: str
    plant: object
    gust: object
    velocity_selector: object
    reference_command: object
    reference_model: object
    controller: object
    analytic_controller: object
    S: np.ndarray
    D: np.ndarray
    U: np.ndarray

    @property
    def applied_control(self):
        """The system whose ``control``-type output drives the plant."""
        return (
            self.analytic_controller
            if self.scenario.controller.kind == "analytic"
            else self.controller
        )

    def port(self, name: str):
        """The output port behind an exported name of :data:`EXPORTED_PORTS`."""
        attr, port = EXPORTED_PORTS[name]
        if name == "control":
            system = self.applied_control
            port = "optimal_control" if system is self.analytic_controller else "control"
            return system.GetOutputPort(port)
        return getattr(self, attr).GetOutputPort(port)

    def set_initial_conditions(self, root_context, x0=None, x_m0=None) -> None:
        """Writes x(0) and x_m(0) of the scenario (or the given ones) into ``root_context``.

        Needed for the ``cpp`` backend (its C++ systems default to zero state); harmless for
        ``python``. The controller's e(0) is captured later by Simulator.Initialize().
        """
        s = self.scenario
        x0 = s.initial_state_vector if x0 is None else np.asarray(x0, float)
        x_m0 = s.reference_model.initial_state_vector(s.model.n) if x_m0 is None else x_m0
        _set_state(self.plant, root_context, x0)
        _set_state(self.reference_model, root_context, np.asarray(x_m0, float))


def _set_state(system, root_context, value) -> None:
    # A compiled block is a Diagram whose only continuous state is its C++ system's.
    system.GetMyMutableContextFromRoot(root_context).SetContinuousState(value)


def add_closed_loop(
    builder: DiagramBuilder, scenario: Scenario, *, backend: str = "cpp", prefix: str = ""
) -> ClosedLoop:
    """Adds the closed loop of eq. (1)-(4), (23)-(24), (51)-(53) to ``builder``.

    Wiring: reference command -> reference model; plant output y and reference output
    y_m -> robust controller -> control u -> plant; plant velocity -> gust -> plant
    disturbance; the analytic controller reads x, x_m, u_m, d (eq. 8) and drives the
    plant instead when ``scenario.controller.kind == "analytic"``.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend: must be one of {', '.join(BACKENDS)}, got {backend!r}")
    scenario.validate()
    model = scenario.model
    n = model.n
    S, D, U = sdu_factorize(model.C_matrix @ model.B_matrix)

    def name(base: str) -> str:
        return f"{prefix}{base}"

    if backend == "cpp":
        plant = compiled_plant(model, name("plant"))
        reference_model = compiled_reference_model(
            scenario.reference_model, model.C_matrix, name("reference_model")
        )
        controller = compiled_controller(
            D, scenario.controller, scenario.weights, name("controller")
        )
        analytic = compiled_analytic_controller(
            model, scenario.reference_model, scenario.weights, name("analytic_controller")
        )
        command = compiled_reference_command(scenario.reference_command, name("reference_command"))
        gust = compiled_gust(scenario.gust, n, name("gust"))
    else:
        plant = AircraftPlant(model, scenario.initial_state_vector)
        reference_model = ReferenceModel(scenario.reference_model, model.C_matrix)
        controller = RobustOptimalController(D, scenario.controller, scenario.weights)
        analytic = AnalyticOptimalController(model, scenario.reference_model, scenario.weights)
        command = ReferenceCommand(scenario.reference_command)
        gust = DiscreteGust(scenario.gust, n)

    plant = builder.AddNamedSystem(name("plant"), plant)
    reference_model = builder.AddNamedSystem(name("reference_model"), reference_model)
    controller = builder.AddNamedSystem(name("controller"), controller)
    analytic = builder.AddNamedSystem(name("analytic_controller"), analytic)
    reference_command = builder.AddNamedSystem(name("reference_command"), command)
    gust = builder.AddNamedSystem(name("gust"), gust)
    selector = np.zeros((1, n))
    selector[0, scenario.gust.velocity_index] = 1.0
    velocity = builder.AddNamedSystem(name("velocity_selector"), MatrixGain(selector))

    connect = builder.Connect
    connect(
        reference_command.GetOutputPort("reference_command"),
        reference_model.GetInputPort("reference_command"),
    )
    connect(plant.GetOutputPort("output"), controller.GetInputPort("output"))
    connect(
        reference_model.GetOutputPort("reference_output"),
        controller.GetInputPort("reference_output"),
    )
    connect(plant.GetOutputPort("state"), velocity.get_input_port())
    connect(velocity.get_output_port(), gust.GetInputPort("velocity"))
    connect(gust.GetOutputPort("disturbance"), plant.GetInputPort("disturbance"))
    connect(plant.GetOutputPort("state"), analytic.GetInputPort("state"))
    connect(
        reference_model.GetOutputPort("reference_state"), analytic.GetInputPort("reference_state")
    )
    connect(
        reference_command.GetOutputPort("reference_command"),
        analytic.GetInputPort("reference_command"),
    )
    connect(gust.GetOutputPort("disturbance"), analytic.GetInputPort("disturbance"))
    loop = ClosedLoop(
        scenario,
        backend,
        plant,
        gust,
        velocity,
        reference_command,
        reference_model,
        controller,
        analytic,
        S,
        D,
        U,
    )
    connect(loop.port("control"), plant.GetInputPort("control"))
    return loop


def build_closed_loop(scenario: Scenario, *, backend: str = "cpp") -> tuple[Diagram, ClosedLoop]:
    """The closed loop as a Diagram named ``osprey_closed_loop`` with every signal of
    :data:`EXPORTED_PORTS` exported as an output port."""
    builder = DiagramBuilder()
    loop = add_closed_loop(builder, scenario, backend=backend)
    for exported in EXPORTED_PORTS:
        builder.ExportOutput(loop.port(exported), exported)
    diagram = builder.Build()
    diagram.set_name("osprey_closed_loop")
    return diagram, loop
