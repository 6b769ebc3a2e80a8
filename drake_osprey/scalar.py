"""Branches and vectors that work for every scalar type Drake converts a system to.

The equations (:mod:`drake_osprey.equations`) and the blocks run on floats, ``AutoDiffXd``
and ``symbolic.Expression`` (numpy object arrays), so that the Python LeafSystems, their
scalar conversions (``ToAutoDiffXd``, ``Linearize``) and the symbolic form the fused loop
and the compiled engine are generated from evaluate one and the same function. A Python
``if`` cannot branch on an ``Expression``: :func:`where` becomes ``if_then_else`` for a
symbolic condition and stays a plain branch otherwise.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.symbolic import Expression, Formula, if_then_else, logical_and

__all__ = ["as_vector", "both", "clip", "in_window", "where"]


def where(cond, a, b):
    """``a if cond else b`` for bools, ``if_then_else`` for symbolic formulas."""
    if isinstance(cond, Formula):
        return if_then_else(
            cond,
            Expression(a) if not isinstance(a, Expression) else a,
            Expression(b) if not isinstance(b, Expression) else b,
        )
    return a if bool(cond) else b


def both(c1, c2):
    """Logical and of two conditions (bools or symbolic formulas)."""
    if isinstance(c1, Formula) or isinstance(c2, Formula):
        return logical_and(
            Formula(c1) if isinstance(c1, bool) else c1,
            Formula(c2) if isinstance(c2, bool) else c2,
        )
    return bool(c1) and bool(c2)


def clip(value, limit):
    """``value`` clipped to [-limit, limit] for any scalar type (floats, AutoDiffXd,
    symbolic: nested ``if_then_else``); ``limit`` > 0, in ``value``'s unit."""
    return where(
        value > limit, limit + 0.0 * value, where(value < -limit, -limit + 0.0 * value, value)
    )


def in_window(t, start: float, end: float):
    """start <= t < end, with infinite bounds dropped; t, start and end in s."""
    lower = True if start == -math.inf else (t >= start)
    upper = True if end == math.inf else (t < end)
    return both(lower, upper)


def as_vector(values) -> np.ndarray:
    """An array of the values' scalar type (object arrays for non-double scalars)."""
    if isinstance(values, np.ndarray) and values.dtype.kind in "fiu":
        return np.array(values, dtype=float)  # a float array already: no per-entry check
    values = list(values)
    if all(isinstance(v, (float, int, np.floating)) for v in values):
        return np.array(values, dtype=float)
    return np.array(values, dtype=object)
