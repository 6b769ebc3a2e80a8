"""The lean fused loop: :func:`add_lean_loop` (the fused backend without signal ports).

What :func:`~drake_osprey.loop.fused.add_fused_loop` builds with ``lean=True``: the C++
core ``SymbolicVectorSystem`` of the loop's deviation state z' (see
:mod:`~drake_osprey.loop.fused`), the latch of e(0) = y(0) - y_m(0) fed by a stateless
``AffineSystem`` of z' (evaluated only at initialization) and the witnesses, all in the
caller's builder. The signals are computed after the run from the logged z'; the run's
integrals of e e^T and u u^T (the RMS errors, MSE and J) ride in the core as states of its
own (:mod:`~drake_osprey.loop.quadrature`).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.primitives import SymbolicVectorSystem

from drake_osprey.loop.fused_state import Derive, FusedInternals
from drake_osprey.loop.ports import ClosedLoop, LoopInternals
from drake_osprey.symbolic.affine import flatten_affine
from drake_osprey.systems.witnesses import GustWitnesses, InitialValueLatch, SwitchingTimeWitnesses

__all__ = ["add_lean_loop"]


def add_lean_loop(
    builder,
    scenario,
    t,
    z_dev,
    e0,
    derivatives,
    signals,
    state_slices,
    z0,
    derived,
    prefix="",
    moments=True,
):
    """The lean fused loop's systems, added to ``builder`` (see
    :func:`~drake_osprey.loop.fused.add_fused_loop`, whose symbolic time ``t`` (s), z',
    e(0), derivatives and signals it takes;
    their names start with ``prefix``); returns a function connections -> ClosedLoop
    (``system`` None: there is no Diagram of its own), or None when e(0) = y(0) - y_m(0)
    is not affine in z' (then the caller builds the full loop, and nothing was added).
    ``moments``: the core's state is [z'; SCALE x M's e e^T and u u^T blocks] (see
    :func:`~drake_osprey.loop.quadrature.moment_dynamics`), its output z' alone."""
    from pydrake.symbolic import DecomposeAffineExpressions
    from pydrake.systems.primitives import AffineSystem

    from drake_osprey.loop.quadrature import MOMENT_SIGNALS, block_pairs, moment_dynamics

    with np.errstate(invalid="ignore"):
        error = np.asarray(signals["output"]) - np.asarray(signals["reference_output"])
    try:
        D, y0 = DecomposeAffineExpressions(error, z_dev)
    except RuntimeError:
        return None
    m = len(e0)
    variables = list(z_dev) + list(e0)
    dynamics = flatten_affine(derivatives, variables)
    state, pairs = z_dev, None
    if moments:
        with np.errstate(invalid="ignore"):
            s = np.concatenate([np.asarray(signals[k], dtype=object) for k in MOMENT_SIGNALS])
        pairs = block_pairs(m)  # every state costs each evaluation: only what is read
        quadrature, rates = moment_dynamics(flatten_affine(s, variables), f"{prefix}M", pairs)
        state = np.concatenate([z_dev, quadrature])
        dynamics = list(dynamics) + list(rates)
    core = builder.AddNamedSystem(
        f"{prefix}closed_loop_cpp",
        SymbolicVectorSystem(time=t, state=state, input=e0, dynamics=dynamics, output=z_dev),
    )
    # e(0) = y(0) - y_m(0) from z' (C++, stateless: evaluated only at Initialize)
    error_of_state = builder.AddNamedSystem(
        f"{prefix}initial_error_of_state", AffineSystem(D=D, y0=y0)
    )
    e0_latch = builder.AddNamedSystem(f"{prefix}initial_error_latch", InitialValueLatch(m))
    builder.Connect(core.get_output_port(), error_of_state.get_input_port())
    builder.Connect(error_of_state.get_output_port(), e0_latch.GetInputPort("plus"))
    builder.Connect(e0_latch.GetOutputPort("value"), core.get_input_port())
    builder.AddNamedSystem(
        f"{prefix}reference_command_witnesses",
        SwitchingTimeWitnesses(scenario.reference_command.switching_times()),
    )
    gust = builder.AddNamedSystem(
        f"{prefix}gust_witnesses",
        GustWitnesses(scenario.gust, len(z_dev), state_slices["gust"].start),
    )
    builder.Connect(core.get_output_port(), gust.GetInputPort("state"))

    def finish(connections):
        extra = len(state) - len(z_dev)
        fused = FusedInternals(core, state_slices, np.array(z0, dtype=float), None, 0, extra)
        internals = LoopInternals(
            outputs={},
            inputs={},
            log_sources=[(core.get_output_port(), Derive(derived, e0_latch, None))],
            fused=fused,
            initial_error_latch=e0_latch,
            quadrature=core if extra else None,
            quadrature_start=len(z_dev),
            quadrature_pairs=pairs if extra else None,
        )
        return ClosedLoop(
            scenario=scenario, backend="fused", connections=connections, internals=internals
        )

    return finish
