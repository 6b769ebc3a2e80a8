"""Bad input: a ValueError naming the parameter, raised when the scenario is constructed,
before anything is built or simulated."""

import dataclasses

import numpy as np
import pytest

from drake_osprey.simulation import SimulationError, simulate
from drake_osprey.systems.robust_controller import RobustOptimalController


def _rows(a):
    return tuple(tuple(float(v) for v in row) for row in np.asarray(a))


def _bad_cases(p):
    """Per case: (changes for ``p.replace``, the message it must raise)."""
    model, ctrl = p.model, p.controller
    B_singular = np.array(model.B)
    B_singular[2, 0] = 0.0  # C B loses its first leading minor (pitch-rate row)
    A_m_unstable = np.array(p.reference_model.A_m)
    A_m_unstable[0, 0] = 5.0
    K_offdiag = np.array(ctrl.K)
    K_offdiag[0, 1] = 1.0
    return {
        "B shape": (
            dict(model=dataclasses.replace(model, B=model.B[:7])),
            r"model.B: must have shape 8x4",
        ),
        "C shape": (
            dict(model=dataclasses.replace(model, C=tuple(r[:7] for r in model.C))),
            r"model.C: must have shape \?x8",
        ),
        "vanishing minor": (
            dict(model=dataclasses.replace(model, B=_rows(B_singular))),
            r"model: C B leading principal minor 1",
        ),
        "non-Hurwitz": (
            dict(reference_model=dataclasses.replace(p.reference_model, A_m=_rows(A_m_unstable))),
            r"reference_model.A_m: must be Hurwitz",
        ),
        "negative beta": (
            dict(controller=dataclasses.replace(ctrl, beta=_rows(-np.array(ctrl.beta)))),
            r"controller.beta: must be a positive diagonal 4x4 matrix",
        ),
        "non-diagonal K": (
            dict(controller=dataclasses.replace(ctrl, K=_rows(K_offdiag))),
            r"controller.K: must be a positive diagonal 4x4 matrix",
        ),
        "zero Lambda": (
            dict(controller=dataclasses.replace(ctrl, Lambda=_rows(0 * np.eye(4)))),
            r"controller.Lambda: must be a positive diagonal",
        ),
        "negative eps": (
            dict(controller=dataclasses.replace(ctrl, boundary_layer_width=-1e-3)),
            r"controller.boundary_layer_width: must be positive",
        ),
        "R not SPD": (
            dict(weights=dataclasses.replace(p.weights, R=_rows(-np.eye(4)))),
            r"weights.R: must be a symmetric positive definite",
        ),
        "final time 0": (dict(final_time=0.0), r"final_time: must be positive"),
        "final time negative": (dict(final_time=-3.0), r"final_time: must be positive"),
        "x0 length": (
            dict(initial_state=p.initial_state[:5]),
            r"initial_state: must have shape 8",
        ),
        "unknown sign": (
            dict(controller=dataclasses.replace(ctrl, sign="smooth")),
            r"controller.sign: must be one of",
        ),
    }


@pytest.mark.parametrize(
    "case",
    [
        "B shape",
        "C shape",
        "vanishing minor",
        "non-Hurwitz",
        "negative beta",
        "non-diagonal K",
        "zero Lambda",
        "negative eps",
        "R not SPD",
        "final time 0",
        "final time negative",
        "x0 length",
        "unknown sign",
    ],
)
def test_bad_scenario_is_named(paper, case):
    changes, message = _bad_cases(paper)[case]
    with pytest.raises(ValueError, match=message):  # constructing it already fails
        paper.replace(**changes)


def test_bad_parameters_fail_once_at_construction(paper):
    # Validated once, where the scenario is built, not again in each block.
    A_m = np.array(paper.reference_model.A_m)
    A_m[7, 7] = 0.0  # a zero eigenvalue is not Hurwitz either
    A_m[7, 6] = 0.0
    with pytest.raises(ValueError, match="reference_model.A_m: must be Hurwitz"):
        paper.replace(reference_model=dataclasses.replace(paper.reference_model, A_m=_rows(A_m)))
    # The controller block checks the structure it relies on (D of Lemma 1 is +-1 diagonal).
    with pytest.raises(ValueError, match="D: must be diagonal with entries"):
        RobustOptimalController(2 * np.eye(4), paper.controller, paper.weights)


def test_diverging_run_names_time_and_signal(paper):
    # An unstable velocity mode (A[0, 0] = +5 1/s) with gains too weak to hold it: every
    # check passes (A is not constrained), but the run blows up and the monitor stops it.
    A = np.array(paper.model.A)
    A[0, 0] = 5.0
    weak = _rows(1e-6 * np.eye(4))
    scenario = paper.replace(
        model=dataclasses.replace(paper.model, A=_rows(A)),
        controller=dataclasses.replace(paper.controller, K=weak, beta=weak),
        divergence_bound=1e3,
    )
    with pytest.raises(
        SimulationError, match=r"diverged at t = [0-9.e+-]+ s: plant state"
    ) as info:
        simulate(scenario)
    assert 0 < info.value.time < scenario.final_time
    assert "'velocity'" in str(info.value) and "divergence_bound" in str(info.value)
    assert info.value.result is not None and info.value.result.t.size > 1
