"""Example: the controller on a different plant, the longitudinal subsystem alone.

The paper's model is block diagonal (eq. 48-49): x = [x_lon, x_lat] with x_lon =
[v, alpha, q, theta], u_lon = [elevator, thrust], y_lon = [q, v]. :func:`subsystem_scenario`
cuts any decoupled subsystem out of a scenario programmatically (A, B, C, the f1 terms of
eq. 50, the gust direction, the reference model, reference command channels, gains and
weights), checking that nothing it drops couples into what it keeps. The longitudinal
subsystem (n = 4, m = 2) gets its own Lemma 1 factorisation C_lon B_lon = S D U, and the
same robust optimal controller (only D, R, K, beta, Lambda) tracks its reference.

Run: ``python -m drake_osprey.examples.longitudinal``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from drake_osprey.loop.backends import DEFAULT_BACKEND
from drake_osprey.scenario import (
    AircraftModel,
    ControllerParameters,
    ReferenceModelParameters,
    ReferenceSchedule,
    Scenario,
    SinusoidalTerm,
    Weights,
    paper_scenario,
)
from drake_osprey.simulation import SimulationResult, simulate

__all__ = [
    "LONGITUDINAL",
    "Subsystem",
    "subsystem_scenario",
    "longitudinal_scenario",
    "run",
    "main",
]


@dataclass(frozen=True)
class Subsystem:
    """Indices of the kept states, inputs and outputs (into the full model's vectors)."""

    states: tuple[int, ...]
    inputs: tuple[int, ...]
    outputs: tuple[int, ...]


#: the longitudinal subsystem of eq. (48)-(50): [v, alpha, q, theta], [elevator, thrust],
#: [q, v]
LONGITUDINAL = Subsystem(states=(0, 1, 2, 3), inputs=(0, 1), outputs=(0, 1))


def _rows(matrix: np.ndarray) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(float(v) for v in row) for row in matrix)


def _check_decoupled(matrix: np.ndarray, rows, cols, path: str) -> None:
    """The dropped columns must not feed the kept rows."""
    dropped = [j for j in range(matrix.shape[1]) if j not in cols]
    if dropped and np.any(matrix[np.ix_(list(rows), dropped)] != 0):
        raise ValueError(f"{path}: the kept rows {list(rows)} depend on dropped columns {dropped}")


def subsystem_scenario(scenario: Scenario, sub: Subsystem) -> Scenario:
    """The scenario restricted to ``sub``; ValueError if the cut would drop a coupling."""
    model = scenario.model
    s, i, o = list(sub.states), list(sub.inputs), list(sub.outputs)
    if len(i) != len(o):
        raise ValueError(f"subsystem: needs as many inputs as outputs, got {len(i)}, {len(o)}")
    for name, index, size in (
        ("states", s, model.n),
        ("inputs", i, model.m),
        ("outputs", o, model.m),
    ):
        if not index or len(set(index)) != len(index) or not all(0 <= k < size for k in index):
            raise ValueError(f"subsystem.{name}: must be distinct indices in [0, {size})")
    A, B, C = model.A_matrix, model.B_matrix, model.C_matrix
    _check_decoupled(A, s, s, "model.A")
    _check_decoupled(B, s, i, "model.B")
    _check_decoupled(C, o, s, "model.C")
    terms = []
    for k, term in enumerate(model.disturbance_terms):
        if term.row in s:
            if term.state_index not in s:
                raise ValueError(f"model.disturbance_terms[{k}]: uses a dropped state")
            terms.append(
                SinusoidalTerm(s.index(term.row), s.index(term.state_index), term.coefficient)
            )
    ref = scenario.reference_model
    A_m, B_m = ref.A_m_matrix, ref.B_m_matrix
    _check_decoupled(A_m, s, s, "reference_model.A_m")
    _check_decoupled(B_m, s, o, "reference_model.B_m")
    gust = scenario.gust
    if gust.velocity_index not in s:
        raise ValueError("gust.velocity_index: the gust's velocity state is dropped")

    def pick(names, index):
        return tuple(names[k] for k in index) if names else ()

    def square(matrix, index):
        return _rows(np.asarray(matrix, dtype=float)[np.ix_(index, index)])

    c = scenario.controller
    return replace(
        scenario,
        model=AircraftModel(
            A=_rows(A[np.ix_(s, s)]),
            B=_rows(B[np.ix_(s, i)]),
            C=_rows(C[np.ix_(o, s)]),
            disturbance_terms=tuple(terms),
            state_names=pick(model.state_names, s),
            input_names=pick(model.input_names, i),
            output_names=pick(model.output_names, o),
            output_units=pick(model.output_units, o),
        ),
        gust=replace(
            gust,
            direction=tuple(gust.direction[k] for k in s),
            velocity_index=s.index(gust.velocity_index),
        ),
        reference_model=ReferenceModelParameters(
            A_m=_rows(A_m[np.ix_(s, s)]),
            B_m=_rows(B_m[np.ix_(s, o)]),
            initial_state=tuple(ref.initial_state[k] for k in s) if ref.initial_state else (),
        ),
        reference_command=ReferenceSchedule(
            channels=tuple(scenario.reference_command.channels[k] for k in o)
        ),
        controller=ControllerParameters(
            K=square(c.K, o),
            beta=square(c.beta, o),
            Lambda=square(c.Lambda, o),
            kind=c.kind,
            sign=c.sign,
            boundary_layer_width=c.boundary_layer_width,
        ),
        weights=Weights(Q=square(scenario.weights.Q, o), R=square(scenario.weights.R, o)),
        initial_state=tuple(scenario.initial_state[k] for k in s),
    )


def longitudinal_scenario(scenario: Scenario | None = None) -> Scenario:
    """The paper scenario's longitudinal subsystem (n = 4, m = 2)."""
    return subsystem_scenario(paper_scenario() if scenario is None else scenario, LONGITUDINAL)


def run(scenario: Scenario | None = None, *, backend: str = DEFAULT_BACKEND) -> SimulationResult:
    """Simulates the longitudinal closed loop."""
    return simulate(longitudinal_scenario(scenario), backend=backend)


def main() -> int:
    """Prints the longitudinal subsystem, its Lemma 1 factors, and the RMS (output units) and
    steady-state errors of its closed-loop run; returns the exit code 0 (``python -m
    drake_osprey.examples.longitudinal``).
    """
    scenario = longitudinal_scenario()
    model = scenario.model
    S, D, U = scenario.lemma1  # its own Lemma 1 factorisation, of C_lon B_lon
    np.set_printoptions(precision=5, suppress=True)
    print(f"longitudinal subsystem: n = {model.n}, m = {model.m}")
    print(f"C_lon B_lon =\n{model.C_matrix @ model.B_matrix}")
    print(f"Lemma 1: S =\n{S}\nD = {np.diag(D)}\nU =\n{U}")
    result = simulate(scenario)
    window = scenario.steady_state_window
    print(f"RMS error: {result.rms_error()}")
    print(f"max |e| over the last {window:g} s: {result.max_steady_state_error()}")
    print(f"{result.steps} steps, wall time {result.wall_time_s:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
