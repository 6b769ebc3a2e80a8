"""Small helpers shared by the hybrid blocks (witness events)."""

from __future__ import annotations

from pydrake.systems.framework import EventStatus, PublishEvent_


def _no_op(context, event=None):
    return EventStatus.DidNothing()


def marker_event(T=float):
    """A publish event (of scalar type T) that does nothing: attached to a witness so the
    simulator isolates the crossing and ends an integration step there."""
    return PublishEvent_[T](_no_op)


def time_as_float(context) -> float:
    """The context time as a float for any scalar type (used only to pick witnesses)."""
    t = context.get_time()
    for attr in ("value", "Evaluate"):
        if hasattr(t, attr):
            return float(getattr(t, attr)())
    return float(t)


def pending_after(times, witnesses, t: float):
    """The witnesses whose switching time is still ahead of ``t`` (times sorted).

    Switches already passed can no longer trigger; offering only the pending ones saves
    guard evaluations. (Offering just the next one is not enough: Drake 1.51 then missed
    the isolation of later switches.)
    """
    import bisect

    return witnesses[bisect.bisect_right(times, t) :]
