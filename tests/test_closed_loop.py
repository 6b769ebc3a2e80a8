"""The closed loop: tracking, Theorem 2, witness-isolated switches, sign modes, backends."""

import dataclasses
import json

import numpy as np
import pytest

from drake_osprey.loop import SIGNALS, build_closed_loop
from drake_osprey.simulation import simulate


def test_tracks_last_five_seconds(paper_result):
    late = paper_result.t >= paper_result.t[-1] - 5.0
    worst = np.max(np.abs(paper_result.e[late]), axis=0)
    assert np.all(worst < 1e-4), worst


def test_error_is_y_minus_y_m(paper_result):
    np.testing.assert_allclose(paper_result.e, paper_result.y - paper_result.y_m, atol=1e-15)
    C = paper_result.scenario.model.C_matrix
    np.testing.assert_allclose(paper_result.y, paper_result.x @ C.T, atol=1e-15)


def test_initial_error_and_estimator_start(paper_result):
    # e(0) = y(0) - y_m(0) = C x(0) since x_m(0) = 0, and w_hat(0) = 0 by eq. (24).
    np.testing.assert_allclose(paper_result.e[0], [0.2, 1.0, 0.2, 0.2], atol=1e-15)
    np.testing.assert_allclose(paper_result.w_hat[0], 0.0, atol=1e-15)


def test_theorem2_estimator_and_control_converge(paper):
    # A tight accuracy so that integration ripple on the fast K-loop does not mask the
    # convergence (at the default 1e-5 the ripple leaves |w_hat - w| ~ 1e-3 on roll rate).
    result = simulate(paper.with_simulator(accuracy=1e-7))
    late = result.t >= result.t[-1] - 5.0
    gap_w = np.abs(result.w_hat - result.w)
    gap_u = np.abs(result.u - result.u_star)
    assert np.all(gap_w[late].max(axis=0) < 1e-4 * gap_w.max(axis=0)), gap_w[late].max(axis=0)
    assert np.all(gap_u[late].max(axis=0) < 1e-4 * gap_u.max(axis=0)), gap_u[late].max(axis=0)
    # ... and the gap shrinks over time: the last 5 s are far below the first 5 s.
    early = result.t <= 5.0
    assert np.all(gap_w[late].max(axis=0) < 1e-3 * gap_w[early].max(axis=0))


def test_step_boundaries_on_switching_times(paper_result):
    t = paper_result.t
    # Witness isolation window is about 0.01 x accuracy (drake-notes); allow 1 x accuracy.
    tolerance = paper_result.scenario.simulator.accuracy
    for switch in (2.0, 4.0, 6.0, 10.0):
        after = t[t >= switch]
        before = t[t < switch]
        assert after[0] - switch < tolerance, (switch, after[0] - switch)
        assert switch - before[-1] < tolerance, (switch, switch - before[-1])


def test_exact_and_boundary_layer_agree(paper, paper_result):
    exact = simulate(
        paper.replace(
            controller=dataclasses.replace(paper.controller, sign="exact")
        ).with_simulator(accuracy=1e-4)
    )
    for name, value in paper_result.rms_error().items():
        assert exact.rms_error()[name] == pytest.approx(value, rel=1e-2), name


def test_backends_agree(paper, paper_result):
    # paper_result uses the default "fused" backend; both integrate the same equations.
    assert paper_result.backend == "fused"
    other = simulate(paper, backend="python")
    for name, value in paper_result.rms_error().items():
        assert other.rms_error()[name] == pytest.approx(value, rel=1e-4), name

    # u, w and w_hat carry the integrator's ripple on the fast K loop (about 1% on the
    # roll channel at the default accuracy, depending on the step sequence), so they are
    # compared as time averages over [12, 18] s, where the ripple averages out.
    grid = np.linspace(12.0, 18.0, 6001)

    def window_mean(result, values):
        return np.mean([np.interp(grid, result.t, v) for v in values.T], axis=1)

    # (the ripple is not exactly zero-mean: 1e-3 on the roll-channel aileron)
    for signal, rtol in (("x", 1e-4), ("u", 2e-3), ("w", 2e-3), ("w_hat", 2e-3)):
        np.testing.assert_allclose(
            window_mean(other, getattr(other, signal)),
            window_mean(paper_result, getattr(paper_result, signal)),
            rtol=rtol,
            atol=1e-6,
            err_msg=signal,
        )


