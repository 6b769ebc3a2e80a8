"""Model data, gains and scenarios as frozen dataclasses, with validation.

Every number of the paper lives in ``drake_osprey/scenario/data/paper_scenario.yaml`` and nowhere
else in the code; :func:`paper_scenario` loads it. Matrices are stored as tuples of rows
(immutable) and exposed as fresh numpy arrays through properties. ``validate()`` checks a
scenario before anything is built and raises ``ValueError`` naming the dotted path.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import functools
import importlib.resources
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.yaml import yaml_load_data
from pydrake.systems.analysis import SimulatorConfig

from drake_osprey.scenario.yaml_io import (
    apply_overrides,
    dump_yaml,
    from_data,
    load_yaml,
    short_repr,
)

Matrix = tuple[tuple[float, ...], ...]
Vector = tuple[float, ...]

SIGN_MODES = ("boundary_layer", "exact")
CONTROLLER_KINDS = ("robust_optimal", "robust", "analytic")
J_INPUTS = ("u_bar", "u")
DISTANCE_RATES = ("velocity_state", "airspeed")
INTEGRATION_SCHEMES = (
    "bogacki_shampine3",
    "explicit_euler",
    "implicit_euler",
    "radau1",
    "radau3",
    "runge_kutta2",
    "runge_kutta3",
    "runge_kutta5",
    "semi_explicit_euler",
    "velocity_implicit_euler",
)


_BYPASS = contextvars.ContextVar("validation_bypassed", default=False)


@contextlib.contextmanager
def validation_bypassed():
    """Within this block every ``validate()`` of this module (and ``check_hurwitz``) does
    nothing, so the blocks accept data they would reject. For tests that inject failures
    (an unstable A_m, a negative gain) to exercise the run-time monitor; never for real runs.
    ``simulate(..., validate=False)`` uses it."""
    token = _BYPASS.set(True)
    try:
        yield
    finally:
        _BYPASS.reset(token)


def validation_is_bypassed() -> bool:
    """True inside :func:`validation_bypassed`."""
    return _BYPASS.get()


def _checked(method):
    """Makes a ``validate`` method a no-op inside :func:`validation_bypassed`."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        if _BYPASS.get():
            return self
        return method(self, *args, **kwargs)

    return wrapper


def _given(value):
    """``value`` as the user wrote it (tuples shown as lists), for error messages."""
    if isinstance(value, (tuple, list)):
        return [_given(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def _is_number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_)
    )


def _number(value, path: str, *, low=None, low_open=False, what="a number") -> float:
    """Checks a finite real (not bool) scalar, optionally bounded below; returns it."""
    if not _is_number(value) or not math.isfinite(value):
        raise ValueError(f"{path}: must be {what}, got {short_repr(_given(value))}")
    if low is not None and (value <= low if low_open else value < low):
        raise ValueError(f"{path}: must be {what}, got {short_repr(_given(value))}")
    return float(value)


def _positive(value, path: str) -> float:
    return _number(value, path, low=0.0, low_open=True, what="positive and finite")


def _integer(value, path: str, low: int, high: int | None = None) -> int:
    """Checks an int (not bool) in [low, high)."""
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
    ok = ok and value >= low and (high is None or value < high)
    if not ok:
        where = f"[{low}, {high})" if high is not None else f">= {low}"
        raise ValueError(f"{path}: must be an integer in {where}, got {short_repr(_given(value))}")
    return int(value)


def _choice(value, path: str, choices) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ValueError(
            f"{path}: must be one of {', '.join(choices)}, got {short_repr(_given(value))}"
        )
    return value


