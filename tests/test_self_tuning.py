"""The self-tuning controller: update laws against numpy, the block against
RobustOptimalController and against eq. (24) differentiated, boundedness, convergence."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.common.yaml import yaml_load_data
from pydrake.symbolic import Variable

from drake_osprey.equations import SelfTuningLaws, gain_rate
from drake_osprey.scenario import load_scenario
from drake_osprey.scenario.tuning import SelfTuningParameters
from drake_osprey.studies.tuning.common import diag_rows
from drake_osprey.systems.robust_controller import RobustOptimalController
from drake_osprey.systems.self_tuning_controller import SelfTuningController


def numpy_law(g, e, gamma, p, delta, sigma, lower, upper):
    """g_dot = Proj(gamma max(|e| - delta, 0)^p - sigma (g - lower)), written directly."""
    rate = gamma * np.maximum(np.abs(e) - delta, 0.0) ** p - sigma * (g - lower)
    rate = np.where((g >= upper) & (rate > 0), 0.0, rate)
    return np.where((g <= lower) & (rate < 0), 0.0, rate)


def test_gain_rate_against_numpy():
    rng = np.random.default_rng(3)
    for _ in range(400):
        g = rng.uniform(0, 12)
        e = rng.normal(scale=0.5)
        gamma, delta, sigma = rng.uniform(0, 50), rng.uniform(0, 0.3), rng.choice([0.0, 0.7])
        p = int(rng.choice([1, 2]))
        lower, upper = 1.0, 10.0
        want = numpy_law(g, e, gamma, p, delta, sigma, lower, upper)
        got = gain_rate(g, e, gamma, p, delta, sigma, lower, upper)
        assert got == pytest.approx(float(want), rel=1e-12, abs=1e-12)


def test_gain_rate_is_scalar_generic():
    gv, ev = Variable("g"), Variable("e")
    expr = gain_rate(gv, ev, 3.0, 2, 0.1, 0.5, 1.0, 10.0)
    for g, e in ((5.0, 0.4), (10.0, 0.9), (1.0, 0.05), (4.0, -0.02)):
        want = numpy_law(g, e, 3.0, 2, 0.1, 0.5, 1.0, 10.0)
        env = {gv: g, ev: e}
        assert expr.Evaluate(env) == pytest.approx(float(want), abs=1e-12)
        ad = gain_rate(
            AutoDiffXd(g, [1.0, 0.0]), AutoDiffXd(e, [0.0, 1.0]), 3.0, 2, 0.1, 0.5, 1.0, 10.0
        )
        assert ad.value() == pytest.approx(float(want), abs=1e-12)


def _scenario(paper, **self_tuning):
    c = dataclasses.replace(paper.controller, self_tuning=SelfTuningParameters(**self_tuning))
    return paper.replace(controller=c)


def _evaluate(block, state, y, y_m):
    context = block.CreateDefaultContext()
    context.SetContinuousState(state)
    block.get_output_input_port().FixValue(context, y)
    block.get_reference_output_input_port().FixValue(context, y_m)
    u = block.get_control_output_port().Eval(context)
    w_hat = block.get_w_hat_output_port().Eval(context)
    xdot = block.EvalTimeDerivatives(context).CopyToVector()
    return u, w_hat, xdot


def test_frozen_block_equals_robust_controller(paper):
    """adapt: false -> the same u, w_hat and state derivatives as eq. (23)-(24)."""
    s = _scenario(paper, adapt=False)
    D = s.lemma1.D
    plain = RobustOptimalController(D, paper.controller, paper.weights)
    frozen = SelfTuningController(D, s.controller, s.weights)
    layout = frozen.state_layout
    rng = np.random.default_rng(0)
    gains = np.concatenate(
        [np.diag(np.array(getattr(s.controller, g))) for g in ("K", "beta", "Lambda")]
    )
    for _ in range(20):
        z = rng.normal(size=12)
        y, y_m = rng.normal(size=4), rng.normal(size=4)
        state = np.zeros(layout.size)
        v = layout.view(state)
        v.integral_e[:], v.integral_sgn_e[:], v.initial_error[:] = z[:4], z[4:8], z[8:]
        v.K[:], v.beta[:], v.Lambda[:] = gains[:4], gains[4:8], gains[8:]
        u1, w1, d1 = _evaluate(plain, z, y, y_m)
        u2, w2, d2 = _evaluate(frozen, state, y, y_m)
        np.testing.assert_allclose(u2, u1, rtol=1e-14, atol=1e-12)
        np.testing.assert_allclose(w2, w1, rtol=1e-14, atol=1e-12)
        np.testing.assert_allclose(d2[: 3 * 4], d1, rtol=1e-14, atol=1e-14)
        assert np.all(d2[3 * 4 :] == 0.0)  # c and the gains do not move


def test_adapting_block_against_the_laws_and_eq24_differentiated(paper):
    """Gain rates are the laws; w_hat_dot = K (e_dot + Lambda e) + beta Sgn(e) with the
    current gains (the correction state), checked by central differences along the flow."""
    s = _scenario(
        paper, gamma_K=400.0, gamma_beta=30.0, gamma_Lambda=5.0, dead_zone=0.01, sigma=0.2
    )
    block = SelfTuningController(s.lemma1.D, s.controller, s.weights)
    laws = SelfTuningLaws.from_parameters(s.controller.self_tuning)
    layout = block.state_layout
    rng = np.random.default_rng(1)
    eps = s.controller.boundary_layer_width
    for _ in range(10):
        state = np.zeros(layout.size)
        v = layout.view(state)
        v.integral_e[:], v.integral_sgn_e[:] = rng.normal(size=4), rng.normal(size=4)
        v.initial_error[:], v.correction[:] = rng.normal(size=4), rng.normal(size=4)
        v.K[:], v.beta[:], v.Lambda[:] = (
            rng.uniform(20, 900, 4),
            rng.uniform(2, 400, 4),
            rng.uniform(0.2, 15, 4),
        )
        y, y_m = rng.normal(scale=0.2, size=4), rng.normal(scale=0.2, size=4)
        e = y - y_m
        _, w_hat, xdot = _evaluate(block, state, y, y_m)
        d = layout.view(xdot)
        for name in ("K", "beta", "Lambda"):
            want = [
                numpy_law(
                    getattr(v, name)[i],
                    e[i],
                    laws.gamma[name],
                    laws.power[name],
                    0.01,
                    0.2,
                    *laws.bounds[name],
                )
                for i in range(4)
            ]
            np.testing.assert_allclose(getattr(d, name), want, rtol=1e-12, atol=1e-12)
        e_dot = rng.normal(size=4)
        h = 1e-6
        w = []
        for sign in (1.0, -1.0):
            _, w_s, _ = _evaluate(block, state + sign * h * xdot, y + sign * h * e_dot, y_m)
            w.append(w_s)
        numeric = (w[0] - w[1]) / (2 * h)
        want = v.K * (e_dot + v.Lambda * e) + v.beta * np.tanh(e / eps)
        np.testing.assert_allclose(numeric, want, rtol=1e-5, atol=1e-4 * np.max(np.abs(want)))
        assert np.allclose(
            w_hat,
            v.K * (e - v.initial_error + v.Lambda * v.integral_e)
            + v.beta * v.integral_sgn_e
            + v.correction,
            rtol=1e-13,
        )


def _rms(t, e):
    return np.sqrt(np.trapezoid(e**2, t, axis=0) / (t[-1] - t[0]))


@pytest.mark.parametrize("backend, rtol", [("python", 1e-12), ("fused", 1e-6)])
def test_frozen_run_reproduces_the_paper_run(paper, backend, rtol):
    """adapt: false with eq. (54)'s gains: the same RMS errors as the plain controller's
    run, each computed here with numpy from the logged e. On the python backend (the same
    LeafSystem equations, extra constant states) the runs are identical sample for sample:
    the same integrator steps, bit-equal e and u. The fused backend's symbolic form of the
    self-tuning block differs, so its steps differ and the RMS agrees to 1e-6."""
    from drake_osprey.simulation import simulate

    final_time = 5.0 if backend == "python" else 20.0
    base = paper.replace(final_time=final_time)
    plain = simulate(base, backend=backend)
    frozen = simulate(_scenario(base, adapt=False), backend=backend)
    np.testing.assert_allclose(_rms(frozen.t, frozen.e), _rms(plain.t, plain.e), rtol=rtol)
    assert frozen.t[-1] == pytest.approx(final_time)
    if backend == "python":
        np.testing.assert_array_equal(frozen.t, plain.t)
        np.testing.assert_array_equal(frozen.e, plain.e)
        np.testing.assert_array_equal(frozen.u, plain.u)


def test_bounded_under_a_large_initial_error(paper):
    """x(0) ten times the paper's plus 3 m/s: the gains stay in their bounds and never
    decrease (sigma = 0), the run finishes, and the error returns near zero."""
    from drake_osprey.studies.tuning.runs import simulate_with_gains

    x0 = 10 * paper.initial_state_vector
    x0[0] += 3.0
    s = _scenario(
        paper.replace(initial_state=tuple(x0)),
        gamma_K=5e3,
        gamma_beta=300.0,
        K_bounds=(10.0, 800.0),
        beta_bounds=(1.0, 200.0),
    )
    s = s.replace(
        controller=dataclasses.replace(
            s.controller, K=diag_rows([50.0] * 4), beta=diag_rows([10.0] * 4)
        )
    )
    result, log = simulate_with_gains(s)
    assert result.t[-1] == pytest.approx(20.0)
    # the projection switches the rate off within one integrator step of the bound
    assert np.all(log.K <= 800.0 * (1 + 1e-5)) and np.all(log.beta <= 200.0 * (1 + 1e-5))
    assert np.all(np.diff(log.gains, axis=0) >= -1e-9)
    assert log.K.max() > 50.0  # adapted
    assert np.max(np.abs(result.e[result.t >= 15.0])) < 0.05


def test_gain_logs_agree_on_both_backends(paper):
    from drake_osprey.studies.tuning.runs import simulate_with_gains

    s = _scenario(
        paper.replace(
            final_time=3.0, metrics=dataclasses.replace(paper.metrics, steady_state_window=1.0)
        )
    )
    s = s.replace(
        controller=dataclasses.replace(
            s.controller, K=diag_rows([50.0] * 4), beta=diag_rows([10.0] * 4)
        )
    )
    _, fused = simulate_with_gains(s, "fused")
    _, python = simulate_with_gains(s, "python")
    np.testing.assert_allclose(fused.final(), python.final(), rtol=1e-3)
    assert fused.K[0] == pytest.approx([50.0] * 4)
    assert np.all(fused.final()[:4] > 50.0)


def test_self_tune_converges_and_the_frozen_rerun_tracks(paper):
    from drake_osprey.studies.tuning.self_tune import relative_rate, self_tune

    result = self_tune(paper)
    assert result.converged
    run, log, converged, worst = result.episodes[-1]
    params = SelfTuningParameters()
    laws = SelfTuningLaws.from_parameters(params)
    rate = relative_rate(laws, run.t, run.e, log.t, log.gains)
    assert (
        np.max(rate[log.t >= log.t[-1] - params.convergence_window]) < params.convergence_tolerance
    )
    frozen, base = result.frozen.rms_error(), result.paper.rms_error()
    for name in frozen:
        assert frozen[name] < 1.5 * base[name]  # the frozen gains track like eq. (54)'s
    assert result.frozen.scenario.controller.K[0][0] == pytest.approx(result.gains[0])


@pytest.mark.parametrize(
    "override, message",
    [
        (
            "controller.self_tuning.K_bounds=[500, 100]",
            "controller.self_tuning.K_bounds: lower bound 500 is above",
        ),
        (
            "controller.self_tuning.gamma_K=-1",
            "controller.self_tuning.gamma_K: must be non-negative",
        ),
        (
            "controller.self_tuning.beta_bounds=[100, 200]",
            "controller.beta[0][0]: must lie in controller.self_tuning.beta_bounds",
        ),
    ],
)
def test_bad_self_tuning_parameters(override, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        load_scenario(overrides=[override])


def test_self_tune_command(tmp_path):
    out = tmp_path / "st"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "drake_osprey.cli",
            "self-tune",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    text = (out / "self_tuning.md").read_text()
    assert "eq. (54)" in text and "criterion held" in text
    assert (out / "gains.png").stat().st_size > 1000
    # the fragment and the tuned scenario carry the converged gains of self_tuning.json
    # (diagonal), not eq. (54)'s; YAML and JSON both write floats that read back exactly
    fragment = yaml_load_data(data=(out / "tuned_gains.yaml").read_text())["controller"]
    tuned = load_scenario(str(out / "tuned_scenario.yaml"))
    report = json.loads((out / "self_tuning.json").read_text())
    m = tuned.model.m
    converged = np.asarray(report["gains"], dtype=float)
    for j, gain in enumerate(("K", "beta", "Lambda")):
        expected = np.diag(converged[j * m : (j + 1) * m])
        np.testing.assert_allclose(np.asarray(fragment[gain]), expected, rtol=0, atol=0)
        np.testing.assert_allclose(getattr(tuned.controller, gain), expected, rtol=0, atol=0)
    eq54_K = np.asarray(report["eq54_gains"][:m])
    assert np.all(np.abs(converged[:m] - eq54_K) > 1e-3 * eq54_K)  # the tuned K moved
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "drake_osprey.cli",
            "self-tune",
            "--out",
            str(out),
            "--initial-K",
            "5000",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2
    assert bad.stderr.strip().count("\n") == 0 and bad.stderr.startswith("error: --initial-K:")


def test_self_tuning_needs_the_continuous_robust_controller():
    with pytest.raises(ValueError, match=r"^controller.self_tuning: needs the continuous-time"):
        load_scenario(overrides=["controller.self_tuning.adapt=true", "controller.kind=analytic"])
