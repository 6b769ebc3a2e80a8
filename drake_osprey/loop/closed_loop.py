"""The paper's closed loop, added to anyone's ``DiagramBuilder``: :func:`add_closed_loop`.

One function for every backend (:data:`~drake_osprey.loop.backends.BACKENDS`), one handle
type (:class:`ClosedLoop`) with the same accessors whatever the backend:

- every signal of :data:`SIGNALS` as an output port (``loop.get_output_port("control")``
  or ``loop.get_control_output_port()``);
- the connections of :data:`CONNECTIONS` that the caller left open (``connect=``) as input
  ports, so a zero-order hold, a delay, a filter, noise or saturation goes between two
  blocks without ``Disconnect`` (``loop.get_input_port("control")``, the plant's u);
- for ``python`` the blocks themselves (``loop.plant``, ``loop.controller``, ...); for
  ``fused`` (one C++ system) the ports stand for them and ``loop.system`` is the Diagram.

A default context is right on every backend: x(0) and x_m(0) are the scenario's. With
``initial_state_distribution`` x(0) is drawn by Drake's own random machinery (a
``RandomSource`` that ``SetRandomContext`` samples), so ``MonteCarloSimulation`` works.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import AffineSystem, MatrixGain, PassThrough, RandomSource

from drake_osprey.loop.backends import DEFAULT_BACKEND, check_backend
from drake_osprey.scenario import Scenario
from drake_osprey.systems.analytic_controller import AnalyticOptimalController
from drake_osprey.systems.gust import DiscreteGust
from drake_osprey.systems.layout import (
    controller_layout,
    gust_layout,
    plant_layout,
    reference_model_layout,
)
from drake_osprey.systems.plant import AircraftPlant
from drake_osprey.systems.reference_command import ReferenceCommand
from drake_osprey.systems.reference_model import ReferenceModel
from drake_osprey.systems.robust_controller import RobustOptimalController
from drake_osprey.systems.witnesses import InitialValueLatch

__all__ = [
    "CONNECTIONS",
    "SIGNALS",
    "ClosedLoop",
    "InitialStateDistribution",
    "add_closed_loop",
    "build_closed_loop",
]

#: signal name -> (source block, its output port); "control" is the applied controller's u
SIGNALS = {
    "control": ("controller", "control"),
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

#: connection name -> (source signal, [(consumer block, its input port), ...])
CONNECTIONS = {
    "control": ("control", [("plant", "control")]),
    "output_feedback": ("output", [("controller", "output")]),
    "reference_output": ("reference_output", [("controller", "reference_output")]),
    "reference_command": (
        "reference_command",
        [("reference_model", "reference_command"), ("analytic_controller", "reference_command")],
    ),
    "disturbance": (
        "disturbance",
        [("plant", "disturbance"), ("analytic_controller", "disturbance")],
    ),
}


@dataclass(frozen=True)
class InitialStateDistribution:
    """x(0) drawn per run around the scenario's x(0), by a ``RandomSource``.

    ``kind``: "uniform" on x(0) +- ``spread`` or "gaussian" with standard deviation
    ``spread`` (per state, in the state's units). ``SetRandomContext`` draws a new x(0).
    """

    spread: tuple[float, ...]
    kind: str = "uniform"

    def check(self, n: int) -> None:
        """Checks the distribution for a plant of ``n`` states (a known ``kind``; ``spread``
        n non-negative finite numbers, state units); ValueError naming the field otherwise.
        """
        if self.kind not in ("uniform", "gaussian"):
            raise ValueError(
                f"initial_state_distribution.kind: must be 'uniform' or 'gaussian', "
                f"got {self.kind!r}"
            )
        spread = np.asarray(self.spread, dtype=float)
        if spread.shape != (n,) or not np.all(np.isfinite(spread)) or np.any(spread < 0):
            raise ValueError(
                f"initial_state_distribution.spread: must be {n} non-negative finite "
                f"numbers, got {list(self.spread)}"
            )

    def affine(self, center):
        """(scale, offset) with x(0) = offset + scale * sample (RandomSource's sample)."""
        spread = np.asarray(self.spread, dtype=float)
        if self.kind == "uniform":  # sample in [0, 1)
            return 2.0 * spread, np.asarray(center) - spread
        return spread, np.asarray(center, dtype=float)


def _connections(connect) -> dict[str, bool]:
    """``connect`` (None, or a mapping connection name -> bool) as a full mapping."""
    if connect is None:
        return dict.fromkeys(CONNECTIONS, True)
    if not isinstance(connect, Mapping):
        raise ValueError(
            f"connect: must be a mapping of connection names to True/False, got {connect!r}"
        )
    unknown = sorted(set(connect) - set(CONNECTIONS))
    if unknown:
        raise ValueError(f"connect: unknown connections {unknown}; known: {list(CONNECTIONS)}")
    return {name: bool(connect.get(name, True)) for name in CONNECTIONS}


@dataclass
class ClosedLoop:
    """Handles to a closed loop added to a builder (see module docstring)."""

    scenario: Scenario
    backend: str
    connections: dict  # connection name -> connected (bool)
    outputs: dict  # signal name -> OutputPort (in the caller's builder)
    inputs: dict  # open connection name -> InputPort (in the caller's builder)
    blocks: dict = field(default_factory=dict)  # python: block name -> LeafSystem
    system: Diagram | None = None  # fused: the Diagram that stands for the blocks (lean: None)
    initial_state_distribution: InitialStateDistribution | None = None
    # backend internals: how to log, name the state and write initial conditions
    # [(OutputPort, {signal: slice} or derive(t, logged values, root_context) -> signals)]
    log_sources: list = field(default_factory=list)
    loggers: list = field(default_factory=list)
    fused: object = None  # drake_osprey.loop.fused.FusedInternals
    initial_error_latch: object = None  # holds e(0) when the controller reads it as input
    initial_state_latch: object = None

    # ------------------------------------------------------------------ blocks
    def __getattr__(self, name):
        blocks = self.__dict__.get("blocks", {})
        if name in blocks:
            return blocks[name]
        if name in BLOCK_NAMES:
            raise AttributeError(
                f"{name}: the {self.__dict__.get('backend')} backend has no separate "
                f"blocks; use loop.get_output_port(...) / loop.get_input_port(...)"
            )
        raise AttributeError(name)

    @property
    def lemma1(self):
        """Lemma 1's (S, D, U) of C B, as the controller uses it."""
        return self.scenario.lemma1

    # ------------------------------------------------------------------ ports
    def get_output_port(self, name: str):
        """The output port of signal ``name`` (:data:`SIGNALS`)."""
        try:
            return self.outputs[name]
        except KeyError:
            raise KeyError(f"unknown signal {name!r}; signals: {list(SIGNALS)}") from None

    def get_input_port(self, name: str):
        """The input port that an open connection ``name`` (:data:`CONNECTIONS`) left."""
        if name in self.inputs:
            return self.inputs[name]
        if name in CONNECTIONS:
            raise KeyError(
                f"connection {name!r} is connected inside the loop; pass "
                f"connect={{{name!r}: False}} to add_closed_loop to leave it open"
            )
        raise KeyError(f"unknown connection {name!r}; connections: {list(CONNECTIONS)}")

    def get_control_output_port(self):
        """u of the controller that drives the plant (eq. 23, or eq. 9 for analytic): m
        entries [input units; the paper states none]."""
        return self.get_output_port("control")

    def get_plant_output_port(self):
        """y = C x (eq. 2), the plant's measured output: m entries [output units: rad/s or
        m/s for the paper's model]."""
        return self.get_output_port("output")

    def get_state_output_port(self):
        """x, the plant's state of eq. (1): n entries [state units, ``model.state_names``]."""
        return self.get_output_port("state")

    def get_reference_output_port(self):
        """y_m = C x_m, the reference model's output of eq. (4): m entries [output units]."""
        return self.get_output_port("reference_output")

    def get_reference_command_output_port(self):
        """u_m(t), the reference command of eq. (53): m entries [input units of the
        reference model]."""
        return self.get_output_port("reference_command")

    def get_tracking_error_output_port(self):
        """e = y - y_m, the output tracking error: m entries [output units]."""
        return self.get_output_port("tracking_error")

    def get_w_hat_output_port(self):
        """w_hat, the controller's uncertainty estimate of eq. (24): m entries [input units,
        as D^-1 u: u = -D (w_hat + R^-1 e)]."""
        return self.get_output_port("w_hat")

    def get_plant_control_input_port(self):
        """The plant's u input (open when ``connect={"control": False}``): m entries [input
        units]."""
        return self.get_input_port("control")

    def get_controller_output_input_port(self):
        """The controller's y input (open when ``connect={"output_feedback": False}``): m
        entries [output units]."""
        return self.get_input_port("output_feedback")

    def get_reference_model_command_input_port(self):
        """The reference model's u_m input (``connect={"reference_command": False}``): m
        entries [input units of the reference model]."""
        return self.get_input_port("reference_command")

    # ------------------------------------------------------------------ state
    def set_initial_conditions(self, root_context, x0=None, x_m0=None) -> None:
        """Writes x(0) and x_m(0) (n entries each, state units; default: the scenario's)
        into ``root_context``.

        Not needed for a default context (it already holds them); refused when x(0) comes
        from ``initial_state_distribution``.
        """
        s = self.scenario
        if self.initial_state_distribution is not None and x0 is not None:
            raise ValueError("x0: this loop draws x(0) from its initial_state_distribution")
        x0 = s.initial_state_vector if x0 is None else np.asarray(x0, float)
        x_m0 = s.reference_model.initial_state_vector(s.model.n) if x_m0 is None else x_m0
        x_m0 = np.asarray(x_m0, dtype=float)
        if self.fused is not None:
            self.fused.set_initial_conditions(root_context, x0, x_m0, self)
            return
        if self.initial_state_distribution is None:
            self.plant.GetMyMutableContextFromRoot(root_context).SetContinuousState(x0)
        self.reference_model.GetMyMutableContextFromRoot(root_context).SetContinuousState(x_m0)

    def initial_error(self, root_context) -> np.ndarray:
        """e(0) = y(0) - y_m(0) as the controller holds it (after ``Initialize``): m entries
        [output units]."""
        latch = self.initial_error_latch
        if latch is not None:
            return latch.get_value(latch.GetMyContextFromRoot(root_context))
        controller = self.controller
        xc = controller.GetMyContextFromRoot(root_context).get_continuous_state_vector()
        return controller.state_layout.view(xc.CopyToVector()).initial_error.copy()

    def drawn_initial_state(self, root_context) -> np.ndarray:
        """x(0) as drawn for this run (only with ``initial_state_distribution``)."""
        if self.initial_state_latch is None:
            raise ValueError("initial_state_distribution: this loop has none")
        latch = self.initial_state_latch
        return latch.get_value(latch.GetMyContextFromRoot(root_context))

    def state_layouts(self) -> dict:
        """Block name -> StateLayout of the loop's blocks (named views)."""
        model = self.scenario.model
        return {
            "plant": plant_layout(model),
            "reference_model": reference_model_layout(model.n),
            "controller": self._controller_layout(),
            "gust": gust_layout(),
        }

    def _controller_layout(self):
        if self.scenario.controller.kind == "lqr":
            from drake_osprey.systems.lqr_controller import lqr_layout

            return lqr_layout(self.scenario.model.m)
        if self.scenario.controller.self_tuning is not None:
            from drake_osprey.systems.self_tuning_controller import self_tuning_layout

            return self_tuning_layout(self.scenario.model.m, self.initial_error_latch is None)
        return controller_layout(self.scenario.model.m, self.initial_error_latch is None)

    # ------------------------------------------------------------------ logging
    def add_loggers(self, builder: DiagramBuilder) -> None:
        """Adds loggers of every signal at the integrator's steps (before ``Build``), for
        :func:`~drake_osprey.loop.run.simulate_diagram`. A periodic logger would
        force extra steps."""
        from pydrake.systems.primitives import LogVectorOutput

        self.loggers = [(LogVectorOutput(port, builder), cuts) for port, cuts in self.log_sources]

    def collect(self, root_context) -> tuple[np.ndarray, dict]:
        """(t, {signal: time-major array}) from the loggers after a run."""
        if not self.loggers:
            raise RuntimeError("no loggers: call loop.add_loggers(builder) before Build")
        t, data = None, {}
        for logger, cuts in self.loggers:
            log = logger.FindLog(root_context)
            values = log.data().T
            if t is None:
                t = log.sample_times().copy()
            if callable(cuts):  # signals computed from the logged values after the run
                data.update(cuts(log.sample_times(), values, root_context))
                continue
            for signal, cut in cuts.items():
                data[signal] = values[:, cut].copy()
        return t, data


BLOCK_NAMES = (
    "plant",
    "gust",
    "velocity_selector",
    "reference_command",
    "reference_model",
    "controller",
    "analytic_controller",
)


def add_python_blocks(
    builder,
    scenario: Scenario,
    connections: dict,
    name=lambda s: s,
    initial_state_input=False,
    initial_error_input=False,
    design: Scenario | None = None,
):
    """The Python LeafSystems of the loop, wired in ``builder`` except the open
    connections. Returns (blocks, outputs, inputs, seen): each open connection gets a
    ``PassThrough`` whose input is the one port standing for all its consumers; ``seen``
    maps each connection to the output port its consumers read. ``design``: the scenario
    the controllers are designed on (D of Lemma 1, the LQR model); default ``scenario``."""
    model = scenario.model
    n = model.n
    factors = scenario.lemma1  # the true plant's, for the analytic (full-knowledge) controller
    design = scenario if design is None else design
    controller = RobustOptimalController
    if scenario.controller.self_tuning:  # its module is imported only for it
        from drake_osprey.systems.self_tuning_controller import SelfTuningController

        controller = SelfTuningController
    blocks = {
        "plant": AircraftPlant(model, scenario.initial_state_vector, initial_state_input),
        "reference_model": ReferenceModel(scenario.reference_model, model.C_matrix),
        "controller": controller(
            design.lemma1.D, scenario.controller, scenario.weights, initial_error_input
        ),
        "analytic_controller": AnalyticOptimalController(
            model, scenario.reference_model, scenario.weights, tuple(factors)
        ),
        "reference_command": ReferenceCommand(scenario.reference_command),
        "gust": DiscreteGust(scenario.gust, n),
    }
    selector = np.zeros((1, n))
    selector[0, scenario.gust.velocity_index] = 1.0
    blocks["velocity_selector"] = MatrixGain(selector)
    if scenario.controller.kind == "lqr":  # the model-based baseline (issue 11)
        from drake_osprey.systems.lqr_controller import LqrController, lqr_design

        gains = lqr_design(design.model, scenario.lqr)
        blocks["controller"] = LqrController(gains.K_x, gains.K_z, initial_error_input)
    blocks = {key: builder.AddNamedSystem(name(key), system) for key, system in blocks.items()}
    if scenario.controller.kind == "lqr":
        builder.Connect(
            blocks["plant"].GetOutputPort("state"), blocks["controller"].GetInputPort("state")
        )

    def out(block, port):
        return blocks[block].GetOutputPort(port)

    outputs = {signal: out(*source) for signal, source in SIGNALS.items()}
    if scenario.controller.kind == "analytic":
        outputs["control"] = out("analytic_controller", "optimal_control")
    builder.Connect(out("plant", "state"), blocks["velocity_selector"].get_input_port())
    builder.Connect(blocks["velocity_selector"].get_output_port(), blocks["gust"].get_input_port())
    builder.Connect(out("plant", "state"), blocks["analytic_controller"].GetInputPort("state"))
    builder.Connect(
        out("reference_model", "reference_state"),
        blocks["analytic_controller"].GetInputPort("reference_state"),
    )
    inputs, seen = {}, {}
    for connection, (signal, consumers) in CONNECTIONS.items():
        source = outputs[signal]
        if not connections[connection]:
            size = source.size()
            entry = builder.AddNamedSystem(name(f"{connection}_entry"), PassThrough(size))
            inputs[connection] = entry.get_input_port()
            source = entry.get_output_port()
        seen[connection] = source
        for block, port in consumers:
            builder.Connect(source, blocks[block].GetInputPort(port))
    return blocks, outputs, inputs, seen


def add_initial_state_source(builder, distribution, center, name):
    """RandomSource -> x(0) = offset + scale * sample (feedthrough). Returns its output."""
    kind = {"uniform": RandomDistribution.kUniform, "gaussian": RandomDistribution.kGaussian}
    n = len(center)
    # The sample is latched at Initialize, so later periodic draws are never read.
    source = builder.AddNamedSystem(
        name("initial_state_random_source"),
        RandomSource(kind[distribution.kind], n, math.inf),
    )
    scale, offset = distribution.affine(center)
    affine = builder.AddNamedSystem(
        name("initial_state_draw"),
        AffineSystem(D=np.diag(scale), y0=offset),
    )
    builder.Connect(source.get_output_port(), affine.get_input_port())
    return affine.get_output_port()


def add_closed_loop(
    builder: DiagramBuilder,
    scenario: Scenario,
    *,
    backend: str = DEFAULT_BACKEND,
    connect: Mapping[str, bool] | None = None,
    initial_state_distribution: InitialStateDistribution | None = None,
    design: Scenario | None = None,
    prefix: str = "",
    signal_ports: bool = True,
) -> ClosedLoop:
    """Adds the closed loop of eq. (1)-(4), (23)-(24), (51)-(53) to ``builder``.

    Wiring: reference command -> reference model; plant output y and reference output
    y_m -> robust controller -> u -> plant; plant velocity -> gust -> plant disturbance;
    the analytic controller (eq. 8, 9) reads x, x_m, u_m, d and drives the plant instead
    when ``scenario.controller.kind == "analytic"``. ``connect`` maps connection names
    (:data:`CONNECTIONS`) to False to leave them open. ``backend``: "fused" (default, one
    C++ system) or "python" (the LeafSystems). ``design``: the scenario the controllers are
    designed on (Lemma 1's D, the LQR model) when the plant differs from it (parametric
    uncertainty); default ``scenario``. ``signal_ports=False`` (``fused`` only, what
    :func:`~drake_osprey.loop.run.simulate` uses when nothing is wired in): the
    loop may omit its signal output ports, so that no signal is evaluated during a run
    (the loggers still give every signal, computed after the run); that lean loop adds its
    few systems to ``builder`` itself, without a Diagram of its own (``loop.system`` is
    None), because every level of nesting slowed the integrator. Simulate with a
    plain ``Simulator`` after :func:`~drake_osprey.loop.simulator.configure_simulator`.
    """
    check_backend(backend)
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario: must be a Scenario, got {type(scenario).__name__}")
    connections = _connections(connect)
    if initial_state_distribution is not None:
        initial_state_distribution.check(scenario.model.n)
    if backend == "fused":
        from drake_osprey.loop.fused import add_fused_loop

        return add_fused_loop(
            builder,
            scenario,
            connections,
            initial_state_distribution,
            design,
            prefix=prefix,
            lean=not signal_ports,
        )

    def name(base: str) -> str:
        return f"{prefix}{base}"

    random_x0 = initial_state_distribution is not None
    blocks, outputs, inputs, seen = add_python_blocks(
        builder, scenario, connections, name, random_x0, random_x0, design
    )
    latch = e0_latch = None
    if random_x0:
        # The plant copies the draw into x at Initialize (an unrestricted update, applied
        # first); a latch records the draw; e(0) is latched after it, from the new y.
        draw = add_initial_state_source(
            builder, initial_state_distribution, scenario.initial_state_vector, name
        )
        builder.Connect(draw, blocks["plant"].get_initial_state_input_port())
        latch = builder.AddNamedSystem(
            name("initial_state_latch"), InitialValueLatch(scenario.model.n, True)
        )
        builder.Connect(draw, latch.GetInputPort("plus"))
        e0_latch = builder.AddNamedSystem(
            name("initial_error_latch"), InitialValueLatch(scenario.model.m)
        )
        builder.Connect(seen["output_feedback"], e0_latch.GetInputPort("plus"))
        builder.Connect(seen["reference_output"], e0_latch.GetInputPort("minus"))
        builder.Connect(
            e0_latch.GetOutputPort("value"),
            blocks["controller"].get_initial_error_input_port(),
        )
    loop = ClosedLoop(
        scenario=scenario,
        backend=backend,
        connections=connections,
        outputs=outputs,
        inputs=inputs,
        blocks=blocks,
        initial_state_distribution=initial_state_distribution,
        log_sources=[(port, {signal: slice(None)}) for signal, port in outputs.items()],
        initial_state_latch=latch,
        initial_error_latch=e0_latch,
    )
    return loop


def build_closed_loop(
    scenario: Scenario,
    *,
    backend: str = DEFAULT_BACKEND,
    connect: Mapping[str, bool] | None = None,
    initial_state_distribution: InitialStateDistribution | None = None,
) -> tuple[Diagram, ClosedLoop]:
    """The closed loop as a Diagram named ``osprey_closed_loop`` exporting every signal of
    :data:`SIGNALS` as an output port and every open connection as an input port. The
    handle's ports are those of the subsystems inside; use the Diagram's own ports
    (same names) from outside."""
    builder = DiagramBuilder()
    loop = add_closed_loop(
        builder,
        scenario,
        backend=backend,
        connect=connect,
        initial_state_distribution=initial_state_distribution,
    )
    for signal in SIGNALS:
        builder.ExportOutput(loop.get_output_port(signal), signal)
    for connection, port in loop.inputs.items():
        builder.ExportInput(port, connection)
    diagram = builder.Build()
    diagram.set_name("osprey_closed_loop")
    return diagram, loop