def _boolean(value, path: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{path}: must be true or false, got {short_repr(_given(value))}")
    return bool(value)


def _strings(value, path: str) -> None:
    if not isinstance(value, (tuple, list)):
        raise ValueError(f"{path}: must be a list of strings, got {short_repr(_given(value))}")
    for i, item in enumerate(value):
        if not isinstance(item, str):
            raise ValueError(f"{path}[{i}]: must be a string, got {short_repr(_given(item))}")


def _instance(value, cls, path: str) -> None:
    if not isinstance(value, cls):
        raise ValueError(f"{path}: must be a {cls.__name__}, got {short_repr(_given(value))}")


def _leaves_are_numbers(rows, path: str, depth: int) -> None:
    """Walks nested lists ``depth`` levels deep; names the first entry that is no number."""
    if depth == 0:
        if not _is_number(rows):
            raise ValueError(f"{path}: must be a number, got {short_repr(_given(rows))}")
        return
    if not isinstance(rows, (tuple, list, np.ndarray)):
        kind = "list of numbers" if depth == 1 else "list of rows"
        raise ValueError(f"{path}: must be a {kind}, got {short_repr(_given(rows))}")
    for i, item in enumerate(rows):
        _leaves_are_numbers(item, f"{path}[{i}]", depth - 1)


def _array(rows, path: str, shape=None) -> np.ndarray:
    """Converts nested tuples to a float array, checking types, shape and finiteness.

    ``shape`` gives the expected dimensions (None: any size); its length is the nesting
    depth, so a matrix must be a list of rows of numbers (no bools, strings or ragged rows).
    """
    depth = 2 if shape is None else len(shape)
    _leaves_are_numbers(rows, path, depth)
    if depth == 2 and len({len(row) for row in rows}) > 1:
        raise ValueError(
            f"{path}: must be a matrix with rows of equal length, got row lengths "
            f"{[len(row) for row in rows]}: {short_repr(_given(rows))}"
        )
    value = np.array(rows, dtype=float)
    if depth == 2 and value.size == 0:
        value = value.reshape(len(rows), 0)
    if shape is not None:
        if value.ndim != len(shape) or any(
            want is not None and got != want for got, want in zip(value.shape, shape)
        ):
            want = "x".join("?" if s is None else str(s) for s in shape)
            raise ValueError(
                f"{path}: must have shape {want}, got shape "
                f"{'x'.join(map(str, value.shape)) or 'scalar'}: {short_repr(_given(rows))}"
            )
    bad = np.argwhere(~np.isfinite(value))
    if bad.size:
        index = "".join(f"[{i}]" for i in bad[0])
        raise ValueError(f"{path}{index}: must be finite, got {value[tuple(bad[0])]}")
    return value


def check_positive_diagonal(value: np.ndarray, path: str, m: int, given=None) -> None:
    """Raises unless ``value`` is an m x m diagonal matrix with positive diagonal."""
    given = value if given is None else given
    ok = (
        value.shape == (m, m)
        and np.all(np.isfinite(value))
        and np.allclose(value, np.diag(np.diag(value)), rtol=0, atol=0)
        and np.all(np.diag(value) > 0)
    )
    if not ok:
        raise ValueError(
            f"{path}: must be a positive diagonal {m}x{m} matrix, got {short_repr(_given(given))}"
        )


def check_symmetric_positive_definite(value: np.ndarray, path: str, m: int, given=None) -> None:
    """Raises unless ``value`` is an m x m symmetric positive definite matrix."""
    given = value if given is None else given
    ok = value.shape == (m, m) and np.allclose(value, value.T, rtol=1e-12, atol=1e-12)
    if ok:
        ok = bool(np.all(np.linalg.eigvalsh(0.5 * (value + value.T)) > 0))
    if not ok:
        raise ValueError(
            f"{path}: must be a symmetric positive definite {m}x{m} matrix, "
            f"got {short_repr(_given(given))}"
        )


def _square(rows, path: str, m: int, what: str) -> np.ndarray:
    """An m x m matrix of numbers; a wrong shape is reported as "must be <what> mxm"."""
    try:
        value = _array(rows, path, None)
    except ValueError as err:
        if "must be a number" in str(err) or "must be finite" in str(err):
            raise
        value = None
    if value is None or value.shape != (m, m):
        raise ValueError(f"{path}: must be {what} {m}x{m} matrix, got {short_repr(_given(rows))}")
    return value


@dataclass(frozen=True)
class SinusoidalTerm:
    """One term ``f[row] += coefficient * sin(x[state_index])`` of f1(x) in eq. (50).

    The paper's f1 has two: gravity, -9.81 sin(theta) on the velocity row, and
    0.39 sin(phi) on the side-slip row. Units are those of the row's derivative.
    """

    row: int
    state_index: int
    coefficient: float


@dataclass(frozen=True)
class AircraftModel:
    """The plant of eq. (1)-(2): xdot = A x + f(x) + B u + d, y = C x (data of eq. 48-50).

    Any n > m works; names label states, inputs and outputs in logs and plots.
    """

    A: Matrix
    B: Matrix
    C: Matrix
    disturbance_terms: tuple[SinusoidalTerm, ...] = ()
    state_names: tuple[str, ...] = ()
    input_names: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ()
    output_units: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.A)

    @property
    def m(self) -> int:
        """Number of inputs (= number of outputs)."""
        return len(self.C)

    @property
    def A_matrix(self) -> np.ndarray:
        return np.array(self.A, dtype=float)

    @property
    def B_matrix(self) -> np.ndarray:
        return np.array(self.B, dtype=float)

    @property
    def C_matrix(self) -> np.ndarray:
        return np.array(self.C, dtype=float)

    @_checked
    def validate(self, path: str = "model") -> AircraftModel:
        A = _array(self.A, f"{path}.A", (None, None))
        n = A.shape[0]
        if A.shape != (n, n) or n == 0:
            raise ValueError(f"{path}.A: must be square n x n, got shape {A.shape}")
        C = _array(self.C, f"{path}.C", (None, n))
        m = C.shape[0]
        if not 0 < m < n:
            raise ValueError(f"{path}.C: needs 0 < m < n rows (n = {n}), got m = {m}")
        _array(self.B, f"{path}.B", (n, m))
        if not isinstance(self.disturbance_terms, (tuple, list)):
            raise ValueError(
                f"{path}.disturbance_terms: must be a list, got "
                f"{short_repr(_given(self.disturbance_terms))}"
            )
        for i, term in enumerate(self.disturbance_terms):
            where = f"{path}.disturbance_terms[{i}]"
            _instance(term, SinusoidalTerm, where)
            _integer(term.row, f"{where}.row", 0, n)
            _integer(term.state_index, f"{where}.state_index", 0, n)
            _number(term.coefficient, f"{where}.coefficient", what="a finite number")
        for name, want in (
            ("state_names", n),
            ("input_names", m),
            ("output_names", m),
            ("output_units", m),
        ):
            got = getattr(self, name)
            _strings(got, f"{path}.{name}")
            if got and len(got) != want:
                raise ValueError(f"{path}.{name}: must have {want} entries, got {len(got)}")
        return self

    def state_label(self, i: int) -> str:
        return self.state_names[i] if self.state_names else f"x{i}"

    def input_label(self, i: int) -> str:
        return self.input_names[i] if self.input_names else f"u{i}"

    def output_label(self, i: int) -> str:
        return self.output_names[i] if self.output_names else f"y{i}"


