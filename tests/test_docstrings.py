"""Every public function, class and method of drake_osprey has a docstring, with units.

The scan imports every public module of the package (pkgutil, so the installed package is the
one scanned when tests run against a wheel) and inspects the live objects, so classes made at
runtime (the TemplateSystem instantiations ``AircraftPlant = AircraftPlant_[None]``) and the
methods they carry are covered. Public: no leading underscore in the module path or the name;
defined in that module (``__module__``), so re-exports are checked once, where they live.

Rules:

- a module needs a docstring that says what it holds (more than its own name);
- a class needs its own docstring (not a base class's, not the signature a dataclass or a
  NamedTuple writes when there is none); a function or method needs a docstring; a method
  that overrides a documented base method (Drake's ``DoCalcTimeDerivatives``) may inherit it
  (``inspect.getdoc``);
- a port accessor (``get_<signal>_input_port``, ``get_<signal>_output_port``,
  ``get_output_port_<signal>``) names its signal's size (``m entries``, ``2 entries``, ...; or
  ``abstract value``) and a unit of :data:`UNITS`;
- a function or method with a parameter of :data:`PHYSICAL_PARAMETERS` (a time, a state, an
  output, an input, a rate), or whose name says it returns one (:data:`PHYSICAL_RESULT_RE`:
  ``switching_times``, ``rms_error``, ``plant_derivatives``), names a unit of :data:`UNITS`.

Units of the model's signals depend on the aircraft model (``AircraftModel.output_units``;
the paper's outputs are rad/s and m/s, its inputs have no stated unit), so ``output units``,
``state units`` and ``input units`` are units of the vocabulary. Every failure lists each
offender as ``module:qualname: what is missing``.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import re

import drake_osprey

#: the unit vocabulary a docstring may use (``s`` for seconds; ``m`` is not a unit here,
#: it is the number of outputs)
UNITS = (
    "rad/s^2",
    "rad/s",
    "rad",
    "m/s^2",
    "m/s",
    "Hz",
    "1/s",
    "s",
    "seconds",
    "dimensionless",
    "output units",
    "state units",
    "input units",
)

#: a unit of UNITS as a word of its own ("[rad/s]", "(s)", "in s", "rad/s or m/s"), so "it's"
#: or "rads" do not count
UNIT_RE = re.compile(
    r"(?:^|[\s\[(,;/=])(?:"
    + "|".join(re.escape(u).replace(r"\ ", r"\s+") for u in sorted(UNITS, key=len, reverse=True))
    + r")(?=$|[\s\]),;.:])"
)

#: a port's size: "m entries", "n entries", "2 entries", "2m entries", "m + n entries"
SIZE_RE = re.compile(r"\b(?:\d+|\d*[mn](?:\s*\+\s*\d*[mn])*)\s+entr(?:y|ies)\b|\babstract value\b")

#: a port accessor with a specific signal (ClosedLoop.get_output_port(name) is generic)
PORT_ACCESSOR_RE = re.compile(r"^get_\w+_(?:input|output)_port$|^get_output_port_\w+$")

#: parameter names that carry a physical quantity: times (s), rates (Hz), states, outputs
#: and inputs of the model (their units)
PHYSICAL_PARAMETERS = frozenset(
    {
        "t",
        "time",
        "t0",
        "t1",
        "final_time",
        "start_time",
        "dt",
        "period",
        "sample_period",
        "publish_period",
        "seconds",
        "sample_rate",
        "x",
        "x0",
        "y",
        "y_m",
        "u",
        "e",
        "d",
    }
)


#: names of functions and methods that return a physical quantity: a time or times (s), a
#: period (s), state derivatives (state units/s), an error (output units)
PHYSICAL_RESULT_RE = re.compile(r"(?:^|_)(?:times?|period|seconds|derivatives|errors?)$")


def _public_modules():
    """Every public module of the package, imported (names in a sorted order)."""
    names = [drake_osprey.__name__]
    for info in pkgutil.walk_packages(drake_osprey.__path__, prefix="drake_osprey."):
        parts = info.name.split(".")
        if any(p.startswith("_") for p in parts[1:]):  # private, or __main__ (runs main)
            continue
        names.append(info.name)
    return [importlib.import_module(n) for n in sorted(names)]


def _auto_doc(cls) -> bool:
    """The docstring a dataclass or NamedTuple writes for a class that has none."""
    doc = cls.__dict__.get("__doc__")
    if not doc:
        return True
    if dataclasses.is_dataclass(cls) or (issubclass(cls, tuple) and hasattr(cls, "_fields")):
        try:
            generated = cls.__name__ + str(inspect.signature(cls)).replace(" -> None", "")
        except (TypeError, ValueError):
            return False
        return (
            doc == generated or doc == f"{cls.__name__}({', '.join(cls._fields)})"
            if (hasattr(cls, "_fields"))
            else doc == generated
        )
    return False


def _is_template(obj) -> bool:
    from pydrake.common.cpp_template import TemplateBase

    return isinstance(obj, TemplateBase)


def _members(module):
    """(qualname, kind, object) of every public function, class, template and method defined
    in ``module``."""
    out = []

    def visit_class(cls, prefix: str):
        out.append((prefix, "class", cls))
        for name, attr in vars(cls).items():
            if name.startswith("_"):
                continue
            qual = f"{prefix}.{name}"
            if isinstance(attr, (staticmethod, classmethod)):
                attr = attr.__func__
            if isinstance(attr, property):
                if attr.fget is not None and attr.fget.__module__ == module.__name__:
                    out.append((qual, "property", (cls, name, attr.fget)))
                continue
            if inspect.isclass(attr):
                if attr.__module__ == module.__name__ and attr.__qualname__.endswith(name):
                    visit_class(attr, qual)
                continue
            func = getattr(attr, "func", attr)  # functools.cached_property
            if inspect.isfunction(func) and func.__module__ == module.__name__:
                out.append((qual, "method", (cls, name, func)))

    seen = set()
    for name, obj in sorted(vars(module).items()):
        # TemplateSystem also binds each instantiation ("AircraftPlant_\U0001d4e3float..."):
        # scanned once, through its public alias or its template
        if name.startswith("_") or "\U0001d4e3" in name or id(obj) in seen:
            continue
        if _is_template(obj):
            if obj._scope is module and obj.name == name:
                out.append((name, "template", obj))
                default = obj[obj.param_list[0]]
                if id(default) not in seen:
                    seen.add(id(default))
                    visit_class(default, f"{name}[{obj.param_list[0][0].__name__}]")
            continue
        if getattr(obj, "__module__", None) != module.__name__:
            continue
        seen.add(id(obj))
        if inspect.isclass(obj):
            visit_class(obj, name)
        elif inspect.isfunction(obj):
            out.append((name, "function", obj))
    return out


def _method_doc(cls, name: str, func) -> str | None:
    """The method's docstring, or the documented base method's it overrides."""
    if func.__doc__:
        return func.__doc__
    for base in cls.__mro__[1:]:
        attr = base.__dict__.get(name)
        if attr is not None:
            doc = inspect.getdoc(attr)
            if doc:
                return doc
    return None


def _parameters(func) -> set[str]:
    try:
        return set(inspect.signature(func).parameters)
    except (TypeError, ValueError):
        return set()


def _problems():
    """``module:qualname: what is missing`` for every offender of the package."""
    return [p for module in _public_modules() for p in _module_problems(module)]


def _module_problems(module):
    """``module:qualname: what is missing`` for every offender of ``module``."""
    problems = []
    doc = (module.__doc__ or "").strip()
    if len(doc.split()) < 3:
        problems.append(f"{module.__name__}: module docstring missing or only a name")
    for qual, kind, obj in _members(module):
        where = f"{module.__name__}:{qual}"
        if kind == "class":
            if _auto_doc(obj):
                problems.append(f"{where}: class without a docstring")
            continue
        if kind == "template":
            if not (obj.__doc__ or "").strip():
                problems.append(f"{where}: template without a docstring")
            continue
        if kind in ("method", "property"):
            cls, name, func = obj
            doc = _method_doc(cls, name, func)
        else:
            name, func = qual, obj
            doc = func.__doc__
        if not (doc or "").strip():
            problems.append(f"{where}: no docstring")
            continue
        short = name.rsplit(".", 1)[-1]
        if PORT_ACCESSOR_RE.match(short):
            if not SIZE_RE.search(doc):
                problems.append(f"{where}: port accessor names no size ('m entries')")
            if not UNIT_RE.search(doc):
                problems.append(f"{where}: port accessor names no unit of UNITS")
            continue
        physical = sorted(_parameters(func) & PHYSICAL_PARAMETERS)
        if physical and not UNIT_RE.search(doc):
            problems.append(f"{where}: takes {', '.join(physical)} but names no unit of UNITS")
        elif PHYSICAL_RESULT_RE.search(short) and not UNIT_RE.search(doc):
            problems.append(f"{where}: returns a physical quantity but names no unit of UNITS")
    return problems


def test_unit_vocabulary_matches_words_only():
    assert UNIT_RE.search("final time [s]") and UNIT_RE.search("y (rad/s or m/s)")
    assert UNIT_RE.search("in s") and UNIT_RE.search("e [output\n    units]")
    assert not UNIT_RE.search("the run's steps") and not UNIT_RE.search("rads and seconds2")
    assert SIZE_RE.search("u (m entries)") and SIZE_RE.search("x(0), n entries")
    assert SIZE_RE.search("the gains, 2m entries") and not SIZE_RE.search("entries of u")


def test_scan_sees_runtime_classes_and_their_methods():
    from drake_osprey.systems import plant

    members = {q: k for q, k, _ in _members(plant)}
    assert members["AircraftPlant_"] == "template"
    # the class TemplateSystem made at import (AircraftPlant = AircraftPlant_[None])
    assert members["AircraftPlant"] == "class"
    assert members["AircraftPlant.get_output_port_y"] == "method"


_SYNTHETIC = '''
"""A module the scan must fault, once per rule."""
import dataclasses


def undocumented():
    pass


def takes_time(t):
    """Something at time t."""


def takes_time_with_unit(t):
    """Something at time t [s]."""


def switching_times():
    """Where the reference jumps."""


@dataclasses.dataclass
class Plain:
    x: float


class Block:
    """A block."""

    def get_state_output_port(self):
        """x, the state."""

    def get_control_input_port(self):
        """u: m entries [input units]."""

    @property
    def gain(self):
        pass
'''


def test_the_scan_faults_each_rule(tmp_path, monkeypatch):
    (tmp_path / "synthetic_docstrings.py").write_text(_SYNTHETIC)
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("synthetic_docstrings")
    found = sorted(_module_problems(module))
    assert found == sorted(
        f"synthetic_docstrings:{p}"
        for p in (
            "Block.gain: no docstring",
            "Block.get_state_output_port: port accessor names no size ('m entries')",
            "Block.get_state_output_port: port accessor names no unit of UNITS",
            "Plain: class without a docstring",
            "switching_times: returns a physical quantity but names no unit of UNITS",
            "takes_time: takes t but names no unit of UNITS",
            "undocumented: no docstring",
        )
    )


def test_every_public_object_has_a_docstring_with_units():
    problems = _problems()
    assert not problems, f"{len(problems)} offenders:\n" + "\n".join(problems)
