"""The :class:`Scenario`: everything one run needs, validated once, when it is constructed.

Every number of the paper lives in ``drake_osprey/scenario/data/paper_scenario.yaml`` and nowhere
else in the code; :func:`paper_scenario` loads it. Constructing a Scenario (directly,
through ``replace``/``with_simulator``/``with_run_settings``/``shortened`` or from YAML) is
the one place a scenario is checked: every field, by the ``validate`` methods of its parts,
with a one-line ``ValueError`` naming the dotted path, unless inside
:func:`validation_bypassed` (for tests that inject failures). The Lemma 1 factors S, D, U of
C B, computed by that check, are cached (:attr:`Scenario.lemma1`).
"""

from __future__ import annotations

import copy
import dataclasses
import os
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from pydrake.common.yaml import yaml_load_data
from pydrake.systems.analysis import SimulatorConfig

from drake_osprey import lemma1 as lemma1_module
from drake_osprey.scenario.budget import (
    DEFAULT_MAX_LOGGED_STEPS,
    SEED_LIMIT,
    check_final_time,
    check_sample_rate,
    check_step_budget,
)
from drake_osprey.scenario.checks import (
    _array,
    _given,
    _instance,
    _integer,
    _number,
    _positive,
    validation_bypassed,
    validation_is_bypassed,
)
from drake_osprey.scenario.imperfections import Imperfections, LqrWeights
from drake_osprey.scenario.messages import short_repr
from drake_osprey.scenario.overrides import apply_overrides
from drake_osprey.scenario.parameters import (
    AircraftModel,
    ControllerParameters,
    GustParameters,
    MetricsParameters,
    Vector,
    Weights,
)
from drake_osprey.scenario.plant import PlantParameters
from drake_osprey.scenario.reference import ReferenceModelParameters, ReferenceSchedule
from drake_osprey.scenario.simulator import (
    MINIMUM_STEP_FACTOR,
    SIMULATOR_CONFIG_FIELDS,
    TIME_RESOLUTION,
    check_simulator,
    copy_simulator_config,
    default_simulator_config,
)
from drake_osprey.scenario.yaml_io import dump_yaml, from_data, load_yaml


class Lemma1Factors(NamedTuple):
    """Lemma 1 of C B = S D U: S symmetric positive definite, D diagonal +-1, U unit upper
    triangular (read-only arrays)."""

    S: np.ndarray
    D: np.ndarray
    U: np.ndarray


def _factor(model: AircraftModel) -> Lemma1Factors:
    """S, D, U of the model's C B; ``model: C B ...`` when a leading minor vanishes."""
    CB = model.C_matrix @ model.B_matrix
    try:
        factors = lemma1_module.sdu_factorize(CB)
    except ValueError as err:
        raise ValueError(f"model: C B {err}") from None
    arrays = []
    for value in factors:
        value = np.array(value, dtype=float)
        value.flags.writeable = False
        arrays.append(value)
    return Lemma1Factors(*arrays)


#: the fields that are run settings (the horizon, x(0), the integrator, the stop criteria, the
#: seed, the metrics) rather than parameters of the blocks: no check of the blocks reads
#: them, so :meth:`Scenario.with_run_settings` checks only these again
RUN_SETTINGS = (
    "initial_state",
    "final_time",
    "metrics",
    "simulator",
    "divergence_bound",
    "seed",
    "minimum_step_size",
    "wall_clock_limit",
    "max_logged_steps",
)


