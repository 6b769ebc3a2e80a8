"""The LQR baseline against scipy's Riccati solution, and bad imperfection values (exit 2)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

import drake_osprey as osp
from drake_osprey.cli import main
from drake_osprey.scenario import load_scenario
from drake_osprey.systems.lqr_controller import DiscreteLqrController, LqrController, lqr_design


def test_lqr_gain_matches_scipy_riccati():
    s = osp.paper_scenario()
    design = lqr_design(s.model, s.lqr)
    P = scipy.linalg.solve_continuous_are(design.A_aug, design.B_aug, design.Q, design.R)
    K = np.linalg.solve(design.R, design.B_aug.T @ P)
    k = len(design.kept)
    np.testing.assert_allclose(design.K_x[:, list(design.kept)], K[:, :k], rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(design.K_z, K[:, k:], rtol=1e-7, atol=1e-7)
    dropped = [j for j in range(s.model.n) if j not in design.kept]
    assert dropped == [3, 7]  # pitch angle and bank angle: zero columns of A and C
    assert np.all(design.K_x[:, dropped] == 0)
    closed = design.A_aug - design.B_aug @ K
    assert np.linalg.eigvals(closed).real.max() < -0.1


def test_lqr_block_evaluates_its_law():
    s = osp.paper_scenario()
    design = lqr_design(s.model, s.lqr)
    builder = DiagramBuilder()
    block = builder.AddSystem(LqrController(design.K_x, design.K_z))
    x = np.linspace(-0.3, 0.4, 8)
    y, y_m = np.array([0.1, 2.0, -0.1, 0.05]), np.array([0.0, 3.0, 0.0, 0.0])
    for name, value in (("state", x), ("output", y), ("reference_output", y_m)):
        source = builder.AddSystem(ConstantVectorSource(value))
        builder.Connect(source.get_output_port(), block.GetInputPort(name))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    sub = block.GetMyMutableContextFromRoot(context)
    z = np.array([0.01, -0.02, 0.03, 0.004])
    sub.SetContinuousState(z)
    u = block.GetOutputPort("control").Eval(sub)
    np.testing.assert_allclose(u, -design.K_x @ x - design.K_z @ z, rtol=1e-12)
    np.testing.assert_allclose(block.EvalTimeDerivatives(sub).CopyToVector(), y - y_m, rtol=1e-12)


def test_sampled_lqr_holds_its_law_with_forward_euler_integral():
    # constant x, y, y_m: e_j = y - y_m at every sample, so z_k = k h e (forward Euler) and
    # u on [t_k, t_k+1) is -K_x x - K_z k h e
    s = osp.paper_scenario()
    design = lqr_design(s.model, s.lqr)
    fs = 40.0
    h = 1.0 / fs
    x = np.linspace(-0.3, 0.4, 8)
    y, y_m = np.array([0.1, 2.0, -0.1, 0.05]), np.array([0.0, 3.0, 0.0, 0.0])
    builder = DiagramBuilder()
    block = builder.AddSystem(DiscreteLqrController(design.K_x, design.K_z, fs))
    for name, value in (("state", x), ("output", y), ("reference_output", y_m)):
        source = builder.AddSystem(ConstantVectorSource(value))
        builder.Connect(source.get_output_port(), block.GetInputPort(name))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    for t in (0.0, 0.3 * h, 1.5 * h, 2.99 * h, 7.2 * h):
        simulator.AdvanceTo(t)
        sub = block.GetMyContextFromRoot(simulator.get_context())
        k = int(np.floor(t / h + 1e-12))
        expected = -design.K_x @ x - design.K_z @ (k * h * (y - y_m))
        np.testing.assert_allclose(block.GetOutputPort("control").Eval(sub), expected, atol=1e-12)
        np.testing.assert_allclose(block.GetOutputPort("tracking_error").Eval(sub), y - y_m)


def test_sampled_lqr_loop_converges_to_continuous():
    # the sampled LQR in the loop: its error against the continuous LQR shrinks with h
    base = load_scenario(
        overrides=[
            ("controller.kind", "lqr"),
            ("final_time", 1.0),
            ("metrics.steady_state_window", 0.5),
        ]
    )
    reference = osp.simulate(base)
    gaps = []
    for fs in (100.0, 400.0):
        r = osp.simulate(
            base.replace(controller=dataclasses.replace(base.controller, sample_rate=fs))
        )
        e = np.array([np.interp(reference.t, r.t, r.e[:, i]) for i in range(4)]).T
        gaps.append(np.abs(e - reference.e).max())
    assert gaps[1] < 0.5 * gaps[0]


@pytest.mark.slow
def test_lqr_loop_tracks_on_both_backends():
    # At the default accuracy 1e-5 the LQR loop's RMS errors are not converged (roll rate
    # 0.00644 there, 0.00629 at 1e-9) and the backends' step sequences differ by up to 0.3%;
    # compared at 1e-9, where they agree within 2e-5 on drake 1.51.1 and 2.5e-4 on the
    # lowest supported drake, 1.42.0 (pitch rate): 1e-3 leaves a 4x margin on both.
    s = load_scenario(overrides=[("controller.kind", "lqr"), ("simulator.accuracy", 1e-9)])
    fused = osp.simulate(s)
    python = osp.simulate(s, backend="python")
    for name, value in fused.rms_error().items():
        assert value == pytest.approx(python.rms_error()[name], rel=1e-3)
    assert max(fused.max_steady_state_error().values()) < 1e-3


@pytest.mark.parametrize(
    "setting, path",
    [
        ("controller.sample_rate=0", "controller.sample_rate"),
        ("controller.sample_rate=-100", "controller.sample_rate"),
        ("imperfections.noise_rate=0", "imperfections.noise_rate"),
        ("imperfections.parameter_uncertainty=1.0", "imperfections.parameter_uncertainty"),
        ("imperfections.noise_std=[-0.1,0,0,0]", "imperfections.noise_std[0]"),
        ("imperfections.saturation=[0,1,1,1]", "imperfections.saturation[0]"),
        ("imperfections.actuator_time_constant=-0.1", "imperfections.actuator_time_constant"),
    ],
)
def test_bad_values_exit_2(setting, path, capsys, tmp_path):
    code = main(["simulate", "--out", str(tmp_path), "--no-figures", "--set", setting])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith(f"error: {path}: "), err


def test_delay_not_whole_samples_exit_2(capsys, tmp_path):
    code = main(
        [
            "simulate",
            "--out",
            str(tmp_path),
            "--no-figures",
            "--set",
            "controller.sample_rate=1000",
            "--set",
            "imperfections.input_delay=0.0015",
        ]
    )
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("error: imperfections.input_delay: must be a whole number")
