"""Python source (for numba) from ``pydrake.symbolic`` expressions.

:class:`SourceWriter` walks an ``Expression``/``Formula`` tree with ``get_kind()`` and
``Unapply()`` and writes one assignment per distinct subexpression (common subexpressions
are shared: equal subtrees, found by their text, get one temporary). Only the kinds listed
in ``_UNARY``/``_BINARY`` and the arithmetic, comparison, logic and ``if_then_else`` nodes
are translated; anything else raises :class:`Untranslatable` (the caller falls back to
Drake). Constants are written with ``repr`` (exact round trip of the double).
"""

from __future__ import annotations

import math

from pydrake.symbolic import Expression, ExpressionKind, Formula, FormulaKind

__all__ = ["NumpySourceWriter", "SourceWriter", "Untranslatable"]


class Untranslatable(ValueError):
    """An expression node the code generator does not translate."""


_UNARY = {
    ExpressionKind.Sin: "math.sin",
    ExpressionKind.Cos: "math.cos",
    ExpressionKind.Tan: "math.tan",
    ExpressionKind.Asin: "math.asin",
    ExpressionKind.Acos: "math.acos",
    ExpressionKind.Atan: "math.atan",
    ExpressionKind.Sinh: "math.sinh",
    ExpressionKind.Cosh: "math.cosh",
    ExpressionKind.Tanh: "math.tanh",
    ExpressionKind.Exp: "math.exp",
    ExpressionKind.Log: "math.log",
    ExpressionKind.Sqrt: "math.sqrt",
    ExpressionKind.Abs: "abs",
    ExpressionKind.Ceil: "math.ceil",
    ExpressionKind.Floor: "math.floor",
}
_BINARY = {
    ExpressionKind.Atan2: "math.atan2",
    ExpressionKind.Min: "min",
    ExpressionKind.Max: "max",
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
        return "math.nan"
    if math.isinf(value):
        return "math.inf" if value > 0 else "(-math.inf)"
    return repr(value) if value >= 0 else f"({value!r})"


class SourceWriter:
    """Straight-line code for a set of expressions.

    ``names``: Variable id -> the Python name it has in the generated code (e.g. ``z[3]``).
    ``expression(e)`` returns the text that holds ``e`` after ``lines`` (a list of
    statements, indented by the caller).
    """

    #: the scalar (math module) dialect numba compiles; :class:`NumpySourceWriter` the
    #: element-wise one
    unary = _UNARY
    binary = _BINARY

    @staticmethod
    def constant(value: float) -> str:
        """Source for a double constant (exact round trip)."""
        return _constant(value)

    @staticmethod
    def if_then_else(condition: str, then: str, other: str) -> str:
        """Source for if_then_else(condition, then, other)."""
        return f"{then} if {condition} else {other}"

    @staticmethod
    def conjunction(parts: list[str], operator: str) -> str:
        """Source for the ``"and"``/``"or"`` of formula sources ``parts``."""
        return f" {operator} ".join(f"({part})" for part in parts)

    @staticmethod
    def negation(part: str) -> str:
        """Source for the logical not of a formula source."""
        return f"not ({part})"

    #: if_then_else as an ``if`` statement that evaluates only the branch taken (the
    #: scalar dialect): the paper loop's reference sin(t) and gust cos(.) are used only
    #: inside their time windows, so they are not computed at every right-hand side
    lazy_branches = True

    def __init__(self, names: dict[int, str], prefix: str = "_v"):
        self.names = names
        self.prefix = prefix
        self.lines: list[str] = []
        self._memo: dict[str, str] = {}
        self._count = 0
        self._indent = ""

    def _name(self) -> str:
        name = f"{self.prefix}{self._count}"
        self._count += 1
        return name

    def _temporary(self, text: str, key: str) -> str:
        name = self._name()
        self.lines.append(f"{self._indent}{name} = {text}")
        self._memo[key] = name
        return name

    def _branch(self, name: str, expr) -> None:
        """Writes ``name = expr`` one level deeper; the temporaries it makes stay local to
        the branch (forgotten afterwards: the other branch and what follows never see
        them)."""
        saved, indent = dict(self._memo), self._indent
        self._indent = indent + "    "
        text = self.expression(expr)
        self.lines.append(f"{self._indent}{name} = {text}")
        self._memo, self._indent = saved, indent

    def _lazy_if_then_else(self, args, key: str) -> str:
        condition = self.formula(args[0])
        name = self._name()
        self.lines.append(f"{self._indent}if {condition}:")
        self._branch(name, args[1])
        self.lines.append(f"{self._indent}else:")
        self._branch(name, args[2])
        self._memo[key] = name
        return name

    def expression(self, expr) -> str:
        """Python source for the symbolic expression (or constant) ``expr``; shared
        subexpressions become local variables in ``self.lines``."""
        e = expr
        if isinstance(e, (int, float)):
            return self.constant(e)
        if not isinstance(e, Expression):
            e = Expression(e)
        kind = e.get_kind()
        if kind == ExpressionKind.Constant:
            return self.constant(e.Evaluate())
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
        elif kind in self.unary:
            text = f"{self.unary[kind]}({self.expression(args[0])})"
        elif kind in self.binary:
            text = f"{self.binary[kind]}({self.expression(args[0])}, {self.expression(args[1])})"
        elif kind == ExpressionKind.IfThenElse and self.lazy_branches:
            return self._lazy_if_then_else(args, key)
        elif kind == ExpressionKind.IfThenElse:
            condition = self.formula(args[0])
            then, other = self.expression(args[1]), self.expression(args[2])
            text = self.if_then_else(condition, then, other)
        else:
            raise Untranslatable(f"expression kind {kind.name}: {key[:80]}")
        return self._temporary(text, key)

    def formula(self, f: Formula) -> str:
        """Python source for the symbolic formula f (a comparison or a conjunction of
        them, as in if-then-else expressions)."""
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
            text = f"{left} {_COMPARISON[kind]} {right}"
        elif kind == FormulaKind.And:
            text = self.conjunction([self.formula(a) for a in args], "and")
        elif kind == FormulaKind.Or:
            text = self.conjunction([self.formula(a) for a in args], "or")
        elif kind == FormulaKind.Not:
            text = self.negation(self.formula(args[0]))
        else:
            raise Untranslatable(f"formula kind {kind.name}: {str(f)[:80]}")
        return self._temporary(text, key)


_NUMPY_UNARY = {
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
_NUMPY_BINARY = {
    ExpressionKind.Atan2: "np.arctan2",
    ExpressionKind.Min: "np.minimum",
    ExpressionKind.Max: "np.maximum",
}


class NumpySourceWriter(SourceWriter):
    """The same walk, written element-wise for numpy arrays (``np`` in the namespace):
    numpy functions, ``np.where`` for if_then_else, ``&``/``|``/``np.logical_not``."""

    unary = _NUMPY_UNARY
    binary = _NUMPY_BINARY
    lazy_branches = False  # element-wise: both branches, np.where

    @staticmethod
    def constant(value: float) -> str:
        """Source for a double constant (``np.nan``/``np.inf`` for the special values)."""
        return _constant(value).replace("math.", "np.")

    @staticmethod
    def if_then_else(condition: str, then: str, other: str) -> str:
        """``np.where`` (both branches are evaluated)."""
        return f"np.where({condition}, {then}, {other})"

    @staticmethod
    def conjunction(parts: list[str], operator: str) -> str:
        """Element-wise ``&`` / ``|`` of the formula sources ``parts``."""
        symbol = "&" if operator == "and" else "|"
        return f" {symbol} ".join(f"np.asarray({part})" for part in parts)

    @staticmethod
    def negation(part: str) -> str:
        """Element-wise not."""
        return f"np.logical_not({part})"
