"""What the fused backend keeps of its loop: :class:`FusedInternals`, :class:`Derive`.

Shared by the full fused loop (:mod:`~drake_osprey.loop.fused`) and the lean one
(:mod:`~drake_osprey.loop.lean`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.primitives import SymbolicVectorSystem

from drake_osprey.systems.witnesses import InitialValueLatch

__all__ = ["Derive", "FusedInternals"]


@dataclass
class FusedInternals:
    """What the handle needs to read and write the fused state."""

    system: SymbolicVectorSystem  # the core: state z' (kept entries of z), then any integrals
    state_slices: dict  # block name -> slice of z'
    constant_offset: np.ndarray  # z(0) (its x(0) entries come from a latch when drawn)
    initial_state_latch: InitialValueLatch | None
    inert_states: int = 0  # the stateless readouts' inert states (always zero)
    #: the core's states after z' that hold the run's integrals (the lean loop's quadrature)
    quadrature_states: int = 0

    def offset(self, root_context) -> np.ndarray:
        """z(0) for this run, one entry per state of the core: z = z' + offset (zero on the
        quadrature states)."""
        offset = self.constant_offset
        if self.initial_state_latch is not None:
            latch = self.initial_state_latch
            offset = offset.copy()
            offset[self.state_slices["plant"]] = latch.get_value(
                latch.GetMyContextFromRoot(root_context)
            )
        if self.quadrature_states:
            offset = np.concatenate([offset, np.zeros(self.quadrature_states)])
        return offset

    def set_initial_conditions(self, root_context, x0, x_m0) -> None:
        """Writes x(0) and x_m(0) (n entries each, state units) into the fused state of
        ``root_context`` as z' = z - offset (x(0) left alone when it comes from a latch);
        what :meth:`ClosedLoop.set_initial_conditions` calls on this backend."""
        context = self.system.GetMyMutableContextFromRoot(root_context)
        state = context.get_continuous_state_vector().CopyToVector()
        base = self.constant_offset
        plant, reference = self.state_slices["plant"], self.state_slices["reference_model"]
        if self.initial_state_latch is None:
            state[plant] = x0 - base[plant]
        state[reference] = x_m0 - base[reference]
        context.SetContinuousState(state)


class Derive:
    """Log reader: the signals from the logged z' samples, e(0) and x(0) of the run."""

    def __init__(self, readout, e0_latch, x0_latch):
        self.readout = readout
        self.latches = [("e0", e0_latch)] + ([("x0", x0_latch)] if x0_latch else [])

    def __call__(self, t, z, root_context) -> dict:
        """{signal: samples x entries} at the logged times ``t`` (s) and states ``z``."""
        values = {
            name: latch.get_value(latch.GetMyContextFromRoot(root_context))
            for name, latch in self.latches
        }
        return self.readout.evaluate(t, z, **values)
