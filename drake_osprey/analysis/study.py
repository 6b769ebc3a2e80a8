"""Margins of several controllers at several operating points: :func:`margins_study`.

For each controller kind (default: the robust optimal, robust and LQR controllers of
:data:`~drake_osprey.scenario.controllers.CONTROLLER_KINDS`) and each operating point (by
default the settled state just before each switch of the reference command, and the end
of the run: :func:`operating_times`), the loop is linearized at the plant input and at the
plant output (:func:`~drake_osprey.analysis.linearization.linearize`) and every channel's
loop-at-a-time margins (:func:`~drake_osprey.analysis.margins.loop_margins`) and the
multi-loop disk margin (:func:`~drake_osprey.analysis.margins.disk_margin_all_loops`) are
computed. :class:`MarginRow` is one line of the table (a channel, or ``all`` for the
multi-loop row).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from drake_osprey.analysis.linearization import BREAK_POINTS, LinearModel, linearize
from drake_osprey.analysis.margins import disk_margin_all_loops, loop_margins
from drake_osprey.analysis.operating_point import operating_point
from drake_osprey.loop.backends import DEFAULT_BACKEND
from drake_osprey.scenario import Scenario
from drake_osprey.scenario.controllers import CONTROLLER_KINDS

__all__ = [
    "DEFAULT_KINDS",
    "SETTLE_BEFORE_SWITCH",
    "MarginRow",
    "MarginsStudy",
    "margins_study",
    "operating_times",
]

#: the controllers whose margins the study computes by default
DEFAULT_KINDS = ("robust_optimal", "robust", "lqr")
#: an operating point "after a step" is this long [s] before the next switch of u_m
SETTLE_BEFORE_SWITCH = 0.01


@dataclass(frozen=True)
class MarginRow:
    """One line of the margins table. ``channel``: a channel's loop (the others closed), or
    ``all`` (the multi-loop disk margin; its delay margin is the smallest over the loops).
    Gains in dB, phases in deg, frequencies in rad/s (``disk_frequency``: where the disk
    margin is smallest), delays in s; ``stable``: the loop
    closed at the break is stable at that point (largest closed-loop pole real part below
    ``1e-9`` 1/s; a pole at 0 of an unreachable combination of states is not counted)."""

    kind: str
    time: float
    break_at: str
    channel: str
    gain_margin_db: float
    lower_gain_margin_db: float
    phase_crossover: float
    phase_margin_deg: float
    gain_crossover: float
    delay_margin: float
    disk_margin: float
    disk_gain_margin_db: float
    disk_phase_margin_deg: float
    disk_frequency: float
    stable: bool

    def as_dict(self) -> dict:
        """The row as a plain dict (column name -> value)."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class MarginsStudy:
    """The study's ``rows`` and, per (kind, break point), the :class:`LinearModel` at the
    last operating point (``models``, for the figures)."""

    rows: tuple[MarginRow, ...]
    models: dict
    times: tuple[float, ...]


def operating_times(scenario: Scenario, settle: float = SETTLE_BEFORE_SWITCH) -> tuple:
    """``settle`` [s] before each switch of the reference command inside the run (a
    segment's start or end), and the end of the run; sorted, without duplicates."""
    switches = set()
    for channel in scenario.reference_command.channels:
        for segment in channel:
            for t in (segment.start, segment.end):
                if math.isfinite(t) and settle < t < scenario.final_time:
                    switches.add(float(t) - settle)
    return tuple(sorted(switches)) + (float(scenario.final_time),)


def with_kind(scenario: Scenario, kind: str) -> Scenario:
    """``scenario`` with ``controller.kind`` set to the registry entry ``kind``."""
    if kind not in CONTROLLER_KINDS or CONTROLLER_KINDS[kind].adapts_gains:
        choices = [k for k, v in CONTROLLER_KINDS.items() if not v.adapts_gains]
        raise ValueError(f"kinds: unknown or gain-adapting controller {kind!r}; kinds: {choices}")
    controller = dataclasses.replace(scenario.controller, kind=CONTROLLER_KINDS[kind].kind)
    return scenario.replace(controller=controller)


def _stable(model: LinearModel) -> bool:
    return bool(np.max(model.closed_loop_poles().real) < 1e-9)


def _rows(model: LinearModel) -> list[MarginRow]:
    stable = _stable(model)
    rows = []
    loops = loop_margins(model)
    for loop in loops:
        c = loop.classical
        rows.append(
            MarginRow(
                kind=model.kind,
                time=model.time,
                break_at=model.break_at,
                channel=loop.channel,
                gain_margin_db=c.gain_margin_db,
                lower_gain_margin_db=c.lower_gain_margin_db,
                phase_crossover=c.phase_crossover,
                phase_margin_deg=c.phase_margin_deg,
                gain_crossover=c.gain_crossover,
                delay_margin=c.delay_margin,
                disk_margin=loop.disk_margin,
                disk_gain_margin_db=loop.disk_gain_margin_db,
                disk_phase_margin_deg=loop.disk_phase_margin_deg,
                disk_frequency=loop.disk_frequency,
                stable=stable,
            )
        )
    disk = disk_margin_all_loops(model)
    nan = math.nan
    rows.append(
        MarginRow(
            kind=model.kind,
            time=model.time,
            break_at=model.break_at,
            channel="all",
            gain_margin_db=min(r.gain_margin_db for r in rows),
            lower_gain_margin_db=max(r.lower_gain_margin_db for r in rows),
            phase_crossover=nan,
            phase_margin_deg=min(r.phase_margin_deg for r in rows),
            gain_crossover=nan,
            delay_margin=min(r.delay_margin for r in rows),
            disk_margin=disk.alpha,
            disk_gain_margin_db=disk.gain_margin_db,
            disk_phase_margin_deg=disk.phase_margin_deg,
            disk_frequency=disk.frequency,
            stable=stable,
        )
    )
    return rows


def margins_study(
    scenario: Scenario,
    *,
    kinds=DEFAULT_KINDS,
    times=None,
    break_points=tuple(BREAK_POINTS),
    backend: str = DEFAULT_BACKEND,
    progress=None,
) -> MarginsStudy:
    """The margins of ``kinds`` at ``times`` [s] (default :func:`operating_times`) at each
    of ``break_points``; ``progress(done, total)`` is called after each linearization."""
    times = operating_times(scenario) if times is None else tuple(float(t) for t in times)
    for name in break_points:
        if name not in BREAK_POINTS:
            raise ValueError(f"break_points: unknown {name!r}; known: {list(BREAK_POINTS)}")
    scenarios = [with_kind(scenario, kind) for kind in kinds]
    rows, models = [], {}
    total, done = len(scenarios) * len(times) * len(break_points), 0
    for kind, case in zip(kinds, scenarios):
        for t in times:
            point = operating_point(case, t, backend=backend)
            for break_at in break_points:
                model = linearize(case, break_at=break_at, point=point)
                rows += _rows(model)
                models[(kind, break_at)] = model
                done += 1
                if progress is not None:
                    progress(done, total)
    return MarginsStudy(rows=tuple(rows), models=models, times=times)
