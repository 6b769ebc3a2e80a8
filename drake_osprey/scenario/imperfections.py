"""Real-world imperfections of a run and the LQR baseline's weights, as frozen dataclasses.

Every imperfection is off by default (the paper's run is unchanged). They are applied by
:mod:`drake_osprey.loop.imperfect` around the closed loop, through the open
connections of :func:`~drake_osprey.loop.build.add_closed_loop`. Validated once, by
:class:`~drake_osprey.scenario.Scenario`, with one-line errors naming the dotted path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from drake_osprey.scenario.budget import SEED_LIMIT
from drake_osprey.scenario.checks import (
    _array,
    _given,
    _integer,
    _is_number,
    _number,
    _positive,
)
from drake_osprey.scenario.messages import short_repr

Vector = tuple[float, ...]

#: how a delay of the continuous-time loop is modelled (``Imperfections.delay_model``)
DELAY_MODELS = ("transport", "pade")

#: a delay is a whole number of samples when delay * f_s is this close to an integer
WHOLE_SAMPLE_TOLERANCE = 1e-9


def delay_samples(delay: float, sample_rate: float) -> int:
    """The delay (s) as a whole number of samples at ``sample_rate`` (Hz)."""
    return int(round(delay * sample_rate))


@dataclass(frozen=True)
class Imperfections:
    """What a real aircraft adds to the paper's loop; all off by default.

    ``measurement_delay`` / ``input_delay`` (s): transport delay of y before the controller
    and of u before the plant; a whole number of samples with a discrete-time controller
    (``controller.sample_rate``; n samples apply u_k at t_(k+n) and give the controller
    y(t_(k-n)) at t_k: :class:`~drake_osprey.systems.sampled_delay.SampledDelay`). With the
    continuous controller, ``delay_model`` says how: ``transport`` (default) a true delay,
    output(t) = input(t - T) (:class:`~drake_osprey.systems.transport_delay.TransportDelay`,
    Drake path only), ``pade`` the first-order Pade approximation (1 - s T/2) / (1 + s T/2)
    per channel (optimistic near a stability boundary; the compiled engine runs it).
    ``noise_std`` (per output, output units; empty: none): Gaussian noise on the y the
    controller sees, a new sample every 1 / ``noise_rate`` s (held), from Drake's
    ``RandomSource`` seeded with ``noise_seed``.
    ``saturation`` (per input; empty: none): |u_i| <= saturation_i
    (``SymmetricSaturation``: Drake's ``Saturation(-L, L)`` with L a numeric parameter).
    ``rate_limit`` (per input, units/s; empty: none) and ``actuator_time_constant`` tau (s):
    the actuator u_a' = clip((u_c - u_a) / tau, -rate, rate), u_a(0) = 0; with a rate
    limit and tau = 0, tau = ``rate_limit_time_constant``.
    ``parameter_uncertainty`` p in [0, 1): every nonzero entry of A and B multiplied by an
    independent factor uniform in [1 - p, 1 + p] (drawn with ``parameter_seed``); the
    controllers keep the nominal model (D, LQR gain).
    ``gust_factor``: U_ds of eq. (51) multiplied by this (>= 0).
    """

    measurement_delay: float = 0.0
    input_delay: float = 0.0
    delay_model: str = "transport"
    noise_std: Vector = ()
    noise_rate: float = 1000.0  # Hz
    noise_seed: int = 0
    saturation: Vector = ()
    rate_limit: Vector = ()
    actuator_time_constant: float = 0.0  # s
    rate_limit_time_constant: float = 1e-3  # s
    parameter_uncertainty: float = 0.0
    parameter_seed: int = 0
    gust_factor: float = 1.0

    @property
    def any(self) -> bool:
        """True when any imperfection is on."""
        return bool(
            self.measurement_delay
            or self.input_delay
            or any(self.noise_std)
            or self.saturation
            or self.rate_limit
            or self.actuator_time_constant
            or self.parameter_uncertainty
            or self.gust_factor != 1.0
        )

    def validate(
        self, m: int, sample_rate: float | None = None, path: str = "imperfections"
    ) -> Imperfections:
        """Checks every field for ``m`` outputs (delays in s a whole number of samples at
        ``sample_rate`` Hz when given); ValueError ``<path>.<field>: <what>`` otherwise."""
        for name in ("measurement_delay", "input_delay"):
            delay = _number(
                getattr(self, name), f"{path}.{name}", low=0.0, what="a non-negative time (s)"
            )
            if sample_rate is not None and delay:
                samples = delay * sample_rate
                if abs(samples - round(samples)) > WHOLE_SAMPLE_TOLERANCE * max(1.0, samples):
                    raise ValueError(
                        f"{path}.{name}: must be a whole number of samples at "
                        f"controller.sample_rate = {sample_rate:g} Hz (multiples of "
                        f"{1.0 / sample_rate:g} s), got {delay:g} s = {samples:g} samples"
                    )
        if self.delay_model not in DELAY_MODELS:
            raise ValueError(
                f"{path}.delay_model: must be one of {', '.join(DELAY_MODELS)}, "
                f"got {short_repr(_given(self.delay_model))}"
            )
        if self.noise_std:
            _array(self.noise_std, f"{path}.noise_std", (m,))
            for i, value in enumerate(self.noise_std):
                _number(value, f"{path}.noise_std[{i}]", low=0.0, what="a non-negative std")
        _positive(self.noise_rate, f"{path}.noise_rate")
        _integer(self.noise_seed, f"{path}.noise_seed", 0, SEED_LIMIT)
        for name in ("saturation", "rate_limit"):
            values = getattr(self, name)
            if values:
                _array(values, f"{path}.{name}", (m,))
                for i, value in enumerate(values):
                    _positive(value, f"{path}.{name}[{i}]")
        _number(
            self.actuator_time_constant,
            f"{path}.actuator_time_constant",
            low=0.0,
            what="a non-negative time constant (s)",
        )
        _positive(self.rate_limit_time_constant, f"{path}.rate_limit_time_constant")
        p = self.parameter_uncertainty
        if not (_is_number(p) and math.isfinite(p) and 0.0 <= p < 1.0):
            raise ValueError(
                f"{path}.parameter_uncertainty: must be in [0, 1), got {short_repr(_given(p))}"
            )
        _integer(self.parameter_seed, f"{path}.parameter_seed", 0, SEED_LIMIT)
        _number(self.gust_factor, f"{path}.gust_factor", low=0.0, what="a non-negative factor")
        return self


#: the largest ratio of two non-zero LQR weights (the Riccati problem's conditioning)
LQR_WEIGHT_SPREAD = 1e12


@dataclass(frozen=True)
class LqrWeights:
    """Weights of the LQR baseline (``controller.kind: lqr``), designed on the nominal
    linear model augmented with z = int (y - y_m) dt:
    J = int (x' Q_x x + z' Q_z z + u' R u) dt with Q_x = state_weight I_n,
    Q_z = integral_weight I_m, R = input_weight I_m."""

    state_weight: float = 1.0
    integral_weight: float = 1.0e6
    input_weight: float = 1.0

    def validate(self, path: str = "lqr") -> LqrWeights:
        """Checks the weights (state weight >= 0, integral and input weights > 0) and the
        conditioning of their Riccati problem: the largest over the smallest non-zero
        weight at most :data:`LQR_WEIGHT_SPREAD` (the ARE's solution and gain scale with
        that ratio; beyond it double precision leaves them no correct digits)."""
        _number(self.state_weight, f"{path}.state_weight", low=0.0, what="non-negative")
        _positive(self.integral_weight, f"{path}.integral_weight")
        _positive(self.input_weight, f"{path}.input_weight")
        weights = {
            "state_weight": self.state_weight,
            "integral_weight": self.integral_weight,
            "input_weight": self.input_weight,
        }
        used = {k: float(v) for k, v in weights.items() if v > 0}
        high, low = max(used, key=used.get), min(used, key=used.get)
        if used[high] > LQR_WEIGHT_SPREAD * used[low]:
            raise ValueError(
                f"{path}.{low if low == 'input_weight' else high}: {path}.{high} / {path}.{low} "
                f"= {used[high] / used[low]:.3g} makes the Riccati problem ill-conditioned "
                f"(at most {LQR_WEIGHT_SPREAD:g})"
            )
        return self
