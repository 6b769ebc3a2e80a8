"""Shared helpers of the tuning commands: gains <-> scenario, tables, templates."""

from __future__ import annotations

import dataclasses
import importlib.resources
from string import Template

import numpy as np

from drake_osprey.scenario import Scenario

__all__ = [
    "check_arguments",
    "diag_rows",
    "fixed_gain_scenario",
    "gains_fragment",
    "render",
    "markdown_table",
]


def check_arguments(scenario, backends: dict, **typed) -> None:
    """A one-line TypeError or ValueError naming the argument of a study function
    (``tune``, ``self_tune``): ``scenario`` not a Scenario, ``backends`` (argument name ->
    value) not a backend, ``typed`` (argument name -> (value, its class)) of another type."""
    from drake_osprey.loop.backends import check_backend

    typed = {"scenario": (scenario, Scenario), **typed}
    for name, (value, kind) in typed.items():
        if not isinstance(value, kind):
            raise TypeError(f"{name}: must be a {kind.__name__}, got {type(value).__name__}")
    for name, value in backends.items():
        try:
            check_backend(value)
        except ValueError as err:
            raise ValueError(f"{name}: {str(err).partition(': ')[2]}") from None


def diag_rows(values) -> tuple[tuple[float, ...], ...]:
    """A diagonal matrix as tuples of rows."""
    v = [float(x) for x in values]
    return tuple(tuple(v[i] if i == j else 0.0 for j in range(len(v))) for i in range(len(v)))


def fixed_gain_scenario(scenario: Scenario, gains, width: float | None = None) -> Scenario:
    """``scenario`` with fixed diagonal gains [diag K, diag beta, diag Lambda] (3m) and no
    self-tuning; ``width``: the boundary-layer width (default: unchanged)."""
    m = scenario.model.m
    g = np.asarray(gains, dtype=float)
    changes = {
        "K": diag_rows(g[:m]),
        "beta": diag_rows(g[m : 2 * m]),
        "Lambda": diag_rows(g[2 * m :]),
        "self_tuning": None,
    }
    if width is not None:
        changes["boundary_layer_width"] = float(width)
    return scenario.replace(controller=dataclasses.replace(scenario.controller, **changes))


def gains_fragment(scenario: Scenario) -> dict:
    """The controller's gains as a scenario fragment (``controller:`` mapping)."""
    c = scenario.controller
    return {
        "controller": {
            "K": [list(r) for r in c.K],
            "beta": [list(r) for r in c.beta],
            "Lambda": [list(r) for r in c.Lambda],
            "boundary_layer_width": c.boundary_layer_width,
        }
    }


def render(template: str, **fields) -> str:
    """Fills ``templates/<template>`` (string.Template)."""
    text = (
        importlib.resources.files("drake_osprey.studies.tuning")
        .joinpath(f"templates/{template}")
        .read_text(encoding="utf-8")
    )
    return Template(text).substitute(**fields)


def markdown_table(header, rows) -> str:
    """A Markdown table of ``header`` (cells) and ``rows`` (lists of cells, str()-ed)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def fmt(value, spec=".4g") -> str:
    """``value`` formatted with ``spec`` (4 significant digits), "-" for None."""
    if value is None:
        return "-"
    return format(float(value), spec)