@dataclass(frozen=True)
class GustParameters:
    """The discrete 1-cos gust of eq. (51), added to xdot as the plant's disturbance input.

    g = U_ds / (2 V0) [1 - cos(pi d_g / H)] direction, for 0 <= d_g <= 2H, else 0.
    ``onset_time`` (t1, s) and ``distance_rate`` are not given by the paper: d_g integrates
    the velocity state v ("velocity_state", as the paper writes it) or the airspeed V0 + v
    ("airspeed") from t1 on. ``enabled: false`` removes the gust.
    """

    design_gust_velocity: float  # U_ds, m/s
    gust_length: float  # H, m (distance to peak gust velocity)
    entry_velocity: float  # V0, m/s
    direction: Vector  # the n-vector [-11.1, 7.2, 37.4, 0, ...] of eq. (51)
    velocity_index: int = 0  # which state is the forward velocity v
    onset_time: float = 0.0  # t1, s
    distance_rate: str = "velocity_state"
    enabled: bool = True

    @property
    def direction_vector(self) -> np.ndarray:
        return np.array(self.direction, dtype=float)

    @_checked
    def validate(self, n: int, path: str = "gust") -> GustParameters:
        for name in ("design_gust_velocity", "gust_length", "entry_velocity"):
            _positive(getattr(self, name), f"{path}.{name}")
        _array(self.direction, f"{path}.direction", (n,))
        _integer(self.velocity_index, f"{path}.velocity_index", 0, n)
        _number(self.onset_time, f"{path}.onset_time", low=0.0, what="a non-negative finite time")
        _choice(self.distance_rate, f"{path}.distance_rate", DISTANCE_RATES)
        _boolean(self.enabled, f"{path}.enabled")
        return self


