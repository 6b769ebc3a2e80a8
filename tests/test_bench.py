"""Correctness of the benchmark's contenders (not timing): they simulate the same closed loop.

The python-control and SciPy contenders are written directly in numpy; here they are checked
against drake_osprey.equations and the scenario's own reference implementation point by
point, and all contenders must agree with our simulate() on RMS error within 0.5% on a
short run.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("scipy")
pytest.importorskip("control")

from drake_osprey import equations  # noqa: E402
from drake_osprey.bench import runner  # noqa: E402
from drake_osprey.bench.contenders import ContenderRun, time_grid  # noqa: E402
from drake_osprey.bench.numpy_loop import LoopData  # noqa: E402
from drake_osprey.bench.python_control_contender import python_control_closed_loop  # noqa: E402
from drake_osprey.cli import main as cli_main  # noqa: E402
from drake_osprey.lemma1 import sdu_factorize  # noqa: E402
from drake_osprey.scenario import paper_scenario  # noqa: E402

SHORT = 3.0  # s


@pytest.fixture(scope="module")
def scenario():
    return paper_scenario()


@pytest.fixture(scope="module")
def data(scenario):
    return LoopData.from_scenario(scenario)


@pytest.fixture(scope="module")
def report():
    return runner.run_benchmark(
        1,
        final_time=SHORT,
        scaling_times=(SHORT,),
        study=False,
        warmup=False,
        monte_carlo_runs=0,
        process=False,
    )


def random_loop_state(data, rng, distance):
    n, m = data.n, data.m
    return np.concatenate(
        [rng.normal(size=n), rng.normal(size=n), rng.normal(size=3 * m) * 0.01, [distance]]
    )


def test_grid_is_one_millisecond():
    t = time_grid(20.0)
    assert len(t) == 20001
    assert t[-1] == 20.0
    np.testing.assert_allclose(np.diff(t), 1e-3, rtol=1e-9)


def test_reference_command_matches_schedule(scenario, data):
    schedule = scenario.reference_command
    # both sides of every switch, and points in between
    times = [0.0, 1.0, 3.0, 5.0, 7.5, 12.0]
    for s in schedule.switching_times():
        times += [s - 1e-9, s, s + 1e-9]
    for t in times:
        np.testing.assert_allclose(
            data.reference_command(t), schedule.evaluate(t), rtol=0, atol=1e-15, err_msg=f"{t}"
        )


def test_closed_loop_rhs_matches_equations(scenario, data):
    """Every block of the numpy loop against drake_osprey.equations on random states."""
    rng = np.random.default_rng(4)
    model, gust = scenario.model, scenario.gust
    C = model.C_matrix
    _, D, _ = sdu_factorize(C @ model.B_matrix)
    cm = equations.ControllerMatrices.from_parameters(D, scenario.controller, scenario.weights)
    H = gust.gust_length
    n, m = data.n, data.m
    for t, distance in [(0.5, 0.0), (3.0, 0.3 * H), (7.0, 1.7 * H), (12.0, 2.0 * H + 0.1)]:
        s = random_loop_state(data, rng, distance)
        x, x_m, ie, isg, e0, dg = data.split(s)
        u, _, e, de, dsgn = equations.robust_controller(cm, C @ x, C @ x_m, ie, isg, e0)
        d = equations.gust_disturbance(gust, t, dg)
        expected = np.concatenate(
            [
                equations.plant_derivatives(model.A_matrix, model.B_matrix, model, x, u, d),
                equations.reference_model_derivatives(
                    data.A_m,
                    data.B_m,
                    x_m,
                    equations.reference_command(scenario.reference_command, t),
                ),
                de,
                dsgn,
                np.zeros(m),
                [equations.gust_distance_rate(gust, t, dg, x[gust.velocity_index])],
            ]
        )
        got = data.closed_loop_rhs(t, s)
        assert got.shape == expected.shape == (2 * n + 3 * m + 1,)
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12, err_msg=f"t={t}")


def test_gust_closed_form(data):
    """Eq. (51) by hand: peak U_ds / V0 times the direction at d_g = H, zero past 2H."""
    H = data.gust_length
    np.testing.assert_allclose(
        data.gust(1.0, H), 2.0 * data.gust_scale * data.gust_direction, rtol=1e-14
    )
    assert not np.any(data.gust(1.0, 2.0 * H + 1e-9))
    assert data.gust_rate(1.0, 2.0 * H, 3.0) == 0.0
    assert data.gust_rate(1.0, 0.5 * H, 3.0) == 3.0


def test_python_control_wiring_equals_one_rhs(data):
    """The interconnected nlsys blocks give the same derivative as the single RHS."""
    system, X0 = python_control_closed_loop(data)
    np.testing.assert_array_equal(X0, data.initial_state())
    rng = np.random.default_rng(7)
    for t, distance in [(0.1, 0.0), (5.0, 10.0), (15.0, 40.0)]:
        s = random_loop_state(data, rng, distance)
        np.testing.assert_allclose(
            system._rhs(t, s, np.zeros(0)), data.closed_loop_rhs(t, s), rtol=1e-13, atol=1e-13
        )


def test_initial_error_is_y0_minus_ym0(scenario, data):
    C = scenario.model.C_matrix
    x0 = np.array(scenario.initial_state, dtype=float)
    np.testing.assert_allclose(data.initial_error(), C @ x0, rtol=0, atol=0)  # x_m(0) = 0


def test_contenders_agree_on_rms(report):
    assert set(report.summaries) == {
        runner.DEFAULT,
        runner.COMPILED,
        runner.EXACT,
        runner.PYTHON_CONTROL,
        runner.SCIPY,
    }
    ours = report.ours.first.rms
    for name, summary in report.summaries.items():
        for output, value in summary.first.rms.items():
            assert math.isfinite(value) and value > 0
            assert value == pytest.approx(ours[output], rel=runner.AGREEMENT_RTOL), (
                f"{name} {output}"
            )
        assert report.agrees(name)
        assert summary.evaluations > 0
    text = runner.format_report(report)
    assert text.count("PASS") == 5 and "FAIL" not in text
    assert report.summaries[runner.COMPILED].first.notes["engine"] == "compiled"
    # the engine logs its step ends (sample_spacing 0)
    compiled = report.summaries[runner.COMPILED].first
    assert compiled.samples == compiled.steps + 1
    callbacks = report.engine["callbacks"]
    assert callbacks["compiled"]["callbacks"] == 0 < callbacks["drake"]["callbacks"]


def test_disagreement_is_detected(report):
    """A contender off by 1% on one output fails the check."""
    good = report.summaries[runner.SCIPY].first
    rms = dict(good.rms)
    rms["velocity"] *= 1.01
    bad = ContenderRun("bad", good.final_time, 1.0, 1.0, 10, rms, 10)
    report.summaries["bad"] = runner.Summary("bad", [bad])
    try:
        assert not report.agrees("bad")
        assert not report.all_agree
        assert "FAIL" in runner.format_report(report)
    finally:
        del report.summaries["bad"]


def test_bad_repeats_is_rejected_before_running():
    assert cli_main(["bench", "--repeats", "0"]) == 2
    with pytest.raises(ValueError, match="repeats"):
        runner.run_benchmark(0)


def _imported_names(tree: ast.AST) -> list[str]:
    """Every module name ``tree`` imports: import statements (``from a import b`` gives a and
    a.b) and string arguments of ``__import__`` and ``importlib.import_module`` calls."""
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names += [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
        elif isinstance(node, ast.Call) and node.args:
            func = node.func
            name = func.id if isinstance(func, ast.Name) else getattr(func, "attr", "")
            first = node.args[0]
            if name in ("__import__", "import_module") and isinstance(first, ast.Constant):
                names.append(str(first.value))
    return names


def test_bench_imports_nothing_from_the_cli():
    """drake_osprey.bench sits below drake_osprey.cli: no module of it imports the CLI, at
    module level, inside a function or through __import__."""
    package = Path(runner.__file__).parent
    for path in sorted(package.glob("*.py")):
        names = _imported_names(ast.parse(path.read_text(encoding="utf-8")))
        cli = [n for n in names if n == "drake_osprey.cli" or n.startswith("drake_osprey.cli.")]
        assert not cli, (path.name, cli)
