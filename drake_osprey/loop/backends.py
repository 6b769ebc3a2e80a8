"""The loop backends, defined once.

``fused``: the Python-block Diagram's symbolic form as one C++ system (the fast default);
``python``: the Python LeafSystems (scalar-convertible, for Linearize and introspection).
"""

from __future__ import annotations

__all__ = ["BACKENDS", "DEFAULT_BACKEND", "check_backend"]

BACKENDS = ("fused", "python")
DEFAULT_BACKEND = "fused"


def check_backend(backend: str) -> str:
    """``backend`` if it is one of :data:`BACKENDS`, else a one-line ValueError."""
    if backend not in BACKENDS:
        raise ValueError(f"backend: must be one of {', '.join(BACKENDS)}, got {backend!r}")
    return backend
