"""The benchmark's contender record and our own contender.

Every contender returns a :class:`ContenderRun` with wall times, the number of closed-loop
right-hand-side evaluations and the RMS tracking error per output (a trapezoidal time
integral over the contender's own samples, :func:`trapezoid_rms`). Ours is
:func:`run_drake` (:func:`drake_osprey.simulation.simulate`); the python-control and SciPy
contenders are in :mod:`drake_osprey.bench.python_control_contender` and
:mod:`drake_osprey.bench.scipy_contender`, both on the numpy closed loop of
:mod:`drake_osprey.bench.numpy_loop`, sampled on :func:`time_grid`.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from drake_osprey.scenario import Scenario

__all__ = [
    "EXACT_SIGN_SCHEME",
    "GRID_SPACING",
    "PYTHON_TOLERANCES",
    "ContenderRun",
    "exact_sign_scenario",
    "run_drake",
    "time_grid",
    "trapezoid_rms",
]

#: rtol/atol of solve_ivp (RK45) for the python-control and SciPy contenders.
PYTHON_TOLERANCES = {"rtol": 1e-6, "atol": 1e-9}
#: spacing of the evaluation grid (t_eval) of the python-control and SciPy contenders, s.
GRID_SPACING = 1e-3


@dataclass
class ContenderRun:
    """One timed run of one contender.

    ``wall_s``: total wall time including building the system; ``sim_wall_s``: the
    simulation only (ours: ``SimulationResult.wall_time_s``; the others: the solver call).
    ``evaluations``: full closed-loop right-hand-side evaluations; ``callbacks``: Python
    function calls made by the library per run (python-control's block functions), if known.
    """

    name: str
    final_time: float
    wall_s: float
    sim_wall_s: float
    evaluations: int
    rms: dict[str, float]
    samples: int
    steps: int | None = None
    callbacks: int | None = None
    notes: dict = field(default_factory=dict)

    @property
    def us_per_evaluation(self) -> float:
        """Simulation wall time per RHS evaluation, microseconds."""
        return 1e6 * self.sim_wall_s / max(self.evaluations, 1)


def time_grid(final_time: float, spacing: float = GRID_SPACING) -> np.ndarray:
    """The uniform evaluation grid 0..final_time (20001 points for 20 s at 1 ms)."""
    count = int(round(final_time / spacing)) + 1
    return np.linspace(0.0, final_time, count)


def trapezoid_rms(t, e, names) -> dict[str, float]:
    """Per output: sqrt((1/T) int e^2 dt) by the trapezoidal rule on the samples ``t`` [s]
    of the errors ``e`` (samples x outputs, output units), keyed by ``names``."""
    e = np.asarray(e, dtype=float)
    values = np.sqrt(np.trapezoid(e**2, t, axis=0) / (t[-1] - t[0]))
    return dict(zip(names, map(float, values)))


#: the scheme of the exact-signum contender: on the chattering exact signum RK5 takes far
#: fewer steps and evaluations than the default RK3 at the same accuracy
EXACT_SIGN_SCHEME = "runge_kutta5"


def exact_sign_scenario(scenario: Scenario, accuracy: float = 1e-4) -> Scenario:
    """The same scenario with the exact signum of eq. (24) at the given accuracy, on
    :data:`EXACT_SIGN_SCHEME`."""
    controller = dataclasses.replace(scenario.controller, sign="exact")
    return scenario.replace(controller=controller).with_simulator(
        accuracy=accuracy, integration_scheme=EXACT_SIGN_SCHEME
    )


# ---------------------------------------------------------------- ours


def _timed_run(name: str, scenario: Scenario, run) -> ContenderRun:
    """``run()`` (a SimulationResult) timed as a whole, as a ContenderRun named ``name``."""
    start = time.perf_counter()
    result = run()
    wall = time.perf_counter() - start
    return ContenderRun(
        name=name,
        final_time=scenario.final_time,
        wall_s=wall,
        sim_wall_s=result.wall_time_s,
        evaluations=result.derivative_evaluations,
        rms=result.rms_error(),
        samples=len(result.t),
        steps=result.steps,
        notes={"rejected_steps": result.rejected_steps, "engine": result.engine},
    )


def run_drake(
    scenario: Scenario, name: str = "drake_osprey (default)", engine: str = "drake"
) -> ContenderRun:
    """``drake_osprey.simulation.simulate(scenario, engine=engine)`` timed as a whole
    (building the loop and simulating; the runner's warm-up has already paid the imports
    and, for ``engine="compiled"``, the generated code's compilation or cache load)."""
    from drake_osprey.simulation import simulate

    return _timed_run(name, scenario, lambda: simulate(scenario, engine=engine))
