"""The closed loop's vocabulary and its handle: :data:`SIGNALS`, :data:`CONNECTIONS`,
:class:`ClosedLoop`.

One handle type (:class:`ClosedLoop`) with the same accessors whatever the backend
(:data:`~drake_osprey.loop.backends.BACKENDS`) and whatever the scenario's imperfections:

- every signal of :data:`SIGNALS` as an output port (``loop.get_output_port("control")``
  or ``loop.get_control_output_port()``); with imperfections, "control" is the u applied
  to the plant, "tracking_error" the true e = y - y_m and "w_hat" the driving controller's;
- the connections of :data:`CONNECTIONS` that the caller left open (``connect=``) as input
  ports, so a zero-order hold, a delay, a filter, noise or saturation goes between two
  blocks without ``Disconnect`` (``loop.get_input_port("control")``, the plant's u);
- for ``python`` the blocks themselves (``loop.plant``, ``loop.controller``, ...); for
  ``fused`` (one C++ system) the ports stand for them and ``loop.system`` is the Diagram;
  the imperfections' blocks by their names (``loop.blocks["input_delay"]``).

A default context is right on every backend: x(0) and x_m(0) are the scenario's. With
``initial_state_distribution`` x(0) is drawn by Drake's own random machinery (a
``RandomSource`` that ``SetRandomContext`` samples), so ``MonteCarloSimulation`` works.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.framework import Diagram, DiagramBuilder

from drake_osprey.scenario import Scenario
from drake_osprey.systems.controllers import controller_state_layout
from drake_osprey.systems.layout import gust_layout, plant_layout, reference_model_layout

__all__ = [
    "BLOCK_NAMES",
    "CONNECTIONS",
    "SIGNALS",
    "ClosedLoop",
    "InitialStateDistribution",
    "LoopInternals",
    "connection_flags",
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


def connection_flags(connect) -> dict[str, bool]:
    """``connect`` (None, or a mapping connection name -> bool) as a full mapping; a
    TypeError for another type or a value that is not True/False (``"no"`` is not False),
    a ValueError for an unknown name."""
    if connect is None:
        return dict.fromkeys(CONNECTIONS, True)
    if not isinstance(connect, Mapping):
        raise TypeError(
            f"connect: must be a mapping of connection names to True/False, got {connect!r}"
        )
    unknown = sorted(set(connect) - set(CONNECTIONS), key=str)
    if unknown:
        raise ValueError(f"connect: unknown connections {unknown}; known: {list(CONNECTIONS)}")
    for name, value in connect.items():
        if not isinstance(value, (bool, np.bool_)):
            raise TypeError(f"connect[{name!r}]: must be True or False, got {value!r}")
    return {name: bool(connect.get(name, True)) for name in CONNECTIONS}


#: the blocks of the loop (the ``python`` backend's, by these names)
BLOCK_NAMES = (
    "plant",
    "gust",
    "velocity_selector",
    "reference_command",
    "reference_model",
    "controller",
    "analytic_controller",
)


@dataclass
class LoopInternals:
    """What a backend keeps to log, name and initialize its loop (not the handle's API)."""

    outputs: dict  # signal name -> OutputPort (in the caller's builder)
    inputs: dict  # open connection name -> InputPort (in the caller's builder)
    #: [(OutputPort, {signal: slice} or derive(t, logged values, root_context) -> signals)];
    #: a later source of a signal wins
    log_sources: list = field(default_factory=list)
    loggers: list = field(default_factory=list)
    fused: object = None  # drake_osprey.loop.fused.FusedInternals
    initial_error_latch: object = None  # holds e(0) when the controller reads it as input
    initial_state_latch: object = None  # holds the drawn x(0)
    noise_sources: list = field(default_factory=list)  # RandomSources seeded per run
    imperfections: dict | None = None  # what the imperfect loop changed (loop_scenario)
    quadrature: object = None  # int s s^T dt of s = [e; u] (drake_osprey.loop.quadrature)
    quadrature_start: int = 0  # the quadrature system's first state that holds M
    quadrature_pairs: list | None = None  # the entries of M it holds (None: all)


@dataclass
class ClosedLoop:
    """Handles to a closed loop added to a builder (see module docstring).

    ``connections``: connection name -> connected (bool); ``blocks``: block name ->
    LeafSystem (the ``python`` backend's blocks and every imperfection's block);
    ``system``: the fused Diagram that stands for the blocks (None for ``python`` and for
    the lean fused loop, whose few systems are in the caller's builder)."""

    scenario: Scenario
    backend: str
    connections: dict
    internals: LoopInternals
    blocks: dict = field(default_factory=dict)
    system: Diagram | None = None
    initial_state_distribution: InitialStateDistribution | None = None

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

    @property
    def open_connections(self) -> tuple[str, ...]:
        """The connections left open, whose consumers' ports are input ports."""
        return tuple(self.internals.inputs)

    @property
    def imperfections(self) -> dict | None:
        """What the imperfect loop changed in the plant (``sign_pattern_changed``,
        ``gust_factor``), or None for the paper's loop."""
        return self.internals.imperfections

    # ------------------------------------------------------------------ ports
    def get_output_port(self, name: str):
        """The output port of signal ``name`` (:data:`SIGNALS`)."""
        try:
            return self.internals.outputs[name]
        except KeyError:
            raise KeyError(f"unknown signal {name!r}; signals: {list(SIGNALS)}") from None

    def get_input_port(self, name: str):
        """The input port that an open connection ``name`` (:data:`CONNECTIONS`) left."""
        if name in self.internals.inputs:
            return self.internals.inputs[name]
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
        s, internals = self.scenario, self.internals
        if self.initial_state_distribution is not None and x0 is not None:
            raise ValueError("x0: this loop draws x(0) from its initial_state_distribution")
        x0 = s.initial_state_vector if x0 is None else np.asarray(x0, float)
        x_m0 = s.reference_model.initial_state_vector(s.model.n) if x_m0 is None else x_m0
        x_m0 = np.asarray(x_m0, dtype=float)
        if internals.fused is not None:
            internals.fused.set_initial_conditions(root_context, x0, x_m0)
            return
        if self.initial_state_distribution is None:
            self.plant.GetMyMutableContextFromRoot(root_context).SetContinuousState(x0)
        self.reference_model.GetMyMutableContextFromRoot(root_context).SetContinuousState(x_m0)

    def initial_error(self, root_context) -> np.ndarray:
        """e(0) = y(0) - y_m(0) as the controller holds it (after ``Initialize``): m entries
        [output units]."""
        latch = self.internals.initial_error_latch
        if latch is not None:
            return latch.get_value(latch.GetMyContextFromRoot(root_context))
        controller = self.controller
        xc = controller.GetMyContextFromRoot(root_context).get_continuous_state_vector()
        return controller.state_layout.view(xc.CopyToVector()).initial_error.copy()

    def drawn_initial_state(self, root_context) -> np.ndarray:
        """x(0) as drawn for this run (only with ``initial_state_distribution``)."""
        latch = self.internals.initial_state_latch
        if latch is None:
            raise ValueError("initial_state_distribution: this loop has none")
        return latch.get_value(latch.GetMyContextFromRoot(root_context))

    def state_layouts(self) -> dict:
        """Block name -> StateLayout of the loop's blocks (named views)."""
        model = self.scenario.model
        reads_error = self.internals.initial_error_latch is not None  # e(0) from a latch
        return {
            "plant": plant_layout(model),
            "reference_model": reference_model_layout(model.n),
            "controller": controller_state_layout(self.scenario.controller, model.m, reads_error),
            "gust": gust_layout(),
        }

    # ------------------------------------------------------------------ logging
    def add_loggers(self, builder: DiagramBuilder) -> None:
        """Adds loggers of every signal at the integrator's steps (before ``Build``), for
        :func:`~drake_osprey.loop.run.simulate_diagram`. A periodic logger would force extra
        steps. When e and u are ports of the loop (every loop but the lean fused one, whose
        signals are computed after the run), it also adds their quadrature
        (:mod:`~drake_osprey.loop.quadrature`): the RMS, MSE and J then come from integrals the
        integrator carries (:meth:`moments`)."""
        from pydrake.systems.primitives import LogVectorOutput

        from drake_osprey.loop.quadrature import MOMENT_SIGNALS, add_moment_quadrature

        internals = self.internals
        internals.loggers = [
            (LogVectorOutput(port, builder), cuts) for port, cuts in internals.log_sources
        ]
        sources = self.signal_sources()
        for signal in MOMENT_SIGNALS:  # the fused loop's signal ports, when it has them
            if signal not in sources and signal in internals.outputs:
                sources[signal] = (internals.outputs[signal], slice(None))
        if internals.quadrature is None and all(signal in sources for signal in MOMENT_SIGNALS):
            error_source = sources[MOMENT_SIGNALS[0]][0].get_system().get_name()
            internals.quadrature = add_moment_quadrature(
                builder, sources, self.scenario.model.m, f"{error_source}_moment_quadrature"
            )

    def moments(self, root_context) -> np.ndarray | None:
        """int s s^T dt over the run so far (s = [e; u], 2m x 2m) from the quadrature
        states, or None when the loop has none."""
        from drake_osprey.loop.quadrature import moments

        q = self.internals
        if q.quadrature is None:
            return None
        return moments(q.quadrature, root_context, q.quadrature_start, q.quadrature_pairs)

    def collect(self, root_context) -> tuple[np.ndarray, dict]:
        """(t, {signal: time-major array}) from the loggers after a run."""
        if not self.internals.loggers:
            raise RuntimeError("no loggers: call loop.add_loggers(builder) before Build")
        t, data = None, {}
        for logger, cuts in self.internals.loggers:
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

    @property
    def has_loggers(self) -> bool:
        """True after :meth:`add_loggers`."""
        return bool(self.internals.loggers)

    def signal_sources(self) -> dict:
        """{signal: (OutputPort, slice)}: where each signal logged from a port is read (the
        port's entries ``slice``); signals computed after the run are not in it."""
        sources = {}
        for port, cuts in self.internals.log_sources:
            if not callable(cuts):
                sources.update({signal: (port, cut) for signal, cut in cuts.items()})
        return sources

    def seed_noise(self, root_context, seed: int | None = None) -> None:
        """Draws the sensor noise sources' state from ``RandomGenerator(seed)`` (default:
        ``imperfections.noise_seed``); what :func:`~drake_osprey.loop.simulator
        .configure_simulator` calls, so a plain ``Simulator`` runs the same noise."""
        sources = self.internals.noise_sources
        if not sources:
            return
        seed = self.scenario.imperfections.noise_seed if seed is None else seed
        generator = RandomGenerator(int(seed))
        for source in sources:
            source.SetRandomContext(source.GetMyMutableContextFromRoot(root_context), generator)
