"""What every controller block of the loop shares: its ports and how it gets e(0).

The robust, self-tuning, discrete-time and LQR controllers all read ``output`` (y) and
``reference_output`` (y_m) and write ``control`` (u), ``w_hat`` and ``tracking_error``
(e = y - y_m), so the loop can swap one for another (``controller.kind``). This mixin gives
them one set of Drake-style accessors (by port name, so each block declares its ports as it
needs) and, for the continuous ones whose state layout has ``initial_error``, the
initialization event that captures e(0) = y(0) - y_m(0) of eq. (24). :class:`SampledController`
adds what the two discrete-time controllers share: the sample period h = 1 / f_s, its numeric
parameter and their two events.
"""

from __future__ import annotations

import math

from pydrake.systems.framework import BasicVector_, EventStatus

from drake_osprey.scalar import as_vector

__all__ = ["ControllerPorts", "SampledController"]


class ControllerPorts:
    """Mixin for a controller LeafSystem (see module docstring); needs ``self._layout``."""

    @property
    def state_layout(self):
        """The block's state layout (:mod:`drake_osprey.systems.layout`)."""
        return self._layout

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

    def _tracking_error(self, context):
        return self.get_output_input_port().Eval(context) - (
            self.get_reference_output_input_port().Eval(context)
        )

    def _calc_e(self, context, output):
        output.SetFromVector(as_vector(self._tracking_error(context)))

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
