"""Gain tuning parameters: the online self-tuning laws and the offline search.

:class:`SelfTuningParameters` is ``controller.self_tuning`` (null by default: fixed gains):
the adaptive gain laws of :func:`drake_osprey.equations.gain_rate`. The initial gains are
the controller's K, beta and Lambda (diagonals), which must lie inside the bounds. It is
checked with its scenario (``ControllerParameters.validate``).

:class:`TuningParameters` configures ``drake-osprey tune`` (``--tuning FILE`` and
``--set tuning.<field>=VALUE``): the search box, the objective, the constraints, the
Monte Carlo draws and the CMA-ES budget; it is checked at construction. Every mistake is a
one-line ValueError naming the dotted path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from drake_osprey.scenario.budget import SEED_LIMIT, check_study_size
from drake_osprey.scenario.checks import (
    _boolean,
    _choice,
    _given,
    _integer,
    _is_number,
    _number,
    _positive,
)
from drake_osprey.scenario.messages import short_repr

__all__ = ["OBJECTIVES", "SelfTuningParameters", "TuningParameters"]

Bounds = tuple[float, ...]

#: objective name -> what it is (mean over the draws)
OBJECTIVES = {
    "ise": "int_0^T e^T Q e dt",
    "J_u": "J of eq. (11)-(12) with the applied u",
    "settling_time": "last time any |e_i| exceeds settling_band",
}


def _bounds(value, path: str, *, low: float = 0.0) -> tuple[float, float]:
    """A pair [lower, upper] of finite numbers with low < lower <= upper."""
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise ValueError(f"{path}: must be a pair [lower, upper], got {short_repr(_given(value))}")
    lower, upper = value
    for i, v in enumerate(value):
        if not _is_number(v) or not math.isfinite(v):
            raise ValueError(f"{path}[{i}]: must be a finite number, got {short_repr(_given(v))}")
    if lower <= low:
        raise ValueError(f"{path}: lower bound must be > {low:g}, got {lower:g}")
    if lower > upper:
        raise ValueError(f"{path}: lower bound {lower:g} is above the upper bound {upper:g}")
    return float(lower), float(upper)


def _optional_positive(value, path: str) -> None:
    if value is not None:
        _positive(value, path)


@dataclass(frozen=True)
class SelfTuningParameters:
    """Adaptive diagonal gains (``controller.self_tuning``), per channel i:

    k_dot_i = Proj(gamma_K phi2(e_i) - sigma (k_i - K_lower)),  phi2 = (|e_i| - delta)^2,
    b_dot_i = Proj(gamma_beta phi1(e_i) - sigma (b_i - beta_lower)),  phi1 = |e_i| - delta,
    l_dot_i = Proj(gamma_Lambda phi2(e_i) - sigma (l_i - Lambda_lower)),
    phi = 0 on the dead zone |e_i| <= delta; Proj keeps each gain in its bounds.
    Units: gamma_K in 1/(s (units of e)^2) per unit of K, gamma_beta in 1/(s unit of e).
    """

    gamma_K: float = 2.0e3
    gamma_beta: float = 100.0
    gamma_Lambda: float = 0.0  # 0: Lambda stays at the controller's
    dead_zone: float = 0.002  # delta, in the units of e
    sigma: float = 0.0  # leakage towards the lower bound (1/s); 0: none
    K_bounds: Bounds = (10.0, 1000.0)
    beta_bounds: Bounds = (1.0, 500.0)
    Lambda_bounds: Bounds = (0.1, 20.0)
    adapt: bool = True  # False: the gains are frozen at their initial values
    # convergence criterion of `drake-osprey self-tune`: max_i |g_dot_i| / g_i below
    # convergence_tolerance (1/s) over the last convergence_window (s)
    convergence_window: float = 5.0
    convergence_tolerance: float = 1e-3

    def validate(self, path: str = "controller.self_tuning") -> SelfTuningParameters:
        """Checks every field (one-line ValueError naming ``path``); returns self."""
        for name in ("gamma_K", "gamma_beta", "gamma_Lambda"):
            _number(getattr(self, name), f"{path}.{name}", low=0.0, what="non-negative, finite")
        _number(self.dead_zone, f"{path}.dead_zone", low=0.0, what="non-negative, finite")
        _number(self.sigma, f"{path}.sigma", low=0.0, what="non-negative, finite")
        for name in ("K_bounds", "beta_bounds", "Lambda_bounds"):
            _bounds(getattr(self, name), f"{path}.{name}")
        _boolean(self.adapt, f"{path}.adapt")
        _positive(self.convergence_window, f"{path}.convergence_window")
        _positive(self.convergence_tolerance, f"{path}.convergence_tolerance")
        return self

    def check_initial_gains(self, controller, path: str = "controller") -> None:
        """The controller's diagonal K, beta, Lambda must lie in the bounds."""
        for name, bounds in (
            ("K", self.K_bounds),
            ("beta", self.beta_bounds),
            ("Lambda", self.Lambda_bounds),
        ):
            rows = getattr(controller, name)
            for i, row in enumerate(rows):
                if not bounds[0] <= row[i] <= bounds[1]:
                    raise ValueError(
                        f"{path}.{name}[{i}][{i}]: must lie in {path}.self_tuning.{name}_bounds "
                        f"[{bounds[0]:g}, {bounds[1]:g}], got {row[i]:g}"
                    )


