"""The engine of each run of a study, and the first-run cross-check against Drake.

:func:`assign_engines` is what :func:`drake_osprey.studies.runner.run_study` calls before it
dispatches any run. With ``engine="auto"`` (the study default) the runs are grouped by
:func:`~drake_osprey.engine.structure.structure_key` (what decides the generated code); a group
runs on the compiled engine when it is supported and has enough runs to pay back the one-off
cost (:func:`drake_osprey.engine.costs.min_runs`: 5, 21 or 84 runs as the structure's code,
numba's cache or nothing is already on this machine; the runs of that structure this process
was given before count too: a study of several calls, as the robustness study's bisection
levels, is one sweep of a structure), or when its runs have at least
:data:`SAMPLE_EVENTS_TO_COMPILE` sample events between them (a discrete-time controller's
samples and sensor-noise samples are Python events on Drake), or when its code is already
loaded. A structure is everything but the run-time inputs: the magnitudes of a sweep are
parameters of one code. ``"compiled"`` uses the engine for every supported group, ``"drake"``
never. The first compiled run of every group is run on both engines, in this process, before
anything else (:func:`cross_check`): when RMS errors differ by more than ``RELATIVE_TOLERANCE``
(or ``ABSOLUTE_TOLERANCE``), that structure runs on Drake for the rest of the study, with one
warning line, and the mismatch is recorded (:func:`engine_mismatches`, which the study reports
read). The study's first checked run is compared over its whole final time; the first runs of
the other groups over their first ``LATER_CHECK_HORIZON`` seconds only (a Drake run of a
fast-sampled discrete controller is slow: checking every group in full would make the Drake
side of the checks cost more than the sweep). A structure is checked once per process: a study
made of several ``run_study`` calls (the robustness study's bisection levels) checks each
structure's first run, not every call's (the magnitudes are run-time inputs of the code, so a
sweep is one structure). The generated module is loaded here, so forked workers inherit it.
Whether a case can run on the engine at all is
:func:`drake_osprey.simulation.engine_unsupported`'s answer, the same as for a single run.
"""

from __future__ import annotations

from drake_osprey.engine.run import note
from drake_osprey.engine.structure import (
    EngineUnsupported,
    compiled_loop,
    loaded_structures,
    structure_key,
)
from drake_osprey.simulation import ENGINES, engine_unsupported
from drake_osprey.studies.progress import announce

__all__ = [
    "ABSOLUTE_TOLERANCE",
    "CHECK_ACCURACY",
    "RECHECK_ACCURACY",
    "INCONCLUSIVE_RMS",
    "MIN_RUNS_TO_COMPILE",
    "SAMPLE_EVENTS_TO_COMPILE",
    "RELATIVE_TOLERANCE",
    "STUDY_ENGINES",
    "EngineMismatch",
    "LATER_CHECK_HORIZON",
    "assign_engines",
    "check_scenario",
    "cross_check",
    "engine_mismatches",
    "mismatch_text",
    "record_mismatch",
    "forget_checks",
    "sample_events",
    "scenario_from_payload",
]

