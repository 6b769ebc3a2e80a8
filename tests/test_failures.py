"""Failures at run time: each is injected and must give its message (time and signal),
exit code 1, and the files of the run up to that point with a summary marked failed.
Output files are written atomically."""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import re

import numpy as np
import pytest

from drake_osprey.cli import main
from drake_osprey.io.files import atomic_write, write_run
from drake_osprey.scenario import (
    MetricsParameters,
    load_scenario,
    paper_scenario,
    validation_bypassed,
)
from drake_osprey.simulation import SimulationError, simulate

SHORT = ["final_time=2", "metrics.steady_state_window=1"]


def _rows(a):
    return tuple(tuple(float(v) for v in row) for row in np.asarray(a))


@pytest.fixture(scope="module")
def short():
    return load_scenario(overrides=SHORT)


def _unstable_reference(s):
    A_m = np.array(s.reference_model.A_m)
    A_m[0, 0] = 5.0  # eigenvalue 1.4 + sqrt(10.76) = 4.68 > 0
    return s.replace(
        reference_model=dataclasses.replace(s.reference_model, A_m=_rows(A_m)),
        divergence_bound=1e3,
    )


def test_unstable_reference_model_is_rejected_unless_bypassed(short):
    with pytest.raises(ValueError, match=r"^reference_model.A_m: must be Hurwitz"):
        _unstable_reference(short)
    with validation_bypassed():
        bad = _unstable_reference(short)
    for backend in ("fused", "python"):
        with pytest.raises(SimulationError) as info:
            simulate(bad, backend=backend)
        err = info.value
        # x_m grows like exp(4.68 t) from the command 3 m/s: it leaves |.| <= 1e3 in ~1-2 s
        assert re.fullmatch(
            r"simulation diverged at t = [0-9.]+ s: reference model state 'x_m\[[01]\]' = "
            r"-?[0-9.e+]+ \(\|\.\| > divergence_bound 1000\)",
            str(err),
        ), str(err)
        assert 0.5 < err.time < 2.0
        assert err.signal.startswith("reference model state")
        result = err.result
        assert result.failed and result.t.size > 10 and result.t[-1] == pytest.approx(err.time)
        assert np.max(np.abs(result.x_m[-1])) > 1e3
        assert np.all(np.abs(result.x_m[:-1]) <= 1e3)  # it stopped at the first step beyond


def test_bypass_is_scoped(short):
    with validation_bypassed():
        bad = _unstable_reference(short)  # no check inside the block
        bad.validate()
    with pytest.raises(ValueError):
        bad.validate()


def _weak_gains_args():
    weak = "[[1e-6, 0, 0, 0], [0, 1e-6, 0, 0], [0, 0, 1e-6, 0], [0, 0, 0, 1e-6]]"
    # an unstable velocity mode (A[0][0] = +5 1/s) and gains far too weak to hold it:
    # every check passes, the loop diverges
    return [
        "model.A[0][0]=5",
        f"controller.K={weak}",
        f"controller.beta={weak}",
        "divergence_bound=1000",
    ]


def _read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def test_diverging_gain_through_the_cli(tmp_path, capsys):
    out = tmp_path / "run"
    sets = [a for item in SHORT + _weak_gains_args() for a in ("--set", item)]
    code = main(["simulate", "--out", str(out), *sets])
    captured = capsys.readouterr()
    assert code == 1
    [line] = captured.err.splitlines()
    match = re.fullmatch(
        r"error: simulation diverged at t = ([0-9.]+) s: plant state 'velocity' = "
        r"([-0-9.e+]+) \(\|\.\| > divergence_bound 1000\)",
        line,
    )
    assert match, line
    t_fail = float(match.group(1))
    # v grows like exp(5 t) from v(0) = 1 (plus the 3 m/s command's pull): 1e3 near t = 1.4
    assert 0.5 < t_fail < 2.0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failed"] is True and summary["failure"] == line.removeprefix("error: ")
    assert summary["failure_signal"] == "plant state 'velocity'"
    assert summary["failure_time"] == pytest.approx(t_fail, rel=1e-5)
    header, data = _read_csv(out / "trajectory.csv")
    assert header[0] == "t" and data.shape[1] == len(header)
    assert data[-1, 0] == pytest.approx(t_fail, rel=1e-5)  # up to the failure, no further
    assert np.all(np.diff(data[:, 0]) > 0)
    for name in ("figure_1_velocity.png", "figure_5_tracking_error.png"):
        assert (out / name).stat().st_size > 0
    assert not [p for p in os.listdir(out) if p.endswith(".tmp")]
    assert "FAILED: simulation diverged" in captured.out


def test_minimum_step_violation_through_the_cli(tmp_path, capsys):
    # The first transient needs steps of about 1e-3 s; a 0.05 s floor cannot follow it.
    out = tmp_path / "run"
    sets = [a for item in [*SHORT, "minimum_step_size=0.05"] for a in ("--set", item)]
    code = main(["simulate", "--out", str(out), "--no-figures", *sets])
    captured = capsys.readouterr()
    assert code == 1
    [line] = captured.err.splitlines()
    assert re.fullmatch(
        r"error: integrator failed at t = [0-9.e-]+ s in [a-z ]+ '[\w\[\]]+': error control "
        r"wants a step below the minimum step size 0.05 s \(minimum_step_size\): the run is "
        r"going unstable or is too stiff for "
        + re.escape(paper_scenario().simulator.integration_scheme),
        line,
    ), line
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failed"] is True and summary["integrator"]["minimum_step_size"] == 0.05
    assert summary["failure_time"] < 0.1
    header, data = _read_csv(out / "trajectory.csv")
    assert data.ndim == 2 and data.shape[1] == len(header)  # the sample(s) logged before


