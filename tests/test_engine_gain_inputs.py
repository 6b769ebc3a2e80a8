"""The gains of eq. (23)-(24) are run-time inputs of the imperfect loop's generated code.

K, beta, Lambda, the boundary-layer width and R^-1 are numeric parameters of the robust
controller blocks, so two scenarios that differ only in them share one compiled code (a
tuning search compiles once), and a run with other gains on that code agrees with the Drake
path within the cross-check's tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest

import drake_osprey as osp
from drake_osprey.engine.structure import compiled_loop, structure_key
from drake_osprey.scenario import load_scenario

pytest.importorskip("numba")


def _diagonal(value):
    return [[value if i == j else 0.0 for j in range(4)] for i in range(4)]


BASE = [
    ("controller.sample_rate", 200.0),
    ("final_time", 2.0),
    ("metrics.steady_state_window", 1.0),
]
OTHER_GAINS = [
    ("controller.K", _diagonal(237.0)),
    ("controller.beta", _diagonal(275.0)),
    ("controller.Lambda", _diagonal(5.64)),
    ("controller.boundary_layer_width", 3.5e-4),
    ("weights.R", _diagonal(2.0)),
]


def test_other_gains_run_on_the_same_code_and_agree_with_drake():
    base = load_scenario(overrides=BASE)
    other = load_scenario(overrides=BASE + OTHER_GAINS)
    assert structure_key(base) == structure_key(other)
    assert compiled_loop(other) is compiled_loop(base)  # no second code generation
    compiled = osp.simulate(other, engine="compiled")
    assert compiled.engine == "compiled"
    drake = osp.simulate(other)
    np.testing.assert_allclose(
        list(compiled.rms_error().values()), list(drake.rms_error().values()), rtol=1e-3
    )
    # and the gains are not ignored: eq. (54)'s gains give another run on that code
    paper_gains = osp.simulate(base.shortened(0.3), engine="compiled").rms_error()
    other_short = osp.simulate(other.shortened(0.3), engine="compiled").rms_error()
    assert abs(other_short["pitch_rate"] / paper_gains["pitch_rate"] - 1.0) > 0.01


def test_the_continuous_loop_keeps_its_gains_in_the_code():
    """Without imperfections the lean loop's code folds the gains (not run-time inputs)."""
    base = load_scenario()
    other = load_scenario(overrides=OTHER_GAINS[:1])
    assert structure_key(base) != structure_key(other)
