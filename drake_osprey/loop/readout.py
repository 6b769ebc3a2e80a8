"""Signals computed after a run from the same symbolic expressions, on every sample at once.

The fused loop (:mod:`drake_osprey.loop.fused`) logs only its state z' during the run;
every signal of :data:`~drake_osprey.loop.closed_loop.SIGNALS` (y, e, u, w_hat, w, u*, ...)
is a function of (t, z', e(0), x(0)) given by the expressions the ``ToSymbolic()`` form
of the blocks produced. Evaluating them at every integrator step inside the run cost
about 10% of ``AdvanceTo`` (a 57-entry output per step); :class:`NumpyReadout` evaluates
them once after the run, vectorised over the samples with numpy (the same expression
trees, written as numpy source: ``if_then_else`` becomes ``np.where``, comparisons are
element-wise). Within double rounding the values equal the ``SymbolicVectorSystem``
output at each sample (tested).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.symbolic import Expression, ExpressionKind, FormulaKind

__all__ = ["NumpyReadout", "Untranslatable"]


class Untranslatable(ValueError):
    """An expression node the numpy writer does not translate (the caller logs instead)."""


_UNARY = {
    ExpressionKind.Sin: "np.sin",
    ExpressionKind.Cos: "np.cos",
    ExpressionKind.Tan: "np.tan",
    ExpressionKind.Asin: "np.arcsin",
    ExpressionKind.Acos: "np.arccos",
    ExpressionKind.Atan: "np.arctan",
    ExpressionKind.Sinh: "np.sinh",
    ExpressionKind.Cosh: "np.cosh",
    ExpressionKind.Tanh: "np.tanh",
    ExpressionKind.Exp: "np.exp",
    ExpressionKind.Log: "np.log",
    ExpressionKind.Sqrt: "np.sqrt",
    ExpressionKind.Abs: "np.abs",
    ExpressionKind.Ceil: "np.ceil",
    ExpressionKind.Floor: "np.floor",
}
_BINARY = {
    ExpressionKind.Atan2: "np.arctan2",
    ExpressionKind.Min: "np.minimum",
    ExpressionKind.Max: "np.maximum",
}
_COMPARISON = {
    FormulaKind.Eq: "==",
    FormulaKind.Neq: "!=",
    FormulaKind.Gt: ">",
    FormulaKind.Geq: ">=",
    FormulaKind.Lt: "<",
    FormulaKind.Leq: "<=",
}


def _constant(value: float) -> str:
    value = float(value)
    if math.isnan(value):
        return "np.nan"
    if math.isinf(value):
        return "np.inf" if value > 0 else "(-np.inf)"
    return repr(value) if value >= 0 else f"({value!r})"


class _Writer:
    """Straight-line numpy code; equal subtrees (same text) share one temporary."""

    def __init__(self, names: dict):
        self.names = names
        self.lines: list[str] = []
        self._memo: dict[str, str] = {}

    def _temporary(self, text: str, key: str) -> str:
        name = f"_v{len(self.lines)}"
        self.lines.append(f"{name} = {text}")
        self._memo[key] = name
        return name

    def expression(self, e) -> str:
        if isinstance(e, (int, float)):
            return _constant(e)
        if not isinstance(e, Expression):
            e = Expression(e)
        kind = e.get_kind()
        if kind == ExpressionKind.Constant:
            return _constant(e.Evaluate())
        if kind == ExpressionKind.Var:
            (variable,) = e.GetVariables()
            try:
                return self.names[variable.get_id()]
            except KeyError:
                raise Untranslatable(f"free variable {variable.get_name()}") from None
        key = str(e)
        if key in self._memo:
            return self._memo[key]
        _, args = e.Unapply()
        if kind == ExpressionKind.Add:
            text = " + ".join(self.expression(a) for a in args)
        elif kind == ExpressionKind.Mul:
            text = " * ".join(self.expression(a) for a in args)
        elif kind == ExpressionKind.Div:
            text = f"{self.expression(args[0])} / {self.expression(args[1])}"
        elif kind == ExpressionKind.Pow:
            text = f"{self.expression(args[0])} ** {self.expression(args[1])}"
        elif kind in _UNARY:
            text = f"{_UNARY[kind]}({self.expression(args[0])})"
        elif kind in _BINARY:
            text = f"{_BINARY[kind]}({self.expression(args[0])}, {self.expression(args[1])})"
        elif kind == ExpressionKind.IfThenElse:
            condition = self.formula(args[0])
            then, other = self.expression(args[1]), self.expression(args[2])
            text = f"np.where({condition}, {then}, {other})"
        else:
            raise Untranslatable(f"expression kind {kind.name}: {key[:80]}")
        return self._temporary(f"({text})", key)

    def formula(self, f) -> str:
        kind = f.get_kind()
        if kind == FormulaKind.True_:
            return "True"
        if kind == FormulaKind.False_:
            return "False"
        key = f"formula {f}"
        if key in self._memo:
            return self._memo[key]
        _, args = f.Unapply()
        if kind in _COMPARISON:
            left, right = self.expression(args[0]), self.expression(args[1])
            text = f"({left} {_COMPARISON[kind]} {right})"
        elif kind == FormulaKind.And:
            text = " & ".join(f"np.asarray({self.formula(a)})" for a in args)
        elif kind == FormulaKind.Or:
            text = " | ".join(f"np.asarray({self.formula(a)})" for a in args)
        elif kind == FormulaKind.Not:
            text = f"np.logical_not({self.formula(args[0])})"
        else:
            raise Untranslatable(f"formula kind {kind.name}: {str(f)[:80]}")
        return self._temporary(f"({text})", key)


class NumpyReadout:
    """The signals ``{name: expressions}`` as one numpy function of the samples.

    ``time``: the time Variable; ``state``: the state Variables (columns of the sample
    matrix); ``parameters``: [(name, Variables)] of per-run constants (e(0), x(0)).
    :meth:`evaluate` returns {signal: array (samples x entries)}.
    """

    _CACHE: dict = {}  # generated source -> compiled function (one per loop structure)

    def __init__(self, time, state, parameters, signals: dict):
        names = {time.get_id(): "t"}
        names.update({v.get_id(): f"z[:, {i}]" for i, v in enumerate(state)})
        self.parameters = [name for name, _ in parameters]
        for name, variables in parameters:
            names.update({v.get_id(): f"{name}[{j}]" for j, v in enumerate(variables)})
        self.states = len(state)
        writer = _Writer(names)
        self.slices, outputs, start = {}, [], 0
        for signal, values in signals.items():
            outputs += [writer.expression(v) for v in values]
            self.slices[signal] = slice(start, start + len(values))
            start += len(values)
        self.size = start
        arguments = ", ".join(["t", "z", *self.parameters])
        body = [f"    {line}" for line in writer.lines]
        body.append(f"    return [{', '.join(outputs)}]")
        self.source = f"def readout({arguments}):\n" + "\n".join(body) + "\n"
        function = self._CACHE.get(self.source)
        if function is None:
            namespace = {"np": np}
            exec(compile(self.source, "<drake_osprey readout>", "exec"), namespace)  # noqa: S102
            function = self._CACHE[self.source] = namespace["readout"]
        self._function = function

    def evaluate(self, t, z, **parameters) -> dict:
        """Every signal at samples ``t`` (s, shape (N,)) and states ``z`` (N x states);
        ``parameters``: the per-run constants by name (e.g. ``e0=``, ``x0=``)."""
        t = np.asarray(t, dtype=float)
        z = np.asarray(z, dtype=float).reshape(len(t), self.states)
        args = [np.asarray(parameters[name], dtype=float) for name in self.parameters]
        with np.errstate(all="ignore"):  # np.where evaluates both branches
            columns = self._function(t, z, *args)
        stacked = np.empty((len(t), self.size))
        for j, column in enumerate(columns):
            stacked[:, j] = column  # broadcasts constants
        return {signal: stacked[:, cut].copy() for signal, cut in self.slices.items()}