def test_tiny_maximum_step(short, tmp_path, capsys):
    # Through the checks: a maximum step below the minimum is bad input (exit code 2) ...
    sets = [a for item in [*SHORT, "minimum_step_size=1e-3", "simulator.max_step_size=1e-6"]
            for a in ("--set", item)]  # fmt: skip
    assert main(["simulate", "--out", str(tmp_path / "a"), *sets]) == 2
    assert capsys.readouterr().err == (
        "error: minimum_step_size: must not exceed simulator.max_step_size = 1e-06, got 0.001\n"
    )
    assert not (tmp_path / "a").exists()
    # ... and with the checks bypassed the integrator itself refuses at t = 0.
    with validation_bypassed():
        bad = short.with_simulator(max_step_size=1e-6).replace(minimum_step_size=1e-3)
    with pytest.raises(SimulationError) as info:
        simulate(bad)
    err = info.value
    assert str(err) == (
        "integrator failed at t = 0 s in simulator.max_step_size: "
        "Integrator maximum step size is less than the minimum step size"
    )
    assert err.time == 0.0 and err.signal == "simulator.max_step_size"
    # the summary and files of a run that never advanced are still written
    summary = write_run(err.result, tmp_path / "b")
    assert summary["failed"] and summary["final_time"] == 0.0
    assert summary["rms_error"] == dict.fromkeys(err.result.output_names)
    assert json.loads((tmp_path / "b" / "summary.json").read_text())["J"] is None
    header, data = _read_csv(tmp_path / "b" / "trajectory.csv")
    assert data.size == 0 and header[0] == "t"


def test_metrics_of_partial_runs_do_not_crash(short):
    bad = short.replace(minimum_step_size=0.05)
    with pytest.raises(SimulationError) as info:
        simulate(bad)
    result = info.value.result
    summary = result.summary()
    assert summary["failed"] and summary["failure_time"] == pytest.approx(info.value.time)
    assert result.t.size == 1  # only the initial sample: no duration to average over
    assert all(v is None for v in summary["rms_error"].values())
    assert summary["mean_squared_error"] is None
    # e(0) = C x(0) - C x_m(0) = (q, v, p, mu)(0) = (0.2, 1, 0.2, 0.2): the max over the window
    assert list(summary["max_steady_state_error"].values()) == pytest.approx(
        [0.2, 1.0, 0.2, 0.2], abs=1e-12
    )


def test_successful_short_run_is_not_failed():
    s = paper_scenario().replace(
        final_time=0.5, metrics=MetricsParameters(steady_state_window=0.25)
    )
    result = simulate(s)
    assert not result.failed and result.t[-1] == pytest.approx(0.5, abs=1e-12)


# Atomic writes
class Boom(RuntimeError):
    pass


def test_interrupted_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "trajectory.csv"

    def half_then_crash(f):
        f.write(b"t,y\n0,1\n")
        f.flush()
        raise Boom("interrupted")

    with pytest.raises(Boom):
        atomic_write(target, half_then_crash)
    assert not target.exists()
    assert os.listdir(tmp_path) == []  # the temporary file is gone too

    atomic_write(target, lambda f: f.write(b"complete\n"))
    with pytest.raises(Boom):
        atomic_write(target, half_then_crash)
    assert target.read_bytes() == b"complete\n"  # the old complete file is kept intact
    assert os.listdir(tmp_path) == ["trajectory.csv"]


def test_write_run_goes_through_atomic_write(tmp_path, monkeypatch, short):
    import drake_osprey.io.files as outputs

    result = simulate(short)
    written = []
    real = outputs.atomic_write

    def spy(path, write):
        written.append(path.name)
        real(path, write)

    monkeypatch.setattr(outputs, "atomic_write", spy)
    write_run(result, tmp_path)
    assert sorted(written) == sorted(os.listdir(tmp_path))
    assert "summary.json" in written and "trajectory.csv" in written
    assert sum(name.endswith(".png") for name in written) == 6

    # a crash while writing the figures publishes nothing: no folder, no staging left
    def crash_on_png(path, write):
        if path.suffix == ".png":
            raise Boom("disk full")
        real(path, write)

    parent = tmp_path / "p"
    out = parent / "second"
    monkeypatch.setattr(outputs, "atomic_write", crash_on_png)
    with pytest.raises(Boom):
        write_run(result, out)
    assert os.listdir(parent) == []
    # ... and over a previous run, leaves that run untouched, byte for byte
    monkeypatch.setattr(outputs, "atomic_write", real)
    write_run(result, out, figures=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    monkeypatch.setattr(outputs, "atomic_write", crash_on_png)
    with pytest.raises(Boom):
        write_run(result, out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert os.listdir(parent) == ["second"]