#: the engine choices of run_study: "auto" (module docstring) or one of the engines
STUDY_ENGINES = ("auto", *ENGINES)
#: the first-run cross-check: relative and absolute RMS tolerance per output
RELATIVE_TOLERANCE = 1e-3
ABSOLUTE_TOLERANCE = 1e-6
#: accuracy of both sides of a cross-check (when the scenario's is coarser): the check is of
#: the equations, not of the study's accuracy. Both sides' RMS are integrals their
#: error-controlled integrators carry (Drake: the quadrature states of
#: drake_osprey.loop.quadrature; the engine: its interpolants), so they converge to the same
#: value as the accuracy tightens; RELATIVE_TOLERANCE rests on the measured gap at this
#: accuracy (docs/delays/metrics.md, ``python -m benchmarks.metric_convergence``), which is
#: far below it. Near a stability boundary both engines' accuracy shows more in the RMS.
CHECK_ACCURACY = 1e-5
#: accuracy of the second comparison of a check that failed at CHECK_ACCURACY: on a
#: non-smooth loop (a rate limit's clipped derivative) an integrator's RMS at 1e-5 can be
#: 0.2% from its converged value while both engines agree within 0.01% at this accuracy
#: (the LQR rate-limit sweep's first run); the check costs a few seconds more only then
RECHECK_ACCURACY = 1e-7
#: a check whose runs both have an RMS error above this (output units: rad/s, m/s) on some
#: output is inconclusive and passes: such a run is unstable (far outside any tracking
#: specification), and differences at the integrators' accuracy grow exponentially there
INCONCLUSIVE_RMS = 1.0
#: ``auto``: fewest runs of one structure worth a compilation when the caller fixes it; by
#: default each structure's own count comes from what is cached on this machine
#: (:func:`drake_osprey.engine.costs.min_runs`: 5, 21 or 84 runs)
MIN_RUNS_TO_COMPILE = 20
#: ``auto``: fewest sample events (final_time x (f_s + noise rate), summed over a group's
#: runs) worth a compilation: on Drake every sample is a Python event, so many sampled
#: runs cost more than one compilation with its cross-check
#: (``python -m benchmarks.engine_imperfections`` measures both)
SAMPLE_EVENTS_TO_COMPILE = 10_000
#: horizon (s) of the cross-check of every group but the study's first (module docstring);
#: None: every check over the whole final time
LATER_CHECK_HORIZON = 2.0


class EngineMismatch(RuntimeError):
    """The compiled engine's first run disagrees with the Drake path."""


def _with_signal_ports(builder, loop) -> None:
    """Wires nothing in; asks for the loop with its signal ports, whose quadrature system
    integrates e e^T and u u^T on every loop (the check compares the compiled engine with
    the loop as a user's Diagram holds it)."""


def _rms_or_failure(scenario, engine):
    from drake_osprey.simulation import SimulationError, simulate

    lean = engine == "drake" and not scenario.plant.is_6dof  # the 6-DOF loop takes none
    customize = _with_signal_ports if lean else None
    try:
        return simulate(scenario, engine=engine, customize=customize).rms_error(), None
    except SimulationError as err:
        return None, str(err)


def cross_check(scenario, name: str = "first run", simulate_compiled=None) -> dict:
    """Runs ``scenario`` on both engines, both at accuracy ``CHECK_ACCURACY`` when the
    scenario's is coarser (the check is of the equations, not of the study's accuracy);
    raises :class:`EngineMismatch` when an output's RMS
    error differs by more than the tolerances (or one engine fails and the other not),
    also at ``RECHECK_ACCURACY`` (a gap that closes as both integrators tighten is theirs,
    not the equations'). Returns {output: (drake, compiled)}. ``simulate_compiled``
    replaces the engine (tests)."""
    error_control = scenario.simulator.use_error_control
    reference = scenario
    if error_control and scenario.simulator.accuracy > CHECK_ACCURACY:
        reference = scenario.with_simulator(accuracy=CHECK_ACCURACY)
    try:
        return _compare(reference, name, simulate_compiled)
    except EngineMismatch as first:
        if not (error_control and reference.simulator.accuracy > RECHECK_ACCURACY):
            raise
        tighter = reference.with_simulator(accuracy=RECHECK_ACCURACY)
        try:
            return _compare(tighter, name, simulate_compiled)
        except EngineMismatch as again:
            raise EngineMismatch(
                f"{again} at accuracy {RECHECK_ACCURACY:g} (at {reference.simulator.accuracy:g}: "
                f"{str(first).split(': ', 2)[-1]})"
            ) from None