def test_accuracy_is_converged(paper, paper_result):
    tighter = simulate(paper.with_simulator(accuracy=paper.simulator.accuracy / 10))
    for name, value in paper_result.rms_error().items():
        assert tighter.rms_error()[name] == pytest.approx(value, rel=1e-3), name


def expm(M):
    """Matrix exponential of a diagonalisable matrix (numpy only)."""
    values, vectors = np.linalg.eig(M)
    return (vectors @ np.diag(np.exp(values)) @ np.linalg.inv(vectors)).real


def test_analytic_controller_drives_plant(paper):
    result = simulate(
        paper.replace(controller=dataclasses.replace(paper.controller, kind="analytic"))
    )
    np.testing.assert_allclose(result.u, result.u_star, atol=1e-12)
    # eq. (10) with u_bar = -R^-1 e (eq. 19): e' = -M^-1 R^-1 e = -S R^-1 e, whatever the
    # gust and the reference do, so e(t) = expm(-S R^-1 t) e(0) in closed form.
    S = paper.lemma1.S
    R_inv = np.linalg.inv(paper.weights.R_matrix)
    for t in (1.0, 5.0, 12.3, 20.0):
        k = np.argmin(np.abs(result.t - t))
        expected = expm(-S @ R_inv * result.t[k]) @ result.e[0]
        np.testing.assert_allclose(result.e[k], expected, rtol=1e-4, atol=1e-7)


@pytest.mark.parametrize("backend", ["fused", "python"])
def test_diagram_exports_ports(paper, backend):
    diagram, loop = build_closed_loop(paper, backend=backend)
    for name in SIGNALS:
        assert diagram.HasOutputPort(name), name
    if backend == "fused":
        return
    names = {s.get_name() for s in diagram.GetSystems()}
    assert {
        "plant",
        "gust",
        "reference_command",
        "reference_model",
        "controller",
        "analytic_controller",
    } <= names


def test_cli_simulate_writes_everything(tmp_path):
    from drake_osprey.cli import main

    assert main(["simulate", "--out", str(tmp_path)]) == 0
    for name in [
        "figure_1_velocity.png",
        "figure_2_pitch_rate.png",
        "figure_3_roll_rate.png",
        "figure_4_yaw_rate.png",
        "figure_5_tracking_error.png",
        "figure_6_control_input.png",
        "trajectory.csv",
        "summary.json",
    ]:
        assert (tmp_path / name).stat().st_size > 0, name
    summary = json.loads((tmp_path / "summary.json").read_text())
    outputs = {"velocity", "pitch_rate", "roll_rate", "yaw_rate"}
    assert set(summary["rms_error"]) == outputs
    assert set(summary["max_steady_state_error"]) == outputs
    for key in ["J", "final_time", "wall_time_s", "integrator", "steps", "derivative_evaluations"]:
        assert key in summary
    assert summary["final_time"] == pytest.approx(20.0)
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0].split(",")
    for column in [
        "t",
        "velocity",
        "pitch_rate_ref",
        "e_roll_rate",
        "u_elevator",
        "u_thrust",
        "u_aileron",
        "u_rudder",
        "w_hat_yaw_rate",
        "w_velocity",
    ]:
        assert column in header, column
    data = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1)
    t = data[:, 0]
    e_velocity = data[:, header.index("e_velocity")]
    # summary.json's RMS is the run's integral; the trapezoid over the logged steps
    # overestimates it by O(h^2) (2.6e-5 relative for the velocity on the paper run)
    rms = np.sqrt(np.trapezoid(e_velocity**2, t) / t[-1])
    assert rms == pytest.approx(summary["rms_error"]["velocity"], rel=1e-4)
    assert summary["rms_error"]["velocity"] < rms
