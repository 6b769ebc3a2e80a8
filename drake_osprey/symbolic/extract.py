"""The one symbolic extraction: a Diagram's equations on symbolic time, state and inputs.

``Diagram.ToSymbolic()`` converts the blocks (each a scalar-generic TemplateSystem whose
equations live in :mod:`drake_osprey.equations`); :func:`symbolic_form` evaluates the
converted Diagram's time derivatives, output ports, periodic discrete update and
initialization events on the Expressions it is given. The ``fused`` loop backend and the
compiled engine both read the loop through it, so both run the same equations.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from pydrake.symbolic import Expression

from drake_osprey._lazy import fast_template_lookup

__all__ = ["SymbolicForm", "symbolic_form"]


@dataclass(frozen=True)
class SymbolicForm:
    """The equations of a Diagram as Expressions (numpy object arrays and lists).

    ``derivatives``: dx_c/dt of the continuous state; ``outputs``: output port name ->
    values; ``update``: the discrete state after the unique periodic discrete update
    (every group, stacked; None when not asked for); ``initial``: the continuous then the
    discrete state after the initialization events (None when not asked for)."""

    derivatives: np.ndarray
    outputs: dict
    update: list | None = None
    initial: list | None = None


def symbolic_form(
    diagram,
    time,
    continuous_state,
    *,
    discrete_state: Sequence = (),
    inputs: Mapping | None = None,
    parameters: Mapping | None = None,
    outputs: Sequence[str] = (),
    update: bool = False,
    initialization: bool = False,
) -> SymbolicForm:
    """``diagram``'s equations at time ``time`` (a Variable standing for t in s) and state
    ``continuous_state``
    (Expressions, one per continuous state entry).

    ``discrete_state``: the values of each discrete state group, in order; ``inputs``:
    input port name -> values fixed on that port; ``parameters``: numeric parameter group
    index -> values (the group becomes symbolic; others keep the Diagram's defaults);
    ``outputs``: the output ports to evaluate; ``update`` / ``initialization``: also the
    periodic discrete update and the state after the initialization events."""
    with fast_template_lookup():  # the blocks' Expression instantiations are made here
        symbolic = diagram.ToSymbolic()
    context = symbolic.CreateDefaultContext()
    for group, values in (parameters or {}).items():
        context.get_mutable_numeric_parameter(group).SetFromVector(values)
    context.SetTime(Expression(time))
    context.SetContinuousState(continuous_state)
    for group, values in enumerate(discrete_state):
        context.SetDiscreteState(group, values)
    for name, values in (inputs or {}).items():
        symbolic.GetInputPort(name).FixValue(context, values)
    # numpy's object loops report flags left set by Drake's C++ (NaN placeholders),
    # meaningless for symbolic arithmetic
    with np.errstate(invalid="ignore"):
        derivatives = symbolic.EvalTimeDerivatives(context).CopyToVector()
        values = {name: symbolic.GetOutputPort(name).Eval(context) for name in outputs}
        updated = None
        if update:
            state = symbolic.EvalUniquePeriodicDiscreteUpdate(context)
            updated = []
            for group in range(len(discrete_state)):
                updated += list(state.get_vector(group).CopyToVector())
        initial = None
        if initialization:
            after = context.Clone()
            symbolic.ExecuteInitializationEvents(after)
            initial = list(after.get_continuous_state_vector().CopyToVector())
            for group in range(len(discrete_state)):
                initial += list(after.get_discrete_state(group).CopyToVector())
    return SymbolicForm(derivatives, values, updated, initial)
