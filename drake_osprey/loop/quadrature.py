"""The run's integrals of e e^T and u u^T as states of the loop: :func:`add_moment_quadrature`.

The RMS errors, the mean squared error and J of eq. (11)-(12) are time integrals of products
of e and u. A trapezoid over the integrator's steps biases them (upward, by O(h^2), most on
a high-gain loop whose e crosses zero fast), so the Drake path integrates them with the loop:
a ``SymbolicVectorSystem`` (C++) with input s = [e; u] (2m) and state the upper triangle of
M = int s s^T dt (scaled by :data:`SCALE`), M(0) = 0, integrated by the error-controlled
integrator's own stages on the steps the loop's states choose (the compiled engine integrates
the same products on every step's interpolant).
The lean fused loop (no signal ports) carries the same integrands as extra states of its
own C++ core instead (:func:`moment_dynamics`; only the e e^T and u u^T blocks that the
metrics read, :func:`block_pairs`: every state costs each derivative evaluation there).
:func:`moments` reads M after a run as the 2m x 2m matrix of
``SimulationResult.moments`` (NaN where not integrated). The divergence monitor ignores
these states (they are not the loop's).
"""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import MakeVectorVariable
from pydrake.systems.primitives import Multiplexer, SymbolicVectorSystem

__all__ = [
    "MOMENT_SIGNALS",
    "add_moment_quadrature",
    "block_pairs",
    "moment_dynamics",
    "moments",
    "quadrature_system",
]

#: the signals whose products are integrated, in the order of s
MOMENT_SIGNALS = ("tracking_error", "control")
#: the states hold SCALE x M: Drake's error control weighs every state's error estimate alike
#: (absolute), and the integrals of u u^T (u of order 100) would otherwise set the step size
#: of the whole loop; scaled down, the quadrature rides on the steps the loop's own states
#: choose, integrated by the same Runge-Kutta stages (moments() divides it out)
SCALE = 1e-9


def add_moment_quadrature(builder, sources: dict, m: int, name: str = "moment_quadrature"):
    """Adds the quadrature system fed by ``sources`` ({signal: (OutputPort, slice)} holding
    both :data:`MOMENT_SIGNALS`, m entries each) to ``builder`` as ``name`` (unique in the
    builder) and returns it."""
    ports, offsets, width = [], {}, 0
    for signal in MOMENT_SIGNALS:
        port, _ = sources[signal]
        key = (port.get_system().get_name(), port.get_name())
        if key not in offsets:
            offsets[key] = width
            ports.append(port)
            width += port.size()
    inputs = MakeVectorVariable(width, f"{name}_in")
    s = []
    for signal in MOMENT_SIGNALS:
        port, cut = sources[signal]
        start = offsets[(port.get_system().get_name(), port.get_name())]
        s += list(inputs[start : start + port.size()][cut])
    k = len(s)
    if k != 2 * m:
        raise ValueError(f"sources: e and u must have {m} entries each, got {k} in all")
    system = quadrature_system(inputs, s, name)
    builder.AddSystem(system)
    if len(ports) == 1:
        builder.Connect(ports[0], system.get_input_port())
    else:
        mux = builder.AddSystem(Multiplexer([p.size() for p in ports]))
        mux.set_name(f"{name}_inputs")
        for i, port in enumerate(ports):
            builder.Connect(port, mux.get_input_port(i))
        builder.Connect(mux.get_output_port(), system.get_input_port())
    return system


def quadrature_system(inputs, s, name: str, time=None) -> SymbolicVectorSystem:
    """The quadrature ``SymbolicVectorSystem`` named ``name``: input the variables ``inputs``,
    state SCALE x the upper triangle of int s s^T dt for the expressions ``s`` (in
    ``inputs`` and the time variable ``time``)."""
    state, dynamics = moment_dynamics(s, f"{name}_M")
    system = SymbolicVectorSystem(
        time=time,
        state=state,
        input=inputs,
        dynamics=dynamics,
        output=[state[0]],  # unused; pydrake requires an output expression list
    )
    system.set_name(name)
    return system


def moment_dynamics(s, name: str, pairs=None):
    """(state variables named ``name``, their derivatives): SCALE x the entries
    M[i, j] = int s_i s_j dt for (i, j) in ``pairs`` (default: M's upper triangle, row by
    row) of the expressions ``s``, in the order :func:`moments` reads them."""
    rows, cols = np.triu_indices(len(s)) if pairs is None else np.asarray(pairs).T
    state = MakeVectorVariable(len(rows), name)
    dynamics = np.array([SCALE * s[i] * s[j] for i, j in zip(rows, cols)], dtype=object)
    return state, dynamics


def block_pairs(m: int) -> list:
    """The (i, j) of the upper triangles of M's e e^T and u u^T blocks (s = [e; u], m
    entries each): what the RMS errors, the MSE and both J's read."""
    return [(i, j) for i, j in zip(*np.triu_indices(2 * m)) if (i < m) == (j < m)]


def moments(system, root_context, start: int = 0, pairs=None) -> np.ndarray:
    """M = int s s^T dt (2m x 2m, symmetric; units of e and u squared times s) from the
    state of the quadrature ``system`` in ``root_context``: its entries from ``start`` on
    (the lean fused core holds z' before them) hold the ``pairs`` of
    :func:`moment_dynamics`; an entry not integrated (neither (i, j) nor (j, i) listed) is
    NaN."""
    values = system.GetMyContextFromRoot(root_context).get_continuous_state_vector()
    values = values.CopyToVector()[start:]
    if pairs is None:
        k = int(round((np.sqrt(8 * values.size + 1) - 1) / 2))
        rows, cols = np.triu_indices(k)
    else:
        rows, cols = np.asarray(pairs).T
        k = int(max(rows.max(), cols.max())) + 1
    M = np.full((k, k), np.nan)
    M[rows, cols] = values / SCALE
    M[cols, rows] = values / SCALE
    return M
