"""The reference side of a scenario: the reference model of eq. (3)-(4) and the reference
command u_m(t) of eq. (53), as frozen dataclasses. Each ``validate(..., path)`` needs the
sizes n, m of the model, so :class:`~drake_osprey.scenario.Scenario` calls them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_osprey.scenario.checks import (
    _array,
    _given,
    _instance,
    _is_number,
    _number,
    check_hurwitz,
)
from drake_osprey.scenario.messages import short_repr
from drake_osprey.scenario.parameters import Matrix, Vector

#: most reference segments over all channels: the closed loop's cost grows with their
#: number (a witness function per switching time, evaluated every step)
MAX_REFERENCE_SEGMENTS = 64


@dataclass(frozen=True)
class ReferenceModelParameters:
    """The reference model of eq. (3)-(4): xdot_m = A_m x_m + B_m u_m, y_m = C x_m (eq. 52).

    A_m must be Hurwitz; ``initial_state`` is x_m(0) (zeros when empty).
    """

    A_m: Matrix
    B_m: Matrix
    initial_state: Vector = ()

    @property
    def A_m_matrix(self) -> np.ndarray:
        """A_m of eq. (3) as an n x n float array (Hurwitz)."""
        return np.array(self.A_m, dtype=float)

    @property
    def B_m_matrix(self) -> np.ndarray:
        """B_m of eq. (3) as an n x m float array."""
        return np.array(self.B_m, dtype=float)

    def initial_state_vector(self, n: int) -> np.ndarray:
        """x_m(0) as an n-vector of floats [state units] (zeros when not given)."""
        return np.array(self.initial_state, dtype=float) if self.initial_state else np.zeros(n)

    def validate(self, n: int, m: int, path: str = "reference_model") -> ReferenceModelParameters:
        """Checks the shapes of A_m (n x n, Hurwitz), B_m (n x m) and x_m(0) (n) and returns the
        parameters; ValueError with the field's path otherwise.
        """
        A_m = _array(self.A_m, f"{path}.A_m", (n, n))
        _array(self.B_m, f"{path}.B_m", (n, m))
        check_hurwitz(A_m, f"{path}.A_m")
        if not isinstance(self.initial_state, (tuple, list)) or len(self.initial_state):
            _array(self.initial_state, f"{path}.initial_state", (n,))
        return self


@dataclass(frozen=True)
class Segment:
    """One piece of a reference channel: offset + amplitude sin(frequency t + phase) on
    start <= t < end (s); zero elsewhere. A step is a constant segment (amplitude 0)."""

    start: float
    end: float
    offset: float = 0.0
    amplitude: float = 0.0
    frequency: float = 0.0  # rad/s
    phase: float = 0.0  # rad


@dataclass(frozen=True)
class ReferenceSchedule:
    """The reference input u_m(t) of eq. (53): per channel, a sum of segments."""

    channels: tuple[tuple[Segment, ...], ...]

    def switching_times(self) -> tuple[float, ...]:
        """Sorted finite segment boundaries after t = 0, where u_m may jump [s]."""
        times = set()
        for channel in self.channels:
            for seg in channel:
                for t in (seg.start, seg.end):
                    if math.isfinite(t) and t > 0:
                        times.add(float(t))
        return tuple(sorted(times))

    def evaluate(self, t: float) -> np.ndarray:
        """u_m(t) for a float time t [s] (numpy reference implementation of eq. 53): m entries, the
        reference model's input units.
        """
        out = np.zeros(len(self.channels))
        for i, channel in enumerate(self.channels):
            for seg in channel:
                if seg.start <= t < seg.end:
                    out[i] += seg.offset + seg.amplitude * math.sin(seg.frequency * t + seg.phase)
        return out

    def validate(self, m: int, path: str = "reference_command") -> ReferenceSchedule:
        """Checks m channels of segments (finite offset, amplitude, frequency in rad/s and phase in
        rad; 0 <= start < end in s, starts increasing; at most MAX_REFERENCE_SEGMENTS in all)
        and returns the schedule; ValueError with the field's path otherwise.
        """
        if not isinstance(self.channels, (tuple, list)):
            raise ValueError(
                f"{path}.channels: must be a list of {m} channels, got "
                f"{short_repr(_given(self.channels))}"
            )
        if len(self.channels) != m:
            raise ValueError(f"{path}.channels: must have {m} channels, got {len(self.channels)}")
        total = sum(len(c) if isinstance(c, (tuple, list)) else 0 for c in self.channels)
        if total > MAX_REFERENCE_SEGMENTS:
            raise ValueError(
                f"{path}.channels: at most {MAX_REFERENCE_SEGMENTS} segments in all, got {total}"
            )
        for i, channel in enumerate(self.channels):
            if not isinstance(channel, (tuple, list)):
                raise ValueError(
                    f"{path}.channels[{i}]: must be a list of segments, got "
                    f"{short_repr(_given(channel))}"
                )
            previous = None
            for j, seg in enumerate(channel):
                where = f"{path}.channels[{i}][{j}]"
                _instance(seg, Segment, where)
                for name in ("offset", "amplitude", "frequency", "phase"):
                    _number(getattr(seg, name), f"{where}.{name}", what="a finite number")
                start = _number(
                    seg.start, f"{where}.start", low=0.0, what="a non-negative finite time"
                )
                end = seg.end
                if not (_is_number(end) and not math.isnan(end) and end > start):
                    raise ValueError(
                        f"{where}.end: must be a time greater than start = {start:g} "
                        f"(.inf allowed), got {short_repr(_given(end))}"
                    )
                if previous is not None and start < previous:
                    raise ValueError(
                        f"{where}.start: segments must be in increasing start time, got "
                        f"{start:g} after {previous:g}"
                    )
                previous = start
        return self
