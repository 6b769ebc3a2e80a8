"""The closed loop broken at a named point and linearized there: :func:`linearize`.

The loop is broken at the plant input (the plant's u, one entry per actuator) or at the
plant output (the controller's y, one entry per measured output): the linear model
:class:`LinearModel` is the map G from the signal injected at the break to the signal that
fed it (the controller's u, or the plant's y), so the loop closes with u_in = G u_in
(unity positive feedback) and the loop transfer in the negative-feedback convention of the
margins (python-control's) is L = -G. ``channels`` breaks only some channels; the others
stay closed inside G. The LQR controller also reads the plant state x: at the plant output
only its y is broken, its x feedback stays closed inside G.

How: the scenario runs on the chosen backend to the operating point
(:func:`~drake_osprey.analysis.operating_point.operating_point`); the ``python`` backend's
blocks (the same equations the ``fused`` backend is generated from, all continuous state)
are built with the break's connection open, set to that state and time, and linearized by
Drake's ``Linearize`` (automatic differentiation through the blocks' own equations;
``equilibrium_check_tolerance=inf``, because a point of a trajectory is no equilibrium:
the result is the frozen-time first-order model). Discrete state, which makes pydrake's
``Linearize`` raise ``SystemExit``, never reaches it: the ``fused`` backend's e(0) latch is
read into the Python blocks' e(0) state.

The boundary-layer Sgn of eq. (24), tanh(e / eps), is linearized with its slope
(1 - tanh^2(e / eps)) / eps at the operating point, which is 1 / eps at e = 0
(``LinearModel.sign_slopes``). The exact signum has no slope at e = 0 and is refused.
States that no input of G reaches (the reference model, e(0), an inactive gust) do not
change G and are left out (``LinearModel.dropped_states``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.primitives import Linearize

from drake_osprey.analysis.operating_point import OperatingPoint, operating_point
from drake_osprey.loop.backends import DEFAULT_BACKEND
from drake_osprey.loop.build import build_closed_loop
from drake_osprey.loop.imperfect import needs_wiring
from drake_osprey.loop.ports import ClosedLoop
from drake_osprey.loop.python import block_state_slices
from drake_osprey.scenario import Scenario
from drake_osprey.scenario.controllers import controller_kind

__all__ = ["BREAK_POINTS", "LinearModel", "check_linearizable", "close_channels", "linearize"]

#: break point -> (connection left open, output signal that feeds the break)
BREAK_POINTS = {
    "plant_input": ("control", "control"),
    "plant_output": ("output_feedback", "output"),
}


@dataclass(frozen=True)
class LinearModel:
    """x' = A x + B v, w = C x + D v: the loop broken at ``break_at`` and linearized at
    ``time`` [s] (see module docstring). v: the signals injected at the break (``inputs``:
    the plant's u [input units] at the plant input, the controller's y [output units] at
    the plant output); w: the signals that fed them (``outputs``: the controller's u, or the
    plant's y). ``channels``: the names of the broken channels (the other channels are
    closed inside the model). ``states``: the kept states' names (block_group_entry);
    ``dropped_states``: the unreached ones left out. ``sign_slopes``: d Sgn(e_i)/d e_i used
    for each output [1 / output units] (None for a controller without Sgn). ``kind``: the
    controller; ``backend``: the backend of the trajectory."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    channels: tuple[str, ...]
    break_at: str
    time: float
    kind: str
    backend: str
    sign_slopes: tuple[float, ...] | None = None
    dropped_states: tuple[str, ...] = ()

    def loop_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, -C, -D): the loop transfer L = -G in the negative-feedback convention."""
        return self.A, self.B, -self.C, -self.D

    def closed_loop_poles(self) -> np.ndarray:
        """The eigenvalues [1/s] of the loop closed at the break (u_in = G u_in)."""
        n_in = self.D.shape[1]
        M = np.linalg.solve(np.eye(n_in) - self.D, self.C)
        return np.linalg.eigvals(self.A + self.B @ M)


def _channel_names(scenario: Scenario, break_at: str) -> list[str]:
    model = scenario.model
    if break_at == "plant_input":
        return [model.input_label(i) for i in range(model.m)]
    return [model.output_label(i) for i in range(model.m)]


def _signal_names(channel: str, break_at: str) -> tuple[str, str]:
    """(input name, output name) of one channel: at the plant input the plant's u
    ``elevator`` and the controller's ``elevator_command``; at the plant output the
    controller's ``pitch_rate_measured`` and the plant's ``pitch_rate``."""
    if break_at == "plant_input":
        return channel, f"{channel}_command"
    return f"{channel}_measured", channel


def _check(scenario, break_at: str) -> None:
    if break_at not in BREAK_POINTS:
        raise ValueError(f"break_at: must be one of {', '.join(BREAK_POINTS)}, got {break_at!r}")
    check_linearizable(scenario)


def check_linearizable(scenario: Scenario) -> None:
    """ValueError (one line, naming the field) unless :func:`linearize` can linearize the
    loop of ``scenario``: no imperfections, no sample rate, no exact signum."""
    if needs_wiring(scenario):
        raise ValueError(
            "scenario: linearize works on the continuous-time loop without imperfections; "
            "set imperfections to none and controller.sample_rate to null (the sample-rate "
            "boundary of the margins is half a sample of delay plus the hold)"
        )
    kind = controller_kind(scenario.controller)
    if not kind.model_based and scenario.controller.sign == "exact":
        raise ValueError(
            "controller.sign: the exact signum of eq. (24) has no slope at e = 0 and cannot "
            "be linearized; use sign: boundary_layer (linearized with slope 1 / eps)"
        )


def _channel_indices(names: list[str], channels) -> list[int]:
    if channels is None:
        return list(range(len(names)))
    chosen = [channels] if isinstance(channels, (str, int)) else list(channels)
    indices = []
    for channel in chosen:
        if isinstance(channel, (int, np.integer)) and not isinstance(channel, bool):
            if not 0 <= channel < len(names):
                raise ValueError(f"channels: index {channel} is not in 0..{len(names) - 1}")
            indices.append(int(channel))
        elif channel in names:
            indices.append(names.index(channel))
        else:
            raise ValueError(f"channels: unknown channel {channel!r}; channels: {names}")
    if not indices or len(set(indices)) != len(indices):
        raise ValueError(f"channels: must name distinct channels, got {channels!r}")
    return sorted(indices)


def close_channels(A, B, C, D, keep) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The square G (u_in -> u_out) with every channel not in ``keep`` closed by u_in_j =
    u_out_j (unity positive feedback): the model of the loop broken at ``keep`` only."""
    keep = list(keep)
    other = [j for j in range(D.shape[1]) if j not in keep]
    if not other:
        return A, B, C, D
    M = np.linalg.inv(np.eye(len(other)) - D[np.ix_(other, other)])
    B_o, C_o = B[:, other], C[other, :]
    D_ok, D_ko = D[np.ix_(other, keep)], D[np.ix_(keep, other)]
    A_new = A + B_o @ M @ C_o
    B_new = B[:, keep] + B_o @ M @ D_ok
    C_new = C[keep, :] + D_ko @ M @ C_o
    D_new = D[np.ix_(keep, keep)] + D_ko @ M @ D_ok
    return A_new, B_new, C_new, D_new


