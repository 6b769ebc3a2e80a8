"""Named views of the blocks' continuous state vectors, each defined once.

A :class:`StateLayout` lists a block's state groups in order, e.g. the robust
controller's [int e, int Sgn(e), e(0)]; blocks, the fused loop, the divergence monitor and
the logs all slice a state vector through it, never through hand-written offsets. (Drake's
``namedview`` names scalar entries; here the groups are vectors of size m or n, so the
view maps group names to slices.)
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

__all__ = [
    "StateLayout",
    "controller_layout",
    "gust_layout",
    "plant_layout",
    "reference_model_layout",
]


@dataclass(frozen=True)
class StateLayout:
    """Named, contiguous groups of a state vector: ((name, size), ...), in order."""

    label: str  # what the state is, for messages ("controller state")
    groups: tuple[tuple[str, int], ...]
    entry_labels: tuple[str, ...] = ()  # optional names of the entries (plant: "velocity")

    @property
    def size(self) -> int:
        """The state vector's length: the sum of the groups' sizes."""
        return sum(size for _, size in self.groups)

    def slice(self, name: str) -> slice:
        """The slice of group ``name``."""
        start = 0
        for group, size in self.groups:
            if group == name:
                return slice(start, start + size)
            start += size
        raise KeyError(f"{self.label} has no group {name!r}; groups: {self.names}")

    @property
    def names(self) -> tuple[str, ...]:
        """The groups' names, in order."""
        return tuple(name for name, _ in self.groups)

    def view(self, vector) -> SimpleNamespace:
        """The groups of ``vector`` as attributes (numpy views, any scalar type)."""
        return SimpleNamespace(**{name: vector[self.slice(name)] for name in self.names})

    def entry_names(self) -> list[str]:
        """A name for every entry, e.g. ``controller state 'integral_e[2]'``."""
        if self.entry_labels:
            return [f"{self.label} {name!r}" for name in self.entry_labels]
        names = []
        for group, size in self.groups:
            names += (
                [f"{self.label} {group!r}"]
                if size == 1
                else [f"{self.label} '{group}[{i}]'" for i in range(size)]
            )
        return names


def plant_layout(model) -> StateLayout:
    """The aircraft's x (n), with the model's state names."""
    return StateLayout(
        "plant state", (("x", model.n),), tuple(model.state_label(i) for i in range(model.n))
    )


def reference_model_layout(n: int) -> StateLayout:
    """The reference model's x_m (n)."""
    return StateLayout("reference model state", (("x_m", n),))


def controller_layout(m: int, with_initial_error: bool = True) -> StateLayout:
    """The robust controller's [int e, int Sgn(e), e(0)] (eq. 24); e(0) has zero rate and
    is left out when it comes from an input."""
    groups = (("integral_e", m), ("integral_sgn_e", m))
    if with_initial_error:
        groups += (("initial_error", m),)
    return StateLayout("controller state", groups)


def gust_layout() -> StateLayout:
    """The gust's distance penetrated d_g (eq. 51)."""
    return StateLayout("gust distance", (("d_g", 1),))
