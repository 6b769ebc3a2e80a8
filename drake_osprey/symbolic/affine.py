"""Affine regrouping of symbolic expressions, for faster C++ evaluation.

:func:`flatten_affine` rewrites an expression as one flat affine sum over chosen
variables plus the terms that are not affine in them: Drake's ``SymbolicVectorSystem``
evaluates every occurrence of a variable with an environment lookup, so the flat form of
the nested sums that ``ToSymbolic()`` composes evaluates faster
(``benchmarks/diagram_depth.py`` measures it).
"""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import Expression, ExpressionKind

__all__ = ["flatten_affine"]


def flatten_affine(expressions, variables) -> list:
    """``expressions`` rewritten as c_i + sum_k a_ik v_k + r_i(...) with the affine part in
    ``variables`` (v) collected into one flat sum per expression and every other term
    (sin, tanh, if_then_else, products of variables, ...) kept as it is in r_i.

    The same functions (the terms are only regrouped; rounding may differ in the last
    bits). ``ToSymbolic()`` composes the blocks' equations into nested sums of scaled
    sums, in which a state variable occurs once per block that reads it; Drake's
    ``SymbolicVectorSystem`` evaluates every occurrence with an environment lookup, so the
    flat form evaluates faster (the paper loop: 128 variable occurrences against 101)."""
    index = {v.get_id(): k for k, v in enumerate(variables)}
    size = len(index)

    def split(e):
        """(coefficients over ``variables``, constant, remainder) of e."""
        e = e if isinstance(e, Expression) else Expression(e)
        kind = e.get_kind()
        coefficients = np.zeros(size)
        if kind == ExpressionKind.Constant:
            return coefficients, e.Evaluate(), Expression(0.0)
        if kind == ExpressionKind.Var:
            (variable,) = e.GetVariables()
            k = index.get(variable.get_id())
            if k is None:
                return coefficients, 0.0, e
            coefficients[k] = 1.0
            return coefficients, 0.0, Expression(0.0)
        if kind == ExpressionKind.Add:
            constant, rest = 0.0, Expression(0.0)
            for term in e.Unapply()[1]:
                c, k, r = split(term)
                coefficients += c
                constant += k
                rest = rest + r
            return coefficients, constant, rest
        if kind == ExpressionKind.Mul:
            factors = [a if isinstance(a, Expression) else Expression(a) for a in e.Unapply()[1]]
            constants = [a.Evaluate() for a in factors if a.get_kind() == ExpressionKind.Constant]
            others = [a for a in factors if a.get_kind() != ExpressionKind.Constant]
            if len(others) == 1:
                scale = float(np.prod(constants)) if constants else 1.0
                c, k, r = split(others[0])
                return scale * c, scale * k, scale * r
        return coefficients, 0.0, e

    flat = []
    for expression in expressions:
        coefficients, constant, rest = split(expression)
        total = Expression(float(constant))
        for k in np.flatnonzero(coefficients):
            total = total + float(coefficients[k]) * variables[k]
        flat.append(total + rest)
    return flat
