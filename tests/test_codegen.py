"""The engine's code generator (drake_osprey.symbolic.codegen) against Drake's own
``Expression.Evaluate``: shared subexpressions, if_then_else evaluated lazily."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.symbolic import Variable, cos, if_then_else, log, sin

from drake_osprey.symbolic.codegen import NumpySourceWriter, SourceWriter


def _compile(writer_class, expressions, variables):
    """A Python function f(x, y) returning the expressions, from the writer's source."""
    names = {v.get_id(): name for v, name in zip(variables, ("x", "y"))}
    writer = writer_class(names)
    outputs = [writer.expression(e) for e in expressions]
    body = "\n".join(f"    {line}" for line in writer.lines)
    text = f"def f(x, y):\n{body}\n    return [{', '.join(outputs)}]\n"
    namespace = {"math": math, "np": np}
    exec(text, namespace)  # the generated code, as the engine writes it for numba
    return namespace["f"], text


@pytest.fixture
def case():
    x, y = Variable("x"), Variable("y")
    shared = sin(x) * y  # used inside a branch, outside, and in the other branch
    expressions = [
        if_then_else(x > 0, shared + 1.0, 2.0 * shared) + shared,
        if_then_else(y < 0, cos(x) * if_then_else(x > 0.5, shared, -shared), shared**2),
        shared * cos(x),
    ]
    return x, y, expressions


def test_generated_code_equals_evaluate(case):
    x, y, expressions = case
    f, _ = _compile(SourceWriter, expressions, (x, y))
    g, _ = _compile(NumpySourceWriter, expressions, (x, y))
    rng = np.random.default_rng(4)
    for xv, yv in rng.uniform(-2, 2, size=(200, 2)):
        env = {x: xv, y: yv}
        expected = [e.Evaluate(env) for e in expressions]
        np.testing.assert_allclose(f(xv, yv), expected, rtol=1e-15, atol=1e-15)
        np.testing.assert_allclose(g(xv, yv), expected, rtol=1e-15, atol=1e-15)


def test_untaken_branch_is_not_evaluated():
    """if_then_else(x > 0, log(x), 0) at x = -1: the scalar code never calls math.log
    (which raises for a negative argument); the element-wise code evaluates both."""
    x, y = Variable("x"), Variable("y")
    expression = if_then_else(x > 0, log(x), 0.0 * y)
    f, text = _compile(SourceWriter, [expression], (x, y))
    assert "if " in text and "else:" in text
    assert f(-1.0, 0.0) == [0.0]
    assert f(math.e, 0.0) == [pytest.approx(1.0, rel=1e-15)]
    eager, _ = _compile(NumpySourceWriter, [expression], (x, y))
    with np.errstate(invalid="ignore"):
        assert eager(np.array(-1.0), np.array(0.0))[0] == 0.0


def test_flatten_affine_keeps_the_functions():
    """symbolic.affine.flatten_affine regroups nested scaled sums into one affine sum plus the
    other terms: the same values as the original at random points (1e-14 relative), the
    affine part collected (fewer occurrences of the variables), the rest untouched."""
    from pydrake.symbolic import Variable as V
    from pydrake.symbolic import tanh

    from drake_osprey.symbolic.affine import flatten_affine

    x, y, z, t = V("x"), V("y"), V("z"), V("t")
    expressions = [
        0.5 * (x - 2.0 * (y + 3.0 * (x - z))) + 4.0 * sin(x) - 1.5 * (2.0 - y),
        2.0 * (x * y + 3.0 * z) + if_then_else(t >= 1.0, 0.2 * x, -y) + 7.0,
        -3.0 * (tanh(10.0 * (x - y)) + z) + t,
        3.0,
    ]
    flat = flatten_affine(expressions, [x, y, z])
    rng = np.random.default_rng(5)
    for values in rng.uniform(-2, 2, size=(100, 4)):
        env = dict(zip((x, y, z, t), values))
        for before, after in zip(expressions, flat):
            a, b = (
                before.Evaluate(env) if hasattr(before, "Evaluate") else before,
                after.Evaluate(env),
            )
            assert b == pytest.approx(a, rel=1e-14, abs=1e-14)
    # 0.5 (x - 2 (y + 3 (x - z))) - 1.5 (2 - y) = -2.5 x + 0.5 y + 3 z - 3: x, y, z once each
    assert str(flat[0]).count("x") == 2  # once in the sum, once in sin(x)
    assert "tanh" in str(flat[2])
