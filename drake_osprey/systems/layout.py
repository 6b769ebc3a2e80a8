"""Named views of the blocks' state vectors: every block's layout, defined once, here.

A :class:`StateLayout` lists a block's state groups in order, e.g. the robust
controller's [int e, int Sgn(e), e(0)]. Each block declares its state from its layout and
exposes it (``block.state_layout``); the fused loop, the engine, the divergence monitor and
the logs slice a state vector through the same layout, never through hand-written offsets.
The layouts live here rather than beside their blocks so that a loop can name the state of
a block without importing the block's module (the robustness and self-tuning blocks are
imported only for a scenario that uses them). Which layout the controller of a scenario has
is :func:`~drake_osprey.systems.controllers.controller_state_layout`. (Drake's
``namedview`` names scalar entries; here the groups are vectors of size m or n, so the
view maps group names to slices.)
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

__all__ = [
    "HasStateLayout",
    "StateLayout",
    "actuator_layout",
    "controller_layout",
    "discrete_controller_layout",
    "discrete_lqr_layout",
    "gust_layout",
    "lqr_layout",
    "pade_delay_layout",
    "plant_layout",
    "reference_model_layout",
    "self_tuning_layout",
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


class HasStateLayout:
    """Mixin of a block with state: ``state_layout``, the layout it declared its state from
    (set ``self._layout`` before declaring the state)."""

    @property
    def state_layout(self) -> StateLayout:
        """The block's state layout (this module's layout of its kind)."""
        return self._layout


# ---------------------------------------------------------------- the paper's loop


def plant_layout(model) -> StateLayout:
    """The aircraft's x (n), with the model's state names."""
    return StateLayout(
        "plant state", (("x", model.n),), tuple(model.state_label(i) for i in range(model.n))
    )


def reference_model_layout(n: int) -> StateLayout:
    """The reference model's x_m (n)."""
    return StateLayout("reference model state", (("x_m", n),))


def gust_layout() -> StateLayout:
    """The gust's distance penetrated d_g (eq. 51)."""
    return StateLayout("gust distance", (("d_g", 1),))


# ---------------------------------------------------------------- controllers


def controller_layout(m: int, with_initial_error: bool = True) -> StateLayout:
    """The robust controller's [int e, int Sgn(e), e(0)] (eq. 24); e(0) has zero rate and
    is left out when it comes from an input."""
    groups = (("integral_e", m), ("integral_sgn_e", m))
    if with_initial_error:
        groups += (("initial_error", m),)
    return StateLayout("controller state", groups)


def self_tuning_layout(m: int, with_initial_error: bool = True) -> StateLayout:
    """The self-tuning controller's [int e, int Sgn(e), e(0), c, diag K, diag beta,
    diag Lambda]; e(0) is left out when it comes from an input."""
    groups = (("integral_e", m), ("integral_sgn_e", m))
    if with_initial_error:
        groups += (("initial_error", m),)
    groups += (("correction", m), ("K", m), ("beta", m), ("Lambda", m))
    return StateLayout("controller state", groups)


def lqr_layout(m: int) -> StateLayout:
    """[int e] (units of y times s) of the continuous LQR controller."""
    return StateLayout("lqr controller state", (("integral_e", m),))


def discrete_controller_layout(m: int) -> StateLayout:
    """The discrete-time robust controller's discrete state: [int e, int Sgn(e), e(0),
    u held, w_hat held, e sampled]."""
    return StateLayout(
        "discrete controller state",
        (
            ("integral_e", m),
            ("integral_sgn_e", m),
            ("initial_error", m),
            ("control", m),
            ("w_hat", m),
            ("tracking_error", m),
        ),
    )


def discrete_lqr_layout(m: int) -> StateLayout:
    """[int e (forward Euler), u held, e sampled] of the sampled LQR controller."""
    return StateLayout(
        "discrete lqr controller state",
        (("integral_e", m), ("control", m), ("tracking_error", m)),
    )


# ---------------------------------------------------------------- imperfections


def actuator_layout(m: int) -> StateLayout:
    """[u_a]: the actuator's output, m entries [input units], its only state."""
    return StateLayout("actuator state", (("u_a", m),))


def pade_delay_layout(m: int) -> StateLayout:
    """[x]: the Pade delay's internal state, m entries (the delayed signal's unit times s)."""
    return StateLayout("pade delay state", (("x", m),))
