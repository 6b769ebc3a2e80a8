"""``trajectory.csv`` is the text ``np.savetxt(..., fmt="%.10g")`` writes
(:func:`drake_osprey.io.files.format_csv_rows`), and reading it back gives the result's values
to the 10 digits written."""

from __future__ import annotations

import io

import numpy as np

from drake_osprey.io.files import format_csv_rows, trajectory_columns, write_run


def _savetxt(data) -> str:
    f = io.BytesIO()
    np.savetxt(f, data, delimiter=",", fmt="%.10g")
    return f.getvalue().decode()


def test_csv_rows_are_savetxts_text():
    """format_csv_rows gives np.savetxt's text byte for byte: signs, zeros, NaN and
    infinities, subnormal and huge magnitudes, integers, 1 and more chunks of rows."""
    rng = np.random.default_rng(10)
    values = rng.standard_normal((5000, 7)) * 10.0 ** rng.integers(-320, 300, (5000, 7))
    values[0] = [np.nan, np.inf, -np.inf, -0.0, 0.0, 5e-324, 1.7976931348623157e308]
    values[1] = [1.0, -2.5, 123456789.0, 1234567890.0, 12345678901.0, 1e-5, 0.0001]
    values[2] = [0.12345678905, 2.0000000005, 9.9999999995, 99999.999995, 1e16, 3e-7, 7.0]
    for data in (values, values[:1], values[:, :1], np.empty((0, 3)), np.empty((2, 0))):
        assert format_csv_rows(data) == _savetxt(data), data.shape


def test_trajectory_round_trip(paper_result, tmp_path):
    """trajectory.csv read back (np.loadtxt) gives every value of the result's columns
    as ``%.10g`` rounds it: float(f"{v:.10g}"), so within 5e-10 relative of the value."""
    result = paper_result
    write_run(result, tmp_path / "run", figures=False)
    header, data = trajectory_columns(result)
    text = (tmp_path / "run" / "trajectory.csv").read_text()
    assert text.splitlines()[0] == ",".join(header)
    back = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1)
    assert back.shape == data.shape
    expected = np.array([[float(f"{v:.10g}") for v in row] for row in data.tolist()])
    np.testing.assert_array_equal(back, expected)
    np.testing.assert_allclose(back, data, rtol=5e-10, atol=0.0)
