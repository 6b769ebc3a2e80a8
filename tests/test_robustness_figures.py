"""The robustness figures label every axis in physical units (the per-channel scales in a
legend or the title), never "output units" or a bare tuple, and draw the magnitudes in
them."""

from __future__ import annotations

import re
from types import SimpleNamespace

import pytest

from drake_osprey.scenario import paper_scenario
from drake_osprey.studies.robustness import QUICK
from drake_osprey.studies.robustness.figures import axis, curves_figure, map_figure
from drake_osprey.studies.robustness.parameters import IMPERFECTIONS, MAPS

PHYSICAL = re.compile(r"\[(Hz|s|rad/s|m/s|rad/s or m/s: each output's unit|-|samples at f_s)\]")


@pytest.mark.parametrize("name", [*IMPERFECTIONS, "delay_samples"])
def test_every_axis_has_a_physical_unit(name):
    for unit in (None, "rad/s", "m/s"):
        label, scale, note = axis(name, unit)
        assert PHYSICAL.search(label), label
        assert "output units" not in label and "x (" not in label
        assert scale > 0
        if "[-]" in label:  # a dimensionless scale: what it scales is in the note
            assert note, name


def test_noise_is_drawn_in_each_outputs_unit_and_the_gust_in_m_per_s():
    assert axis("noise", "m/s")[0] == "noise std on this output [m/s]"
    u_ds = paper_scenario().gust.design_gust_velocity
    assert axis("gust_factor")[1] == u_ds and "[m/s]" in axis("gust_factor")[0]
    note = axis("saturation")[2]
    assert note == "|u_i| <= s L_i, L = elevator 1, thrust 100, aileron 1, rudder 14 [input units]"


def _record(tail, rms):
    return SimpleNamespace(ok=True, metrics={"max_tail": [tail] * 4, "rms": [rms] * 4})


def test_curves_draw_the_physical_magnitudes_with_plain_titles():
    values = (1.0, 10.0, 100.0)
    rows = [{"imperfection": "gust_factor", "controller": "robust_optimal", "evaluated": values}]
    point_runs = {(("robust_optimal", "gust_factor"), v): [_record(1e-5 * v, 1.0)] for v in values}
    nominal = {"nominal__robust_optimal__d0": _record(1e-5, 1.0)}
    p = SimpleNamespace(draws=1, specification=QUICK.specification)
    figure = curves_figure("gust_factor", rows, point_runs, nominal, p)
    u_ds = paper_scenario().gust.design_gust_velocity
    for ax in figure.axes:
        assert ax.get_xlabel() == "design gust velocity U_ds [m/s]"
        (curve,) = [ln for ln in ax.get_lines() if ln.get_label() == "robust_optimal"]
        assert list(curve.get_xdata()) == pytest.approx([u_ds * v for v in values])
    assert figure.axes[0].get_ylabel() == "max |e| over the last 5 s [rad/s]"
    assert figure.axes[1].get_ylabel() == "max |e| over the last 5 s [m/s]"
    legend = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert "the gust factor times the paper's U_ds = 10.12 m/s" in legend
    assert figure.get_suptitle() == "gust factor: the worst of 1 initial states at each magnitude"


def test_map_axes_and_title_name_the_scales():
    grid = MAPS["noise_saturation"]
    cells = [
        {"controller": "lqr", "x": x, "y": y, "passed": True, "worst_max_tail": 1e-5}
        for x in grid.x_values
        for y in grid.y_values
    ]
    p = SimpleNamespace(map_draws=1, specification=QUICK.specification)
    figure = map_figure("noise_saturation", grid, cells, p)
    ax = figure.axes[0]
    assert ax.get_xlabel() == "noise std [rad/s or m/s: each output's unit]"
    assert ax.get_ylabel() == "saturation scale s [-]"
    title = figure.get_suptitle().splitlines()
    assert title[0] == "sensor noise x saturation"
    assert (
        "|u_i| <= s L_i, L = elevator 1, thrust 100, aileron 1, rudder 14 [input units]" in title
    )
