"""The LQR weights are refused by the conditioning of their Riccati problem
(``LqrWeights.validate``, :data:`~drake_osprey.scenario.imperfections.LQR_WEIGHT_SPREAD`)."""

from __future__ import annotations

import numpy as np
import pytest

from drake_osprey.scenario import paper_scenario
from drake_osprey.scenario.checks import validation_bypassed
from drake_osprey.scenario.imperfections import LQR_WEIGHT_SPREAD, LqrWeights
from drake_osprey.systems.lqr_controller import lqr_design


@pytest.mark.parametrize(
    ("weights", "message"),
    [
        (
            dict(integral_weight=1e15),
            "lqr.integral_weight: lqr.integral_weight / lqr.state_weight = 1e+15 makes the "
            "Riccati problem ill-conditioned (at most 1e+12)",
        ),
        (
            dict(input_weight=1e-100),
            "lqr.input_weight: lqr.integral_weight / lqr.input_weight = 1e+106 makes the "
            "Riccati problem ill-conditioned (at most 1e+12)",
        ),
    ],
)
def test_ill_conditioned_weights_are_refused_in_one_line(weights, message):
    with pytest.raises(ValueError) as info:
        paper_scenario().replace(lqr=LqrWeights(**weights))
    assert str(info.value) == message


@pytest.mark.parametrize(
    "weights",
    [
        LqrWeights(integral_weight=LQR_WEIGHT_SPREAD),
        LqrWeights(integral_weight=1e6, input_weight=1e6 / LQR_WEIGHT_SPREAD),
    ],
)
def test_weights_at_the_bound_give_a_stabilizing_riccati_solution(weights):
    # checked independently: the residual of the ARE A'S + SA - S B R^-1 B'S + Q = 0 in
    # numpy, and the eigenvalues of the closed loop A - B K with K = R^-1 B'S
    model = paper_scenario().replace(lqr=weights).model
    design = lqr_design(model, weights)
    A, B, Q, R, S = design.A_aug, design.B_aug, design.Q, design.R, design.S
    K = np.linalg.solve(R, B.T @ S)
    residual = A.T @ S + S @ A - S @ B @ np.linalg.solve(R, B.T @ S) + Q
    assert np.abs(residual).max() <= 1e-9 * np.abs(Q).max()
    assert np.linalg.eigvals(A - B @ K).real.max() < 0


def test_drakes_riccati_failure_is_a_one_line_value_error():
    with validation_bypassed():
        scenario = paper_scenario().replace(lqr=LqrWeights(integral_weight=1e15))
    with pytest.raises(ValueError) as info:
        lqr_design(scenario.model, scenario.lqr)
    assert str(info.value).startswith("lqr: the Riccati equation has no stabilizing solution (")
    assert "\n" not in str(info.value)
