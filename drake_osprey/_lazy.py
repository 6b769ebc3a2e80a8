"""Lazy public names (PEP 562) and a faster module lookup for defining template systems.

:func:`lazy_exports` gives a package the module ``__getattr__``/``__dir__`` that import its
public names on first use (``drake_osprey`` and ``drake_osprey.systems``), so a command
loads only the blocks it uses.

:func:`fast_template_lookup` is a context manager for the package's own system
definitions. ``TemplateSystem.define`` and the ``TemplateMethod`` objects it makes for
every scalar type find their module with ``pydrake.common.cpp_template
._get_module_from_stack``, which calls ``inspect.stack()``: that reads the source of every
frame on the stack and scans ``sys.modules`` for each (``benchmarks/startup.py`` measures
what it costs a ``simulate`` process). Inside the ``with`` block the same answer is read
from the caller frame's globals (``sys._getframe``), falling back to pydrake's own lookup
when that gives no module; on leaving it pydrake's function is put back. Nothing changes
outside the block: a user's process keeps the pydrake it imported.
"""

from __future__ import annotations

import importlib
import sys
import threading
from contextlib import contextmanager

__all__ = ["fast_template_lookup", "lazy_exports"]

_LOCK = threading.RLock()


def _fast_lookup(original):
    """pydrake's ``_get_module_from_stack(frame)`` read from ``sys._getframe``."""

    def get_module_from_stack(frame=2):
        # inspect.stack()[frame][0] is sys._getframe(frame) seen from this function
        caller = sys._getframe(frame)
        module = sys.modules.get(caller.f_globals.get("__name__", ""))
        if module is None or getattr(module, "__dict__", None) is not caller.f_globals:
            return original(frame + 1)
        return module

    return get_module_from_stack


@contextmanager
def fast_template_lookup():
    """The faster module lookup in pydrake's template modules while the block runs
    (module docstring); pydrake's own function is restored on exit, also on error. Nested
    and concurrent uses are serialized by a lock, so the restore is always to pydrake's."""
    from pydrake.common import cpp_template
    from pydrake.systems import scalar_conversion

    modules = [
        m for m in (cpp_template, scalar_conversion) if hasattr(m, "_get_module_from_stack")
    ]
    with _LOCK:
        saved = [(m, m._get_module_from_stack) for m in modules]
        if getattr(cpp_template, "_get_module_from_stack", None) is None:
            yield  # another pydrake layout: nothing to speed up
            return
        fast = _fast_lookup(cpp_template._get_module_from_stack)
        try:
            for module, _ in saved:
                module._get_module_from_stack = fast
            yield
        finally:
            for module, function in saved:
                module._get_module_from_stack = function


def lazy_exports(namespace: dict, exports: dict, public) -> tuple:
    """(``__getattr__``, ``__dir__``) for the module whose globals are ``namespace``:
    a name of ``exports`` (name -> defining module) is imported on first access and then
    kept in ``namespace`` (later lookups cost nothing); ``__dir__`` lists ``public`` too."""

    def __getattr__(name: str):
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {namespace['__name__']!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(public))

    return __getattr__, __dir__
