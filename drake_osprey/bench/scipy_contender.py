"""The SciPy contender: the whole closed loop as one right-hand side in
``scipy.integrate.solve_ivp``."""

from __future__ import annotations

import time

from drake_osprey.bench.contenders import (
    PYTHON_TOLERANCES,
    ContenderRun,
    time_grid,
    trapezoid_rms,
)
from drake_osprey.bench.numpy_loop import LoopData
from drake_osprey.scenario import Scenario

__all__ = ["run_scipy"]


def run_scipy(
    scenario: Scenario, *, tolerances: dict | None = None, name: str = "scipy solve_ivp"
) -> ContenderRun:
    """The closed loop as one RHS in ``scipy.integrate.solve_ivp`` (RK45), sampled on the
    1 ms grid (t_eval); RMS by the trapezoidal rule on the grid. ``sol.nfev`` evaluations."""
    from scipy.integrate import solve_ivp

    tolerances = dict(PYTHON_TOLERANCES if tolerances is None else tolerances)
    start = time.perf_counter()
    data = LoopData.from_scenario(scenario)
    t_eval = time_grid(scenario.final_time)
    sim_start = time.perf_counter()
    sol = solve_ivp(
        data.closed_loop_rhs,
        (0.0, scenario.final_time),
        data.initial_state(),
        method="RK45",
        t_eval=t_eval,
        **tolerances,
    )
    sim_wall = time.perf_counter() - sim_start
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    rms = trapezoid_rms(sol.t, data.tracking_error(sol.y.T), data.output_names)
    wall = time.perf_counter() - start
    return ContenderRun(
        name=name,
        final_time=scenario.final_time,
        wall_s=wall,
        sim_wall_s=sim_wall,
        evaluations=int(sol.nfev),
        rms=rms,
        samples=len(sol.t),
        notes={"tolerances": tolerances},
    )
