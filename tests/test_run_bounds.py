"""Every run is bounded: the wall-clock limit and the step log on both engines, the step
size floor, and the steps a run needs checked before it starts
(:mod:`drake_osprey.scenario.budget`)."""

from __future__ import annotations

import time

import pytest
from interrupts import popen_interruptible

from drake_osprey.scenario import paper_scenario
from drake_osprey.scenario.simulator import copy_simulator_config
from drake_osprey.simulation import SimulationError, simulate


@pytest.mark.parametrize("engine", ["drake", "compiled"])
def test_the_step_log_stops_a_run_at_max_logged_steps(engine):
    scenario = paper_scenario().replace(max_logged_steps=1000)
    with pytest.raises(SimulationError) as info:
        simulate(scenario, engine=engine)
    err = info.value
    assert err.signal == "max_logged_steps"
    assert str(err).startswith("step log limit of 1000 steps (max_logged_steps) reached at t = ")
    # the partial result holds the steps up to the stop: at most 1000 (the compiled engine
    # counts rejected attempts too; Drake's monitor reads the count every 16 steps), and
    # ends before the final time
    assert 500 < err.result.t.size <= 1000 + 17
    assert 0.0 < err.time < scenario.final_time
    assert err.result.t[-1] == pytest.approx(err.time)


def test_the_compiled_engine_honours_the_wall_clock_limit():
    scenario = paper_scenario()
    simulate(scenario, engine="compiled")  # compiled (or loaded) outside the timing
    long = scenario.replace(final_time=20000.0, wall_clock_limit=0.05, max_logged_steps=10**7)
    start = time.perf_counter()
    with pytest.raises(SimulationError) as info:
        simulate(long, engine="compiled")
    elapsed = time.perf_counter() - start
    err = info.value
    assert err.signal == "wall_clock_limit"
    assert str(err).startswith("wall-clock limit of 0.05 s (wall_clock_limit, --timeout) reached")
    assert 0.0 < err.time < 20000.0
    assert err.result.extras["integrator_scheme"] == "dormand_prince5(4)"
    assert elapsed < 20.0  # the whole run takes about 2 s of integration plus logging


def test_minimum_step_size_cannot_lower_the_time_resolution_floor():
    base = paper_scenario()
    config = copy_simulator_config(base.simulator)
    config.max_step_size = 1e-300
    with pytest.raises(ValueError) as info:
        base.replace(simulator=config, minimum_step_size=1e-301)
    assert str(info.value).startswith("minimum_step_size: must be 0 (derived) or at least 1e-14 ")


@pytest.mark.parametrize(
    ("changes", "why"),
    [
        (dict(max_step_size=1e-6), "final_time / simulator.max_step_size = 20 / 1e-06"),
        (dict(), "final_time x controller.sample_rate = 20 x 1e+12"),
    ],
)
def test_a_run_that_needs_more_steps_than_the_log_bound_is_refused_before_it_runs(changes, why):
    base = paper_scenario()
    with pytest.raises(ValueError) as info:
        if changes:
            base.with_simulator(**changes)
        else:
            controller = base.controller.__class__(
                **{**base.controller.__dict__, "sample_rate": 1e12}
            )
            base.replace(controller=controller)
    message = str(info.value)
    assert message.startswith("max_logged_steps: the run needs at least 2e+") and why in message
    assert "\n" not in message


@pytest.mark.parametrize("field", ["noise_seed", "parameter_seed"])
def test_seeds_beyond_32_bits_are_refused(field):
    # RandomGenerator takes a 32-bit seed: 2**32 + 1 would run as seed 1
    base = paper_scenario()
    imperfections = base.imperfections.__class__(
        **{**base.imperfections.__dict__, field: 2**32 + 1}
    )
    with pytest.raises(
        ValueError, match=rf"^imperfections.{field}: must be an integer in \[0, 4294967296\)"
    ):
        base.replace(imperfections=imperfections)


def test_resample_refuses_a_grid_above_the_memory_budget_before_allocating(paper_result):
    import tracemalloc

    tracemalloc.start()
    with pytest.raises(ValueError) as info:
        paper_result.resample(1e-9)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    message = str(info.value)
    # 20 s at 1 ns: 2e10 + 1 points
    assert message.startswith("sample_period: 1e-09 s over 20 s is 2e+10 samples, about ")
    assert message.endswith("above the resample budget of 1 GB; choose a longer period")
    assert peak < 50e6
    assert paper_result.resample(0.01).t.size == 2001


def test_simulate_sample_period_above_the_budget_is_refused_before_the_run(tmp_path, capsys):
    from drake_osprey.cli import main

    out = tmp_path / "o"
    assert main(["simulate", "--no-figures", "--out", str(out), "--sample-period", "1e-9"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("error: --sample-period: 1e-09 s over 20 s is ")
    assert not out.exists()


def test_ctrl_c_stops_a_compiled_run_with_its_partial_result(tmp_path):
    import json
    import os
    import signal
    import subprocess
    import sys
    import textwrap
    from pathlib import Path

    import drake_osprey

    out, marker = tmp_path / "o", tmp_path / "started"
    code = textwrap.dedent(
        f"""
        import sys
        from contextlib import contextmanager
        from pathlib import Path
        import drake_osprey.engine.interrupt as interrupt
        real = interrupt.sigint_stops_engine
        @contextmanager
        def marked():
            with real() as stop:
                Path({str(marker)!r}).write_text("")
                yield stop
        interrupt.sigint_stops_engine = marked  # the engine imports it with each run
        from drake_osprey.cli import main
        sys.exit(main(["simulate", "--engine", "compiled", "--no-figures", "--out",
                       {str(out)!r}, "--final-time", "2000", "--set",
                       "controller.sample_rate=1000", "--set", "max_logged_steps=10000000"]))
        """
    )
    env = dict(os.environ, PYTHONPATH=str(Path(drake_osprey.__file__).resolve().parents[1]))
    proc = popen_interruptible(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env
    )
    try:
        end = time.monotonic() + 120
        while not marker.exists() and time.monotonic() < end:
            time.sleep(0.02)
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, err.decode()
    assert err.decode().splitlines()[0].startswith("error: interrupted (SIGINT) at t = ")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failed"] and 0 < summary["final_time"] < 2000