def _compare(reference, name, simulate_compiled) -> dict:
    """One comparison of :func:`cross_check`, at ``reference``'s own accuracy."""
    from drake_osprey.result import SimulationError

    drake, drake_failure = _rms_or_failure(reference, "drake")
    if simulate_compiled is None:
        compiled, compiled_failure = _rms_or_failure(reference, "compiled")
    else:
        try:
            compiled, compiled_failure = simulate_compiled(reference).rms_error(), None
        except SimulationError as err:
            compiled, compiled_failure = None, str(err)
    if drake_failure or compiled_failure:
        if drake_failure and compiled_failure:
            return {}
        raise EngineMismatch(
            f"engine: the compiled engine's {name} disagrees with Drake: "
            f"drake {'failed: ' + drake_failure if drake_failure else 'ran'}, compiled "
            f"{'failed: ' + compiled_failure if compiled_failure else 'ran'}"
        )
    worst = [max(v for v in rms.values() if v is not None) for rms in (drake, compiled)]
    if min(worst) > INCONCLUSIVE_RMS:
        return {}  # both far outside any specification: unstable, not comparable
    pairs = {}
    for output, a in drake.items():
        b = compiled[output]
        pairs[output] = (a, b)
        if a is None or b is None:
            continue
        if abs(a - b) > max(RELATIVE_TOLERANCE * abs(a), ABSOLUTE_TOLERANCE):
            raise EngineMismatch(
                f"engine: the compiled engine's {name} differs from Drake in the RMS error of "
                f"{output}: {b:.9g} vs {a:.9g} ({100 * abs(a - b) / max(abs(a), 1e-300):.3g}%"
                f" > {100 * RELATIVE_TOLERANCE:g}% and > {ABSOLUTE_TOLERANCE:g})"
            )
    return pairs


def cross_check_task(scenario, name: str) -> str | None:
    """Worker entry point of a deferred cross-check of ``scenario``: None when the engines
    agree on it, else the :class:`EngineMismatch` message."""
    try:
        cross_check(scenario, name)
    except EngineMismatch as err:
        return str(err)
    return None


#: structures (structure_key) whose first run this process has cross-checked (or scheduled)
_CHECKED: set = set()
#: structures whose cross-check failed: they run on Drake for the rest of the process's study
_MISMATCHED: set = set()
#: structure key -> the runs of it this process's studies were given (the engine choice)
_RUNS_SEEN: dict = {}
#: the failed cross-checks of this process, in order: {"run": name, "message": text}
_MISMATCHES: list = []


def forget_checks() -> None:
    """Forgets every cross-check of this process, its mismatches and the runs it counted:
    the next study checks and counts again."""
    _CHECKED.clear()
    _RUNS_SEEN.clear()
    _MISMATCHED.clear()
    _MISMATCHES.clear()


def record_mismatch(key, run: str, message: str) -> None:
    """Records a failed cross-check of structure ``key`` (first run ``run``) and writes one
    warning line: the structure runs on Drake from now on."""
    import sys

    _MISMATCHED.add(key)
    _MISMATCHES.append({"run": run, "message": message})
    print(
        f"warning: {message}; this structure runs on Drake for the rest of the study",
        file=sys.stderr,
    )


def mismatch_text() -> str:
    """ "; the engine's cross-check failed for k structures, run on Drake: <message>" or ""
    (:func:`engine_mismatches`)."""
    mismatches = engine_mismatches()
    if not mismatches:
        return ""
    return (
        f"; the compiled engine's cross-check failed for {len(mismatches)} structure(s), "
        f"which ran on Drake from then on ({mismatches[0]['message']})"
    )


def engine_mismatches() -> list:
    """The failed cross-checks of this process (since :func:`forget_checks`), oldest first:
    [{"run": first run's name, "message": the mismatch}], for the study reports."""
    return [dict(item) for item in _MISMATCHES]


