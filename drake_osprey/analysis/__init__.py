"""Linear analysis of the closed loop: linearization at a chosen operating point, the
python-control bridge and the stability margins.

- :func:`~drake_osprey.analysis.linearization.linearize`: the loop broken at the plant input or
  output, linearized at a time of a simulated run (:class:`LinearModel`: A, B, C, D with
  signal names), on either backend;
- :func:`~drake_osprey.analysis.control_bridge.to_statespace` and
  :func:`~drake_osprey.analysis.control_bridge.loop_transfer`: the model as a named
  ``control.StateSpace`` (python-control is an optional extra, imported only there);
- :func:`~drake_osprey.analysis.margins.loop_margins`,
  :func:`~drake_osprey.analysis.margins.siso_margins`,
  :func:`~drake_osprey.analysis.disk.disk_margins`: gain, phase, delay and disk margins;
- :func:`~drake_osprey.analysis.study.margins_study`: those margins for several
  controllers at several operating points (``drake-osprey margins``).
"""

from __future__ import annotations

from drake_osprey._lazy import lazy_exports

_EXPORTS = {
    **dict.fromkeys(
        ("BREAK_POINTS", "LinearModel", "linearize"), "drake_osprey.analysis.linearization"
    ),
    **dict.fromkeys(
        ("OperatingPoint", "operating_point"), "drake_osprey.analysis.operating_point"
    ),
    **dict.fromkeys(("loop_transfer", "to_statespace"), "drake_osprey.analysis.control_bridge"),
    **dict.fromkeys(
        ("LoopMargins", "SisoMargins", "loop_margins", "siso_margins"),
        "drake_osprey.analysis.margins",
    ),
    **dict.fromkeys(("DiskMargins", "disk_margins"), "drake_osprey.analysis.disk"),
}

__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(globals(), _EXPORTS, __all__)
