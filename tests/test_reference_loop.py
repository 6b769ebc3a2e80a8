"""The closed loop against an independent numpy reference, and the paper's data pinned by
behaviour.

The reference is the paper's loop written in numpy (``paper_reference.PaperLoop``: eq. 1-4,
23-25, 48-53) with the continuous robust (optimal) controller, integrated by fixed-step RK4;
its RMS errors of e and u and its J come from Simpson's rule on the RK4 grid. The Drake path
must give the same within 0.1%, for the paper's scenario and two variants. The behavioural
pin: the paper's data give the reference's pinned results, and each of the paper's matrices
and gains, perturbed in one entry, moves a result beyond that tolerance (so a typo in the
data file cannot pass unseen).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from paper_reference import PaperLoop
from scipy.integrate import simpson

import drake_osprey as osp
from drake_osprey.scenario import load_scenario

RTOL = 1e-3  # the agreement asked of the Drake path's RMS per output
FINAL_TIME = 7.0  # s: past the pitch (2-4 s) and roll (4-6 s) steps and into the sinusoid


def continuous_results(scenario, final_time, step=1e-3, include_optimal_term=True):
    """RMS of e per output, RMS of u per input and J of eq. (11)-(12) with u_bar = -R^-1 e
    (eq. 19) over [0, final_time] (s) of the continuous loop by RK4, stacked (9 values)."""
    loop = PaperLoop(scenario)
    n, m = loop.n, loop.C.shape[0]
    e0 = loop.C @ loop.x0 - loop.C @ loop.xm0
    R_inv = loop.R_inv if include_optimal_term else np.zeros_like(loop.R_inv)

    def control(z):
        e = loop.C @ z[:n] - loop.C @ z[n : 2 * n]
        i_e, i_s = z[2 * n + 1 : 2 * n + 1 + m], z[2 * n + 1 + m :]
        w_hat = loop.K @ (e - e0 + loop.Lam @ i_e) + loop.beta @ i_s
        return -loop.D @ (w_hat + R_inv @ e), e

    def rhs(t, z, window_time):
        u, e = control(z)
        plant = loop.rhs(t, z[: 2 * n + 1], u, window_time)
        return np.concatenate([plant, e, np.tanh(e / loop.width)])

    z = np.concatenate([loop.x0, loop.xm0, [0.0], np.zeros(2 * m)])
    steps = int(round(final_time / step))
    samples = [np.concatenate(control(z))]
    for k in range(steps):
        t = k * step
        mid = t + 0.5 * step
        k1 = rhs(t, z, mid)
        k2 = rhs(mid, z + 0.5 * step * k1, mid)
        k3 = rhs(mid, z + 0.5 * step * k2, mid)
        k4 = rhs(t + step, z + step * k3, mid)
        z = z + step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        samples.append(np.concatenate(control(z)))
    times = np.linspace(0.0, steps * step, steps + 1)
    u, e = np.array(samples)[:, :m], np.array(samples)[:, m:]
    Q = np.array(scenario.weights.Q, dtype=float)
    R_inv_full = np.linalg.inv(np.array(scenario.weights.R, dtype=float))
    weight = Q + R_inv_full.T @ np.array(scenario.weights.R, dtype=float) @ R_inv_full
    J = simpson(0.5 * np.einsum("ti,ij,tj->t", e, weight, e), x=times)  # L of eq. (12)
    rms = np.sqrt(simpson(np.hstack([e, u]) ** 2, x=times, axis=0) / times[-1])
    return np.concatenate([rms, [J]])


def package_results(result) -> np.ndarray:
    """The same 9 values from the package's run (RMS of u from its integral of u u^T or,
    for a result without ``moments``, the trapezoid over its steps)."""
    if result.moments is not None:
        m = result.scenario.model.m
        u_rms = np.sqrt(np.diag(result.moments)[m:] / result.duration)
    else:
        u_rms = np.sqrt(np.trapezoid(result.u**2, result.t, axis=0) / result.duration)
    rms = list(result.rms_error().values())
    return np.concatenate([rms, u_rms, [result.performance_index("u_bar")]])


def _short(overrides=()):
    return load_scenario(
        overrides=[("final_time", FINAL_TIME), ("metrics.steady_state_window", 1.0), *overrides]
    )


VARIANTS = {
    "paper": [],
    "robust_without_optimal_term": [("controller.kind", "robust")],
    "other_gains_and_x0": [
        ("controller.K", [[150.0 if i == j else 0.0 for j in range(4)] for i in range(4)]),
        ("controller.boundary_layer_width", 2e-3),
        ("initial_state", [0.5, 0.05, -0.1, 0.0, 0.02, -0.1, 0.3, 0.0]),
    ],
}


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_drake_path_results_match_the_independent_rk4_reference(variant):
    scenario = _short(VARIANTS[variant])
    result = osp.simulate(scenario)
    reference = continuous_results(
        scenario, FINAL_TIME, include_optimal_term=scenario.controller.kind != "robust"
    )
    np.testing.assert_allclose(package_results(result), reference, rtol=RTOL)


def test_default_paper_run_integrates_its_metrics_closer_than_a_trapezoid():
    """The default Drake run of the paper's loop (the lean fused loop, no signal ports)
    carries its integrals of e e^T and u u^T: its RMS errors, RMS of u and J meet the
    independent RK4 reference to 1e-5, where the trapezoid over the same run's steps is
    off by more than that."""
    result = osp.simulate(_short())
    assert result.moments is not None
    reference = np.array(PAPER_RESULTS)
    np.testing.assert_allclose(package_results(result), reference, rtol=1e-5)
    trapezoid = package_results(dataclasses.replace(result, moments=None))
    assert np.max(np.abs(trapezoid / reference - 1.0)) > 3e-5


#: the 9 results of continuous_results for the paper's data (RMS of e: pitch_rate, velocity,
#: roll_rate, yaw_rate; RMS of u: elevator, thrust, aileron, rudder; J), step 1e-3 (the same
#: to 1e-7 at step 2.5e-4): the reference's numbers, not the package's
PAPER_RESULTS = (
    2.62881177e-02, 1.64265207e-01, 2.58865770e-02, 2.61848045e-02,
    1.08647376e00, 6.35201116e01, 4.59617826e-01, 3.49177279e00,
    2.03209175e-01,
)  # fmt: skip

#: one entry of each of the paper's matrices, gains and parameters: (dotted path, paper
#: value, factor); 2% unless the results are insensitive to it (the boundary-layer width,
#: Q and R enter only through small terms)
DATA_ENTRIES = [
    ("model.A[2][1]", -37.35, 1.02),
    ("model.B[2][0]", 0.98, 1.02),
    ("model.B[5][2]", 1.5, 1.02),
    ("model.C[0][2]", 1.0, 1.02),
    ("model.disturbance_terms[0].coefficient", -9.81, 1.02),
    ("gust.design_gust_velocity", 10.12, 1.02),
    ("gust.gust_length", 15.24, 1.02),
    ("gust.entry_velocity", 25.0, 1.02),
    ("gust.direction[2]", 37.4, 1.02),
    ("reference_model.A_m[2][3]", -600.0, 1.02),
    ("reference_model.B_m[2][0]", 10.0, 1.02),
    ("reference_command.channels[0][0].offset", 0.2, 1.02),
    ("controller.K[0][0]", 300.0, 1.02),
    ("controller.beta[0][0]", 72.4, 1.02),
    ("controller.Lambda[0][0]", 2.0, 1.02),
    ("controller.boundary_layer_width", 1e-3, 10.0),
    ("weights.Q[0][0]", 1.0, 1.2),
    ("weights.R[0][0]", 1.0, 1.5),
    ("initial_state[0]", 1.0, 1.02),
]


def test_the_paper_data_give_the_pinned_results():
    result = osp.simulate(_short())
    np.testing.assert_allclose(package_results(result), PAPER_RESULTS, rtol=RTOL)


@pytest.mark.parametrize("path, value, factor", DATA_ENTRIES, ids=[p for p, *_ in DATA_ENTRIES])
def test_one_entry_of_the_paper_data_moves_a_result_beyond_the_tolerance(path, value, factor):
    """The entry times ``factor``: some result leaves the pin's tolerance by twice (so a typo
    in the data file fails the pin above)."""
    perturbed = package_results(osp.simulate(_short([(path, value * factor)])))
    assert np.max(np.abs(perturbed / PAPER_RESULTS - 1.0)) > 2 * RTOL
