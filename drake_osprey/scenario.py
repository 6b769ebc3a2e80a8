"""Model data, gains and scenarios as frozen dataclasses, with validation.

Every number of the paper lives in ``drake_osprey/data/paper_scenario.yaml`` and nowhere
else in the code; :func:`paper_scenario` loads it. Matrices are stored as tuples of rows
(immutable) and exposed as fresh numpy arrays through properties. ``validate()`` checks a
scenario before anything is built and raises ``ValueError`` naming the dotted path.
"""

from __future__ import annotations

import dataclasses
import importlib.resources
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import SimulatorConfig

from drake_osprey.yaml_io import dump_yaml, load_yaml, short_repr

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


def _array(rows, path: str, shape=None) -> np.ndarray:
    """Converts nested tuples to a float array, checking shape and finiteness."""
    try:
        value = np.array(rows, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{path}: must be a numeric matrix, got {short_repr(rows)}") from None
    if shape is not None:
        if value.ndim != len(shape) or any(
            want is not None and got != want for got, want in zip(value.shape, shape)
        ):
            want = "x".join("?" if s is None else str(s) for s in shape)
            raise ValueError(
                f"{path}: must have shape {want}, got shape "
                f"{'x'.join(map(str, value.shape)) or 'scalar'}: {short_repr(rows)}"
            )
    if not np.all(np.isfinite(value)):
        raise ValueError(f"{path}: must be finite, got {short_repr(rows)}")
    return value


def check_positive_diagonal(value: np.ndarray, path: str, m: int) -> None:
    """Raises unless ``value`` is an m x m diagonal matrix with positive diagonal."""
    ok = (
        value.shape == (m, m)
        and np.all(np.isfinite(value))
        and np.allclose(value, np.diag(np.diag(value)), rtol=0, atol=0)
        and np.all(np.diag(value) > 0)
    )
    if not ok:
        raise ValueError(
            f"{path}: must be a positive diagonal {m}x{m} matrix, got {short_repr(value.tolist())}"
        )


def check_symmetric_positive_definite(value: np.ndarray, path: str, m: int) -> None:
    """Raises unless ``value`` is an m x m symmetric positive definite matrix."""
    ok = value.shape == (m, m) and np.allclose(value, value.T, rtol=1e-12, atol=1e-12)
    if ok:
        ok = bool(np.all(np.linalg.eigvalsh(0.5 * (value + value.T)) > 0))
    if not ok:
        raise ValueError(
            f"{path}: must be a symmetric positive definite {m}x{m} matrix, "
            f"got {short_repr(value.tolist())}"
        )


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

    def validate(self, path: str = "model") -> None:
        A = _array(self.A, f"{path}.A", (None, None))
        n = A.shape[0]
        if A.shape != (n, n) or n == 0:
            raise ValueError(f"{path}.A: must be square n x n, got shape {A.shape}")
        C = _array(self.C, f"{path}.C", (None, n))
        m = C.shape[0]
        if not 0 < m < n:
            raise ValueError(f"{path}.C: needs 0 < m < n rows (n = {n}), got m = {m}")
        _array(self.B, f"{path}.B", (n, m))
        for i, term in enumerate(self.disturbance_terms):
            where = f"{path}.disturbance_terms[{i}]"
            if not 0 <= term.row < n:
                raise ValueError(f"{where}.row: must be in [0, {n}), got {term.row}")
            if not 0 <= term.state_index < n:
                raise ValueError(
                    f"{where}.state_index: must be in [0, {n}), got {term.state_index}"
                )
            if not math.isfinite(term.coefficient):
                raise ValueError(f"{where}.coefficient: must be finite, got {term.coefficient}")
        for name, want in (
            ("state_names", n),
            ("input_names", m),
            ("output_names", m),
            ("output_units", m),
        ):
            got = getattr(self, name)
            if got and len(got) != want:
                raise ValueError(f"{path}.{name}: must have {want} entries, got {len(got)}")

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

    def validate(self, n: int, path: str = "gust") -> None:
        for name in ("design_gust_velocity", "gust_length", "entry_velocity"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{path}.{name}: must be a positive finite number, got {value}")
        _array(self.direction, f"{path}.direction", (n,))
        if not 0 <= self.velocity_index < n:
            raise ValueError(
                f"{path}.velocity_index: must be in [0, {n}), got {self.velocity_index}"
            )
        if not math.isfinite(self.onset_time):
            raise ValueError(f"{path}.onset_time: must be finite, got {self.onset_time}")
        if self.distance_rate not in DISTANCE_RATES:
            raise ValueError(
                f"{path}.distance_rate: must be one of {', '.join(DISTANCE_RATES)}, "
                f"got {self.distance_rate!r}"
            )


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

    def validate(self, n: int, m: int, path: str = "reference_model") -> None:
        A_m = _array(self.A_m, f"{path}.A_m", (n, n))
        _array(self.B_m, f"{path}.B_m", (n, m))
        check_hurwitz(A_m, f"{path}.A_m")
        if self.initial_state:
            _array(self.initial_state, f"{path}.initial_state", (n,))


def check_hurwitz(A_m: np.ndarray, path: str) -> None:
    """Raises unless every eigenvalue of ``A_m`` has a negative real part."""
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

    def validate(self, m: int, path: str = "reference_command") -> None:
        if len(self.channels) != m:
            raise ValueError(f"{path}.channels: must have {m} channels, got {len(self.channels)}")
        for i, channel in enumerate(self.channels):
            for j, seg in enumerate(channel):
                where = f"{path}.channels[{i}][{j}]"
                for name in ("offset", "amplitude", "frequency", "phase"):
                    if not math.isfinite(getattr(seg, name)):
                        raise ValueError(f"{where}.{name}: must be finite")
                if math.isnan(seg.start) or math.isnan(seg.end) or not seg.start < seg.end:
                    raise ValueError(
                        f"{where}: start must be less than end, got start={seg.start}, "
                        f"end={seg.end}"
                    )


@dataclass(frozen=True)
class ControllerParameters:
    """The robust optimal controller of eq. (23)-(25) and its options.

    ``kind``: "robust_optimal" (eq. 23), "robust" (eq. 23 without the -D R^-1 e term, the
    baseline of Table 4) or "analytic" (eq. 9 with eq. 19, from the true model and state).
    ``sign``: "exact" Sgn(e) of eq. (24), or "boundary_layer" tanh(e / boundary_layer_width).
    """

    K: Matrix
    beta: Matrix
    Lambda: Matrix
    kind: str = "robust_optimal"
    sign: str = "boundary_layer"
    boundary_layer_width: float = 1e-3  # eps, in the units of e

    def validate(self, m: int, path: str = "controller") -> None:
        for name in ("K", "beta", "Lambda"):
            value = _array(getattr(self, name), f"{path}.{name}", None)
            check_positive_diagonal(value, f"{path}.{name}", m)
        if self.kind not in CONTROLLER_KINDS:
            raise ValueError(
                f"{path}.kind: must be one of {', '.join(CONTROLLER_KINDS)}, got {self.kind!r}"
            )
        if self.sign not in SIGN_MODES:
            raise ValueError(
                f"{path}.sign: must be one of {', '.join(SIGN_MODES)}, got {self.sign!r}"
            )
        eps = self.boundary_layer_width
        if not (math.isfinite(eps) and eps > 0):
            raise ValueError(f"{path}.boundary_layer_width: must be positive, got {eps}")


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

    def validate(self, m: int, path: str = "weights") -> None:
        for name in ("Q", "R"):
            value = _array(getattr(self, name), f"{path}.{name}", None)
            check_symmetric_positive_definite(value, f"{path}.{name}", m)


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

    def validate(self, final_time: float, path: str = "metrics") -> None:
        w = self.steady_state_window
        if not (math.isfinite(w) and 0 < w <= final_time):
            raise ValueError(
                f"{path}.steady_state_window: must be in (0, final_time = {final_time}], got {w}"
            )
        if self.J_input not in J_INPUTS:
            raise ValueError(
                f"{path}.J_input: must be one of {', '.join(J_INPUTS)}, got {self.J_input!r}"
            )


def default_simulator_config() -> SimulatorConfig:
    """Error-controlled RK5; accuracy chosen so a tenfold tighter run changes RMS < 0.1%."""
    return SimulatorConfig(
        integration_scheme="runge_kutta5",
        accuracy=1e-5,
        max_step_size=0.1,
        use_error_control=True,
        publish_every_time_step=False,
    )


def copy_simulator_config(config: SimulatorConfig) -> SimulatorConfig:
    """A field-by-field copy of a (mutable) SimulatorConfig."""
    fields = (
        "integration_scheme",
        "max_step_size",
        "accuracy",
        "use_error_control",
        "start_time",
        "target_realtime_rate",
        "publish_every_time_step",
    )
    return SimulatorConfig(**{name: getattr(config, name) for name in fields})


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

    def validate(self) -> Scenario:
        """Checks every field (see module docstring); returns self for chaining."""
        self.model.validate("model")
        n, m = self.model.n, self.model.m
        self.gust.validate(n, "gust")
        self.reference_model.validate(n, m, "reference_model")
        self.reference_command.validate(m, "reference_command")
        self.controller.validate(m, "controller")
        self.weights.validate(m, "weights")
        _array(self.initial_state, "initial_state", (n,))
        if not (math.isfinite(self.final_time) and self.final_time > 0):
            raise ValueError(f"final_time: must be positive and finite, got {self.final_time}")
        self.metrics.validate(self.final_time, "metrics")
        sim = self.simulator
        if sim.integration_scheme not in INTEGRATION_SCHEMES:
            raise ValueError(
                f"simulator.integration_scheme: must be one of {', '.join(INTEGRATION_SCHEMES)},"
                f" got {sim.integration_scheme!r}"
            )
        if not (math.isfinite(sim.accuracy) and sim.accuracy > 0):
            raise ValueError(f"simulator.accuracy: must be positive, got {sim.accuracy}")
        if not (math.isfinite(sim.max_step_size) and sim.max_step_size > 0):
            raise ValueError(f"simulator.max_step_size: must be positive, got {sim.max_step_size}")
        if sim.start_time != 0.0:
            raise ValueError(
                f"simulator.start_time: must be 0 (eq. 24 integrates from 0), got {sim.start_time}"
            )
        if not (self.divergence_bound > 0):
            raise ValueError(f"divergence_bound: must be positive, got {self.divergence_bound}")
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
            if not hasattr(config, key):
                raise ValueError(f"simulator.{key}: unknown SimulatorConfig field")
            setattr(config, key, value)
        return dataclasses.replace(self, simulator=config)

    def to_yaml(self) -> str:
        return dump_yaml(self)


def load_scenario(filename: str | None = None, *, data: str | None = None) -> Scenario:
    """Loads a Scenario from a YAML file or string, strictly, and validates it."""
    return load_yaml(Scenario, filename=filename, data=data).validate()


def paper_scenario() -> Scenario:
    """Section 5 of the paper: the Osprey model, gust, reference, gains of eq. (48)-(54)."""
    text = (
        importlib.resources.files("drake_osprey")
        .joinpath("data/paper_scenario.yaml")
        .read_text(encoding="utf-8")
    )
    return load_scenario(data=text)
