"""The paper's closed loop, added to anyone's ``DiagramBuilder``: :func:`add_closed_loop`.

The one builder of the loop: :func:`~drake_osprey.simulation.simulate` runs the Diagram it
builds, whatever the scenario, so a loop composed by hand is the loop the package runs.
"""

from __future__ import annotations

from collections.abc import Mapping

from pydrake.systems.framework import Diagram, DiagramBuilder

from drake_osprey.loop.backends import DEFAULT_BACKEND, check_backend
from drake_osprey.loop.ideal import add_ideal_loop
from drake_osprey.loop.imperfect import add_imperfect_loop, needs_wiring
from drake_osprey.loop.ports import (
    SIGNALS,
    ClosedLoop,
    InitialStateDistribution,
    connection_flags,
)
from drake_osprey.scenario import Scenario

__all__ = ["add_closed_loop", "build_closed_loop", "check_loop_arguments"]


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
    :func:`~drake_osprey.simulation.simulate` uses when nothing is wired in): the
    loop may omit its signal output ports, so that no signal is evaluated during a run
    (the loggers still give every signal, computed after the run); that lean loop adds its
    few systems to ``builder`` itself, without a Diagram of its own (``loop.system`` is
    None), because every level of nesting slows the integrator.

    A scenario with imperfections or a discrete-time controller (``controller.sample_rate``)
    gets the same loop as :func:`~drake_osprey.simulation.simulate` runs: noise, delays,
    saturation, rate limit, lag, the sampled controller, the perturbed plant and gust
    (:func:`~drake_osprey.loop.imperfect.add_imperfect_loop`); its ``control`` and
    ``output_feedback`` connections carry them and cannot be left open, and the controllers
    are designed on the scenario itself (``design`` must be None). Simulate with a plain
    ``Simulator`` after :func:`~drake_osprey.loop.simulator.configure_simulator` (which also
    seeds the sensor noise), or with :func:`~drake_osprey.loop.run.simulate_diagram`.
    """
    check_backend(backend)
    if not isinstance(builder, DiagramBuilder):
        raise TypeError(f"builder: must be a DiagramBuilder, got {type(builder).__name__}")
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: must be a Scenario, got {type(scenario).__name__}")
    check_loop_arguments(initial_state_distribution, design, prefix, signal_ports)
    connections = connection_flags(connect)
    if initial_state_distribution is not None:
        initial_state_distribution.check(scenario.model.n)
    if needs_wiring(scenario):
        if design is not None:
            raise ValueError(
                "design: a scenario with imperfections or a sample rate designs its "
                "controllers on itself (parameter_uncertainty perturbs the plant); leave "
                "design unset"
            )
        return add_imperfect_loop(
            builder,
            scenario,
            connections,
            backend=backend,
            initial_state_distribution=initial_state_distribution,
            prefix=prefix,
        )
    return add_ideal_loop(
        builder,
        scenario,
        connections,
        backend=backend,
        distribution=initial_state_distribution,
        design=design,
        prefix=prefix,
        lean=not signal_ports,
    )


def check_loop_arguments(
    initial_state_distribution=None, design=None, prefix: str = "", signal_ports: bool = True
) -> None:
    """A one-line TypeError naming the argument of :func:`add_closed_loop` (or of
    :func:`~drake_osprey.simulation.simulate`) whose value has the wrong type."""
    distribution = initial_state_distribution
    if distribution is not None and not isinstance(distribution, InitialStateDistribution):
        raise TypeError(
            "initial_state_distribution: must be an InitialStateDistribution or None, got "
            f"{type(distribution).__name__}"
        )
    if design is not None and not isinstance(design, Scenario):
        raise TypeError(f"design: must be a Scenario or None, got {type(design).__name__}")
    if not isinstance(prefix, str):
        raise TypeError(f"prefix: must be a string, got {type(prefix).__name__}")
    if not isinstance(signal_ports, bool):
        raise TypeError(f"signal_ports: must be True or False, got {signal_ports!r}")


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
    for connection in loop.open_connections:
        builder.ExportInput(loop.get_input_port(connection), connection)
    diagram = builder.Build()
    diagram.set_name("osprey_closed_loop")
    return diagram, loop
