"""Figures 1-6: one panel per channel with its unit, shared time axis, switching times."""

from __future__ import annotations

import numpy as np
import pytest

from drake_osprey.io.figures import (
    DEFAULT_FIGURE_STYLE,
    FIGURE_STYLES,
    PAPER_FIGURES,
    paper_figures,
)


def _vertical_lines(ax) -> list[float]:
    """x of every vertical line on ``ax`` (axvline: two equal x values)."""
    xs = []
    for line in ax.get_lines():
        x = np.asarray(line.get_xdata(), dtype=float)
        if x.size == 2 and x[0] == x[1]:
            xs.append(float(x[0]))
    return sorted(xs)


def test_one_axis_per_channel_with_units_and_switches(paper_result):
    model = paper_result.scenario.model
    figures = paper_figures(paper_result)
    expected_switches = [2.0, 4.0, 6.0, 10.0]  # eq. (53): every finite segment boundary
    assert sorted(paper_result.scenario.reference_command.switching_times()) == expected_switches
    assert list(figures) == list(PAPER_FIGURES) + [
        "figure_5_tracking_error.png",
        "figure_6_control_input.png",
    ]
    for filename, name in PAPER_FIGURES.items():
        (ax,) = figures[filename].axes
        unit = model.output_units[model.output_names.index(name)]
        assert ax.get_ylabel() == f"{name.replace('_', ' ')} [{unit}]"
        assert _vertical_lines(ax) == expected_switches
    for filename, channels, units in (
        ("figure_5_tracking_error.png", model.output_names, model.output_units),
        ("figure_6_control_input.png", model.input_names, ("",) * model.m),
    ):
        axes = figures[filename].axes
        assert len(axes) == len(channels) == model.m
        for ax, channel, unit in zip(axes, channels, units):
            label = ax.get_ylabel()
            assert channel.replace("_", " ") in label
            assert (f"[{unit}]" in label) if unit else ("[" not in label)
            assert _vertical_lines(ax) == expected_switches
            # the panel's own scale: its y range covers its channel, not the largest one
            (data_line,) = [line for line in ax.get_lines() if len(line.get_xdata()) > 2]
            y = np.asarray(data_line.get_ydata())
            low, high = ax.get_ylim()
            assert low <= y.min() and y.max() <= high
        # one shared time axis
        for ax in axes[1:]:
            assert ax.get_shared_x_axes().joined(axes[0], ax)
        assert axes[-1].get_xlabel() == "time [s]"


def test_each_panel_spans_its_own_channel(paper_result):
    figures = paper_figures(paper_result)
    spans = [np.diff(ax.get_ylim())[0] for ax in figures["figure_6_control_input.png"].axes]
    # linear panels; matplotlib's default margins add 5% on each side
    for j, span in enumerate(spans):
        assert span == pytest.approx(1.1 * np.ptp(paper_result.u[:, j]), rel=0.02)
    # errors: |e| on a log axis, 8 decades below the panel's largest |e|, so the steady-state
    # errors (1e-9 to 1e-5 after 10 s) are shown at their size, not squashed by e(0)
    for j, ax in enumerate(figures["figure_5_tracking_error.png"].axes):
        assert ax.get_yscale() == "log"
        magnitude = np.abs(paper_result.e[:, j])
        peak = magnitude.max()
        low, high = ax.get_ylim()
        assert low == pytest.approx(peak * 1e-8, rel=1e-9) and peak <= high <= 2 * peak
        (line,) = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == len(paper_result.t)]
        np.testing.assert_array_equal(line.get_ydata(), np.maximum(magnitude, peak * 1e-8))
        assert ax.get_ylabel().startswith("|e ")


def test_paper_style_keeps_the_single_axis(paper_result):
    figures = paper_figures(paper_result, style="paper")
    m = paper_result.scenario.model.m
    for filename in ("figure_5_tracking_error.png", "figure_6_control_input.png"):
        (ax,) = figures[filename].axes
        assert len(ax.get_lines()) == m
        assert _vertical_lines(ax) == []
    (ax,) = figures["figure_2_pitch_rate.png"].axes
    assert _vertical_lines(ax) == []


def test_bad_style(paper_result):
    with pytest.raises(ValueError, match="^figure_style: must be one of panels, paper"):
        paper_figures(paper_result, style="fancy")
    from drake_osprey.io.files import write_run

    with pytest.raises(ValueError, match="^figure_style: must be one of panels, paper"):
        write_run(paper_result, "never-written", figure_style="channels")


def _channels(result, filename: str) -> int:
    """How many channels a figure shows: one output (Figures 1-4), m errors or m inputs."""
    return 1 if filename in PAPER_FIGURES else result.scenario.model.m


@pytest.mark.parametrize("style", FIGURE_STYLES)
def test_each_figure_has_one_axis_per_channel_or_one_axis(paper_result, style):
    figures = paper_figures(paper_result, style=style)
    assert len(figures) == 6
    for filename, fig in figures.items():
        expected = _channels(paper_result, filename) if style == "panels" else 1
        assert len(fig.axes) == expected, (filename, style)
        for ax in fig.axes:
            assert ax.get_lines(), (filename, style)  # every axis draws data


def test_simulate_and_reproduce_offer_the_same_figure_styles():
    from drake_osprey.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    options = {}
    for name in ("simulate", "reproduce"):
        action = next(
            a for a in sub.choices[name]._actions if "--figure-style" in a.option_strings
        )
        options[name] = (tuple(action.choices), action.default)
    assert options["simulate"] == options["reproduce"] == (FIGURE_STYLES, DEFAULT_FIGURE_STYLE)
    assert DEFAULT_FIGURE_STYLE == "panels" and set(FIGURE_STYLES) == {"panels", "paper"}
