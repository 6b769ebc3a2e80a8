"""The registry of controller kinds: which controllers a scenario can run, and what each is.

One :class:`ControllerKind` per controller, in :data:`CONTROLLER_KINDS` (name -> kind). The
schema reads it (``ControllerParameters.validate``: the allowed ``controller.kind`` values,
which of them have a discrete-time version for ``controller.sample_rate``, which take
``controller.self_tuning``), and so do the command line (``simulate --controller``) and its
help. The factory that builds each one's Drake system is
:mod:`drake_osprey.systems.controllers`, keyed by the same names (this module imports nothing
of ``drake_osprey.systems``, which imports the scenario).

Self-tuning is not a ``controller.kind`` value in the YAML schema: it is the robust optimal
controller with ``controller.self_tuning`` set (its gains adapt online, section 5). Its entry
``self_tuning`` has ``kind="robust_optimal"`` and ``adapts_gains=True``: choosing it sets
``controller.kind: robust_optimal`` and turns ``controller.self_tuning`` on (its defaults,
unless the scenario sets options), so the schema stays as it is. :func:`controller_kind`
names the entry that runs a given ``controller`` (``self_tuning`` whenever
``controller.self_tuning`` is set, on either robust kind).
"""

from __future__ import annotations

import types
from dataclasses import dataclass

__all__ = [
    "CONTROLLER_KINDS",
    "DEFAULT_CONTROLLER",
    "KIND_VALUES",
    "ControllerKind",
    "controller_kind",
    "discrete_time_kinds",
    "kinds_help",
    "kinds_text",
]


@dataclass(frozen=True)
class ControllerKind:
    """One controller a scenario can run.

    ``name``: the registry key, the ``simulate --controller`` choice and the key of the
    systems factory. ``summary``: one line for help texts and docs. ``equations``: the
    paper's equation numbers of its law (empty: not in the paper). ``model_based``: it reads
    the plant model (A, B, f) and the full state x, where the robust controllers need only
    y, y_m and D of Lemma 1. ``discrete_time``: a discrete-time version exists
    (``controller.sample_rate`` f_s in Hz allowed). ``self_tuning``: ``controller.self_tuning``
    (adaptive gains) applies to it. ``kind``: its ``controller.kind`` in the YAML schema.
    ``adapts_gains``: it is selected by turning ``controller.self_tuning`` on.
    """

    name: str
    summary: str
    equations: tuple[int, ...]
    model_based: bool
    discrete_time: bool
    self_tuning: bool
    kind: str
    adapts_gains: bool = False

    @property
    def equations_text(self) -> str:
        """The equation numbers as text: ``eq. (23)-(25)``, ``eq. (23), (24)``, or ``not in
        the paper``."""
        if not self.equations:
            return "not in the paper"
        runs: list[list[int]] = []
        for number in self.equations:
            if runs and number == runs[-1][-1] + 1:
                runs[-1].append(number)
            else:
                runs.append([number])
        parts = []
        for run in runs:  # three or more consecutive numbers as a range
            if len(run) > 2:
                parts.append(f"({run[0]})-({run[-1]})")
            else:
                parts += [f"({number})" for number in run]
        return "eq. " + ", ".join(parts)

    @property
    def scenario_changes(self) -> tuple[tuple[str, object], ...]:
        """The overrides (dotted path, value) that make a scenario run this controller:
        ``controller.kind``, and for a gain-adapting entry ``controller.self_tuning.adapt:
        true``, which creates ``controller.self_tuning`` with its defaults when it is null and
        keeps the scenario's options when it is set."""
        changes: tuple[tuple[str, object], ...] = (("controller.kind", self.kind),)
        if self.adapts_gains:
            changes += (("controller.self_tuning.adapt", True),)
        return changes


_KINDS = (
    ControllerKind(
        name="robust_optimal",
        summary="robust optimal, output feedback from y and y_m",
        equations=(23, 24, 25),
        model_based=False,
        discrete_time=True,
        self_tuning=True,
        kind="robust_optimal",
    ),
    ControllerKind(
        name="robust",
        summary="robust, without the -D R^-1 e term (Table 4's baseline)",
        equations=(23, 24),
        model_based=False,
        discrete_time=True,
        self_tuning=True,
        kind="robust",
    ),
    ControllerKind(
        name="analytic",
        summary="analytic optimal u*, from the true model and full state",
        equations=(8, 9, 19),
        model_based=True,
        discrete_time=False,
        self_tuning=False,
        kind="analytic",
    ),
    ControllerKind(
        name="lqr",
        summary="LQR with integral action on the nominal linear model",
        equations=(),
        model_based=True,
        discrete_time=True,
        self_tuning=False,
        kind="lqr",
    ),
    ControllerKind(
        name="self_tuning",
        summary="robust optimal, diagonal K, beta, Lambda adapted online",
        equations=(23, 24),
        model_based=False,
        discrete_time=False,
        self_tuning=True,
        kind="robust_optimal",
        adapts_gains=True,
    ),
)

#: every controller, name -> :class:`ControllerKind`, in the order help texts list them
CONTROLLER_KINDS = types.MappingProxyType({k.name: k for k in _KINDS})
#: the values of ``controller.kind`` in the YAML schema (self-tuning is not one of them)
KIND_VALUES = tuple(dict.fromkeys(k.kind for k in _KINDS))
#: the controller of a scenario that does not choose one (``ControllerParameters.kind``)
DEFAULT_CONTROLLER = "robust_optimal"


def discrete_time_kinds() -> tuple[str, ...]:
    """The ``controller.kind`` values that have a discrete-time version (registry order)."""
    return tuple(k for k in KIND_VALUES if CONTROLLER_KINDS[k].discrete_time)


def kinds_text(names) -> str:
    """``names`` as an English list: ``a``, ``a or b``, ``a, b or c``."""
    names = list(names)
    if len(names) < 2:
        return "".join(names)
    return ", ".join(names[:-1]) + " or " + names[-1]


def controller_kind(controller) -> ControllerKind:
    """The registered kind that runs ``controller`` (a ``ControllerParameters``): ``self_tuning``
    when ``controller.self_tuning`` is set, else the entry of ``controller.kind``."""
    if controller.self_tuning is not None:
        return CONTROLLER_KINDS["self_tuning"]
    return CONTROLLER_KINDS[controller.kind]


def kinds_help(indent: int = 2) -> str:
    """One line per registered controller (name, summary, equations) for help texts and docs,
    then how each gain-adapting entry is set in a scenario."""
    width = max(len(name) for name in CONTROLLER_KINDS) + 2
    pad = " " * indent
    lines = [f"{pad}{k.name:<{width}}{k.summary}; {k.equations_text}" for k in _KINDS]
    for k in _KINDS:
        if k.adapts_gains:
            setting = f"kind {k.kind}, controller.self_tuning on, its defaults unless set"
            lines.append(f"{pad}({k.name}: {setting})")
    return "\n".join(lines)
