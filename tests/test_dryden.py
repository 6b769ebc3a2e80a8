"""Dryden turbulence from Drake's RandomSource and LinearSystem against the MIL-F-8785C
spectrum: variance and autocorrelation over a long seeded run."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_osprey.aircraft.dryden import add_dryden_turbulence, dryden_turbulence

KNOT, FOOT = 0.514444, 0.3048


def test_low_altitude_intensities_and_scales():
    t = dryden_turbulence("moderate", 100.0)
    h = 100.0 / FOOT
    assert t.sigma[2] == pytest.approx(0.1 * 30 * KNOT)
    assert t.sigma[0] == pytest.approx(t.sigma[2] / (0.177 + 0.000823 * h) ** 0.4)
    assert t.length[2] == pytest.approx(100.0)
    assert t.length[0] == pytest.approx(h / (0.177 + 0.000823 * h) ** 1.2 * FOOT)
    with pytest.raises(ValueError, match="turbulence"):
        dryden_turbulence("strong", 100.0)


def _record(seed: int, airspeed: float, period: float, duration: float, dt: float):
    builder = DiagramBuilder()
    port, source = add_dryden_turbulence(builder, "moderate", 100.0, airspeed, period)
    logger = LogVectorOutput(port, builder, publish_period=dt)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    source.SetRandomContext(source.GetMyMutableContextFromRoot(context), RandomGenerator(seed))
    simulator.AdvanceTo(duration)
    return logger.FindLog(context).data()


def test_variance_and_autocorrelation_match_the_spectrum():
    V, period, T, dt = 100.0, 0.02, 2000.0, 0.1  # correlation times L/V of 1-2.6 s
    data = _record(3, V, period, T, dt)[:, 100:]
    t = dryden_turbulence("moderate", 100.0)
    for i in range(3):
        # the sample variance over ~800-2000 correlation times: within 15% (about 4 sigma)
        assert np.var(data[i]) == pytest.approx(t.sigma[i] ** 2, rel=0.15)
    lag_u = int(round(t.length[0] / V / dt))
    lag_w = int(round(t.length[2] / V / dt))

    def rho(x, lag):
        x = x - x.mean()
        return float(x[:-lag] @ x[lag:] / (x @ x))

    # R_u(tau) = sigma^2 exp(-V tau / L); R_w(tau) = sigma^2 (1 - V tau / (2 L)) exp(-V tau / L)
    assert rho(data[0], lag_u) == pytest.approx(np.exp(-1.0), abs=0.08)
    assert rho(data[2], lag_w) == pytest.approx(0.5 * np.exp(-1.0), abs=0.08)
    assert abs(rho(data[0], 10 * lag_u)) < 0.1


def test_same_seed_same_turbulence():
    a = _record(7, 25.0, 0.01, 5.0, 0.05)
    b = _record(7, 25.0, 0.01, 5.0, 0.05)
    c = _record(8, 25.0, 0.01, 5.0, 0.05)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def _stationary_variance(A, B, C):
    """diag(C P C^T) with A P + P A^T + B B^T = 0: the variance of a filter driven by
    unit-intensity white noise (SciPy's Lyapunov solver)."""
    from scipy.linalg import solve_continuous_lyapunov

    P = solve_continuous_lyapunov(A, -B @ B.T)
    return np.diag(C @ P @ C.T)


@pytest.mark.parametrize("intensity", [0.0, 0.35, 2.5])
def test_turbulence_intensity_scales_the_loops_dryden_sigmas(intensity):
    from drake_osprey.loop.sixdof import SHIPPED_SCENARIO, add_sixdof_loop
    from drake_osprey.scenario import load_scenario

    scenario = load_scenario(
        SHIPPED_SCENARIO,
        overrides=("plant.turbulence=moderate", f"plant.turbulence_intensity={intensity}"),
    )
    builder = DiagramBuilder()
    add_sixdof_loop(builder, scenario)
    diagram = builder.Build()
    filters = next(s for s in diagram.GetSystems() if s.get_name() == "dryden_filters")
    period = scenario.plant.turbulence_sample_period
    # the filters take held unit-variance samples times 1 / sqrt(period): unit intensity
    B = filters.B() * np.sqrt(period)
    variance = _stationary_variance(filters.A(), B, filters.C())
    # MIL-F-8785C at 100 m, W20 = 30 kt, every sigma times the intensity
    h = 100.0 / FOOT
    sigma_w = 0.1 * 30 * KNOT * intensity
    sigma_uv = sigma_w / (0.177 + 0.000823 * h) ** 0.4
    expected = np.array([sigma_uv, sigma_uv, sigma_w]) ** 2
    np.testing.assert_allclose(variance, expected, rtol=1e-9, atol=1e-12)


def test_turbulence_intensity_must_be_a_non_negative_factor():
    from drake_osprey.loop.sixdof import SHIPPED_SCENARIO
    from drake_osprey.scenario import load_scenario

    with pytest.raises(ValueError, match=r"^plant\.turbulence_intensity: must be a non-neg"):
        load_scenario(SHIPPED_SCENARIO, overrides=("plant.turbulence_intensity=-0.5",))
    with pytest.raises(ValueError, match="turbulence_intensity"):
        dryden_turbulence("light", 100.0, float("nan"))
