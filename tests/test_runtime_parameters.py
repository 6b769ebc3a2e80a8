"""The blocks' numeric parameters (the magnitudes the compiled engine takes at run time).

Each block that carries a swept magnitude declares it as a Drake numeric parameter; a
context with another value must give that value's closed form, and the new
``SymmetricSaturation`` must equal Drake's ``Saturation`` primitive.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.primitives import Saturation

from drake_osprey import paper_scenario
from drake_osprey.systems import (
    Actuator,
    AircraftPlant,
    DiscreteGust,
    DiscreteRobustController,
    PadeDelay,
    SymmetricSaturation,
)

RNG = np.random.default_rng(3)


def _set_parameter(system, context, index, values):
    context.get_mutable_numeric_parameter(index).SetFromVector(np.asarray(values, float))


def test_symmetric_saturation_equals_drake_saturation():
    limit = np.array([1.0, 100.0, 1.0, 14.0])
    ours, drake = SymmetricSaturation(limit), Saturation(-limit, limit)
    a, b = ours.CreateDefaultContext(), drake.CreateDefaultContext()
    for _ in range(20):
        u = RNG.normal(scale=2.0 * limit)
        ours.get_input_port().FixValue(a, u)
        drake.get_input_port().FixValue(b, u)
        np.testing.assert_array_equal(
            ours.get_output_port().Eval(a), drake.get_output_port().Eval(b)
        )
    # another limit in the context: clip at it
    _set_parameter(ours, a, 0, 0.5 * limit)
    u = RNG.normal(scale=2.0 * limit)
    ours.get_input_port().FixValue(a, u)
    np.testing.assert_array_equal(
        ours.get_output_port().Eval(a), np.clip(u, -limit / 2, limit / 2)
    )


def test_symmetric_saturation_converts_to_symbolic():
    symbolic = SymmetricSaturation([2.0]).ToSymbolic()
    context = symbolic.CreateDefaultContext()
    symbolic.get_input_port().FixValue(context, [3.0])
    assert symbolic.get_output_port().Eval(context)[0].Evaluate() == 2.0


def test_pade_delay_parameter_is_its_delay():
    block = PadeDelay(1e-3, [0.0, 0.0])
    context = block.CreateDefaultContext()
    x, u = RNG.normal(size=2), RNG.normal(size=2)
    context.SetContinuousState(x)
    block.get_input_port().FixValue(context, u)
    block.get_output_port().Eval(context)  # cached at the old T: the parameter must invalidate it
    _set_parameter(block, context, 0, [4e-3])
    np.testing.assert_allclose(
        block.EvalTimeDerivatives(context).CopyToVector(), -(2.0 / 4e-3) * x + u, rtol=1e-14
    )
    np.testing.assert_allclose(block.get_output_port().Eval(context), (4 / 4e-3) * x - u)


def test_actuator_parameter_is_lag_and_rate():
    block = Actuator(5e-3, [10.0, np.inf])
    context = block.CreateDefaultContext()
    _set_parameter(block, context, 0, [2e-2, 1.0, np.inf])
    u_a, u_c = np.array([0.0, 0.0]), np.array([1.0, 1.0])
    context.SetContinuousState(u_a)
    block.get_input_port().FixValue(context, u_c)
    # (u_c - u_a) / tau = 50 per channel; channel 0 clipped at the new rate 1
    np.testing.assert_allclose(block.EvalTimeDerivatives(context).CopyToVector(), [1.0, 50.0])


def test_plant_parameters_are_A_and_B():
    scenario = paper_scenario()
    model = scenario.model
    plant = AircraftPlant(model)
    context = plant.CreateDefaultContext()
    A = model.A_matrix * RNG.uniform(0.5, 1.5, size=(model.n, model.n))
    B = model.B_matrix * RNG.uniform(0.5, 1.5, size=(model.n, model.m))
    _set_parameter(plant, context, 0, A.reshape(-1))
    _set_parameter(plant, context, 1, B.reshape(-1))
    x, u = RNG.normal(size=model.n), RNG.normal(size=model.m)
    context.SetContinuousState(x)
    plant.get_control_input_port().FixValue(context, u)
    plant.get_disturbance_input_port().FixValue(context, np.zeros(model.n))
    f1 = np.zeros(model.n)  # eq. (50), written out here
    for term in model.disturbance_terms:
        f1[term.row] += term.coefficient * np.sin(x[term.state_index])
    np.testing.assert_allclose(
        plant.EvalTimeDerivatives(context).CopyToVector(), A @ x + f1 + B @ u, rtol=1e-13
    )


def test_gust_parameter_is_design_gust_velocity():
    scenario = paper_scenario()
    gust = scenario.gust
    block = DiscreteGust(gust, scenario.model.n)
    context = block.CreateDefaultContext()
    context.SetContinuousState([0.3 * gust.gust_length])
    context.SetTime(max(gust.onset_time, 0.0) + 0.1)
    nominal = block.get_output_port().Eval(context).copy()
    _set_parameter(block, context, 0, [3.0 * gust.design_gust_velocity])
    np.testing.assert_allclose(block.get_output_port().Eval(context), 3.0 * nominal, rtol=1e-14)
    assert np.any(nominal != 0.0)


def test_discrete_controller_parameter_is_the_euler_step():
    scenario = paper_scenario()
    block = DiscreteRobustController(
        scenario.lemma1.D, scenario.controller, scenario.weights, 1000.0
    )
    m = scenario.model.m
    context = block.CreateDefaultContext()
    _set_parameter(block, context, 0, [5e-3])
    y, y_m = RNG.normal(size=m), RNG.normal(size=m)
    block.GetInputPort("output").FixValue(context, y)
    block.GetInputPort("reference_output").FixValue(context, y_m)
    update = block.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector()
    # from zero integrals: int e <- 5e-3 e_k (the first m entries, the layout's integral_e)
    np.testing.assert_allclose(update[:m], 5e-3 * (y - y_m), rtol=1e-14)
