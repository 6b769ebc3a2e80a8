"""The generated modules' functions as numba first-class function values: their
signatures (:data:`LOOP_SIGNATURE`, :data:`GUARD_SIGNATURE`) and :func:`addressed`, which
hands a compiled function to the integrator of ``dopri5_template.py`` by its machine-code
address."""

from numba import types

try:
    from numba.experimental.function_type import _get_wrapper_address
except ImportError:  # pragma: no cover - another numba layout (addressed() falls back)
    _get_wrapper_address = None

#: (t, z, p, out) -> None: rhs, update, initialize and signals of a generated module
LOOP_SIGNATURE = types.void(
    types.float64, types.float64[::1], types.float64[::1], types.float64[::1]
)
#: (t, z, p) -> the gust-end guard
GUARD_SIGNATURE = types.float64(types.float64, types.float64[::1], types.float64[::1])


class FunctionAddress:
    """A compiled function of a generated module as a numba first-class function value
    whose machine-code address is looked up once (numba's wrapper address protocol,
    ``numba.experimental.function_type``): passing the dispatcher itself makes numba look
    its compile result up again at every call."""

    def __init__(self, dispatcher, signature):
        self.dispatcher = dispatcher  # keeps the machine code alive
        self._numba_type_ = types.FunctionType(signature)
        self._address = _get_wrapper_address(dispatcher, signature)

    def __wrapper_address__(self) -> int:
        """The address of the compiled C wrapper of the function."""
        return self._address


def addressed(dispatcher, signature):
    """``dispatcher`` as a :class:`FunctionAddress`, or the dispatcher itself where this
    numba does not provide the address lookup (slower calls, same results)."""
    try:
        return FunctionAddress(dispatcher, signature)
    except Exception:  # another numba layout: the documented, slower path
        return dispatcher


_F, _I = types.float64, types.int64
_VECTOR, _MATRIX, _INTS = types.float64[::1], types.float64[:, ::1], types.int64[::1]
_LOOP, _GUARD = types.FunctionType(LOOP_SIGNATURE), types.FunctionType(GUARD_SIGNATURE)
#: ``dopri5_template.integrate_events``: (rhs, guard, update, integrands, k, z0, p, stops,
#: kinds, table, layout, h_max, h_min, rtol, atol, bound, guard_on, event_tol, max_steps,
#: safety, fac_min, fac_max, beta, spacing, deadline, record, delays, widths, before,
#: delay_nodes) ->
#: (t samples, z samples, counters, status, failing entry, moments)
INTEGRATE_SIGNATURE = types.Tuple((_VECTOR, _MATRIX, _INTS, _I, _I, _MATRIX))(
    *(_LOOP, _GUARD, _LOOP, _LOOP, _I, _VECTOR, _VECTOR, _VECTOR, _INTS, _MATRIX, _INTS),
    *(_F, _F, _F, _F, _F, types.boolean, _F, _I, _F, _F, _F, _F, _F, _F),
    *(_LOOP, _VECTOR, _INTS, _VECTOR, _I),
)
#: ``dopri5_template.signals_at``: (signals, n_signals, ts, zs, p) -> every signal at ts
SIGNALS_AT_SIGNATURE = _MATRIX(_LOOP, _I, _VECTOR, _MATRIX, _VECTOR)