@dataclass(frozen=True)
class ReferenceModelParameters:
    """The reference model of eq. (3)-(4): xdot_m = A_m x_m + B_m u_m, y_m = C x_m (eq. 52).

    A_m must be Hurwitz; ``initial_state`` is x_m(0) (zeros when empty).
    """

    A_m: Matrix
    B_m: Matrix
    initial_state: Vector = ()

    @property
    def A_m_matrix(self) -> np.ndarray:
        return np.array(self.A_m, dtype=float)

    @property
    def B_m_matrix(self) -> np.ndarray:
        return np.array(self.B_m, dtype=float)

    def initial_state_vector(self, n: int) -> np.ndarray:
        return np.array(self.initial_state, dtype=float) if self.initial_state else np.zeros(n)

    @_checked
    def validate(self, n: int, m: int, path: str = "reference_model") -> ReferenceModelParameters:
        A_m = _array(self.A_m, f"{path}.A_m", (n, n))
        _array(self.B_m, f"{path}.B_m", (n, m))
        check_hurwitz(A_m, f"{path}.A_m")
        if not isinstance(self.initial_state, (tuple, list)) or len(self.initial_state):
            _array(self.initial_state, f"{path}.initial_state", (n,))
        return self


def check_hurwitz(A_m: np.ndarray, path: str) -> None:
    """Raises unless every eigenvalue of ``A_m`` has a negative real part (no-op inside
    :func:`validation_bypassed`)."""
    if _BYPASS.get():
        return
    worst = float(np.max(np.linalg.eigvals(A_m).real))
    if not worst < 0:
        raise ValueError(
            f"{path}: must be Hurwitz (all eigenvalues with negative real part), "
            f"got an eigenvalue with real part {worst:.6g}"
        )


@dataclass(frozen=True)
class Segment:
    """One piece of a reference channel: offset + amplitude sin(frequency t + phase) on
    start <= t < end (s); zero elsewhere. A step is a constant segment (amplitude 0)."""

    start: float
    end: float
    offset: float = 0.0
    amplitude: float = 0.0
    frequency: float = 0.0  # rad/s
    phase: float = 0.0  # rad


@dataclass(frozen=True)
class ReferenceSchedule:
    """The reference input u_m(t) of eq. (53): per channel, a sum of segments."""

    channels: tuple[tuple[Segment, ...], ...]

    def switching_times(self) -> tuple[float, ...]:
        """Sorted finite segment boundaries after t = 0, where u_m may jump."""
        times = set()
        for channel in self.channels:
            for seg in channel:
                for t in (seg.start, seg.end):
                    if math.isfinite(t) and t > 0:
                        times.add(float(t))
        return tuple(sorted(times))

    def evaluate(self, t: float) -> np.ndarray:
        """u_m(t) for a float time (numpy reference implementation of eq. 53)."""
        out = np.zeros(len(self.channels))
        for i, channel in enumerate(self.channels):
            for seg in channel:
                if seg.start <= t < seg.end:
                    out[i] += seg.offset + seg.amplitude * math.sin(seg.frequency * t + seg.phase)
        return out

    @_checked
    def validate(self, m: int, path: str = "reference_command") -> ReferenceSchedule:
        if not isinstance(self.channels, (tuple, list)):
            raise ValueError(
                f"{path}.channels: must be a list of {m} channels, got "
                f"{short_repr(_given(self.channels))}"
            )
        if len(self.channels) != m:
            raise ValueError(f"{path}.channels: must have {m} channels, got {len(self.channels)}")
        for i, channel in enumerate(self.channels):
            if not isinstance(channel, (tuple, list)):
                raise ValueError(
                    f"{path}.channels[{i}]: must be a list of segments, got "
                    f"{short_repr(_given(channel))}"
                )
            previous = None
            for j, seg in enumerate(channel):
                where = f"{path}.channels[{i}][{j}]"
                _instance(seg, Segment, where)
                for name in ("offset", "amplitude", "frequency", "phase"):
                    _number(getattr(seg, name), f"{where}.{name}", what="a finite number")
                start = _number(
                    seg.start, f"{where}.start", low=0.0, what="a non-negative finite time"
                )
                end = seg.end
                if not (_is_number(end) and not math.isnan(end) and end > start):
                    raise ValueError(
                        f"{where}.end: must be a time greater than start = {start:g} "
                        f"(.inf allowed), got {short_repr(_given(end))}"
                    )
                if previous is not None and start < previous:
                    raise ValueError(
                        f"{where}.start: segments must be in increasing start time, got "
                        f"{start:g} after {previous:g}"
                    )
                previous = start
        return self


