"""A plain Drake ``Simulator`` for the loop: :func:`configure_simulator`.

It does what a user of the blocks would otherwise have to know: applies the scenario's
``SimulatorConfig``, sets the *context* accuracy (Drake isolates witness functions, here
the step-input switching times and the gust's onset and end, only with it;
``ApplySimulatorConfig`` sets just the integrator's), sets the minimum step size
(``Scenario.minimum_step``), writes the initial conditions, seeds the sensor noise and
attaches a :class:`DivergenceMonitor` that stops a run whose state turns NaN/inf or leaves
``divergence_bound``, naming the time and the signal.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig
from pydrake.systems.framework import Diagram, EventStatus

__all__ = ["DivergenceMonitor", "configure_simulator", "state_entry_names"]


def _leaves(system):
    """The leaf systems of ``system`` in the order of its continuous state vector."""
    if isinstance(system, Diagram):
        for sub in system.GetSystems():
            yield from _leaves(sub)
    else:
        yield system


def state_entry_names(diagram, loop) -> tuple[list[str], dict]:
    """A name for every entry of ``diagram``'s continuous state vector, and
    [(root slice, fused internals)] where the fused loop's deviation state z' lies."""
    layouts = loop.state_layouts()
    fused = loop.internals.fused
    by_id = {}
    for block, layout in layouts.items():
        system = loop.blocks.get(block)
        if system is not None:
            by_id[id(system)] = layout.entry_names()
    fused_names = None
    if fused is not None:
        fused_names = [""] * fused.system.num_continuous_states()
        for block, cut in fused.state_slices.items():
            fused_names[cut] = layouts[block].entry_names()
    names, fused_at, start = [], [], 0
    for system in _leaves(diagram):
        size = system.num_continuous_states()
        if fused is not None and system is fused.system:
            entries = fused_names
            fused_at.append((slice(start, start + size), fused))
        else:
            entries = by_id.get(id(system)) or [f"{system.get_name()}[{i}]" for i in range(size)]
        names += list(entries)
        start += size
    return names, fused_at


def _quadrature_slice(diagram, quadrature, first: int = 0) -> slice:
    """The slice of ``diagram``'s continuous state that holds the integrals of the
    quadrature system (or None: an empty slice): its states from ``first`` on."""
    start = 0
    for system in _leaves(diagram):
        size = system.num_continuous_states()
        if system is quadrature:
            return slice(start + first, start + size)
        start += size
    return slice(0, 0)


class DivergenceMonitor:
    """Simulator monitor: fails the run when the loop's state is non-finite or its largest
    entry exceeds ``bound``; ``failure`` then holds time, signal and value."""

    def __init__(self, diagram, loop, bound: float):
        self.diagram = diagram
        self.bound = float(bound)
        self.names, self._fused_at = state_entry_names(diagram, loop)
        internals = loop.internals
        self._ignored = _quadrature_slice(
            diagram, internals.quadrature, internals.quadrature_start
        )
        ignored = self._ignored.stop - self._ignored.start
        self._offset = None
        self._offset_peak = 0.0
        # the quick test applies when the fused core holds every non-inert state
        self._quick_core = None
        if len(self._fused_at) == 1:
            fused = self._fused_at[0][1]
            core = fused.system
            inert = fused.inert_states
            if internals.quadrature is core:
                # inside the core: the quick test reads them too, scaled by SCALE to far
                # below the bound, so it stays a sufficient test
                ignored = 0
            if diagram.num_continuous_states() == core.num_continuous_states() + inert + ignored:
                self._quick_core = core
        self.failure: dict = {}

    @property
    def quick_core(self):
        """The fused core whose own state vector the quick test reads (it holds every
        non-inert state of the diagram), or None when the quick test does not apply."""
        return self._quick_core

    @property
    def offset_peak(self) -> float | None:
        """max |z(0)| of the fused loop (state units), None before :meth:`state` has read
        z(0) at the run's start."""
        return None if self._offset is None else self._offset_peak

    def state(self, root_context) -> np.ndarray:
        """The diagram's continuous state with the fused loop's deviation state z' turned
        back into the blocks' state z = z' + z(0)."""
        x = root_context.get_continuous_state_vector().CopyToVector()
        x[self._ignored] = 0.0  # the run's integrals, not the loop's state
        if self._fused_at:
            if self._offset is None or root_context.get_time() <= 0.0:
                self._offset = np.zeros_like(x)
                for cut, fused in self._fused_at:
                    self._offset[cut] = fused.offset(root_context)
                self._offset_peak = float(np.max(np.abs(self._offset), initial=0.0))
            x += self._offset
        return x

    def quick(self, root_context) -> bool:
        """True when the state is certainly finite and within the bound (a sufficient
        test, cheaper than :meth:`__call__`): on the fused loop alone,
        max |z'| + max |z(0)| <= bound read from the core's own state vector (the
        readouts' inert states are always zero). False means "run the full test"."""
        fused = self._quick_core
        if fused is None or self._offset is None:
            return False
        raw = fused.GetMyContextFromRoot(root_context).get_continuous_state_vector()
        return np.abs(raw.CopyToVector()).max() + self._offset_peak <= self.bound

    def __call__(self, root_context):
        x = self.state(root_context)
        # one numpy reduction per step; NaN fails the comparison, so it is caught too
        if np.max(np.abs(x), initial=0.0) <= self.bound:
            return EventStatus.Succeeded()
        signal, value = self._find_bad(x)
        self.failure.update(time=root_context.get_time(), signal=signal, value=value)
        return EventStatus.Failed(self.diagram, f"{signal} = {value}")

    def _find_bad(self, x):
        for name, value in zip(self.names, x):
            if not math.isfinite(value):
                return name, f"{value}"
            if abs(value) > self.bound:
                return name, f"{value:.6g} (|.| > divergence_bound {self.bound:g})"
        return "state", "?"

    def message(self) -> str:
        """The failure as one line: the time (s), the state entry and its value."""
        f = self.failure
        return f"simulation diverged at t = {f['time']:.6g} s: {f['signal']} = {f['value']}"

    def fastest_entry(self, root_context) -> str:
        """The state entry changing fastest relative to its size (|xdot_i| / max(1, |x_i|)):
        the one that drives the step size down. Drake's Python bindings do not expose the
        integrator's error estimate."""
        try:
            x = self.state(root_context)
            xdot = self.diagram.EvalTimeDerivatives(root_context).CopyToVector()
        except RuntimeError:
            return "integrator"
        rate = np.abs(xdot) / np.maximum(1.0, np.abs(x))
        if rate.size != len(self.names) or rate.size == 0:
            return "integrator"
        rate = np.where(np.isfinite(rate), rate, np.inf)
        return self.names[int(np.argmax(rate))]


def configure_simulator(simulator, loop, scenario=None, *, monitor: bool = True):
    """Prepares a plain ``Simulator`` of a diagram that holds ``loop`` (see module
    docstring); ``scenario`` defaults to the loop's. Returns the DivergenceMonitor (or
    None with ``monitor=False``). Call it before ``Initialize``/``AdvanceTo``."""
    scenario = loop.scenario if scenario is None else scenario
    config = scenario.simulator
    ApplySimulatorConfig(config, simulator)
    if config.use_error_control or scenario.minimum_step_size > 0:
        integrator = simulator.get_mutable_integrator()
        integrator.set_requested_minimum_step_size(scenario.minimum_step)
        integrator.set_throw_on_minimum_step_size_violation(True)
    context = simulator.get_mutable_context()
    context.SetAccuracy(config.accuracy)  # witness isolation needs the context accuracy
    loop.set_initial_conditions(context)
    loop.seed_noise(context)
    if not monitor:
        return None
    watcher = DivergenceMonitor(simulator.get_system(), loop, scenario.divergence_bound)
    simulator.set_monitor(watcher)
    return watcher
