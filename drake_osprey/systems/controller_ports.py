"""What every controller block of the loop shares: its checks, its ports and how it gets e(0).

The robust, self-tuning, discrete-time and LQR controllers all read ``output`` (y) and
``reference_output`` (y_m) and write ``control`` (u), ``w_hat`` and ``tracking_error``
(e = y - y_m), so the loop can swap one for another (``controller.kind``). This module is
the one place that checks their constructor arguments (:func:`checked_D`,
:func:`checked_lqr_gains`) and declares their common ports. :class:`ControllerPorts` gives
them one set of Drake-style accessors (by port name, so each block declares its ports as it
needs), the measurement inputs, the held outputs of the discrete-time ones, and, for the
continuous robust ones (eq. 23-24, with or without self-tuning), their outputs, their state
derivative written in the order of their layout and the initialization event that captures
e(0) = y(0) - y_m(0) of eq. (24) when the layout has ``initial_error``.
:class:`SampledController` adds what the two discrete-time controllers share: the sample
period h = 1 / f_s, its numeric parameter and their two events.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydrake.systems.framework import BasicVector_, EventStatus

from drake_osprey.equations import ControllerMatrices
from drake_osprey.scalar import as_vector
from drake_osprey.systems.layout import HasStateLayout, StateLayout
from drake_osprey.systems.template import Port

__all__ = [
    "CONTROLLER_INPUTS",
    "CONTROLLER_OUTPUTS",
    "INITIAL_ERROR_INPUT",
    "ControllerPorts",
    "SampledController",
    "checked_D",
    "checked_lqr_gains",
]

#: the measurement inputs every controller block has (its documented ports)
CONTROLLER_INPUTS = (
    Port("input", "output", "m", "output units (rad/s, m/s)", "y, the measured output"),
    Port("input", "reference_output", "m", "output units", "y_m of eq. (4)"),
)
#: the outputs every controller block has (its documented ports)
CONTROLLER_OUTPUTS = (
    Port("output", "control", "m", "input units", "u of eq. (23)"),
    Port("output", "w_hat", "m", "input units", "w_hat of eq. (24) (zeros for LQR)"),
    Port("output", "tracking_error", "m", "output units", "e = y - y_m"),
)
#: e(0) as an input, for the blocks that take ``initial_error_input``
INITIAL_ERROR_INPUT = Port(
    "input", "initial_error", "m", "output units", "e(0) of eq. (24)", "initial_error_input"
)


def checked_D(D) -> np.ndarray:
    """D = diag(+-1) of Lemma 1 as a float m x m array; ValueError naming ``D`` otherwise."""
    D = np.array(D, dtype=float)
    m = D.shape[0]
    if D.shape != (m, m) or not np.array_equal(np.abs(D), np.eye(m)):
        raise ValueError(f"D: must be diagonal with entries +-1, got {D.tolist()}")
    return D


def checked_lqr_gains(K_x, K_z) -> tuple[np.ndarray, np.ndarray]:
    """(K_x, K_z) of u = -K_x x - K_z int e as float arrays, K_x m x n and K_z m x m;
    ValueError naming ``K_z`` when its shape does not match K_x's m."""
    K_x, K_z = np.array(K_x, dtype=float), np.array(K_z, dtype=float)
    m, _ = K_x.shape
    if K_z.shape != (m, m):
        raise ValueError(f"K_z: must be {m} x {m}, got shape {K_z.shape}")
    return K_x, K_z