def _reached(A, B) -> np.ndarray:
    """True for the states that an input reaches through the structure of (A, B)."""
    reached = np.any(B != 0, axis=1)
    while True:
        more = reached | np.any(A[:, reached] != 0, axis=1)
        if np.array_equal(more, reached):
            return reached
        reached = more


def _state_names(scenario, loop, diagram) -> list[str]:
    names = [""] * diagram.CreateDefaultContext().num_continuous_states()
    layouts = loop.state_layouts()
    for block, where in block_state_slices(diagram, loop.blocks).items():
        layout = layouts[block]
        labels = []
        for group, size in layout.groups:
            if block == "plant":
                labels += [scenario.model.state_label(i) for i in range(size)]
            elif size == 1:
                labels.append(group)
            else:
                labels += [f"{group}_{i}" for i in range(size)]
        for k, label in zip(range(where.start, where.stop), labels):
            names[k] = f"{block}_{label}"
    return names


def linearize(
    scenario: Scenario | ClosedLoop,
    at="end",
    *,
    break_at: str = "plant_input",
    channels=None,
    backend: str | None = None,
    point: OperatingPoint | None = None,
) -> LinearModel:
    """The loop of ``scenario`` (or of a :class:`~drake_osprey.loop.ports.ClosedLoop`
    handle: its scenario and backend) broken at ``break_at`` ("plant_input" or
    "plant_output") and linearized at the time ``at`` names (a time [s] on the simulated
    trajectory, or "end": the end of the run, where the loop has settled); see the module
    docstring. ``channels``: a channel name (``"elevator"``, ``"pitch_rate"``) or index, or
    a list of them, to break (default: all). ``backend``: the backend that runs the
    trajectory (default: the loop's, else "fused"). ``point``: an operating point already
    computed (then ``at`` and ``backend`` are not used). ValueError for a bad argument, an
    exact signum, imperfections or a sample rate, before anything runs."""
    if isinstance(scenario, ClosedLoop):
        backend = scenario.backend if backend is None else backend
        scenario = scenario.scenario
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario: must be a Scenario or a ClosedLoop, got {scenario!r}")
    if point is not None and not isinstance(point, OperatingPoint):
        raise TypeError(
            f"point: must be an OperatingPoint (operating_point(...)) or None, got "
            f"{type(point).__name__}"
        )
    backend = DEFAULT_BACKEND if backend is None else backend
    _check(scenario, break_at)
    names = _channel_names(scenario, break_at)
    keep = _channel_indices(names, channels)
    if point is None:
        point = operating_point(scenario, at, backend=backend)
    connection, feeding = BREAK_POINTS[break_at]
    diagram, loop = build_closed_loop(scenario, backend="python", connect={connection: False})
    context = diagram.CreateDefaultContext()
    context.SetTime(point.time)
    layouts = loop.state_layouts()
    for block in layouts:
        sub = loop.blocks[block].GetMyMutableContextFromRoot(context)
        sub.SetContinuousState(point.block_state(block, layouts[block]))
    inject = point.control if break_at == "plant_input" else point.output
    diagram.GetInputPort(connection).FixValue(context, inject)
    try:
        linear = Linearize(
            diagram,
            context,
            input_port_index=diagram.GetInputPort(connection).get_index(),
            output_port_index=diagram.GetOutputPort(feeding).get_index(),
            equilibrium_check_tolerance=np.inf,
        )
    except SystemExit as err:  # pydrake's linear_system.cc exits instead of raising
        raise RuntimeError(f"Linearize failed: {err}") from None
    A, B, C, D = close_channels(linear.A(), linear.B(), linear.C(), linear.D(), keep)
    states = _state_names(scenario, loop, diagram)
    reached = _reached(A, B)
    kind = controller_kind(scenario.controller)
    slopes = None
    if not kind.model_based:
        model = scenario.model
        x_m = point.groups[("reference_model", "x_m")]
        e = point.output - model.C_matrix @ x_m
        width = scenario.controller.boundary_layer_width
        slopes = tuple(float((1.0 - np.tanh(v / width) ** 2) / width) for v in e)
    pairs = [_signal_names(names[i], break_at) for i in keep]
    return LinearModel(
        A=A[np.ix_(reached, reached)],
        B=B[reached, :],
        C=C[:, reached],
        D=D,
        states=tuple(s for s, r in zip(states, reached) if r),
        inputs=tuple(p[0] for p in pairs),
        outputs=tuple(p[1] for p in pairs),
        channels=tuple(names[i] for i in keep),
        break_at=break_at,
        time=point.time,
        kind=kind.name,
        backend=point.backend,
        sign_slopes=slopes,
        dropped_states=tuple(s for s, r in zip(states, reached) if not r),
    )