@dataclass(frozen=True)
class ControllerParameters:
    """The robust optimal controller of eq. (23)-(25) and its options.

    ``kind``: "robust_optimal" (eq. 23), "robust" (eq. 23 without the -D R^-1 e term, the
    baseline of Table 4) or "analytic" (eq. 9 with eq. 19, from the true model and state).
    ``sign``: "exact" Sgn(e) of eq. (24), or "boundary_layer" tanh(e / boundary_layer_width).
    K is taken as given (positive diagonal). Eq. (25) builds it from k_g and k_d,i > 0
    (:func:`drake_osprey.equations.K_from_eq25`); the paper's own K of eq. (54) does not have
    that form (its last entry, 1 + k_g = 300.1, exceeds the first, 1 + k_g + k_d,1 = 300, so k_d,1 < 0).
    """

    K: Matrix
    beta: Matrix
    Lambda: Matrix
    kind: str = "robust_optimal"
    sign: str = "boundary_layer"
    boundary_layer_width: float = 1e-3  # eps, in the units of e

    @_checked
    def validate(self, m: int, path: str = "controller") -> ControllerParameters:
        for name in ("K", "beta", "Lambda"):
            rows = getattr(self, name)
            value = _square(rows, f"{path}.{name}", m, "a positive diagonal")
            check_positive_diagonal(value, f"{path}.{name}", m, rows)
        _choice(self.kind, f"{path}.kind", CONTROLLER_KINDS)
        _choice(self.sign, f"{path}.sign", SIGN_MODES)
        _positive(self.boundary_layer_width, f"{path}.boundary_layer_width")
        return self


@dataclass(frozen=True)
class Weights:
    """Q and R of the performance index, eq. (11)-(12). The design needs Q = R^-1 (eq. 17);
    R enters the control law through R^-1 e (eq. 19, 23)."""

    Q: Matrix
    R: Matrix

    @property
    def Q_matrix(self) -> np.ndarray:
        return np.array(self.Q, dtype=float)

    @property
    def R_matrix(self) -> np.ndarray:
        return np.array(self.R, dtype=float)

    @_checked
    def validate(self, m: int, path: str = "weights") -> Weights:
        for name in ("Q", "R"):
            rows = getattr(self, name)
            value = _square(rows, f"{path}.{name}", m, "a symmetric positive definite")
            check_symmetric_positive_definite(value, f"{path}.{name}", m, rows)
        return self


@dataclass(frozen=True)
class MetricsParameters:
    """How the summary numbers are computed (choices the paper leaves open).

    ``steady_state_window`` (s): max steady-state error is max |e_i| over the last window.
    ``J_input``: eq. (12) with the auxiliary input u_bar = -R^-1 e of eq. (19) ("u_bar"),
    or with the applied control u ("u"). J is integrated over [0, final_time] (the paper's
    infinite horizon truncated at the run's end) by the trapezoidal rule on integrator steps.
    """

    steady_state_window: float = 5.0
    J_input: str = "u_bar"

    @_checked
    def validate(self, final_time: float, path: str = "metrics") -> MetricsParameters:
        w = self.steady_state_window
        if not (_is_number(w) and math.isfinite(w) and 0 < w <= final_time):
            raise ValueError(
                f"{path}.steady_state_window: must be in (0, final_time = {final_time:g}], "
                f"got {short_repr(_given(w))}"
            )
        _choice(self.J_input, f"{path}.J_input", J_INPUTS)
        return self


def default_simulator_config() -> SimulatorConfig:
    """Error-controlled RK5; accuracy chosen so a tenfold tighter run changes RMS < 0.1%."""
    return SimulatorConfig(
        integration_scheme="runge_kutta5",
        accuracy=1e-5,
        max_step_size=0.1,
        use_error_control=True,
        publish_every_time_step=False,
    )


