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

:func:`lazy_exports` gives a package the module ``__getattr__``/``__dir__`` (PEP 562) that
import its public names on first use (``drake_osprey`` and ``drake_osprey.systems``), so a
command loads only the blocks it uses.
"""

from __future__ import annotations

import importlib
import sys

__all__ = ["install", "lazy_exports"]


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


install()
