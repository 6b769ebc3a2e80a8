"""The linearized loop as python-control systems: :func:`to_statespace`, :func:`loop_transfer`.

python-control (``control>=0.10``, the optional extra ``drake-osprey[margins]``) is
imported only here, when a function is called. The systems carry the model's signal names
(python-control 0.10's named signals), so ``control.margin``, ``control.disk_margins``,
``control.bode_plot``, ``control.nyquist_plot`` and ``control.interconnect`` work on them
directly::

    import control, numpy as np, drake_osprey as osp
    L = osp.loop_transfer(osp.paper_scenario(), at="end")  # plant input, every channel
    DM, DGM, DPM = control.disk_margins(L, np.logspace(-2, 5, 2000))

``to_statespace(model)`` is G itself (u_in -> the signal that fed it; the loop closes with
unity positive feedback, e.g. ``control.interconnect([G], connections=[["elevator",
"elevator_command"], ...])``); ``loop_transfer`` is L = -G, the negative-feedback loop
transfer that python-control's margin functions expect, with outputs named
``<channel>_loop``.
"""

from __future__ import annotations

from drake_osprey.analysis.linearization import LinearModel, linearize

__all__ = ["loop_transfer", "require_control", "to_statespace"]


def require_control():
    """The ``control`` module, or an ImportError saying how to install it."""
    try:
        import control
    except ImportError:
        raise ImportError(
            "python-control is needed for margins and the python-control bridge: "
            'pip install "drake-osprey[margins]" (or pip install control slycot)'
        ) from None
    return control


def to_statespace(model: LinearModel, *, name: str | None = None):
    """G of ``model`` as a ``control.StateSpace`` with its state, input and output names."""
    control = require_control()
    return control.ss(
        model.A,
        model.B,
        model.C,
        model.D,
        states=list(model.states),
        inputs=list(model.inputs),
        outputs=list(model.outputs),
        name=name or f"G_{model.break_at}",
    )


def loop_transfer(scenario_or_model, at="end", *, name: str | None = None, **options):
    """L = -G as a ``control.StateSpace`` (negative-feedback loop transfer: the closed loop
    is ``feedback(L)``'s). ``scenario_or_model``: a :class:`LinearModel`, or a Scenario or
    ClosedLoop handle linearized with :func:`~drake_osprey.analysis.linearization.linearize`
    (``at`` and ``options``: ``break_at``, ``channels``, ``backend``)."""
    control = require_control()
    model = (
        scenario_or_model
        if isinstance(scenario_or_model, LinearModel)
        else linearize(scenario_or_model, at, **options)
    )
    A, B, C, D = model.loop_matrices()
    return control.ss(
        A,
        B,
        C,
        D,
        states=list(model.states),
        inputs=list(model.inputs),
        outputs=[f"{channel}_loop" for channel in model.channels],
        name=name or f"L_{model.break_at}",
    )