#: every field of Drake's SimulatorConfig
SIMULATOR_CONFIG_FIELDS = (
    "integration_scheme",
    "max_step_size",
    "accuracy",
    "use_error_control",
    "start_time",
    "target_realtime_rate",
    "publish_every_time_step",
)


def copy_simulator_config(config: SimulatorConfig) -> SimulatorConfig:
    """A field-by-field copy of a (mutable) SimulatorConfig."""
    return SimulatorConfig(**{name: getattr(config, name) for name in SIMULATOR_CONFIG_FIELDS})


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
    # smaller one fails loudly (exit code 1). 0: Drake's own floor (about 1e-14 (1 + t)).
    minimum_step_size: float = 0.0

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

    @_checked
    def validate(self) -> Scenario:
        """Checks every field (see README, "Scenarios and validation"); returns self.

        Raises ValueError with a one-line message ``<dotted.path>: <expected>, got <given>``.
        """
        for name, cls in (
            ("model", AircraftModel),
            ("gust", GustParameters),
            ("reference_model", ReferenceModelParameters),
            ("reference_command", ReferenceSchedule),
            ("controller", ControllerParameters),
            ("weights", Weights),
            ("metrics", MetricsParameters),
            ("simulator", SimulatorConfig),
        ):
            _instance(getattr(self, name), cls, name)
        self.model.validate("model")
        n, m = self.model.n, self.model.m
        self.gust.validate(n, "gust")
        self.reference_model.validate(n, m, "reference_model")
        self.reference_command.validate(m, "reference_command")
        self.controller.validate(m, "controller")
        self.weights.validate(m, "weights")
        x0 = _array(self.initial_state, "initial_state", (n,))
        _number(self.final_time, "final_time", low=0.0, low_open=True, what="positive and finite")
        self.metrics.validate(self.final_time, "metrics")
        sim = self.simulator
        _choice(sim.integration_scheme, "simulator.integration_scheme", INTEGRATION_SCHEMES)
        _positive(sim.accuracy, "simulator.accuracy")
        _positive(sim.max_step_size, "simulator.max_step_size")
        if sim.start_time != 0.0:
            raise ValueError(
                f"simulator.start_time: must be 0 (eq. 24 integrates from 0), got {sim.start_time}"
            )
        _number(
            sim.target_realtime_rate,
            "simulator.target_realtime_rate",
            low=0.0,
            what="a non-negative finite number (0: as fast as possible)",
        )
        bound = _positive(self.divergence_bound, "divergence_bound")
        worst = float(np.max(np.abs(x0)))
        if worst > bound:
            raise ValueError(
                f"initial_state: must lie within divergence_bound = {bound:g}, got an entry "
                f"of magnitude {worst:g}"
            )
        _integer(self.seed, "seed", 0)
        h_min = _number(
            self.minimum_step_size,
            "minimum_step_size",
            low=0.0,
            what="a non-negative finite step (s)",
        )
        if h_min > sim.max_step_size:
            raise ValueError(
                f"minimum_step_size: must not exceed simulator.max_step_size = "
                f"{sim.max_step_size:g}, got {h_min:g}"
            )
        # Lemma 1 needs non-vanishing leading principal minors of CB.
        from drake_osprey.lemma1 import sdu_factorize

        CB = self.model.C_matrix @ self.model.B_matrix
        try:
            sdu_factorize(CB)
        except ValueError as err:
            raise ValueError(f"model: C B {err}") from None
        return self

    @property
    def initial_state_vector(self) -> np.ndarray:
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

    def to_yaml(self) -> str:
        return dump_yaml(self)


def _paper_text() -> str:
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
    scenario = load_yaml(Scenario, filename=filename, data=data)
    if overrides:
        plain = yaml_load_data(data=dump_yaml(scenario))
        scenario = from_data(Scenario, apply_overrides(plain, overrides))
    return scenario.validate()


def paper_scenario() -> Scenario:
    """Section 5 of the paper: the Osprey model, gust, reference, gains of eq. (48)-(54)."""
    return load_scenario(data=_paper_text())
