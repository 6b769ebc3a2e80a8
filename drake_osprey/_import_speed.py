"""Faster definition of scalar-convertible systems: pydrake's module lookup without
``inspect.stack()``.

``TemplateSystem.define`` and the ``TemplateMethod`` objects it makes for every scalar
type find their module with ``pydrake.common.cpp_template._get_module_from_stack``,
which calls ``inspect.stack()``: that reads the source of every frame on the stack and
scans ``sys.modules`` for each. Under a deep import it cost about 0.75 s of the 1.1 s
``import drake_osprey`` (measured, 14 template systems). :func:`install` replaces it by
the same answer read from the caller frame's globals (``sys._getframe``), falling back
to pydrake's own lookup when that gives no module. Installed once, on import of
``drake_osprey``; the result of every lookup is the module pydrake would find.
"""

from __future__ import annotations

import sys

__all__ = ["install"]


def install() -> None:
    """Installs the fast lookup in pydrake's template modules (idempotent)."""
    from pydrake.common import cpp_template
    from pydrake.systems import scalar_conversion

    original = getattr(cpp_template, "_get_module_from_stack", None)
    if original is None or getattr(original, "_drake_osprey_fast", False):
        return  # another pydrake layout (then nothing is changed), or installed already

    def get_module_from_stack(frame=2):
        # inspect.stack()[frame][0] is sys._getframe(frame) seen from this function
        caller = sys._getframe(frame)
        module = sys.modules.get(caller.f_globals.get("__name__", ""))
        if module is None or getattr(module, "__dict__", None) is not caller.f_globals:
            return original(frame + 1)
        return module

    get_module_from_stack._drake_osprey_fast = True
    cpp_template._get_module_from_stack = get_module_from_stack
    if hasattr(scalar_conversion, "_get_module_from_stack"):
        scalar_conversion._get_module_from_stack = get_module_from_stack


install()
