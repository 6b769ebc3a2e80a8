"""Signals computed after a run from the same symbolic expressions, on every sample at once.

The fused loop (:mod:`drake_osprey.loop.fused`) logs only its state z' during the run;
every signal of :data:`~drake_osprey.loop.ports.SIGNALS` (y, e, u, w_hat, w, u*, ...)
is a function of (t, z', e(0), x(0)) given by the expressions the ``ToSymbolic()`` form
of the blocks produced. Rather than evaluating a many-entry output at every integrator
step inside the run, :class:`NumpyReadout` evaluates them once after the run, vectorised
over the samples with numpy (the same expression trees, written as numpy source:
``if_then_else`` becomes ``np.where``, comparisons are element-wise). Within double
rounding the values equal the ``SymbolicVectorSystem`` output at each sample (tested).
"""

from __future__ import annotations

import numpy as np

from drake_osprey.symbolic.codegen import NumpySourceWriter, Untranslatable

__all__ = ["NumpyReadout", "Untranslatable"]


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
        writer = NumpySourceWriter(names)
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
