"""Counting the Python callbacks of a run: calls into Python made from C++ (Drake).

:func:`count_python_callbacks` runs ``function`` under ``sys.setprofile``. A Python call
that starts while its Python caller is inside a C function (a ``c_call`` not yet
returned, e.g. ``Simulator.AdvanceTo``) is a callback from C++: a monitor, a witness
guard, a LeafSystem calc. Calls made inside a callback are part of it and not counted.
The hook slows the run down: a measurement for the benchmark and tests, never on by
default.
"""

from __future__ import annotations

import sys

__all__ = ["count_python_callbacks"]


def count_python_callbacks(function, *args, within=("AdvanceTo", "integrate"), **kwargs):
    """Returns (``function(*args, **kwargs)``, callbacks, {callee: count}); only callbacks
    from a C function named in ``within`` count (default: the integration itself, Drake's
    ``AdvanceTo`` and the compiled engine's ``integrate``; None: any)."""
    in_c: dict = {}  # frame -> names of its C calls not yet returned
    active: list = []  # frames of the callbacks running now
    counts: dict = {}

    def hook(frame, event, arg):
        if event == "c_call":
            in_c.setdefault(frame, []).append(getattr(arg, "__name__", ""))
        elif event in ("c_return", "c_exception"):
            if in_c.get(frame):
                in_c[frame].pop()
        elif event == "call":
            calls = in_c.get(frame.f_back)
            if not active and calls and (within is None or calls[-1] in within):
                code = frame.f_code
                name = f"{code.co_name} ({code.co_filename.rsplit('/', 1)[-1]})"
                counts[name] = counts.get(name, 0) + 1
                active.append(frame)
        elif event == "return":
            if active and active[-1] is frame:
                active.pop()
            in_c.pop(frame, None)

    sys.setprofile(hook)
    try:
        value = function(*args, **kwargs)
    finally:
        sys.setprofile(None)
    return value, sum(counts.values()), counts
