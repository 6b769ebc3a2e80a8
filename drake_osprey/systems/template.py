"""``define_system``: how the package's blocks define their scalar-generic templates."""

from __future__ import annotations

import sys

from pydrake.systems.scalar_conversion import TemplateSystem

from drake_osprey._lazy import fast_template_lookup

__all__ = ["define_system"]


def define_system(name: str):
    """``TemplateSystem.define(name)`` (the ``Name_`` template, scalar-convertible for
    Linearize and symbolic introspection), defined with its default ``float``
    instantiation under :func:`~drake_osprey._lazy.fast_template_lookup`, so the faster
    module lookup is in force only while the block is defined."""

    def decorator(function):
        with fast_template_lookup():
            template = TemplateSystem.define(name, scope=sys.modules[function.__module__])(
                function
            )
            template[None]  # the default instantiation, made here
        return template

    return decorator
