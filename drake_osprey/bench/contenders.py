"""The benchmark's contenders: our Drake closed loop, python-control, and one SciPy RHS.

All three simulate the same closed loop of eq. (1)-(4), (23)-(24), (51)-(53) from the same
:class:`~drake_osprey.scenario.Scenario`: every matrix and number comes from the scenario
(never retyped). The python-control and SciPy versions are written here directly in numpy,
the way a user of those libraries would write them, independently of
:mod:`drake_osprey.equations`, so the RMS agreement check is also a check of our blocks.

Each contender returns a :class:`ContenderRun` with wall times, the number of closed-loop
right-hand-side evaluations and the RMS tracking error per output (a trapezoidal time
integral over the contender's own samples).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from drake_osprey.scenario import Scenario
from drake_osprey.systems.layout import controller_layout

__all__ = [
    "ContenderRun",
    "LoopData",
    "PYTHON_TOLERANCES",
    "exact_sign_scenario",
    "run_drake",
    "run_python_control",
    "run_scipy",
    "time_grid",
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


def _rms(t, e, names) -> dict[str, float]:
    """Per output: sqrt((1/T) int e^2 dt) by the trapezoidal rule on the samples."""
    e = np.asarray(e, dtype=float)
    values = np.sqrt(np.trapezoid(e**2, t, axis=0) / (t[-1] - t[0]))
    return dict(zip(names, map(float, values)))


#: the scheme of the exact-signum contender: on the chattering exact signum RK5 needs
#: far fewer steps than the default RK3 (measured at accuracy 1e-4: 157,626 evaluations
#: and 1.4 s CPU against RK3's 230,313 and 2.8 s)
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
    """``drake_osprey.loop.run.simulate(scenario, engine=engine)``: build + simulate,
    default backend (the compiled engine: generated code already loaded, see warm-up)."""
    from drake_osprey.simulation import simulate

    return _timed_run(name, scenario, lambda: simulate(scenario, engine=engine))


# ---------------------------------------------------------------- the closed loop in numpy


@dataclass(frozen=True)
class LoopData:
    """Every number the numpy closed loop needs, taken from a Scenario."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    f_index: np.ndarray  # state index of each sin term of f1 (eq. 50)
    f_matrix: np.ndarray  # n x terms: coefficient placed in the term's row
    A_m: np.ndarray
    B_m: np.ndarray
    seg_start: np.ndarray
    seg_end: np.ndarray
    seg_offset: np.ndarray
    seg_amplitude: np.ndarray
    seg_frequency: np.ndarray
    seg_phase: np.ndarray
    seg_to_channel: np.ndarray  # m x segments, 1 where a segment belongs to a channel
    gust_enabled: bool
    gust_direction: np.ndarray
    gust_scale: float  # U_ds / (2 V0)
    gust_length: float  # H
    gust_onset: float  # t1
    gust_rate_offset: float  # 0 (d_g = int v) or V0 (d_g = int V0 + v)
    velocity_index: int
    D: np.ndarray
    DR_inv: np.ndarray  # D R^-1, or zeros for the "robust" controller
    K: np.ndarray
    beta: np.ndarray
    KLambda: np.ndarray  # K Lambda
    exact_sign: bool
    width: float
    x0: np.ndarray
    x_m0: np.ndarray
    output_names: tuple[str, ...]

    @property
    def n(self) -> int:
        """The number of plant states (rows of A), dimensionless."""
        return self.A.shape[0]

    @property
    def m(self) -> int:
        """The number of outputs and of control inputs (rows of C), dimensionless."""
        return self.C.shape[0]

    @staticmethod
    def from_scenario(scenario: Scenario) -> LoopData:
        """Every number of the loop read from ``scenario`` (matrices, the reference command's
        segments, the gust, the controller's gains, x(0) and x_m(0) in state units); only the
        ``robust_optimal`` and ``robust`` controllers are implemented (ValueError otherwise).
        """
        if scenario.controller.kind not in ("robust_optimal", "robust"):
            raise ValueError(
                "controller.kind: the python-control/SciPy contenders implement "
                f"robust_optimal and robust only, got {scenario.controller.kind!r}"
            )
        model, gust, ctrl = scenario.model, scenario.gust, scenario.controller
        n, m = model.n, model.m
        terms = model.disturbance_terms
        f_matrix = np.zeros((n, len(terms)))
        for j, term in enumerate(terms):
            f_matrix[term.row, j] = term.coefficient
        segments = [(i, s) for i, ch in enumerate(scenario.reference_command.channels) for s in ch]
        seg_to_channel = np.zeros((m, len(segments)))
        for j, (i, _) in enumerate(segments):
            seg_to_channel[i, j] = 1.0

        def seg(attr):
            return np.array([getattr(s, attr) for _, s in segments], dtype=float)

        C = model.C_matrix
        D = scenario.lemma1.D
        K = np.array(ctrl.K, dtype=float)
        R_inv = np.linalg.inv(scenario.weights.R_matrix)
        DR_inv = D @ R_inv if ctrl.kind == "robust_optimal" else np.zeros((m, m))
        return LoopData(
            A=model.A_matrix,
            B=model.B_matrix,
            C=C,
            f_index=np.array([t.state_index for t in terms], dtype=int),
            f_matrix=f_matrix,
            A_m=scenario.reference_model.A_m_matrix,
            B_m=scenario.reference_model.B_m_matrix,
            seg_start=seg("start"),
            seg_end=seg("end"),
            seg_offset=seg("offset"),
            seg_amplitude=seg("amplitude"),
            seg_frequency=seg("frequency"),
            seg_phase=seg("phase"),
            seg_to_channel=seg_to_channel,
            gust_enabled=gust.enabled,
            gust_direction=gust.direction_vector,
            gust_scale=gust.design_gust_velocity / (2.0 * gust.entry_velocity),
            gust_length=gust.gust_length,
            gust_onset=gust.onset_time,
            gust_rate_offset=gust.entry_velocity if gust.distance_rate == "airspeed" else 0.0,
            velocity_index=gust.velocity_index,
            D=D,
            DR_inv=DR_inv,
            K=K,
            beta=np.array(ctrl.beta, dtype=float),
            KLambda=K @ np.array(ctrl.Lambda, dtype=float),
            exact_sign=ctrl.sign == "exact",
            width=ctrl.boundary_layer_width,
            x0=scenario.initial_state_vector,
            x_m0=scenario.reference_model.initial_state_vector(n),
            output_names=tuple(model.output_label(i) for i in range(m)),
        )

    # --- the blocks' equations

    def reference_command(self, t: float) -> np.ndarray:
        """u_m(t), eq. (53), t in s: the sum of each channel's segments active on
        start <= t < end: m entries [input units of the reference model]."""
        active = (self.seg_start <= t) & (t < self.seg_end)
        values = self.seg_offset + self.seg_amplitude * np.sin(
            self.seg_frequency * t + self.seg_phase
        )
        return self.seg_to_channel @ np.where(active, values, 0.0)

    def reference_model_rhs(self, t: float, x_m: np.ndarray) -> np.ndarray:
        """Eq. (3): xdot_m = A_m x_m + B_m u_m(t), with u_m computed from t [s]; x_m in state
        units, the result in state units/s."""
        return self.A_m @ x_m + self.B_m @ self.reference_command(t)

    def plant_rhs(self, x: np.ndarray, u: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Eq. (1), (50): xdot = A x + f1(x) + B u + d [state units/s], for the state x (n
        entries, state units), the control u (m entries, input units) and the gust
        disturbance d (n entries, state units/s)."""
        return self.A @ x + self.f_matrix @ np.sin(x[self.f_index]) + self.B @ u + d

    def gust(self, t: float, distance: float) -> np.ndarray:
        """Eq. (51): U_ds/(2 V0) [1 - cos(pi d_g / H)] direction on 0 <= d_g <= 2H, t >= t1,
        else zeros: the disturbance added to xdot (n entries, state units/s) at time t [s]
        and penetrated distance d_g (``distance``, the unit of H)."""
        H = self.gust_length
        if not self.gust_enabled or t < self.gust_onset or not (0.0 <= distance <= 2.0 * H):
            return np.zeros(self.n)
        return self.gust_scale * (1.0 - np.cos(np.pi * distance / H)) * self.gust_direction

    def gust_rate(self, t: float, distance: float, velocity: float) -> float:
        """d(d_g)/dt [m/s]: the velocity state v [m/s] (+ V0) while t >= t1 and d_g < 2H,
        else 0; t in s."""
        if not self.gust_enabled or t < self.gust_onset or distance >= 2.0 * self.gust_length:
            return 0.0
        return velocity + self.gust_rate_offset

    def control(self, e: np.ndarray, integral_e, integral_sgn, e0) -> np.ndarray:
        """Eq. (23)-(24): u = -D w_hat - D R^-1 e,
        w_hat = K [e - e0 + Lambda int e] + beta int Sgn(e).

        ``e`` and ``e0`` (the tracking error now and at t = 0) in output units,
        ``integral_e`` in output units * s, ``integral_sgn`` in s; u (m entries) in input
        units.
        """
        w_hat = self.K @ (e - e0) + self.KLambda @ integral_e + self.beta @ integral_sgn
        return -self.D @ w_hat - self.DR_inv @ e

    def sign(self, e: np.ndarray) -> np.ndarray:
        """Sgn of eq. (24), dimensionless (m entries in [-1, 1]): exact, or the boundary
        layer tanh(e / eps) with e and eps in output units."""
        return np.sign(e) if self.exact_sign else np.tanh(e / self.width)

    # --- the whole loop as one state vector [x, x_m, int e, int Sgn e, e0, d_g]

    def initial_error(self) -> np.ndarray:
        """e(0) = C x(0) - C x_m(0), m entries in output units."""
        return self.C @ self.x0 - self.C @ self.x_m0

    def controller_state0(self) -> np.ndarray:
        """The controller's state at t = 0 in its layout (systems.layout.controller_layout)."""
        layout = controller_layout(self.m)
        z = np.zeros(layout.size)
        layout.view(z).initial_error[:] = self.initial_error()
        return z

    def initial_state(self) -> np.ndarray:
        """The whole loop's state at t = 0: [x(0), x_m(0), the controller's state, d_g = 0]
        (2n + the controller layout's size + 1 entries)."""
        return np.concatenate([self.x0, self.x_m0, self.controller_state0(), [0.0]])

    def split(self, s):
        """The whole loop's state ``s`` as (x, x_m, int e, int Sgn e, e0, d_g): views of the
        plant and reference states (state units), the controller's integrals (output
        units * s, s), e(0) (output units) and the gust's penetrated distance."""
        n = self.n
        x, x_m = s[:n], s[n : 2 * n]
        z = controller_layout(self.m).view(s[2 * n : -1])
        return x, x_m, z.integral_e, z.integral_sgn_e, z.initial_error, s[-1]

    def closed_loop_rhs(self, t: float, s: np.ndarray) -> np.ndarray:
        """The whole closed loop's derivative ds/dt at time t [s] (one function for
        solve_ivp); ``s`` as in :meth:`split`."""
        x, x_m, ie, isg, e0, distance = self.split(s)
        e = self.C @ x - self.C @ x_m
        u = self.control(e, ie, isg, e0)
        d = self.gust(t, distance)
        rate = self.gust_rate(t, distance, x[self.velocity_index])
        return np.concatenate(
            [
                self.plant_rhs(x, u, d),
                self.reference_model_rhs(t, x_m),
                e,
                self.sign(e),
                np.zeros(self.m),
                [rate],
            ]
        )

    def tracking_error(self, states: np.ndarray) -> np.ndarray:
        """e = C x - C x_m [output units], shape (samples, m), for states of shape
        (samples, 2n + ...)."""
        n = self.n
        return states[:, :n] @ self.C.T - states[:, n : 2 * n] @ self.C.T


# ---------------------------------------------------------------- SciPy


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
    rms = _rms(sol.t, data.tracking_error(sol.y.T), data.output_names)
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


# ---------------------------------------------------------------- python-control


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
    rms = _rms(np.asarray(response.time), y[:, :m] - y[:, m:], data.output_names)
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
