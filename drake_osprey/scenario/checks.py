"""Generic validation helpers: one-line ``ValueError`` messages naming the dotted path.

They are the pieces of the ``validate`` methods that :class:`~drake_osprey.scenario.Scenario`
runs when it is constructed. ``validation_bypassed()`` skips that construction-time check, for
tests that inject failures into the run-time monitor.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import re

import numpy as np

from drake_osprey.scenario.messages import short_repr

_BYPASS = contextvars.ContextVar("validation_bypassed", default=False)


@contextlib.contextmanager
def validation_bypassed():
    """Within this block a Scenario is constructed without its check (``Scenario.validate()``
    checks it later), so the blocks get data they would reject. For tests that inject
    failures (an unstable A_m, a negative gain) to exercise the run-time monitor; never for
    real runs. The ``validate`` methods of the parts still check when called."""
    token = _BYPASS.set(True)
    try:
        yield
    finally:
        _BYPASS.reset(token)


def validation_is_bypassed() -> bool:
    """True inside :func:`validation_bypassed`."""
    return _BYPASS.get()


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
    try:
        finite = _is_number(value) and math.isfinite(value)
    except OverflowError:  # an int beyond the float range
        finite = False
    if not finite:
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
            f"{short_repr([len(row) for row in rows])}: {short_repr(_given(rows))}"
        )
    try:
        value = np.array(rows, dtype=float)
    except OverflowError:  # an int beyond the float range
        raise ValueError(f"{path}: entries must be finite numbers (|x| < 1.8e308)") from None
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
        try:
            ok = bool(np.all(np.linalg.eigvalsh(0.5 * (value + value.T)) > 0))
        except np.linalg.LinAlgError:
            ok = False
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


def check_hurwitz(A_m: np.ndarray, path: str) -> None:
    """Raises unless every eigenvalue of ``A_m`` has a negative real part."""
    try:
        worst = float(np.max(np.linalg.eigvals(A_m).real))
    except np.linalg.LinAlgError as err:
        raise ValueError(f"{path}: its eigenvalues cannot be computed ({err})") from None
    if not worst < 0:
        raise ValueError(
            f"{path}: must be Hurwitz (all eigenvalues with negative real part), "
            f"got an eigenvalue with real part {worst:.6g}"
        )


#: the characters a name (state, input, output) may use: it becomes a CSV column, a JSON key
#: and a figure label, so nothing that needs quoting, escaping or rendering
NAME_PATTERN = re.compile(r"^[A-Za-z0-9_]{1,64}$")


def check_names(names, path: str) -> None:
    """Raises unless every name is 1-64 letters, digits or ``_`` and no two are equal."""
    seen = {}
    for i, name in enumerate(names):
        if not NAME_PATTERN.match(name):
            raise ValueError(
                f"{path}[{i}]: must be 1 to 64 letters, digits or _, got {short_repr(name)}"
            )
        if name in seen:
            raise ValueError(f"{path}[{i}]: duplicate name {name!r} (also {path}[{seen[name]}])")
        seen[name] = i
