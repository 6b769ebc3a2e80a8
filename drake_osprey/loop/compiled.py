"""The fast path: each block's equations evaluated in Drake's C++ instead of Python.

Every function here evaluates the very functions of :mod:`drake_osprey.equations` that the
Python LeafSystems call, on symbolic variables, and builds a ``SymbolicVectorSystem`` (C++)
wrapped in a small Diagram with the same named ports as the Python block. A Python
LeafSystem costs about 10 us per callback here against 1-4 us for these C++ systems, and a
derivative evaluation of the closed loop makes several callbacks, so this is the main
speed lever (see README, "Speed").

The hybrid blocks (gust, reference command) are compiled the same way, with their switches
as ``if_then_else`` expressions, and keep their witness functions in small Python blocks
(:class:`SwitchingTimeWitnesses`, :class:`GustWitnesses`) that have no output: their
guards run a few times per integrator step, never per derivative evaluation. The robust
controller's e(0) is held by :class:`InitialErrorLatch`, a Python block whose output
depends only on its discrete state, so Drake caches it: it costs nothing per evaluation.
Per derivative evaluation of the compiled closed loop no Python code runs at all.
"""

from __future__ import annotations

import functools

import numpy as np
from pydrake.symbolic import MakeVectorVariable, Variable
from pydrake.systems.framework import DiagramBuilder, LeafSystem_, WitnessFunctionDirection
from pydrake.systems.primitives import Demultiplexer, Multiplexer, SymbolicVectorSystem
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_osprey.equations import (
    AnalyticMatrices,
    ControllerMatrices,
    analytic_controller,
    as_vector,
    gust_distance_rate,
    gust_disturbance,
    gust_end_guard,
    gust_onset_guard,
    plant_derivatives,
    reference_command,
    reference_model_derivatives,
    robust_controller,
)
from drake_osprey.scenario import (
    AircraftModel,
    ControllerParameters,
    GustParameters,
    ReferenceModelParameters,
    ReferenceSchedule,
    Weights,
)
from drake_osprey.systems.witnesses import (
    as_float,
    make_switch_witnesses,
    marker_event,
    pending_after,
    pending_gust_witnesses,
    time_as_float,
)

__all__ = [
    "GustWitnesses",
    "GustWitnesses_",
    "InitialErrorLatch",
    "InitialErrorLatch_",
    "SwitchingTimeWitnesses",
    "SwitchingTimeWitnesses_",
    "compiled_gust",
    "compiled_reference_command",
    "compiled_plant",
    "compiled_reference_model",
    "compiled_controller",
    "compiled_analytic_controller",
]


