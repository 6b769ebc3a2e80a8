"""The robustness study's choices, as frozen dataclasses with the defaults of the README."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "SIXDOF_REFUSED",
    "check_sixdof",
    "FULL",
    "QUICK",
    "IMPERFECTIONS",
    "MAPS",
    "MapGrid",
    "NOT_APPLICABLE",
    "RobustnessParameters",
    "Specification",
]

#: imperfection -> (good end, bad end, log scale, unit, what the magnitude is)
IMPERFECTIONS = {
    "sample_rate": (1000.0, 10.0, True, "Hz", "controller.sample_rate (discrete controller)"),
    "input_delay": (2e-3, 0.05, True, "s", "imperfections.input_delay (continuous)"),
    "noise": (1e-6, 1e-2, True, "output units", "imperfections.noise_std, every output"),
    "saturation": (2.0, 0.01, True, "x (1, 100, 1, 14)", "imperfections.saturation"),
    "rate_limit": (10.0, 0.01, True, "x (10, 1000, 10, 140) /s", "imperfections.rate_limit"),
    "actuator_lag": (2e-3, 0.1, True, "s", "imperfections.actuator_time_constant"),
    "parameter_uncertainty": (0.0, 0.9, False, "p", "imperfections.parameter_uncertainty"),
    "gust_factor": (1.0, 100.0, True, "x U_ds", "imperfections.gust_factor"),
}
SATURATION_BASE = (1.0, 100.0, 1.0, 14.0)
RATE_BASE = (10.0, 1000.0, 10.0, 140.0)

#: (controller, imperfection) pairs not swept, and why (the report lists them)
NOT_APPLICABLE: dict = {}


@dataclass(frozen=True)
class MapGrid:
    """A 2-D map: every (x, y) of the two axes' values, each a magnitude of an imperfection
    of :data:`IMPERFECTIONS` or ``"delay_samples"`` (an input delay of that many whole
    samples at the cell's ``sample_rate``: the discrete-time delay must be whole samples)."""

    x: str
    x_values: tuple[float, ...]
    y: str
    y_values: tuple[float, ...]


#: the two maps: sample rate x input delay, sensor noise x saturation
MAPS = {
    "sample_rate_delay": MapGrid(
        "sample_rate", (1000.0, 500.0, 250.0, 125.0), "delay_samples", (0.0, 1.0, 2.0, 4.0)
    ),
    "noise_saturation": MapGrid("noise", (1e-5, 1e-4, 1e-3), "saturation", (2.0, 0.5, 0.1, 0.03)),
}


@dataclass(frozen=True)
class Specification:
    """The tracking specification: every run finishes, max |e_i| over the last ``window``
    s <= ``max_error``, RMS_i <= ``rms_factor`` x the nominal RMS_i (same controller, same
    x(0), no imperfection)."""

    window: float = 5.0
    max_error: float = 1e-3
    rms_factor: float = 1.5


@dataclass(frozen=True)
class RobustnessParameters:
    """What ``drake-osprey robustness`` sweeps and how finely."""

    controllers: tuple[str, ...] = ("robust_optimal", "robust", "lqr")
    imperfections: tuple[str, ...] = tuple(IMPERFECTIONS)
    draws: int = 20  # Monte Carlo x(0) per point; the spec must hold for all
    initial_state_spread: float = 0.1  # x(0) = paper x(0) + uniform(-spread, spread)
    iterations: int = 6  # bisection levels after the two ends
    final_time: float = 20.0
    noise_rate: float = 1000.0  # Hz
    seed: int = 0
    specification: Specification = Specification()
    # for these sweeps draw 0 of every point runs first, the other draws only where it
    # passed (a point fails when any draw fails, so the verdicts are the same; a failing
    # point costs one run). The default: the noise and parameter sweeps, the ones whose
    # first level runs on Drake (one draw per point is too few runs to compile; after
    # that the sweep's code is loaded and every draw runs on the engine)
    screened: tuple[str, ...] = ("noise", "parameter_uncertainty")
    first_draw_screens: bool = True  # False: no screening at all
    maps: tuple[str, ...] = tuple(MAPS)  # names of MAPS to draw
    map_draws: int = 2  # x(0) draws per map cell (the first ones of the sweeps' draws)
    map_grids: tuple[tuple[str, MapGrid], ...] = ()  # overrides of MAPS by name
    # the scenario swept: a YAML file ("" = the paper's); a fixed_wing_6dof scenario sweeps
    # only what its loop models (drake_osprey.loop.sixdof_imperfect)
    scenario: str = ""

    def grid(self, name: str) -> MapGrid:
        """The grid of map ``name`` (``map_grids`` override, else :data:`MAPS`)."""
        return dict(self.map_grids).get(name, MAPS.get(name))


FULL = RobustnessParameters()
# --quick: the same 20 s horizon as the full run (the specification's window is the last
# 5 s of the paper's run, after the sinusoid that ends at 10 s; with 16 s the LQR baseline's
# slowest pole, -0.48 1/s, has not settled and its nominal run fails), fewer magnitudes and
# draws, a 2 x 2 noise x saturation map; no sample-rate and no input-delay sweep (their
# loops are each a structure of their own: one more compilation each)
QUICK = RobustnessParameters(
    controllers=("robust_optimal", "lqr"),
    imperfections=("noise", "parameter_uncertainty", "gust_factor"),
    draws=2,
    iterations=2,
    final_time=20.0,
    noise_rate=100.0,
    maps=("noise_saturation",),
    map_draws=1,
    map_grids=(("noise_saturation", MapGrid("noise", (1e-5, 1e-4), "saturation", (2.0, 0.5))),),
)


#: the sweeps a fixed_wing_6dof scenario refuses (its aircraft file has the actuator limits)
SIXDOF_REFUSED = ("saturation", "rate_limit", "actuator_lag", "parameter_uncertainty")


def check_sixdof(p: RobustnessParameters) -> None:
    """A fixed_wing_6dof scenario sweeps only what its loop models."""
    if not p.scenario:
        return
    from drake_osprey.scenario import load_scenario

    base = load_scenario(p.scenario)
    if not base.plant.is_6dof:
        return
    if "gust_factor" in p.imperfections and not base.gust.enabled:
        raise ValueError(
            "robustness.imperfections: gust_factor scales a gust the scenario turns off "
            "(gust.enabled: false; --set is not available here: use a scenario file with it on)"
        )
    for name in (*p.imperfections, *(a for m in p.maps for a in (p.grid(m).x, p.grid(m).y))):
        if name in SIXDOF_REFUSED:
            raise ValueError(
                f"robustness.imperfections: {name} is not modelled on the fixed_wing_6dof "
                "plant (sweep sample_rate, input_delay, noise, gust_factor; maps: "
                "sample_rate_delay)"
            )
