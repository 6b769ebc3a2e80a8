"""The Drake path's RMS, MSE and J are integrals its integrator carries, not trapezoids.

Checked on the sampled high-gain loop where a trapezoid over the integrator's steps is
biased (e crosses zero fast): the RMS per output against the independent sampled reference
(``paper_reference.sampled_run``, e on a fine RK4 grid, integrated by Simpson's rule), and
the quadrature block against the closed form of a known input.
"""

from __future__ import annotations

import numpy as np
import pytest
from paper_reference import sampled_run
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LinearSystem
from scipy.integrate import simpson

import drake_osprey as osp
from drake_osprey.loop.quadrature import add_moment_quadrature, moments
from drake_osprey.metrics import rms_error
from drake_osprey.scenario import load_scenario


def _diagonal(value):
    return [[value if i == j else 0.0 for j in range(4)] for i in range(4)]


#: a 200 Hz high-gain candidate of a tuning search (K, beta, Lambda, boundary-layer width)
CANDIDATE = [
    ("controller.sample_rate", 200.0),
    ("controller.K", _diagonal(237.0)),
    ("controller.beta", _diagonal(275.0)),
    ("controller.Lambda", _diagonal(5.64)),
    ("controller.boundary_layer_width", 3.5e-4),
    ("final_time", 2.0),
    ("metrics.steady_state_window", 1.0),
]


def test_sampled_high_gain_rms_is_the_integral_of_the_independent_reference():
    scenario = load_scenario(overrides=CANDIDATE)  # the scenario's accuracy, 1e-5
    result = osp.simulate(scenario)
    assert result.moments is not None
    times, errors = sampled_run(scenario, 200.0, 2.0, substeps=40, every_substep=True)
    reference = np.sqrt(simpson(errors**2, x=times, axis=0) / 2.0)
    mine = np.array(list(result.rms_error().values()))
    np.testing.assert_allclose(mine, reference, rtol=1e-4)
    # the trapezoid over the same run's steps misses by far more (it could not pass)
    trapezoid = rms_error(result.t, result.e)
    assert np.max(np.abs(trapezoid / reference - 1.0)) > 5e-4


def test_quadrature_integrates_the_products_of_its_inputs():
    """s = [e; u] with e = sin(w t) (an oscillator) and u constant: int s s^T dt in closed
    form."""
    w, T, c = 3.0, 2.0, np.array([0.5, -2.0])
    builder = DiagramBuilder()
    A = np.array([[0.0, 1.0], [-w * w, 0.0]])
    oscillator = builder.AddSystem(
        LinearSystem(A, np.zeros((2, 1)), np.array([[1.0, 0.0], [0.0, 1.0 / w]]), np.zeros((2, 1)))
    )
    zero = builder.AddSystem(ConstantVectorSource([0.0]))
    builder.Connect(zero.get_output_port(), oscillator.get_input_port())
    u = builder.AddSystem(ConstantVectorSource(c))
    sources = {"tracking_error": (oscillator.get_output_port(), slice(None)),
               "control": (u.get_output_port(), slice(None))}  # fmt: skip
    quadrature = add_moment_quadrature(builder, sources, 2)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    oscillator.GetMyMutableContextFromRoot(context).SetContinuousState([0.0, w])
    simulator.get_mutable_integrator().set_target_accuracy(1e-10)
    simulator.AdvanceTo(T)
    M = moments(quadrature, simulator.get_context())
    s2 = T / 2 - np.sin(2 * w * T) / (4 * w)  # int sin^2
    c2 = T / 2 + np.sin(2 * w * T) / (4 * w)  # int cos^2
    sc = np.sin(w * T) ** 2 / (2 * w)  # int sin cos
    S = (1 - np.cos(w * T)) / w  # int sin
    C = np.sin(w * T) / w  # int cos
    expected = np.array(
        [
            [s2, sc, c[0] * S, c[1] * S],
            [sc, c2, c[0] * C, c[1] * C],
            [c[0] * S, c[0] * C, c[0] ** 2 * T, c[0] * c[1] * T],
            [c[1] * S, c[1] * C, c[0] * c[1] * T, c[1] ** 2 * T],
        ]
    )
    np.testing.assert_allclose(M, expected, rtol=1e-7, atol=1e-9)


def test_quadrature_refuses_signals_of_the_wrong_size():
    builder = DiagramBuilder()
    e = builder.AddSystem(ConstantVectorSource([1.0, 2.0, 3.0]))
    sources = {"tracking_error": (e.get_output_port(), slice(None)),
               "control": (e.get_output_port(), slice(0, 2))}  # fmt: skip
    with pytest.raises(ValueError, match=r"^sources: e and u must have 2 entries each"):
        add_moment_quadrature(builder, sources, 2)