def _symbolic(function):
    """Builds expressions with numpy's invalid-value check off: numpy's object-array loops
    report floating-point flags left set by Drake's C++ (NaN placeholders), which are
    meaningless for symbolic arithmetic."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with np.errstate(invalid="ignore"):
            return function(*args, **kwargs)

    return wrapper


def _wrap(name, inputs, outputs, state=(), dynamics=(), time=None):
    """A Diagram around one SymbolicVectorSystem with named, split input/output ports.

    ``inputs``: list of (port name, variable vector); ``outputs``: list of (port name,
    expression vector). Returns the diagram.
    """
    if len(state) == 0:
        # Drake 1.51 aborts in SymbolicVectorSystem::DoCalcTimeDerivatives for a system
        # without state inside a continuous diagram; one inert state (zero derivative)
        # avoids it.
        state = MakeVectorVariable(1, f"{name}_inert")
        dynamics = np.array([0.0 * state[0]], dtype=object)
    builder = DiagramBuilder()
    input_vars = np.concatenate([v for _, v in inputs]) if inputs else np.array([])
    output_exprs = np.concatenate([np.asarray(e, dtype=object) for _, e in outputs])
    svs = builder.AddNamedSystem(
        f"{name}_cpp",
        SymbolicVectorSystem(
            time=time,
            state=np.asarray(state, dtype=object),
            input=input_vars,
            dynamics=np.asarray(dynamics, dtype=object),
            output=output_exprs,
        ),
    )
    if len(inputs) == 1:
        builder.ExportInput(svs.get_input_port(), inputs[0][0])
    elif inputs:
        mux = builder.AddNamedSystem(f"{name}_inputs", Multiplexer([len(v) for _, v in inputs]))
        builder.Connect(mux.get_output_port(), svs.get_input_port())
        for i, (port, _) in enumerate(inputs):
            builder.ExportInput(mux.get_input_port(i), port)
    if len(outputs) == 1:
        builder.ExportOutput(svs.get_output_port(), outputs[0][0])
    else:
        demux = builder.AddNamedSystem(
            f"{name}_outputs", Demultiplexer([len(e) for _, e in outputs])
        )
        builder.Connect(svs.get_output_port(), demux.get_input_port())
        for i, (port, _) in enumerate(outputs):
            builder.ExportOutput(demux.get_output_port(i), port)
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram


@_symbolic
def compiled_plant(model: AircraftModel, name: str = "plant"):
    """Eq. (1)-(2) in C++: ports ``control``, ``disturbance`` -> ``output``, ``state``."""
    n, m = model.n, model.m
    x = MakeVectorVariable(n, "x")
    u = MakeVectorVariable(m, "u")
    d = MakeVectorVariable(n, "d")
    xdot = plant_derivatives(model.A_matrix, model.B_matrix, model, x, u, d)
    y = as_vector(model.C_matrix @ x)
    return _wrap(
        name,
        [("control", u), ("disturbance", d)],
        [("output", y), ("state", x)],
        state=x,
        dynamics=xdot,
    )


@_symbolic
def compiled_reference_model(reference: ReferenceModelParameters, C, name="reference_model"):
    """Eq. (3)-(4) in C++: ``reference_command`` -> ``reference_output``, ``reference_state``."""
    C = np.asarray(C, dtype=float)
    m, n = C.shape
    x_m = MakeVectorVariable(n, "x_m")
    u_m = MakeVectorVariable(m, "u_m")
    xdot = reference_model_derivatives(reference.A_m_matrix, reference.B_m_matrix, x_m, u_m)
    return _wrap(
        name,
        [("reference_command", u_m)],
        [("reference_output", as_vector(C @ x_m)), ("reference_state", x_m)],
        state=x_m,
        dynamics=xdot,
    )


@_symbolic
def compiled_reference_command(schedule: ReferenceSchedule, name: str = "reference_command"):
    """Eq. (53) in C++ (output ``reference_command``) plus its switching-time witnesses."""
    t = Variable("t")
    law = _wrap(f"{name}_law", [], [("reference_command", reference_command(schedule, t))], time=t)
    builder = DiagramBuilder()
    law = builder.AddNamedSystem(f"{name}_law", law)
    builder.AddNamedSystem(f"{name}_witnesses", SwitchingTimeWitnesses(schedule.switching_times()))
    builder.ExportOutput(law.GetOutputPort("reference_command"), "reference_command")
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram


@_symbolic
def compiled_gust(gust: GustParameters, n: int, name: str = "gust"):
    """Eq. (51) in C++ (``velocity`` -> ``disturbance``) plus :class:`GustWitnesses`."""
    t = Variable("t")
    d_g = MakeVectorVariable(1, "d_g")
    v = MakeVectorVariable(1, "v")
    rate = gust_distance_rate(gust, t, d_g[0], v[0])
    law = _wrap(
        f"{name}_law",
        [("velocity", v)],
        [("disturbance", gust_disturbance(gust, t, d_g[0])), ("distance", d_g)],
        state=d_g,
        dynamics=np.array([rate], dtype=object),
        time=t,
    )
    builder = DiagramBuilder()
    law = builder.AddNamedSystem(f"{name}_law", law)
    witnesses = builder.AddNamedSystem(f"{name}_witnesses", GustWitnesses(gust))
    builder.Connect(law.GetOutputPort("distance"), witnesses.GetInputPort("distance"))
    builder.ExportInput(law.GetInputPort("velocity"), "velocity")
    builder.ExportOutput(law.GetOutputPort("disturbance"), "disturbance")
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram


@_symbolic
def compiled_controller(
    D, controller: ControllerParameters, weights: Weights, name: str = "controller"
):
    """Eq. (23)-(24) in C++ plus an :class:`InitialErrorLatch` for e(0).

    Ports as the Python controller: ``output``, ``reference_output`` -> ``control``,
    ``w_hat``, ``tracking_error``. Continuous state [int e, int Sgn(e)].
    """
    m = np.asarray(D).shape[0]
    c = ControllerMatrices.from_parameters(D, controller, weights)
    y = MakeVectorVariable(m, "y")
    y_m = MakeVectorVariable(m, "y_m")
    e0 = MakeVectorVariable(m, "e0")
    z_e = MakeVectorVariable(m, "int_e")
    z_s = MakeVectorVariable(m, "int_sgn_e")
    u, w_hat, e, de, dsgn = robust_controller(c, y, y_m, z_e, z_s, e0)
    law = _wrap(
        f"{name}_law",
        [("output", y), ("reference_output", y_m), ("initial_error", e0)],
        [("control", u), ("w_hat", w_hat), ("tracking_error", e)],
        state=np.concatenate([z_e, z_s]),
        dynamics=np.concatenate([de, dsgn]),
    )
    builder = DiagramBuilder()
    law = builder.AddNamedSystem(f"{name}_law", law)
    latch = builder.AddNamedSystem("initial_error_latch", InitialErrorLatch(m))
    builder.Connect(latch.GetOutputPort("initial_error"), law.GetInputPort("initial_error"))
    for port in ("output", "reference_output"):
        builder.ExportInput(law.GetInputPort(port), port)
        builder.ConnectInput(port, latch.GetInputPort(port))
    for port in ("control", "w_hat", "tracking_error"):
        builder.ExportOutput(law.GetOutputPort(port), port)
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram


@_symbolic
def compiled_analytic_controller(
    model: AircraftModel,
    reference: ReferenceModelParameters,
    weights: Weights,
    name: str = "analytic_controller",
):
    """Eq. (8), (9), (19) in C++: ``state``, ``reference_state``, ``reference_command``,
    ``disturbance`` -> ``w``, ``optimal_control``."""
    n, m = model.n, model.m
    a = AnalyticMatrices.from_parameters(model, reference, weights)
    x = MakeVectorVariable(n, "x")
    x_m = MakeVectorVariable(n, "x_m")
    u_m = MakeVectorVariable(m, "u_m")
    d = MakeVectorVariable(n, "d")
    w, u_star = analytic_controller(a, model, x, x_m, u_m, d)
    diagram = _wrap(
        name,
        [("state", x), ("reference_state", x_m), ("reference_command", u_m), ("disturbance", d)],
        [("w", w), ("optimal_control", u_star)],
    )
    return diagram


@TemplateSystem.define("InitialErrorLatch_")
def InitialErrorLatch_(T):
    class Impl(LeafSystem_[T]):
        """Holds e(0) = y(0) - y_m(0), captured by an initialization event (eq. 24).

        Ports: inputs ``output`` (y), ``reference_output`` (y_m); output ``initial_error``.
        The output depends only on the discrete state, so it is cached between events.
        """

        def _construct(self, m: int, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self._m = m
            self._y = self.DeclareVectorInputPort("output", m)
            self._y_m = self.DeclareVectorInputPort("reference_output", m)
            self._index = self.DeclareDiscreteState(m)
            self.DeclareStateOutputPort("initial_error", self._index)
            self.DeclareInitializationDiscreteUpdateEvent(self._capture)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._m, converter=converter)

        def _capture(self, context, discrete_state):
            e0 = self._y.Eval(context) - self._y_m.Eval(context)
            discrete_state.get_mutable_vector(self._index).SetFromVector(as_vector(e0))

    return Impl


InitialErrorLatch = InitialErrorLatch_[None]


@TemplateSystem.define("SwitchingTimeWitnesses_")
def SwitchingTimeWitnesses_(T):
    class Impl(LeafSystem_[T]):
        """One witness function per switching time t_k (guard t - t_k), no ports."""

        def _construct(self, times, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self._times = tuple(sorted(float(t) for t in times))
            self._witnesses = make_switch_witnesses(self, self._times, T)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._times, converter=converter)

        def DoGetWitnessFunctions(self, context):
            return pending_after(self._times, self._witnesses, time_as_float(context))

    return Impl


SwitchingTimeWitnesses = SwitchingTimeWitnesses_[None]


@TemplateSystem.define("GustWitnesses_")
def GustWitnesses_(T):
    class Impl(LeafSystem_[T]):
        """The gust's witnesses (onset t = t1, end d_g = 2H) on a ``distance`` input."""

        def _construct(self, gust: GustParameters, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self._gust = gust
            self._distance = self.DeclareVectorInputPort("distance", 1)
            direction = WitnessFunctionDirection.kNegativeThenNonNegative
            self._onset = self.MakeWitnessFunction(
                "gust onset (t = t1)",
                direction,
                lambda c: gust_onset_guard(gust, c.get_time()),
                marker_event(T),
            )
            self._end = self.MakeWitnessFunction(
                "gust end (d_g = 2H)",
                direction,
                lambda c: gust_end_guard(gust, self._distance.Eval(c)[0]),
                marker_event(T),
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._gust, converter=converter)

        def DoGetWitnessFunctions(self, context):
            if not self._gust.enabled:
                return []
            distance = as_float(self._distance.Eval(context)[0])
            return pending_gust_witnesses(
                self._gust, time_as_float(context), distance, self._onset, self._end
            )

    return Impl


GustWitnesses = GustWitnesses_[None]
