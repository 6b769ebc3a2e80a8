"""A study's missing loop modules compiled side by side in worker processes before its runs."""

from __future__ import annotations

import dataclasses

import pytest

from drake_osprey import paper_scenario
from drake_osprey.engine.costs import compile_state
from drake_osprey.engine.structure import compiled_loop, structure_key
from drake_osprey.studies.pool import available_cpus
from drake_osprey.studies.precompile import missing_structures, precompile

pytest.importorskip("numba")


def _two_structures():
    """Two structures no other test compiles (a gust length of their own), each twice."""
    paper = paper_scenario()
    base = paper.replace(
        final_time=1.0, gust=dataclasses.replace(paper.gust, gust_length=15.2401)
    ).shortened(1.0, 0.25)
    imp = base.imperfections
    saturated = base.replace(
        imperfections=dataclasses.replace(imp, saturation=(1.0, 100.0, 1.0, 14.0))
    )
    gusty = base.replace(imperfections=dataclasses.replace(imp, gust_factor=3.0))
    other_x0 = tuple(v + 0.01 for v in base.initial_state)
    return [saturated, gusty, saturated.replace(initial_state=other_x0), gusty]


@pytest.mark.slow
def test_precompile_leaves_every_missing_module_on_disk(tmp_path, monkeypatch):
    """Also when the workers come from a fork server started before this process set its
    engine cache (a thread is running: the pool does not fork), as in a long test session."""
    import threading

    from drake_osprey.studies.pool import default_executor

    if available_cpus() < 2:
        pytest.skip("needs two CPUs for side-by-side compilation")
    stop = threading.Event()
    thread = threading.Thread(target=stop.wait, daemon=True)
    thread.start()  # from here on the pool's workers come from a fork server
    try:
        with default_executor(1) as pool:  # starts the server with the old environment
            pool.submit(abs, -1).result(timeout=120)
        monkeypatch.setenv("DRAKE_OSPREY_CACHE", str(tmp_path))
        _check_precompile(tmp_path)
    finally:
        stop.set()
        thread.join(timeout=5)


def _check_precompile(tmp_path) -> None:
    scenarios = _two_structures()
    assert len(missing_structures(scenarios)) == 2  # one per structure
    assert precompile(scenarios, 1) == 0  # one process: nothing to run side by side
    assert precompile(scenarios, 2) == 2
    for scenario in scenarios:
        assert compile_state(structure_key(scenario), tmp_path) == "on_disk"
    assert missing_structures(scenarios) == []
    assert precompile(scenarios, 2) == 0  # nothing missing any more
    # this process finds the workers' module (and numba's code of it: on_disk above)
    assert compiled_loop(scenarios[0]).path.parent == tmp_path


def test_completed_yields_every_call_and_keeps_each_failure_in_its_future():
    """A builtin as the task: workers from a fork server need not import this file."""
    from drake_osprey.studies.pool import completed

    futures = list(completed(int, [("1",), ("x",), ("3",)], 2))
    assert len(futures) == 3
    assert sorted(f.result() for f in futures if f.exception() is None) == [1, 3]
    failures = [f.exception() for f in futures if f.exception() is not None]
    assert len(failures) == 1 and isinstance(failures[0], ValueError)
