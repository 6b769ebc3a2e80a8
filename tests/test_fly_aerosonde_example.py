"""The example that flies the 6-DOF block in a hand-built Diagram tracks its airspeed
command."""

from __future__ import annotations

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator

from drake_osprey.examples.fly_aerosonde import build


def test_hand_built_diagram_tracks_the_airspeed_command():
    diagram, (noise, seed), loggers, trim = build(airspeed_step=2.0, turbulence="light")
    names = {s.get_name() for s in diagram.GetSystems()}
    assert {"aircraft", "controller", "dryden", "limits"} <= names
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    noise.SetRandomContext(noise.GetMyMutableContextFromRoot(context), RandomGenerator(seed))
    simulator.AdvanceTo(8.0)
    log = loggers["output"].FindLog(context)
    t, y = log.sample_times(), log.data()
    tail = t >= 6.0
    # the airspeed deviation settles at the +2 m/s command (light turbulence: within 0.3)
    assert abs(np.mean(y[1, tail]) - 2.0) < 0.3
    u = loggers["control"].FindLog(context).data()
    assert np.all(u[1] >= 0.0) and np.all(u[1] <= 1.0)  # throttle within its limits
