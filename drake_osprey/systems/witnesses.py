"""Small helpers shared by the hybrid blocks (witness events)."""

from __future__ import annotations

import bisect

from pydrake.systems.framework import EventStatus, PublishEvent_, WitnessFunctionDirection


def _no_op(context, event=None):
    return EventStatus.DidNothing()


def marker_event(T=float):
    """A publish event (of scalar type T) that does nothing: attached to a witness so the
    simulator isolates the crossing and ends an integration step there."""
    return PublishEvent_[T](_no_op)


def as_float(value) -> float:
    """A float, AutoDiffXd or constant Expression as a float (used only to pick witnesses)."""
    for attr in ("value", "Evaluate"):
        if hasattr(value, attr):
            return float(getattr(value, attr)())
    return float(value)


def time_as_float(context) -> float:
    """The context time as a float for any scalar type."""
    return as_float(context.get_time())


def make_switch_witnesses(system, times, T):
    """One witness per switching time t_k (guard t - t_k, negative then non-negative)."""
    direction = WitnessFunctionDirection.kNegativeThenNonNegative

    def guard(t_switch):
        return lambda context: context.get_time() - t_switch

    return [
        system.MakeWitnessFunction(
            f"u_m switch at t = {t:g} s", direction, guard(t), marker_event(T)
        )
        for t in times
    ]


def pending_gust_witnesses(gust, t: float, distance: float, onset, end):
    """The gust witnesses that can still trigger: the onset before t1, the end while
    d_g < 2H (once d_g has reached 2H the gust is over for good: its rate is then zero)."""
    if not gust.enabled:
        return []
    witnesses = [onset] if t < gust.onset_time else []
    if distance < 2.0 * gust.gust_length:
        witnesses.append(end)
    return witnesses


def pending_after(times, witnesses, t: float):
    """The witnesses whose switching time is still ahead of ``t`` (times sorted).

    Switches already passed can no longer trigger; offering only the pending ones saves
    guard evaluations. (Offering just the next one is not enough: Drake 1.51 then missed
    the isolation of later switches.)
    """
    return witnesses[bisect.bisect_right(times, t) :]
