"""The README's composition example: the loop with a 1 kHz zero-order hold (run by a test)."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, ZeroOrderHold

import drake_osprey as osp

scenario = osp.paper_scenario()
builder = DiagramBuilder()
# Leave controller -> plant open and put a 1 kHz zero-order hold there.
loop = osp.add_closed_loop(builder, scenario, connect={"control": False})
hold = builder.AddSystem(ZeroOrderHold(1e-3, scenario.model.m))
builder.Connect(loop.get_control_output_port(), hold.get_input_port())
builder.Connect(hold.get_output_port(), loop.get_plant_control_input_port())
error_log = LogVectorOutput(loop.get_tracking_error_output_port(), builder)
diagram = builder.Build()

simulator = Simulator(diagram)
osp.configure_simulator(simulator, loop)  # config, context accuracy, x(0), divergence stop
simulator.AdvanceTo(scenario.final_time)

context = simulator.get_context()
log = error_log.FindLog(context)
late = log.sample_times() >= scenario.final_time - 5.0
print("e(0) =", loop.initial_error(context))
print("max |e| over the last 5 s:", np.abs(log.data()[:, late]).max(axis=1))
