"""One run of a scenario: :func:`simulate`, the one place that chooses the engine.

Two engines compute the same closed loop (the Diagram that
:func:`~drake_osprey.loop.build.add_closed_loop` builds):

- ``drake``: the Diagram itself, run by a Drake ``Simulator`` with an error-controlled
  integrator and witness functions (:func:`drake_osprey.loop.run.simulate_on_drake`);
- ``compiled``: the same Diagram's symbolic form, generated as numba code and integrated by
  an adaptive Dormand-Prince 5(4) (:func:`drake_osprey.engine.run.simulate_compiled`).

:func:`engine_unsupported` says why a case must run on Drake; the study runner asks it too
(:mod:`drake_osprey.studies.engines`), so both choose the same way.
"""

from __future__ import annotations

from drake_osprey.loop.backends import DEFAULT_BACKEND, check_backend
from drake_osprey.result import SimulationError, SimulationResult
from drake_osprey.scenario import Scenario, paper_scenario

__all__ = ["ENGINES", "SimulationError", "SimulationResult", "engine_unsupported", "simulate"]

#: the engines of :func:`simulate`
ENGINES = ("drake", "compiled")


def check_engine(engine: str) -> str:
    """``engine`` if it is one of :data:`ENGINES`, else a one-line ValueError."""
    if engine not in ENGINES:
        raise ValueError(f"engine: must be one of {', '.join(ENGINES)}, got {engine!r}")
    return engine


def engine_unsupported(scenario, *, connect=None, customize=None, distribution=None):
    """Why the compiled engine cannot run this case (one line), or None."""
    from drake_osprey.engine.run import unsupported_reason

    if connect is not None and not all(bool(v) for v in dict(connect).values()):
        return "open connections (connect=...) need the Drake diagram"
    if customize is not None:
        return "a customize callback adds Drake blocks"
    if distribution is not None:
        return "initial_state_distribution draws x(0) with Drake's RandomSource"
    return unsupported_reason(scenario)


def simulate(
    scenario: Scenario | None = None,
    *,
    backend: str = DEFAULT_BACKEND,
    final_time: float | None = None,
    connect=None,
    customize=None,
    initial_state_distribution=None,
    engine: str = "drake",
) -> SimulationResult:
    """Runs ``scenario`` (default: the paper's) to ``final_time`` [s] (default: the
    scenario's) and returns the logged signals.

    ``backend``: "fused" (default) or "python" (:data:`~drake_osprey.loop.backends.BACKENDS`),
    the same equations. ``connect`` and ``customize(builder, loop)``: leave connections
    open and wire your own blocks into them (e.g. a ``ZeroOrderHold`` between controller and
    plant). Raises TypeError (a wrong type) or ValueError for bad input before anything is
    built, and :class:`~drake_osprey.result.SimulationError` (with the partial result) for
    a run that diverges or whose integrator fails.

    ``engine``: "drake" (default) or "compiled" (:mod:`drake_osprey.engine`: the same closed
    loop generated from the blocks' symbolic form and compiled with numba; what it does not
    support runs on Drake with a one-line note on stderr).
    """
    if scenario is None:
        scenario = paper_scenario()
    elif not isinstance(scenario, Scenario):
        raise TypeError(
            f"scenario: must be a Scenario (e.g. drake_osprey.paper_scenario() or "
            f"load_scenario(path)), got {type(scenario).__name__}"
        )
    if connect is not None:
        from drake_osprey.loop.ports import connection_flags

        connection_flags(connect)  # TypeError/ValueError before anything is chosen
    if customize is not None and not callable(customize):
        raise TypeError(
            f"customize: must be a function customize(builder, loop) or None, got "
            f"{type(customize).__name__}"
        )
    if initial_state_distribution is not None:
        from drake_osprey.loop.build import check_loop_arguments

        check_loop_arguments(initial_state_distribution)
    if final_time is not None:
        scenario = scenario.replace(final_time=final_time)
    check_engine(engine)
    check_backend(backend)
    if scenario.plant.is_6dof:
        return _simulate_6dof(scenario, engine, connect, customize, initial_state_distribution)
    if engine == "compiled":
        from drake_osprey.engine.run import EngineUnsupported, note, simulate_compiled

        reason = engine_unsupported(
            scenario, connect=connect, customize=customize, distribution=initial_state_distribution
        )
        if reason is None:
            try:
                return simulate_compiled(scenario)
            except EngineUnsupported as err:
                reason = str(err)
        note(reason)
    from drake_osprey.loop.run import simulate_on_drake

    return simulate_on_drake(
        scenario,
        backend=backend,
        connect=connect,
        customize=customize,
        initial_state_distribution=initial_state_distribution,
    )


def _simulate_6dof(scenario, engine, connect, customize, distribution) -> SimulationResult:
    """The nonlinear 6-DOF aircraft's loop (``plant.kind: fixed_wing_6dof``), on Drake or
    the compiled engine (:mod:`drake_osprey.engine.sixdof_run`)."""
    if connect is not None or customize is not None or distribution is not None:
        raise ValueError(
            "plant.kind: the fixed_wing_6dof loop takes no connect, customize or "
            "initial_state_distribution (compose drake_osprey.loop.sixdof.add_sixdof_loop)"
        )
    if engine == "compiled":
        from drake_osprey.engine.run import EngineUnsupported, note

        reason = engine_unsupported(scenario)
        if reason is None:
            from drake_osprey.engine.sixdof_run import simulate_sixdof_compiled

            try:
                return simulate_sixdof_compiled(scenario)
            except EngineUnsupported as err:
                reason = str(err)
        note(reason)
    from drake_osprey.loop.sixdof_run import simulate_sixdof

    return simulate_sixdof(scenario)
