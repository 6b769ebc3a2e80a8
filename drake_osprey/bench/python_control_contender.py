"""The python-control contender: plant, reference model, controller and gust as
``control.nlsys`` blocks joined by ``control.interconnect``, simulated with
``control.input_output_response``."""

from __future__ import annotations

import time

import numpy as np

from drake_osprey.bench.contenders import (
    PYTHON_TOLERANCES,
    ContenderRun,
    time_grid,
    trapezoid_rms,
)
from drake_osprey.bench.numpy_loop import LoopData
from drake_osprey.scenario import Scenario
from drake_osprey.systems.layout import controller_layout

__all__ = ["python_control_closed_loop", "run_python_control"]


class _Counter:
    """Counts calls of the python-control block functions."""

    def __init__(self):
        self.updates = {}
        self.outputs = {}

    def wrap(self, table: dict, key: str, function):
        table[key] = 0

        def counted(*args):
            table[key] += 1
            return function(*args)

        return counted


def python_control_closed_loop(data: LoopData, counter: _Counter | None = None):
    """Plant, reference model, controller and gust as ``control.nlsys`` blocks joined by
    ``control.interconnect`` (signals connected by name). Returns (system, X0).

    u_m is computed inside the reference block from t; d_g is the state of the gust block;
    e(0) = y(0) - y_m(0) is the controller's initial condition (a state with zero rate).
    """
    import control as ct

    n, m = data.n, data.m
    counter = _Counter() if counter is None else counter
    up, out = counter.updates, counter.outputs
    vi = data.velocity_index

    def plant_update(t, x, u, params):
        return data.plant_rhs(x, u[:m], u[m:])

    def plant_output(t, x, u, params):
        return np.append(data.C @ x, x[vi])

    def reference_update(t, x_m, u, params):
        return data.reference_model_rhs(t, x_m)

    def reference_output(t, x_m, u, params):
        return data.C @ x_m

    def controller_update(t, z, u, params):
        e = u[:m] - u[m:]
        return np.concatenate([e, data.sign(e), np.zeros(m)])  # layout order, e(0) constant

    layout = controller_layout(m)

    def controller_output(t, z, u, params):
        e = u[:m] - u[m:]
        v = layout.view(z)
        return data.control(e, v.integral_e, v.integral_sgn_e, v.initial_error)

    def gust_update(t, distance, u, params):
        return [data.gust_rate(t, distance[0], u[0])]

    def gust_output(t, distance, u, params):
        return data.gust(t, distance[0])

    w = counter.wrap
    plant = ct.nlsys(
        w(up, "plant", plant_update),
        w(out, "plant", plant_output),
        inputs=[f"u[{i}]" for i in range(m)] + [f"d[{i}]" for i in range(n)],
        outputs=[f"y[{i}]" for i in range(m)] + ["v"],
        states=n,
        name="plant",
    )
    reference = ct.nlsys(
        w(up, "reference", reference_update),
        w(out, "reference", reference_output),
        inputs=0,
        outputs=[f"ym[{i}]" for i in range(m)],
        states=n,
        name="reference",
    )
    controller = ct.nlsys(
        w(up, "controller", controller_update),
        w(out, "controller", controller_output),
        inputs=[f"y[{i}]" for i in range(m)] + [f"ym[{i}]" for i in range(m)],
        outputs=[f"u[{i}]" for i in range(m)],
        states=controller_layout(m).size,
        name="controller",
    )
    gust = ct.nlsys(
        w(up, "gust", gust_update),
        w(out, "gust", gust_output),
        inputs=["v"],
        outputs=[f"d[{i}]" for i in range(n)],
        states=1,
        name="gust",
    )
    system = ct.interconnect(
        [plant, reference, controller, gust],
        inputs=0,
        outputs=[f"y[{i}]" for i in range(m)] + [f"ym[{i}]" for i in range(m)],
        name="closed_loop",
    )
    X0 = data.initial_state()
    return system, X0


def run_python_control(
    scenario: Scenario, *, tolerances: dict | None = None, name: str = "python-control"
) -> ContenderRun:
    """``control.input_output_response`` (solve_ivp RK45) on the interconnected blocks,
    evaluated on the 1 ms grid. Evaluations: calls of the plant's update function, which
    python-control makes exactly once per closed-loop RHS evaluation; ``callbacks`` counts
    every block function call (update + output, output functions run several times per
    RHS to propagate the controller's feedthrough)."""
    import control as ct

    tolerances = dict(PYTHON_TOLERANCES if tolerances is None else tolerances)
    start = time.perf_counter()
    data = LoopData.from_scenario(scenario)
    counter = _Counter()
    system, X0 = python_control_closed_loop(data, counter)
    T = time_grid(scenario.final_time)
    sim_start = time.perf_counter()
    response = ct.input_output_response(
        system, T, 0, X0, solve_ivp_method="RK45", solve_ivp_kwargs=tolerances
    )
    sim_wall = time.perf_counter() - sim_start
    if not response.success:
        raise RuntimeError(f"input_output_response failed: {response.message}")
    m = data.m
    y = np.asarray(response.outputs).T  # (samples, 2m)
    rms = trapezoid_rms(np.asarray(response.time), y[:, :m] - y[:, m:], data.output_names)
    wall = time.perf_counter() - start
    return ContenderRun(
        name=name,
        final_time=scenario.final_time,
        wall_s=wall,
        sim_wall_s=sim_wall,
        evaluations=counter.updates["plant"],
        rms=rms,
        samples=len(response.time),
        callbacks=sum(counter.updates.values()) + sum(counter.outputs.values()),
        notes={
            "tolerances": tolerances,
            "updates": dict(counter.updates),
            "outputs": dict(counter.outputs),
        },
    )
