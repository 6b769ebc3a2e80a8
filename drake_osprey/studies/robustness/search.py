"""Boundary search: bisection of many one-dimensional sweeps at once, level by level.

Each :class:`Sweep` has a good end (where the specification holds) and a bad end; every
level evaluates one point per open sweep (the midpoint of its bracket, geometric on a log
scale), all sweeps' points in one batch, so a batch runs in parallel. After ``iterations``
levels the boundary is reported as the bracket [last passing, first failing].
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

__all__ = ["Sweep", "Boundary", "find_boundaries"]


@dataclass(frozen=True)
class Sweep:
    """A magnitude from ``good`` (spec expected to hold) towards ``bad``; ``log`` scale."""

    key: tuple
    good: float
    bad: float
    log: bool = True


@dataclass
class Boundary:
    """Result of one sweep: ``passing`` and ``failing`` ends of the final bracket (None when
    the spec failed already at the good end or still held at the bad end)."""

    sweep: Sweep
    passing: float | None = None
    failing: float | None = None
    evaluated: dict = field(default_factory=dict)  # magnitude -> passed

    @property
    def status(self) -> str:
        """'bracketed', 'fails everywhere' or 'holds everywhere' (the boundary's kind)."""
        if self.passing is None:
            return "fails everywhere"
        if self.failing is None:
            return "holds everywhere"
        return "bracketed"

    @property
    def boundary(self) -> float | None:
        """The bracket's middle (geometric on a log scale)."""
        if self.passing is None or self.failing is None:
            return None
        return _middle(self.passing, self.failing, self.sweep.log)


def _middle(a: float, b: float, log: bool) -> float:
    if log and a > 0 and b > 0:
        return math.sqrt(a * b)
    return 0.5 * (a + b)


def find_boundaries(
    sweeps: list[Sweep],
    evaluate: Callable[[list[tuple[Sweep, float]]], list[bool]],
    iterations: int,
) -> list[Boundary]:
    """``evaluate(points)`` gets [(sweep, magnitude)] and returns passed flags in order."""
    results = [Boundary(s) for s in sweeps]
    ends = [(r.sweep, v) for r in results for v in (r.sweep.good, r.sweep.bad)]
    flags = evaluate(ends)
    for k, r in enumerate(results):
        good_ok, bad_ok = flags[2 * k], flags[2 * k + 1]
        r.evaluated.update({r.sweep.good: good_ok, r.sweep.bad: bad_ok})
        if good_ok:
            r.passing = r.sweep.bad if bad_ok else r.sweep.good
            r.failing = None if bad_ok else r.sweep.bad
    for _ in range(iterations):
        open_ = [r for r in results if r.status == "bracketed"]
        if not open_:
            break
        points = [(r.sweep, _middle(r.passing, r.failing, r.sweep.log)) for r in open_]
        for r, (_, value), ok in zip(open_, points, evaluate(points)):
            r.evaluated[value] = ok
            if ok:
                r.passing = value
            else:
                r.failing = value
    return results
