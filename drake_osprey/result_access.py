"""Access to a run's signals by name, as tables, and on a uniform time grid.

The names are those of the columns of ``trajectory.csv`` (and of the per-output keys of
``summary.json``): ``t``; the outputs (``pitch_rate``, ``velocity``, ...); ``<output>_ref``;
``e_<output>``; ``u_<input>``; ``w_hat_<output>``; ``w_<output>``; ``u_star_<input>``.

:class:`ResultAccessMixin` is a base class of
:class:`~drake_osprey.result.SimulationResult`; it needs only the attributes ``t``,
``y``, ``y_m``, ``e``, ``u``, ``w_hat``, ``w``, ``u_star`` and ``output_names`` and
``input_names``.

Uniform sampling (:meth:`ResultAccessMixin.resample`) interpolates the step log linearly.
Why not Drake's dense output: it covers only the continuous state, so ``u``, ``w_hat``, the
errors and the analytic signals would have to be recomputed by the diagram at every sample,
and the result no longer holds the diagram. Why not extra publish events: a periodic
logger forces an integrator step at every period and so changes the solution and its cost.
Linear interpolation between steps h apart is within h^2/8 max|f''| of the true signal;
the steps land on every switching time (witness functions), so no kink is interpolated
across. The reference command ``u_m``, which jumps at the switching times, is not
interpolated: it is evaluated exactly from the scenario's schedule (eq. 53) at each sample.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = [
    "RESAMPLE_MEMORY_BUDGET",
    "ResultAccessMixin",
    "check_resample_size",
    "signal_groups",
    "uniform_times",
]

#: the most memory (bytes) a resampled result may take: a finer grid is refused before
#: anything is allocated (``resample``, ``simulate --sample-period``)
RESAMPLE_MEMORY_BUDGET = 1e9

#: (column-name pattern, attribute, "outputs" or "inputs"), in the CSV's column order
_GROUPS = (
    ("{}", "y", "outputs"),
    ("{}_ref", "y_m", "outputs"),
    ("e_{}", "e", "outputs"),
    ("u_{}", "u", "inputs"),
    ("w_hat_{}", "w_hat", "outputs"),
    ("w_{}", "w", "outputs"),
    ("u_star_{}", "u_star", "inputs"),
)


def signal_groups() -> tuple[tuple[str, str, str], ...]:
    """(name pattern, attribute, "outputs"/"inputs") of every named column group."""
    return _GROUPS


def _check_period(period) -> None:
    ok = isinstance(period, (int, float)) and not isinstance(period, bool)
    if not (ok and math.isfinite(period) and period > 0):
        raise ValueError(f"sample_period: must be a positive number of seconds, got {period!r}")


def check_resample_size(
    duration: float, period: float, width: int, budget: float = RESAMPLE_MEMORY_BUDGET
) -> int:
    """The number of grid points of ``duration`` s at ``period`` s; a one-line ValueError
    when ``width`` floats per point would take more than ``budget`` bytes."""
    _check_period(period)
    points = math.floor(duration / period + 1e-9) + 1 if duration > 0 else 1
    needed = 8.0 * points * max(1, int(width))
    if needed > budget:
        raise ValueError(
            f"sample_period: {period:g} s over {duration:g} s is {points:.4g} samples, about "
            f"{needed / 1e9:.3g} GB, above the resample budget of {budget / 1e9:g} GB; "
            "choose a longer period"
        )
    return int(points)


def uniform_times(t0: float, t1: float, period: float) -> np.ndarray:
    """t0, t0 + period, ... up to t1 (s); t1 itself when it falls on the grid (to 1e-9)."""
    _check_period(period)
    count = int(math.floor((t1 - t0) / period + 1e-9)) if t1 > t0 else 0
    return t0 + period * np.arange(count + 1)


class ResultAccessMixin:
    """Signals by CSV column name, as a structured array or DataFrame, and resampled."""

    def _columns(self) -> dict[str, tuple[str, int]]:
        names = {"outputs": self.output_names, "inputs": self.input_names}
        columns = {"t": ("t", -1)}
        for pattern, attribute, kind in _GROUPS:
            for i, name in enumerate(names[kind]):
                columns[pattern.format(name)] = (attribute, i)
        return columns

    @property
    def signal_names(self) -> tuple[str, ...]:
        """Every name ``result[name]`` accepts, in the order of ``trajectory.csv``."""
        return tuple(self._columns())

    def __contains__(self, name) -> bool:
        return name in self._columns()

    def __getitem__(self, name: str) -> np.ndarray:
        """The samples of signal ``name`` (a ``trajectory.csv`` column), shape (N,)."""
        columns = self._columns()
        if name not in columns:
            raise KeyError(
                f"{name!r}: not a signal of this result; the names are {', '.join(columns)}"
            )
        attribute, index = columns[name]
        values = np.asarray(getattr(self, attribute))
        return values if index < 0 else values[:, index]

    def to_structured_array(self) -> np.ndarray:
        """One record per sample, one float64 field per signal name (``signal_names``)."""
        names = self.signal_names
        table = np.empty(len(self.t), dtype=[(name, np.float64) for name in names])
        for name in names:
            table[name] = self[name]
        return table

    def to_dataframe(self):
        """The signals as a pandas DataFrame, one column per signal name (needs pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError(
                "to_dataframe needs pandas (pip install pandas); "
                "to_structured_array() gives the same table without it"
            ) from None
        return pd.DataFrame({name: self[name] for name in self.signal_names})

    def resample(self, period: float):
        """A copy of the result on the uniform grid 0, period, 2 period, ... (s).

        Every time-major signal is interpolated linearly between the logged integrator
        steps (``u_m`` is evaluated from the schedule instead); the step counts, the failure
        and the scenario are kept, and ``extras["sample_period"]`` records the period. The metrics
        of a resampled result are trapezoidal sums on the new grid (its ``moments``, the
        engine's integrals, are dropped); those of the original remain the reference values.
        A grid whose signals would take more than :data:`RESAMPLE_MEMORY_BUDGET` bytes is
        refused (ValueError) before anything is allocated.
        """
        t = np.asarray(self.t, dtype=float)
        if t.size == 0:
            raise ValueError("sample_period: the result has no samples to resample")
        width = sum(
            int(np.prod(values.shape[1:], dtype=np.int64))
            for values in (getattr(self, item.name) for item in dataclasses.fields(self))
            if isinstance(values, np.ndarray) and values.ndim > 0 and values.shape[0] == t.size
        )
        check_resample_size(float(t[-1] - t[0]), period, width)
        grid = uniform_times(float(t[0]), float(t[-1]), period)
        changes = {"t": grid}
        if getattr(self, "moments", None) is not None:
            changes["moments"] = None  # not time-major; the new grid's trapezoids apply
        for item in dataclasses.fields(self):
            values = getattr(self, item.name)
            if item.name in changes or not isinstance(values, np.ndarray):
                continue
            if values.ndim == 0 or values.shape[0] != t.size:
                continue
            changes[item.name] = _interpolate(t, values, grid)
        schedule = getattr(getattr(self, "scenario", None), "reference_command", None)
        u_m = getattr(self, "u_m", None)
        if schedule is not None and isinstance(u_m, np.ndarray) and u_m.ndim == 2:
            changes["u_m"] = np.array([schedule.evaluate(float(s)) for s in grid])
        extras = dict(getattr(self, "extras", {}) or {})
        extras["sample_period"] = float(period)
        changes["extras"] = extras
        return dataclasses.replace(self, **changes)


def _interpolate(t: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Columns of ``values`` (N, k) or (N,) at ``grid``, linearly between samples."""
    flat = values.reshape(t.size, -1)
    if flat.shape[1] == 0:
        return np.zeros((grid.size,) + values.shape[1:])
    out = np.column_stack([np.interp(grid, t, flat[:, j]) for j in range(flat.shape[1])])
    return out.reshape((grid.size,) + values.shape[1:])
