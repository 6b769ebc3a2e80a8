"""The parameter objects of the blocks (model, gust, controller, weights, metrics) as frozen
dataclasses; the reference side is in :mod:`drake_osprey.scenario.reference`. Each
``validate(..., path)`` needs the sizes n, m of the model, so
:class:`~drake_osprey.scenario.Scenario` calls them; matrices are tuples of rows, exposed as
fresh numpy arrays through properties.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from drake_osprey.scenario.checks import (
    _array,
    _boolean,
    _choice,
    _given,
    _instance,
    _integer,
    _is_number,
    _number,
    _positive,
    _square,
    _strings,
    check_names,
    check_positive_diagonal,
    check_symmetric_positive_definite,
)
from drake_osprey.scenario.controllers import (
    CONTROLLER_KINDS,
    DEFAULT_CONTROLLER,
    KIND_VALUES,
    kinds_text,
)
from drake_osprey.scenario.messages import short_repr
from drake_osprey.scenario.tuning import SelfTuningParameters

Matrix = tuple[tuple[float, ...], ...]
Vector = tuple[float, ...]

SIGN_MODES = ("boundary_layer", "exact")
J_INPUTS = ("u_bar", "u")
DISTANCE_RATES = ("velocity_state", "airspeed")
#: output units appear in figure labels: a short plain text, no mathtext ($) or controls
UNIT_PATTERN = re.compile(r"^[A-Za-z0-9_/^*.\-]{0,16}$")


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
        """A of eq. (1) as an n x n float array (xdot in state units/s per state unit)."""
        return np.array(self.A, dtype=float)

    @property
    def B_matrix(self) -> np.ndarray:
        """B of eq. (1) as an n x m float array."""
        return np.array(self.B, dtype=float)

    @property
    def C_matrix(self) -> np.ndarray:
        """C of eq. (2) as an m x n float array (y = C x)."""
        return np.array(self.C, dtype=float)

    def validate(self, path: str = "model") -> AircraftModel:
        """Checks the model once (shapes of A, B, C with 0 < m < n, the disturbance terms' indices,
        names and units) and returns it; ValueError with the field's path otherwise.
        """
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
            if name != "output_units":
                check_names(got, f"{path}.{name}")
        for i, unit in enumerate(self.output_units):
            if not UNIT_PATTERN.match(unit):
                raise ValueError(
                    f"{path}.output_units[{i}]: must be at most 16 of letters, digits and "
                    f"_ / ^ * . -, got {short_repr(unit)}"
                )
        self._check_columns(path)
        return self

    def _check_columns(self, path: str) -> None:
        """The names make distinct trajectory.csv columns (e.g. no output "a_ref" beside an
        output "a")."""
        outputs = [self.output_label(i) for i in range(self.m)]
        inputs = [self.input_label(i) for i in range(self.m)]
        columns = {"t": "t"}
        for where, names, forms in (
            ("output_names", outputs, ("{}", "{}_ref", "e_{}", "w_hat_{}", "w_{}")),
            ("input_names", inputs, ("u_{}", "u_star_{}")),
        ):
            for i, name in enumerate(names):
                for form in forms:
                    column = form.format(name)
                    if column in columns:
                        raise ValueError(
                            f"{path}.{where}[{i}]: makes the trajectory.csv column {column!r} "
                            f"twice (also from {columns[column]})"
                        )
                    columns[column] = f"{path}.{where}[{i}]"

    def state_label(self, i: int) -> str:
        """The name of state i (its name, else x<i>), for logs, CSV columns and messages."""
        return self.state_names[i] if self.state_names else f"x{i}"

    def input_label(self, i: int) -> str:
        """The name of input i (its name, else u<i>), for CSV columns and figure labels."""
        return self.input_names[i] if self.input_names else f"u{i}"

    def output_label(self, i: int) -> str:
        """The name of output i (its name, else y<i>), for CSV columns and figure labels."""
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
        """The gust's direction of eq. (51) as an n-vector of floats (multiplies the dimensionless
        profile).
        """
        return np.array(self.direction, dtype=float)

    def validate(self, n: int, path: str = "gust") -> GustParameters:
        """Checks the gust (positive U_ds, H, V0; an n-vector direction; a state index; onset time
        t1 >= 0 s; the distance rate) and returns it; ValueError with the field's path
        otherwise.
        """
        for name in ("design_gust_velocity", "gust_length", "entry_velocity"):
            _positive(getattr(self, name), f"{path}.{name}")
        _array(self.direction, f"{path}.direction", (n,))
        _integer(self.velocity_index, f"{path}.velocity_index", 0, n)
        _number(self.onset_time, f"{path}.onset_time", low=0.0, what="a non-negative finite time")
        _choice(self.distance_rate, f"{path}.distance_rate", DISTANCE_RATES)
        _boolean(self.enabled, f"{path}.enabled")
        return self


@dataclass(frozen=True)
class ControllerParameters:
    """The controller driving the plant (the robust optimal one of eq. (23)-(25) by default)
    and its options.

    ``kind``: "robust_optimal" (eq. 23), "robust" (eq. 23 without the -D R^-1 e term, the
    baseline of Table 4), "analytic" (eq. 9 with eq. 19, from the true model and state) or
    "lqr" (the model-based baseline, weights ``Scenario.lqr``): the values of
    :data:`~drake_osprey.scenario.controllers.KIND_VALUES`, described in
    :data:`~drake_osprey.scenario.controllers.CONTROLLER_KINDS`.
    ``sign``: "exact" Sgn(e) of eq. (24), or "boundary_layer" tanh(e / boundary_layer_width).
    K is taken as given (positive diagonal). Eq. (25) builds it from k_g and k_d,i > 0
    (:func:`drake_osprey.equations.K_from_eq25`); the paper's own K of eq. (54) does not have
    that form (its last entry, 1 + k_g = 300.1, exceeds the first, 1 + k_g + k_d,1 = 300,
    so k_d,1 < 0).
    """

    K: Matrix
    beta: Matrix
    Lambda: Matrix
    kind: str = DEFAULT_CONTROLLER  # a value of KIND_VALUES (scenario/controllers.py)
    sign: str = "boundary_layer"
    boundary_layer_width: float = 1e-3  # eps, in the units of e
    # f_s (Hz) of the discrete-time controller (eq. 23-25 discretised, see
    # drake_osprey.systems.discrete_controller); None: continuous time
    sample_rate: float | None = None
    # adaptive gains (scenario/tuning.py), robust kinds in continuous time; None: fixed gains
    self_tuning: SelfTuningParameters | None = None

    def validate(self, m: int, path: str = "controller") -> ControllerParameters:
        """Checks K, beta, Lambda (positive diagonal m x m), kind, sign, the boundary-layer width
        eps (> 0, output units), the sample rate f_s (> 0 Hz, kinds with a discrete-time
        version only) and the self-tuning options, and returns the parameters; ValueError with
        the field's path otherwise.
        """
        for name in ("K", "beta", "Lambda"):
            rows = getattr(self, name)
            value = _square(rows, f"{path}.{name}", m, "a positive diagonal")
            check_positive_diagonal(value, f"{path}.{name}", m, rows)
        _choice(self.kind, f"{path}.kind", KIND_VALUES)
        _choice(self.sign, f"{path}.sign", SIGN_MODES)
        _positive(self.boundary_layer_width, f"{path}.boundary_layer_width")
        kind = CONTROLLER_KINDS[self.kind]
        if self.sample_rate is not None:
            _positive(self.sample_rate, f"{path}.sample_rate")
            if not kind.discrete_time:
                discrete = kinds_text(k for k in KIND_VALUES if CONTROLLER_KINDS[k].discrete_time)
                raise ValueError(
                    f"{path}.sample_rate: the discrete-time controller is {discrete} only, "
                    f"got kind {self.kind!r} (use null)"
                )
        if self.self_tuning is not None:
            _instance(self.self_tuning, SelfTuningParameters, f"{path}.self_tuning")
            self.self_tuning.validate(f"{path}.self_tuning")
            self.self_tuning.check_initial_gains(self, path)
            if not kind.self_tuning or self.sample_rate is not None:
                tunable = kinds_text(k for k in KIND_VALUES if CONTROLLER_KINDS[k].self_tuning)
                raise ValueError(
                    f"{path}.self_tuning: needs the continuous-time {tunable} controller "
                    f"(kind {self.kind!r}, sample_rate {self.sample_rate}); use null"
                )
        return self


@dataclass(frozen=True)
class Weights:
    """Q and R of the performance index, eq. (11)-(12). The design needs Q = R^-1 (eq. 17);
    R enters the control law through R^-1 e (eq. 19, 23)."""

    Q: Matrix
    R: Matrix

    @property
    def Q_matrix(self) -> np.ndarray:
        """Q of eq. (12) as an m x m float array."""
        return np.array(self.Q, dtype=float)

    @property
    def R_matrix(self) -> np.ndarray:
        """R of eq. (12) as an m x m float array."""
        return np.array(self.R, dtype=float)

    def validate(self, m: int, path: str = "weights") -> Weights:
        """Checks that Q and R are m x m, symmetric positive definite and well conditioned
        (condition number < 1e12), and returns the weights; ValueError with the field's path
        otherwise.
        """
        for name in ("Q", "R"):
            rows = getattr(self, name)
            value = _square(rows, f"{path}.{name}", m, "a symmetric positive definite")
            check_symmetric_positive_definite(value, f"{path}.{name}", m, rows)
            with np.errstate(all="ignore"):
                inverse = np.linalg.inv(value)
            condition = np.linalg.cond(value)
            if not (np.all(np.isfinite(inverse)) and condition < 1e12):
                raise ValueError(
                    f"{path}.{name}: must be well conditioned (condition number < 1e12, "
                    f"finite inverse), got condition number {condition:.3g}"
                )
        return self


#: The default steady-state window is the last DEFAULT_WINDOW_FRACTION of the run ...
DEFAULT_WINDOW_FRACTION = 0.25
#: ... and at most DEFAULT_WINDOW_MAX s (the last 5 s of the paper's 20 s figures).
DEFAULT_WINDOW_MAX = 5.0


@dataclass(frozen=True)
class MetricsParameters:
    """How the summary numbers are computed (choices the paper leaves open).

    ``steady_state_window`` (s): max steady-state error is max |e_i| over the last window;
    ``None`` (the default) means the last quarter of the run, at most 5 s
    (``DEFAULT_WINDOW_FRACTION``, ``DEFAULT_WINDOW_MAX``), so it fits any final time; the
    paper scenario's 20 s run gets the last 5 s. ``J_input``: eq. (12) with the auxiliary
    input u_bar = -R^-1 e of eq. (19) ("u_bar"), or with the applied control u ("u"). J is
    integrated over [0, final_time] (the paper's infinite horizon truncated at the run's end)
    by the trapezoidal rule on integrator steps.
    """

    steady_state_window: float | None = None
    J_input: str = "u_bar"

    def window(self, final_time: float) -> float:
        """The steady-state window in s for a run of ``final_time`` s: the field when set,
        else ``min(DEFAULT_WINDOW_MAX, DEFAULT_WINDOW_FRACTION * final_time)``."""
        if self.steady_state_window is not None:
            return self.steady_state_window
        return min(DEFAULT_WINDOW_MAX, DEFAULT_WINDOW_FRACTION * final_time)

    def validate(self, final_time: float, path: str = "metrics") -> MetricsParameters:
        """Checks a set steady-state window (0 < window <= final_time, both in s) and J_input,
        and returns the parameters; ValueError with the field's path otherwise.
        """
        w = self.steady_state_window
        if w is not None and not (_is_number(w) and math.isfinite(w) and 0 < w <= final_time):
            raise ValueError(
                f"{path}.steady_state_window: must be in (0, final_time = {final_time:g}], "
                f"got {short_repr(_given(w))}"
            )
        _choice(self.J_input, f"{path}.J_input", J_INPUTS)
        return self
