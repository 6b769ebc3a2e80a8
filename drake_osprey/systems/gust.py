"""The discrete 1-cos gust of eq. (51) as a Drake LeafSystem with witness functions.

The gust starts at the onset time t1 and integrates the distance penetrated,
d_g = int_{t1} v dt (or the airspeed V0 + v, see ``GustParameters.distance_rate``), while
d_g < 2H; it outputs g = U_ds / (2 V0) [1 - cos(pi d_g / H)] times the direction vector
on 0 <= d_g <= 2H and zero otherwise. Witness functions at the onset (t = t1) and at the
end (d_g = 2H) make the integrator end a step exactly at both switches.

Ports: input ``velocity`` (v, 1); output ``disturbance`` (g, n). State: d_g in metres
(:func:`~drake_osprey.systems.layout.gust_layout`). U_ds is the block's numeric parameter
``design_gust_velocity`` (m/s, default the parameters'), so that the compiled engine runs
every gust factor of a sweep with one generated code.
"""

from __future__ import annotations

from pydrake.systems.framework import BasicVector_, LeafSystem_

from drake_osprey.equations import gust_distance_rate, gust_disturbance
from drake_osprey.scalar import as_vector
from drake_osprey.scenario import GustParameters
from drake_osprey.systems.layout import HasStateLayout, gust_layout
from drake_osprey.systems.template import Port, define_system
from drake_osprey.systems.witnesses import (
    GuardCounter,
    as_float,
    make_gust_witnesses,
    pending_gust_witnesses,
    time_as_float,
)

__all__ = ["DiscreteGust", "DiscreteGust_"]


PORTS = (
    Port("input", "velocity", "1", "m/s", "v, the velocity perturbation that drives d_g"),
    Port("output", "disturbance", "n", "state units/s", "g of eq. (51) times the direction"),
)


@define_system("DiscreteGust_", PORTS)
def DiscreteGust_(T):
    class Impl(LeafSystem_[T], HasStateLayout):
        """Eq. (51): the 1-cos discrete gust, with witnesses at onset and end."""

        def _construct(self, gust: GustParameters, n: int, converter=None):
            """The 1-cos gust of ``gust`` acting on an n-state plant.

            Args:
                gust: onset time t1 (s), gust length H (m), U_ds (m/s), V0 (m/s), the direction.
                n: the plant's number of states (the size of ``disturbance``).
            """
            LeafSystem_[T].__init__(self, converter=converter)
            self._gust = gust
            self._n = n
            self._layout = gust_layout()
            self._velocity = self.DeclareVectorInputPort("velocity", 1)
            self.DeclareContinuousState(self._layout.size)
            self._U_ds = self.DeclareNumericParameter(
                BasicVector_[T]([float(gust.design_gust_velocity)])
            )
            self._output = self.DeclareVectorOutputPort(
                "disturbance",
                n,
                self._calc_disturbance,
                {self.time_ticket(), self.xc_ticket(), self.all_parameters_ticket()},
            )
            self._counter = GuardCounter()
            self._onset_witness, self._end_witness = make_gust_witnesses(
                self, self._counter, gust, self._distance, T
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._gust, other._n, converter=converter)

        @property
        def parameters(self) -> GustParameters:
            """The gust's parameters (eq. 51: onset t1 [s], length H, U_ds, V0)."""
            return self._gust

        def get_velocity_input_port(self):
            """v, the aircraft's velocity perturbation that drives d_g: 1 entry [m/s]."""
            return self._velocity

        def get_disturbance_output_port(self):
            """g, the gust disturbance of eq. (51) times the direction vector, added to xdot: n
            entries [state units/s].
            """
            return self._output

        def _distance(self, context):
            return context.get_continuous_state_vector().GetAtIndex(0)

        @property
        def guard_evaluations(self) -> int:
            """Calls of the witness guards so far (a diagnostic)."""
            return self._counter.guard_evaluations

        def DoGetWitnessFunctions(self, context):
            """Drake override: the witnesses still to fire (onset at t1 [s], end at d_g = 2H), so
            guards that have fired cost nothing.
            """
            return pending_gust_witnesses(
                self._gust,
                time_as_float(context),
                as_float(self._distance(context)),
                self._onset_witness,
                self._end_witness,
            )

        def _calc_disturbance(self, context, output):
            U_ds = context.get_numeric_parameter(self._U_ds).GetAtIndex(0)
            g = gust_disturbance(self._gust, context.get_time(), self._distance(context), U_ds)
            output.SetFromVector(g)

        def DoCalcTimeDerivatives(self, context, derivatives):
            v = self._velocity.Eval(context)[0]
            rate = gust_distance_rate(self._gust, context.get_time(), self._distance(context), v)
            derivatives.get_mutable_vector().SetFromVector(as_vector([rate]))

    return Impl


DiscreteGust = DiscreteGust_[None]
# TemplateSystem does not keep the decorated function's docstring
DiscreteGust_.__doc__ = """The 1-cos discrete gust of eq. (51) for a scalar type T (float,
AutoDiffXd, Expression): ``DiscreteGust_[T](gust, n)``; ``DiscreteGust`` is the float one.
"""