@dataclass(frozen=True)
class Scenario:
    """Everything one run needs. ``paper_scenario()`` gives section 5 of the paper."""

    model: AircraftModel
    gust: GustParameters
    reference_model: ReferenceModelParameters
    reference_command: ReferenceSchedule
    controller: ControllerParameters
    weights: Weights
    initial_state: Vector
    final_time: float = 20.0  # s
    metrics: MetricsParameters = field(default_factory=MetricsParameters)
    simulator: SimulatorConfig = field(default_factory=default_simulator_config)
    divergence_bound: float = 1e6  # a run stops when |state| exceeds this
    seed: int = 0
    # Smallest step the error-controlled integrator may choose (s); a run that needs a
    # smaller one fails loudly (exit code 1). 0: derived, see `minimum_step`.
    minimum_step_size: float = 0.0
    # A run that takes longer (wall time, s) stops as a failed run with its partial data.
    wall_clock_limit: float = 600.0
    # A run that has logged this many integrator steps stops as a failed run with its
    # partial data; a run that needs more is refused before it starts (scenario.budget).
    max_logged_steps: int = DEFAULT_MAX_LOGGED_STEPS
    # real-world imperfections (all off by default) and the LQR baseline's weights
    imperfections: Imperfections = field(default_factory=Imperfections)
    lqr: LqrWeights = field(default_factory=LqrWeights)
    # the plant flown: the linear model (default) or the nonlinear 6-DOF aircraft
    plant: PlantParameters = field(default_factory=PlantParameters)

    @property
    def minimum_step(self) -> float:
        """The minimum step size in use (s): ``minimum_step_size``, or when 0
        max(1e-6 accuracy, 1e-14 final_time): 1e-4 of the witness isolation window
        (0.01 accuracy), and above the resolution of the time (1e-11 s for the paper)."""
        if self.minimum_step_size > 0:
            return float(self.minimum_step_size)
        return max(
            MINIMUM_STEP_FACTOR * self.simulator.accuracy, TIME_RESOLUTION * self.final_time
        )

    @property
    def steady_state_window(self) -> float:
        """The steady-state window in use (s): ``metrics.steady_state_window``, or when unset
        the last quarter of the run, at most 5 s (``MetricsParameters.window``)."""
        return self.metrics.window(self.final_time)

    def _key(self) -> tuple:
        """The fields, with the (mutable, identity-compared) SimulatorConfig as a tuple."""
        sim = self.simulator
        sim_key = (
            tuple(getattr(sim, name) for name in SIMULATOR_CONFIG_FIELDS)
            if isinstance(sim, SimulatorConfig)
            else sim
        )
        return tuple(
            sim_key if f.name == "simulator" else getattr(self, f.name)
            for f in dataclasses.fields(self)
        )

    def __eq__(self, other) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def __post_init__(self) -> None:
        """The one check of a scenario (every construction: ``Scenario(...)``, ``replace``,
        ``with_simulator``, ``with_run_settings``, YAML), skipped only inside
        :func:`validation_bypassed`."""
        if not validation_is_bypassed():
            self._check()

    def __getstate__(self) -> dict:
        """Without the cached factors (copied arrays would be writeable), the unpicklable
        SimulatorConfig as its field values: a study's workers get pickled Scenarios."""
        state = dict(self.__dict__)
        state.pop("_lemma1", None)
        sim = state["simulator"]
        state["simulator"] = {name: getattr(sim, name) for name in SIMULATOR_CONFIG_FIELDS}
        return state

    def __setstate__(self, state: dict) -> None:
        """The fields of :meth:`__getstate__` (checked when the original was made)."""
        state = {**state, "simulator": SimulatorConfig(**state["simulator"])}
        for name, value in state.items():
            object.__setattr__(self, name, value)

    def validate(self) -> Scenario:
        """Returns self, checked (see README, "Scenarios and validation").

        Construction already checked it, so this checks only a scenario made inside
        :func:`validation_bypassed` (and is a no-op inside the block). Raises ValueError with
        a one-line message ``<dotted.path>: <expected>, got <given>``.
        """
        if not validation_is_bypassed() and not self.__dict__.get("_validated", False):
            self._check()
        return self

    @property
    def lemma1(self) -> Lemma1Factors:
        """Lemma 1 of C B: (S, D, U), read-only, computed once (at construction)."""
        factors = self.__dict__.get("_lemma1")
        if factors is None:  # made inside validation_bypassed(), or unpickled
            factors = _factor(self.model)
            object.__setattr__(self, "_lemma1", factors)
        return factors

    def _check(self) -> None:
        """Every check: the blocks' parameters, then the run settings, then Lemma 1 (whose
        factors it caches). This order decides which mistake is reported first."""
        for name, cls in (
            ("model", AircraftModel),
            ("gust", GustParameters),
            ("reference_model", ReferenceModelParameters),
            ("reference_command", ReferenceSchedule),
            ("controller", ControllerParameters),
            ("weights", Weights),
            ("metrics", MetricsParameters),
            ("simulator", SimulatorConfig),
            ("imperfections", Imperfections),
            ("lqr", LqrWeights),
            ("plant", PlantParameters),
        ):
            _instance(getattr(self, name), cls, name)
        self.model.validate("model")
        n, m = self.model.n, self.model.m
        self.gust.validate(n, "gust")
        self.reference_model.validate(n, m, "reference_model")
        self.reference_command.validate(m, "reference_command")
        self.controller.validate(m, "controller")
        self.weights.validate(m, "weights")
        self.imperfections.validate(m, self.controller.sample_rate, "imperfections")
        self.lqr.validate("lqr")
        self.plant.validate("plant")
        self._check_run_settings()
        # Lemma 1 needs non-vanishing leading principal minors of CB.
        if self.__dict__.get("_lemma1") is None:
            object.__setattr__(self, "_lemma1", _factor(self.model))
        object.__setattr__(self, "_validated", True)

    def _check_run_settings(self) -> None:
        """The checks of the fields of :data:`RUN_SETTINGS` (each other and against the
        model's n); they read no other field but the model."""
        _instance(self.metrics, MetricsParameters, "metrics")
        _instance(self.simulator, SimulatorConfig, "simulator")
        x0 = _array(self.initial_state, "initial_state", (self.model.n,))
        _number(self.final_time, "final_time", low=0.0, low_open=True, what="positive and finite")
        self.metrics.validate(self.final_time, "metrics")
        sim = self.simulator
        check_simulator(sim, "simulator")
        bound = _positive(self.divergence_bound, "divergence_bound")
        worst = float(np.max(np.abs(x0)))
        if worst > bound:
            raise ValueError(
                f"initial_state: must lie within divergence_bound = {bound:g}, got an entry "
                f"of magnitude {worst:g}"
            )
        _integer(self.seed, "seed", 0, SEED_LIMIT)
        h_min = _number(
            self.minimum_step_size,
            "minimum_step_size",
            low=0.0,
            what="a non-negative finite step (s)",
        )
        if 0 < h_min < TIME_RESOLUTION * self.final_time:
            raise ValueError(
                f"minimum_step_size: must be 0 (derived) or at least {TIME_RESOLUTION:g} "
                f"final_time = {TIME_RESOLUTION * self.final_time:g} s (the resolution of the "
                f"time), got {h_min:g}"
            )
        if h_min > sim.max_step_size:
            raise ValueError(
                f"minimum_step_size: must not exceed simulator.max_step_size = "
                f"{sim.max_step_size:g}, got {h_min:g}"
            )
        if self.minimum_step > sim.max_step_size:
            raise ValueError(
                f"simulator.max_step_size: must be at least the minimum step "
                f"max({MINIMUM_STEP_FACTOR:g} x simulator.accuracy, "
                f"{TIME_RESOLUTION:g} x final_time) = "
                f"{self.minimum_step:g} s, got {sim.max_step_size:g}"
            )
        _positive(self.wall_clock_limit, "wall_clock_limit")
        rate = getattr(self.controller, "sample_rate", None)
        check_final_time(
            self.final_time,
            max(MINIMUM_STEP_FACTOR * sim.accuracy, TIME_RESOLUTION * self.final_time),
        )
        check_sample_rate(self.final_time, rate)
        check_step_budget(self.max_logged_steps, self.final_time, sim.max_step_size, rate)

    @property
    def initial_state_vector(self) -> np.ndarray:
        """x(0) as an n-vector of floats [state units]."""
        return np.array(self.initial_state, dtype=float)

    def replace(self, **changes) -> Scenario:
        """A copy with top-level fields replaced (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)

    def with_simulator(self, **changes) -> Scenario:
        """A copy with SimulatorConfig fields changed (the config itself is never mutated)."""
        config = copy_simulator_config(self.simulator)
        for key, value in changes.items():
            if key not in SIMULATOR_CONFIG_FIELDS:
                raise ValueError(f"simulator.{key}: unknown SimulatorConfig field")
            try:
                setattr(config, key, value)
            except TypeError:
                kind = type(getattr(config, key)).__name__
                raise ValueError(
                    f"simulator.{key}: must be a {kind}, got {short_repr(_given(value))}"
                ) from None
        return dataclasses.replace(self, simulator=config)

    def with_run_settings(self, **changes) -> Scenario:
        """A copy with fields of :data:`RUN_SETTINGS` changed: the same scenario, and the same
        error for a bad value, as ``replace(**changes)``, for less work. The blocks'
        parameters and their Lemma 1 factors stay this scenario's, already checked, so only
        the run settings are checked again. (A scenario made inside
        :func:`validation_bypassed` gets the full check of ``replace``.)"""
        others = [name for name in changes if name not in RUN_SETTINGS]
        if others:
            raise ValueError(
                f"{others[0]}: not a run setting (run settings: {', '.join(RUN_SETTINGS)})"
            )
        if validation_is_bypassed() or not self.__dict__.get("_validated", False):
            return self.replace(**changes)
        scenario = copy.copy(self)  # the fields as they are, no construction, no check
        for name, value in changes.items():
            object.__setattr__(scenario, name, value)
        scenario._check_run_settings()
        object.__setattr__(scenario, "_lemma1", self.lemma1)
        object.__setattr__(scenario, "_validated", True)
        return scenario

    def shortened(self, final_time: float, steady_state_window: float | None = None) -> Scenario:
        """This scenario run to ``final_time`` (s), with the steady-state window (s)
        ``steady_state_window`` when given, else its own: a set window clipped to
        ``min(window, final_time)``, the default one (a quarter of the run) as it is."""
        window = steady_state_window
        if window is None and self.metrics.steady_state_window is not None:
            window = min(self.metrics.steady_state_window, final_time)
        metrics = dataclasses.replace(self.metrics, steady_state_window=window)
        return self.with_run_settings(final_time=float(final_time), metrics=metrics)

    def to_yaml(self) -> str:
        """The scenario as YAML text that ``load_scenario`` reads back to an equal scenario."""
        return dump_yaml(self)


#: the paper scenario's YAML file, beside this module (package data)
PAPER_SCENARIO_FILE = os.path.join(os.path.dirname(__file__), "data", "paper_scenario.yaml")


def _paper_text() -> str:
    """The text of the paper scenario's YAML file (package data). Read from the package's
    folder when it is one (every wheel and checkout install); ``importlib.resources`` (and
    the zipfile machinery it imports, which every ``simulate`` would load) only when the
    package is not a plain folder, e.g. run from a zip archive."""
    try:
        with open(PAPER_SCENARIO_FILE, encoding="utf-8") as f:
            return f.read()
    except OSError:
        import importlib.resources

        return (
            importlib.resources.files("drake_osprey.scenario")
            .joinpath("data/paper_scenario.yaml")
            .read_text(encoding="utf-8")
        )


def load_scenario(
    filename: str | None = None, *, data: str | None = None, overrides=()
) -> Scenario:
    """Loads a Scenario from a YAML file or string (default: the paper's), applies
    ``overrides`` (``"dotted.path=VALUE"`` strings or (path, value) pairs, in order) and
    validates it. Every mistake is a one-line ValueError naming the dotted path."""
    if filename is None and data is None:
        data = _paper_text()
    if not overrides:
        return load_yaml(Scenario, filename=filename, data=data)
    with validation_bypassed():  # the file may be fixed by the overrides
        base = load_yaml(Scenario, filename=filename, data=data)
    plain = yaml_load_data(data=dump_yaml(base))
    return from_data(Scenario, apply_overrides(plain, overrides))


def paper_scenario() -> Scenario:
    """Section 5 of the paper: the Osprey model, gust, reference, gains of eq. (48)-(54)."""
    return load_scenario(data=_paper_text())
