"""`drake-osprey robustness` end to end on a tiny sweep, resumption, bad values."""

from __future__ import annotations

import csv
import dataclasses
import json

import numpy as np
import pytest

from drake_osprey.cli import main
from drake_osprey.studies.robustness import QUICK, run_robustness
from drake_osprey.studies.robustness.parameters import MapGrid

#: gust factor 100 fails, 1 passes (the envelope's own bracket); a 2 x 1 map of the same
TINY = dataclasses.replace(
    QUICK, controllers=("robust_optimal",), imperfections=("gust_factor",), draws=2,
    iterations=1, maps=("gust",), map_draws=1, screened=("gust_factor",),
    map_grids=(("gust", MapGrid("gust_factor", (1.0, 100.0), "parameter_uncertainty", (0.0,))),),
)  # fmt: skip


def _rows(path):
    with open(path / "envelope.csv", encoding="utf-8") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_envelope_end_to_end_and_resume(tmp_path):
    first = run_robustness(tmp_path, TINY, max_workers=2, figures=True)
    rows = _rows(tmp_path)
    assert [r["imperfection"] for r in rows] == ["gust_factor"]
    # two draws at each passing point, one at a point whose first draw failed
    evaluated = first["rows"][0]["evaluated"]
    assert int(rows[0]["runs"]) == sum(2 if ok else 1 for ok in evaluated.values())
    for name in ("envelope.md", "report.md", "curves_gust_factor.png", "map_gust.png"):
        assert (tmp_path / name).stat().st_size > 0
    assert "robust_optimal" in (tmp_path / "report.md").read_text()
    # the map's cells: gust x1 passes, x100 fails; a cell's run is the sweep's draw-0 run
    # of the same scenario, so its metrics are the same numbers (within the engines'
    # agreement: each batch picks its engine from its own runs and the engine cache)
    with open(tmp_path / "maps.csv", encoding="utf-8") as f:
        cells = {float(c["x"]): c["passed"] for c in csv.DictReader(f)}
    assert cells == {1.0: "True", 100.0: "False"}
    runs = tmp_path / "runs"
    for v in ("1", "100"):
        cell = json.loads((runs / f"map__gust__robust_optimal__{v}__0__d0.json").read_text())
        sweep = json.loads((runs / f"robust_optimal__gust_factor__{v}__d0.json").read_text())
        assert cell["metrics"].keys() == sweep["metrics"].keys()
        np.testing.assert_allclose(cell["metrics"]["rms"], sweep["metrics"]["rms"], rtol=1e-3)
        np.testing.assert_allclose(
            cell["metrics"]["max_tail"], sweep["metrics"]["max_tail"], rtol=1e-3, atol=1e-5
        )
    # interrupted sweep: drop one record, rerun: only it runs again, same envelope
    victim = next((tmp_path / "runs").glob("robust_optimal__gust_factor__*__d1.json"))
    victim.unlink()
    again = run_robustness(tmp_path, TINY, max_workers=1, figures=False)
    assert _rows(tmp_path) == rows
    assert again["rows"][0]["passing"] == first["rows"][0]["passing"]
    assert sum(not r.resumed for r in again["records"]) == 1
    # without first-draw screening every draw of every point runs: the same brackets
    full = dataclasses.replace(TINY, first_draw_screens=False, maps=())
    every = run_robustness(tmp_path, full, max_workers=2, figures=False)  # reuses records
    keys = ("status", "passing", "failing", "evaluated")
    assert [{k: r[k] for k in keys} for r in every["rows"]] == [
        {k: r[k] for k in keys} for r in first["rows"]
    ]
    assert every["rows"][0]["runs"] == 2 * len(every["rows"][0]["evaluated"])


def test_bad_values_exit_2(tmp_path, capsys):
    assert main(["robustness", "--out", str(tmp_path), "--draws", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: --draws: ") and "\n" not in err


@pytest.mark.parametrize(
    "args, path",
    [
        (["--controllers", "robust_optimal,pid"], "--controllers"),
        (["--imperfections", "wind"], "--imperfections"),
        (["--maps", "altitude"], "--maps"),
        (["--workers", "0"], "--workers"),
    ],
)
def test_bad_study_options_exit_2_before_running(args, path, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["robustness", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {path}: ") and "\n" not in err
    assert not (out / "runs").exists()  # nothing ran