@dataclass(frozen=True)
class TuningParameters:
    """The offline search of ``drake-osprey tune`` (diagonal gains, one value per channel
    with ``per_channel``, else one value per gain shared by all channels).

    Search box (lower, upper), searched on a log scale: ``K_bounds``, ``beta_bounds``,
    ``Lambda_bounds``, ``width_bounds`` (the boundary-layer width eps of Sgn, units of e).
    Objective (``objective``, mean over the search draws, :data:`OBJECTIVES`). Constraints
    (None: not imposed), each on every draw: ``max_rms`` (RMS of every e_i), ``max_steady_state``
    (max |e_i| over the steady-state window), ``max_abs_u`` (peak |u_i| of the applied u),
    ``max_abs_du_dt`` (peak |du_i/dt|, units of u per s: exact from eq. 23-24
    differentiated for the continuous controller; f_s x the largest change of the applied
    u over one sample period, i.e. the largest sample-to-sample jump x f_s, for the
    discrete-time one at ``controller.sample_rate`` = f_s; refused for the continuous
    controller with imperfections); every run must finish.
    Draws: x(0) uniform in x(0) +- ``spread`` (per state; empty: 0.5 x the paper's |x(0)|
    plus 0.05), ``search_draws`` for the search, ``validation_draws`` held out, from
    ``seed``. CMA-ES: ``max_evaluations`` candidates in generations of ``population``,
    initial step ``sigma0`` (in log10 units).
    """

    K_bounds: Bounds = (30.0, 1000.0)
    beta_bounds: Bounds = (5.0, 300.0)
    Lambda_bounds: Bounds = (0.2, 10.0)
    width_bounds: Bounds = (1e-4, 1e-2)
    per_channel: bool = False
    objective: str = "ise"
    settling_band: float = 0.02  # units of e, for objective settling_time
    max_rms: float | None = None
    max_steady_state: float | None = None
    max_abs_u: float | None = None
    max_abs_du_dt: float | None = None
    spread: tuple[float, ...] = ()
    search_draws: int = 4
    validation_draws: int = 8
    seed: int = 0
    max_evaluations: int = 48
    population: int = 8
    sigma0: float = 0.3
    final_time: float | None = None  # s; None: the scenario's

    def __post_init__(self) -> None:
        """Checks every field at construction (a TuningParameters is not part of a Scenario,
        whose construction would check it)."""
        self.validate()

    def validate(self, path: str = "tuning") -> TuningParameters:
        """Checks every field (one-line ValueError naming ``path``); returns self."""
        for name in ("K_bounds", "beta_bounds", "Lambda_bounds", "width_bounds"):
            _bounds(getattr(self, name), f"{path}.{name}")
        if all(
            getattr(self, name)[0] == getattr(self, name)[1]
            for name in ("K_bounds", "beta_bounds", "Lambda_bounds", "width_bounds")
        ):
            raise ValueError(f"{path}: the search box is empty (every lower bound = its upper)")
        _boolean(self.per_channel, f"{path}.per_channel")
        _choice(self.objective, f"{path}.objective", tuple(OBJECTIVES))
        _positive(self.settling_band, f"{path}.settling_band")
        for name in ("max_rms", "max_steady_state", "max_abs_u", "max_abs_du_dt"):
            _optional_positive(getattr(self, name), f"{path}.{name}")
        if not isinstance(self.spread, (tuple, list)):
            raise ValueError(
                f"{path}.spread: must be a list, got {short_repr(_given(self.spread))}"
            )
        for i, v in enumerate(self.spread):
            _number(v, f"{path}.spread[{i}]", low=0.0, what="non-negative, finite")
        check_study_size(self.search_draws, "draws", f"{path}.search_draws")
        check_study_size(self.validation_draws, "draws", f"{path}.validation_draws")
        _integer(self.seed, f"{path}.seed", 0, SEED_LIMIT)
        check_study_size(self.max_evaluations, "max_evaluations", f"{path}.max_evaluations")
        check_study_size(self.population, "population", f"{path}.population", 2)
        _positive(self.sigma0, f"{path}.sigma0")
        _optional_positive(self.final_time, f"{path}.final_time")
        return self

    def box(self, m: int) -> list[tuple[str, int, float, float]]:
        """The search coordinates: (gain, channel or -1 for all, lower, upper)."""
        coords = []
        for gain in ("K", "beta", "Lambda"):
            lower, upper = getattr(self, f"{gain}_bounds")
            channels = range(m) if self.per_channel else [-1]
            coords += [(gain, i, lower, upper) for i in channels]
        coords.append(("width", -1, *self.width_bounds))
        return coords
