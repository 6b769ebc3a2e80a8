"""The paper's loop without imperfections, on either backend: :func:`add_ideal_loop`."""

from __future__ import annotations

from drake_osprey.loop.ports import ClosedLoop
from drake_osprey.scenario import Scenario

__all__ = ["add_ideal_loop"]


def add_ideal_loop(
    builder,
    scenario: Scenario,
    connections: dict,
    *,
    backend: str,
    distribution=None,
    design: Scenario | None = None,
    prefix: str = "",
    lean: bool = False,
) -> ClosedLoop:
    """The loop of eq. (1)-(4), (23)-(24), (51)-(53) in ``builder`` on ``backend``
    ("fused" or "python"), with the connections that ``connections`` marks False left
    open; ``lean`` (fused only): no signal output ports
    (:func:`~drake_osprey.loop.fused.add_fused_loop`)."""
    if backend == "fused":
        from drake_osprey.loop.fused import add_fused_loop

        return add_fused_loop(
            builder, scenario, connections, distribution, design, prefix=prefix, lean=lean
        )
    from drake_osprey.loop.python import add_python_loop

    return add_python_loop(builder, scenario, connections, distribution, design, prefix)
