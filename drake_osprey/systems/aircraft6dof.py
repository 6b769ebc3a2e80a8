"""The nonlinear 6-DOF fixed-wing aircraft as a Drake LeafSystem: :class:`FixedWingAircraft`.

Rigid-body translational and rotational dynamics with the full inertia tensor (J_xz
included), Euler-angle kinematics (singular at theta = +-90 deg), gravity, the stability-
and control-derivative aerodynamics (no stall) and the propeller of Beard and McLain (2012),
eq. (3.14)-(3.17) and (4.18)-(4.20), from :mod:`drake_osprey.aircraft.equations`; wind enters
through the air-relative velocity. Scalar-generic (float, AutoDiffXd, Expression), so
``Linearize``, ``ToAutoDiffXd`` and ``ToSymbolic`` work on it.

Ports (units): the table ``PORTS``, also at the end of the block's docstring.
The wind port may be left unconnected (still air). The default state is ``initial_state``.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector_, LeafSystem_

from drake_osprey.aircraft.equations import (
    ALL_FORCES,
    STATE_NAMES,
    Switches,
    outputs,
    sixdof_derivatives,
)
from drake_osprey.aircraft.parameters import AircraftParameters
from drake_osprey.scalar import as_vector
from drake_osprey.systems.template import Port, define_system

__all__ = ["FixedWingAircraft", "FixedWingAircraft_"]

#: the block's ports (sizes are fixed: 4 controls, 6 wind entries, 12 states, 4 outputs)
PORTS = (
    Port(
        "input",
        "control",
        "4",
        "rad, rad, rad; throttle fraction in [0, 1]",
        "elevator, throttle, aileron, rudder deflections",
    ),
    Port(
        "input",
        "wind",
        "6",
        "m/s",
        "steady wind north, east, down (NED), then gust / turbulence along body x, y, z "
        "(eq. 2.10); unconnected: still air",
    ),
    Port(
        "output",
        "state",
        "12",
        "m (3), m/s (3), rad (3), rad/s (3)",
        "p_n, p_e, p_d (NED), u, v, w (body), phi, theta, psi, p, q, r (eq. 3.14-3.17)",
    ),
    Port(
        "output",
        "output",
        "4",
        "rad/s, m/s, rad/s, rad/s",
        "the paper's outputs q, Va (air-relative, eq. 2.8), p, r",
    ),
)


@define_system("FixedWingAircraft_", PORTS)
def FixedWingAircraft_(T):
    class Impl(LeafSystem_[T]):
        """The 6-DOF aircraft of Beard and McLain (2012), chapters 3-4."""

        def _construct(
            self,
            parameters: AircraftParameters,
            initial_state=None,
            switches: Switches = ALL_FORCES,
            converter=None,
        ):
            """The aircraft of ``parameters`` starting at ``initial_state``.

            Args:
                parameters: the aircraft's mass (kg), inertia (kg m^2), geometry (m, m^2),
                    aerodynamic derivatives (per rad) and propeller
                    (:class:`~drake_osprey.aircraft.parameters.AircraftParameters`; the
                    shipped set is :func:`~drake_osprey.aircraft.parameters.aerosonde`).
                initial_state: x(0), 12 entries [m, m, m, m/s, m/s, m/s, rad, rad, rad,
                    rad/s, rad/s, rad/s], the default state of the block's context; u must
                    be positive (alpha and beta need a relative wind), so None (zeros) is
                    refused: start from a trim's ``x``
                    (:func:`~drake_osprey.aircraft.trim.trim_level_flight`).
                switches: which forces act (aerodynamics, thrust, gravity); default all.
            """
            LeafSystem_[T].__init__(self, converter=converter)
            if not isinstance(parameters, AircraftParameters):
                raise ValueError(
                    f"parameters: must be AircraftParameters, got {type(parameters).__name__}"
                )
            self._parameters = parameters.validate()
            x0 = np.zeros(12) if initial_state is None else np.asarray(initial_state, float)
            if x0.shape != (12,):
                raise ValueError(f"initial_state: must have 12 entries, got shape {x0.shape}")
            if x0[3] <= 0:
                raise ValueError(f"initial_state: u (entry 3) must be positive m/s, got {x0[3]}")
            self._initial_state = x0
            self._switches = Switches(*switches)
            self._control = self.DeclareVectorInputPort("control", 4)
            self._wind = self.DeclareVectorInputPort("wind", 6)
            index = self.DeclareContinuousState(BasicVector_[T](x0))
            self._state = self.DeclareStateOutputPort("state", index)
            # y reads the wind (the airspeed is air-relative), not the control: no
            # feedthrough from control, so a controller may close the loop directly
            self._output = self.DeclareVectorOutputPort(
                "output",
                4,
                self._calc_output,
                {self.input_port_ticket(self._wind.get_index()), self.xc_ticket()},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self,
                other._parameters,
                other._initial_state,
                other._switches,
                converter=converter,
            )

        @property
        def parameters(self) -> AircraftParameters:
            """The aircraft's mass, inertia, geometry and aerodynamic derivatives."""
            return self._parameters

        @property
        def state_names(self) -> tuple[str, ...]:
            """The 12 state names (p_n ... r)."""
            return STATE_NAMES

        def get_control_input_port(self):
            """Elevator, throttle, aileron, rudder: 4 entries [rad, fraction in [0, 1], rad,
            rad]."""
            return self._control

        def get_wind_input_port(self):
            """Steady wind (north, east, down, m/s) then gust in body axes (m/s): 6 entries;
            unconnected: still air."""
            return self._wind

        def get_state_output_port(self):
            """x: 12 entries [m, m, m, m/s, m/s, m/s, rad, rad, rad, rad/s, rad/s, rad/s]."""
            return self._state

        def get_output_port_y(self):
            """y = [q (rad/s), Va (m/s), p (rad/s), r (rad/s)]: 4 entries."""
            return self._output

        def _wind_value(self, context):
            if self._wind.HasValue(context):
                return self._wind.Eval(context)
            return np.zeros(6)

        def _calc_output(self, context, output):
            x = context.get_continuous_state_vector().CopyToVector()
            output.SetFromVector(as_vector(outputs(x, self._wind_value(context))))

        def DoCalcTimeDerivatives(self, context, derivatives):
            x = context.get_continuous_state_vector().CopyToVector()
            xdot = sixdof_derivatives(
                self._parameters,
                x,
                self._control.Eval(context),
                self._wind_value(context),
                self._switches,
            )
            derivatives.get_mutable_vector().SetFromVector(as_vector(xdot))

    return Impl


FixedWingAircraft = FixedWingAircraft_[None]
# TemplateSystem does not keep the decorated function's docstring
FixedWingAircraft_.__doc__ = """The nonlinear 6-DOF fixed-wing aircraft for a scalar type T
(float, AutoDiffXd, Expression): ``FixedWingAircraft_[T](parameters, initial_state=None,
switches=Switches())``; ports ``control`` (4), ``wind`` (6), ``state`` (12), ``output`` (4),
units in the module docstring. ``FixedWingAircraft`` is the float one."""
