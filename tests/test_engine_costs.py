"""How many runs a structure needs before a study compiles it, from what is cached."""

from __future__ import annotations

from drake_osprey.engine.costs import RUNS_TO_PAY_BACK, compile_state, min_runs, remember


def test_compile_state_follows_the_cache_folder(tmp_path):
    key = ("model", ("A", 1.0))
    assert compile_state(key, tmp_path) == "cold"
    assert min_runs(key, tmp_path) == RUNS_TO_PAY_BACK["cold"] == 84
    pycache = tmp_path / "__pycache__"
    pycache.mkdir()
    (pycache / "osprey_loop_other.rhs-1.py311.nbi").write_text("")
    assert compile_state(key, tmp_path) == "numba_warm"  # numba's cache, not this loop
    remember(key, "osprey_loop_abc", tmp_path)
    assert compile_state(key, tmp_path) == "numba_warm"  # recorded, but no module yet
    (tmp_path / "osprey_loop_abc.py").write_text("")
    (pycache / "osprey_loop_abc.rhs-3.py311.nbi").write_text("")
    assert compile_state(key, tmp_path) == "on_disk"
    assert min_runs(key, tmp_path) == 5
    assert compile_state(("another",), tmp_path) == "numba_warm"
    remember(key, "osprey_loop_abc", tmp_path)  # idempotent
    assert (tmp_path / "structures.txt").read_text().count("osprey_loop_abc") == 1
