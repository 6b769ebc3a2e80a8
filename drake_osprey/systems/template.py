"""``define_system``: how the package's blocks define their scalar-generic templates, and how
each block is documented as a block (public name, constructor, port table)."""

from __future__ import annotations

import inspect
import sys
from dataclasses import dataclass

from pydrake.systems.scalar_conversion import TemplateSystem

from drake_osprey._lazy import fast_template_lookup

__all__ = ["Port", "define_system", "documented_ports", "port_table"]

#: the directions of a port
DIRECTIONS = ("input", "output")


@dataclass(frozen=True)
class Port:
    """One port of a block, as its documentation lists it (the way Drake's systems document
    their ports). ``direction``: "input" or "output". ``name``: the port's name. ``size``:
    its number of entries, in the model's sizes (``m`` outputs and inputs, ``n`` states:
    "m", "n", "3m", "1"). ``unit``: the unit of its entries. ``signal``: what it carries
    (the paper's symbol and equation). ``when``: the constructor argument that adds the port
    ("" for a port every instance has)."""

    direction: str
    name: str
    size: str
    unit: str
    signal: str
    when: str = ""

    def __post_init__(self) -> None:
        if self.direction not in DIRECTIONS:
            raise ValueError(f"direction: must be one of {DIRECTIONS}, got {self.direction!r}")

    def entries(self, m: int, n: int) -> int:
        """The port's size for a model of m outputs and n states (``size`` evaluated)."""
        text = self.size.replace(" ", "")
        if text.isdigit():
            return int(text)
        factor, symbol = text[:-1], text[-1]
        return (int(factor) if factor else 1) * {"m": m, "n": n}[symbol]


def port_table(ports: tuple[Port, ...]) -> str:
    """The ports as a plain-text table that is also a reST simple table (direction, name,
    size, unit, signal), for ``help()`` and the Sphinx page alike."""
    rows = [("direction", "name", "size", "unit", "signal")]
    for p in ports:
        signal = f"{p.signal} (with {p.when})" if p.when else p.signal
        rows.append((p.direction, p.name, p.size, p.unit, signal))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    rule = "  ".join("=" * w for w in widths)

    def line(row):
        return "  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip()

    return "\n".join([rule, line(rows[0]), rule, *map(line, rows[1:]), rule])


def documented_ports(cls) -> tuple[Port, ...]:
    """The ports a block class made by :func:`define_system` documents (empty for others)."""
    return getattr(cls, "_documented_ports", ())


def _document(cls, public_name: str, ports: tuple[Port, ...]) -> None:
    """Gives the default instantiation ``cls`` its public name, the constructor's signature
    and docstring (``_construct``'s, without ``converter``) and a port table."""
    cls.__name__ = cls.__qualname__ = public_name
    construct = cls.__dict__["_construct"]
    signature = inspect.signature(construct)
    parameters = [p for name, p in signature.parameters.items() if name != "converter"]
    init = cls.__init__  # TemplateSystem's own per-class function
    init.__signature__ = signature.replace(parameters=parameters)
    init.__doc__ = f"Constructs the block; its parameters are in the {public_name} docstring."
    init.__name__ = "__init__"
    init.__qualname__ = f"{public_name}.__init__"
    cls._documented_ports = tuple(ports)
    parts = [inspect.cleandoc(cls.__doc__ or "")]
    if construct.__doc__:
        parts.append(inspect.cleandoc(construct.__doc__))
    if ports:
        parts.append(f"Ports:\n\n{port_table(tuple(ports))}")
    cls.__doc__ = "\n\n".join(parts) + "\n"


def define_system(name: str, ports: tuple[Port, ...] = ()):
    """``TemplateSystem.define(name)`` (the ``Name_`` template, scalar-convertible for
    Linearize and symbolic introspection), defined with its default ``float``
    instantiation under :func:`~drake_osprey._lazy.fast_template_lookup`, so the faster
    module lookup is in force only while the block is defined.

    The default instantiation is documented as a block: it carries the public name
    (``Name``, not ``Name_[float]``), ``help()`` and Sphinx show the constructor's
    parameters (``_construct``'s signature and docstring, without ``converter``) and the
    class docstring ends with the table of ``ports``."""

    def decorator(function):
        with fast_template_lookup():
            template = TemplateSystem.define(name, scope=sys.modules[function.__module__])(
                function
            )
            default = template[None]  # the default instantiation, made here
        _document(default, name.rstrip("_"), ports)
        return template

    return decorator