def assign_engines(
    payloads,
    scenarios,
    engine: str = "auto",
    *,
    min_runs: int | None = None,
    defer_checks: bool = False,
    later_check_horizon: float | None = LATER_CHECK_HORIZON,
) -> list:
    """Sets ``payload["engine"]`` for every run (see module docstring) and cross-checks the
    first compiled run of every group (a group whose check fails stays on Drake,
    :func:`record_mismatch`). With ``defer_checks`` the checks are not run but returned as
    [(checked Scenario, name, structure key, names of the group's runs)] for
    :func:`cross_check_task`: the caller runs them next to the compiled runs, publishes no
    compiled record before they pass, and re-runs a failed check's group on Drake.
    ``later_check_horizon`` (s): the horizon of every check after the first."""
    checks = []
    if engine not in STUDY_ENGINES:
        raise ValueError(f"engine: must be one of {', '.join(STUDY_ENGINES)}, got {engine!r}")
    groups: dict = {}
    for payload, scenario in zip(payloads, scenarios):
        payload["engine"] = "drake"
        if engine == "drake":
            continue
        key = structure_key(scenario)
        try:
            hash(key)
        except TypeError:
            key = id(scenario)
        groups.setdefault(key, []).append((payload, scenario))
    for key, members in groups.items():
        payload, scenario = members[0]
        runs = _RUNS_SEEN.get(key, 0) + len(members)  # this call's and the earlier calls'
        _RUNS_SEEN[key] = runs
        if key in _MISMATCHED:
            continue  # its check failed earlier in this study
        reason = engine_unsupported(scenario)
        if reason is not None:
            note(reason)
            continue
        structure = structure_key(scenario)  # the group key, unless that is id(scenario)
        loaded = any(structure_key(s) == structure for s in loaded_structures())
        if min_runs is None:
            from drake_osprey.engine.cache import cache_dir
            from drake_osprey.engine.costs import min_runs as measured_min_runs

            many = runs >= measured_min_runs(structure, cache_dir())
        else:
            many = runs >= min_runs
        events = sum(sample_events(s) for _, s in members)
        if engine == "auto" and not (many or events >= SAMPLE_EVENTS_TO_COMPILE or loaded):
            continue
        try:
            announce(f"compiling the engine for {len(members)} runs like {payload['name']}")
            compiled_loop(scenario)
        except EngineUnsupported as err:
            note(str(err))
            continue
        if key not in _CHECKED:  # a structure is checked once per process (module docstring)
            checked_scenario, what = scenario, f"first run {payload['name']!r}"
            if _CHECKED and later_check_horizon is not None:  # not the process's first
                checked_scenario = check_scenario(scenario, later_check_horizon)
                if checked_scenario is not scenario:
                    what += f" (its first {checked_scenario.final_time:g} s)"
            _CHECKED.add(key)
            if defer_checks:
                names = [member["name"] for member, _ in members]
                checks.append((checked_scenario, what, key, names))
            else:
                announce(f"checking the engine against Drake on the {what}")
                try:
                    cross_check(checked_scenario, what)
                except EngineMismatch as err:
                    record_mismatch(key, payload["name"], str(err))
                    continue
        for member, _ in members:
            member["engine"] = "compiled"
    return checks


def sample_events(scenario) -> float:
    """The discrete events of one run that are Python callbacks on Drake: final_time (s) x
    (controller.sample_rate + imperfections.noise_rate when there is noise) (Hz)."""
    rate = scenario.controller.sample_rate or 0.0
    if any(scenario.imperfections.noise_std):
        rate += scenario.imperfections.noise_rate
    return float(scenario.final_time) * rate


def check_scenario(scenario, horizon: float):
    """``scenario`` cut to its first ``horizon`` seconds (the steady-state window shrunk to
    fit), or ``scenario`` itself when it is no longer than that."""
    if scenario.final_time <= horizon:
        return scenario
    return scenario.shortened(horizon, min(scenario.steady_state_window, 0.5 * horizon))


def scenario_from_payload(payload: dict):
    """The run's Scenario: the payload's own (``scenario``: a Scenario pickles in a few
    kB and a tenth of a millisecond, where its YAML text costs tens of milliseconds each
    way) or, from a caller that sends text, its ``scenario_yaml``."""
    scenario = payload.get("scenario")
    if scenario is not None:
        return scenario
    from drake_osprey.scenario import load_scenario

    return load_scenario(data=payload["scenario_yaml"])