class ControllerPorts(HasStateLayout):
    """Mixin for a controller LeafSystem (see module docstring)."""

    def get_output_input_port(self):
        """y, the measured output of eq. (2): m entries [output units: rad/s or m/s for the paper's
        model].
        """
        return self.GetInputPort("output")

    def get_reference_output_input_port(self):
        """y_m, the reference model's output of eq. (4): m entries [output units]."""
        return self.GetInputPort("reference_output")

    def get_control_output_port(self):
        """u, the control of eq. (23): m entries [input units; the paper states none]."""
        return self.GetOutputPort("control")

    def get_w_hat_output_port(self):
        """w_hat, the uncertainty estimate of eq. (24): m entries [input units, as D^-1 u: u = -D
        (w_hat + R^-1 e)].
        """
        return self.GetOutputPort("w_hat")

    def get_tracking_error_output_port(self):
        """e = y - y_m, the output tracking error: m entries [output units]."""
        return self.GetOutputPort("tracking_error")

    def get_initial_error_input_port(self):
        """e(0) = y(0) - y_m(0), when the block reads it as an input (``initial_error_input``): m
        entries [output units]. Raises RuntimeError when the block has no such input.
        """
        if not self.HasInputPort("initial_error"):
            raise RuntimeError("initial_error: this controller has no initial_error input")
        return self.GetInputPort("initial_error")

    # ------------------------------------------------------------ declarations
    def _declare_measurements(self, m: int, layout: StateLayout) -> None:
        """Keeps ``layout`` (the state is declared from it) and declares the inputs
        ``output`` (y) and ``reference_output`` (y_m), m entries each."""
        self._layout = layout
        self._y = self.DeclareVectorInputPort("output", m)
        self._y_m = self.DeclareVectorInputPort("reference_output", m)

    def _declare_robust(self, D, controller, weights, layout: StateLayout) -> None:
        """The robust controllers' part (eq. 23-24): their matrices (``self._c``) from the
        checked D and the scenario's parameters, the layout and the measurement inputs."""
        self._c = ControllerMatrices.from_parameters(D, controller, weights)
        self._declare_measurements(D.shape[0], layout)

    def _declare_gain_parameters(self, T) -> None:
        """The gains of eq. (23)-(24) as numeric parameters (defaults: ``self._c``'s), read
        by :meth:`_matrices`: ``K``, ``beta``, ``Lambda`` and ``R_inv`` (m x m each,
        row-major) and the boundary-layer width (output units), so that the compiled engine
        takes them at run time and a tuning search compiles once."""
        c = self._c
        self._gain_parameters = {
            name: self.DeclareNumericParameter(
                BasicVector_[T](np.asarray(value, dtype=float).reshape(-1))
            )
            for name, value in (
                ("K", c.K),
                ("beta", c.beta),
                ("Lambda", c.Lambda),
                ("R_inv", c.R_inv),
                ("width", [c.width]),
            )
        }

    def _matrices(self, context) -> ControllerMatrices:
        """``self._c`` with the gains of ``context``'s numeric parameters
        (:meth:`_declare_gain_parameters`)."""
        c = self._c
        m = c.K.shape[0]
        values = {
            name: context.get_numeric_parameter(index).CopyToVector()
            for name, index in self._gain_parameters.items()
        }
        return dataclasses.replace(
            c,
            K=values["K"].reshape(m, m),
            beta=values["beta"].reshape(m, m),
            Lambda=values["Lambda"].reshape(m, m),
            R_inv=values["R_inv"].reshape(m, m),
            width=values["width"][0],
        )

    def _declare_estimator_outputs(self, m: int) -> None:
        """``control`` and ``w_hat`` (the first two results of ``self._evaluate``) and
        ``tracking_error`` of a continuous robust controller, m entries each."""
        depends = {self.all_input_ports_ticket(), self.xc_ticket()}
        self.DeclareVectorOutputPort("control", m, self._calc_u, depends)
        self.DeclareVectorOutputPort("w_hat", m, self._calc_w_hat, depends)
        self.DeclareVectorOutputPort(
            "tracking_error", m, self._calc_e, {self.all_input_ports_ticket()}
        )

    def _declare_initial_error(self, m: int, initial_error_input: bool) -> None:
        """e(0) of eq. (24): an input ``initial_error`` (m entries), or, when the layout has
        ``initial_error``, the initialization event that captures it into the state."""
        self._e0 = None
        if initial_error_input:
            self._e0 = self.DeclareVectorInputPort("initial_error", m)
        else:
            self.DeclareInitializationUnrestrictedUpdateEvent(self._capture_initial_error)

    def _declare_held_outputs(self, group, labels, m: int) -> None:
        """An output port per name of ``labels`` (m entries each) that reads the group of
        that name of the discrete state ``group``: the values a sampled controller holds."""
        for label in labels:
            cut = self._layout.slice(label)
            self.DeclareVectorOutputPort(
                label,
                m,
                lambda context, output, cut=cut: output.SetFromVector(
                    context.get_discrete_state(group).CopyToVector()[cut]
                ),
                {self.xd_ticket()},
            )

    def _declare_zero_w_hat(self, m: int) -> None:
        """``w_hat`` = 0 (m entries) of a controller without an estimator (the LQR ones)."""
        self.DeclareVectorOutputPort(
            "w_hat", m, lambda c, out: out.SetFromVector(np.zeros(m)), {self.nothing_ticket()}
        )

    # ------------------------------------------------------------ calculations
    def _tracking_error(self, context):
        return self.get_output_input_port().Eval(context) - (
            self.get_reference_output_input_port().Eval(context)
        )

    def _calc_e(self, context, output):
        output.SetFromVector(as_vector(self._tracking_error(context)))

    def _calc_u(self, context, output):
        output.SetFromVector(self._evaluate(context)[0])

    def _calc_w_hat(self, context, output):
        output.SetFromVector(self._evaluate(context)[1])

    def _initial_error(self, context, state_view):
        """e(0): the ``initial_error`` input if the block has one, else the state's."""
        return self._e0.Eval(context) if self._e0 is not None else state_view.initial_error

    def _set_rates(self, derivatives, **rates) -> None:
        """Writes the state derivative in the order of the layout from the rate of each group
        (keyword per group name); e(0) is held, its rate is zero (in the rates' scalar type)."""
        values = []
        for name, _ in self._layout.groups:
            if name == "initial_error":
                values += [0.0 * v for v in rates["integral_e"]]
            else:
                values += list(rates[name])
        derivatives.get_mutable_vector().SetFromVector(as_vector(values))

    def _capture_initial_error(self, context, state):
        """Initialization event: e(0) = y(0) - y_m(0) into the state's ``initial_error``."""
        xc = context.get_continuous_state_vector().CopyToVector()
        self._layout.view(xc).initial_error[:] = self._tracking_error(context)
        state.get_mutable_continuous_state().SetFromVector(as_vector(xc))
        return EventStatus.Succeeded()


class SampledController:
    """Mixin for a discrete-time controller LeafSystem_[T] with ``_initialize`` and ``_sample``
    discrete-update callbacks: h = 1 / f_s (s) is Drake's period of ``_sample`` and also the
    block's numeric parameter ``sample_period`` (so the compiled engine takes it at run time;
    Drake's event period stays fixed at construction: change both together)."""

    def _declare_sampling(self, sample_rate, T) -> float:
        """Validates ``sample_rate`` (Hz), declares the parameter h and the initialization and
        periodic discrete updates; returns the sample rate as a float."""
        sample_rate = float(sample_rate)
        if not (math.isfinite(sample_rate) and sample_rate > 0):
            raise ValueError(f"sample_rate: must be positive and finite, got {sample_rate}")
        self._h = 1.0 / sample_rate
        self._h_parameter = self.DeclareNumericParameter(BasicVector_[T]([self._h]))
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(self._h, 0.0, self._sample)
        return sample_rate

    @property
    def sample_period(self) -> float:
        """h = 1 / f_s (s), as constructed."""
        return self._h

    def _step(self, context):
        """h (s): the numeric parameter ``sample_period`` of ``context``."""
        return context.get_numeric_parameter(self._h_parameter).GetAtIndex(0)
