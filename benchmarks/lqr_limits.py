"""Why the LQR baseline fails the robustness specification at the mildest saturation and
rate limit swept: its nominal control exceeds those limits.

``python -m benchmarks.lqr_limits [--runs FOLDER]`` prints the nominal peak |u| and
|du/dt| of each controller on draw 0 of the study's x(0), on the Drake path, against the
limits at the sweeps' mild ends, and the worst RMS ratio over a robustness study's run
records at those ends (``--runs``: default the committed ``docs/robustness/runs``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from drake_osprey.simulation import simulate
from drake_osprey.studies.robustness.parameters import (
    FULL,
    IMPERFECTIONS,
    RATE_BASE,
    SATURATION_BASE,
)
from drake_osprey.studies.robustness.study import _base, _initial_states, _scenario

RUNS = Path(__file__).resolve().parent.parent / "docs" / "robustness" / "runs"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, default=RUNS, help="a robustness study's runs/")
    runs = parser.parse_args(argv).runs
    p = FULL
    base = _base(p)
    states = _initial_states(base, p)
    saturation = IMPERFECTIONS["saturation"][0] * np.array(SATURATION_BASE)
    rate = IMPERFECTIONS["rate_limit"][0] * np.array(RATE_BASE)
    print(f"limits at the mild ends: saturation {saturation.tolist()}, rate {rate.tolist()} /s")
    for controller in p.controllers:
        result = simulate(_scenario(base, controller, (), states[0], 0, p))
        u = np.asarray(result.u)
        du = np.abs(np.diff(u, axis=0) / np.diff(result.t)[:, None]).max(axis=0)
        print(
            f"{controller}: nominal peak |u| {np.round(np.abs(u).max(axis=0), 3).tolist()}, "
            f"peak |du/dt| {np.round(du, 1).tolist()} /s"
        )
    for name, value in (("saturation", "2"), ("rate_limit", "10")):
        ratios, tails = [], []
        for k in range(p.draws):
            run = runs / f"lqr__{name}__{value}__d{k}.json"
            if not run.exists():
                continue
            record = json.loads(run.read_text())
            nominal = json.loads((runs / f"nominal__lqr__d{k}.json").read_text())
            rms = np.array(record["metrics"]["rms"]) / np.array(nominal["metrics"]["rms"])
            ratios.append(rms.max())
            tails.append(max(record["metrics"]["max_tail"]))
        print(
            f"lqr, {name} x {value}: {len(ratios)} draws, RMS / nominal RMS from "
            f"{min(ratios):.4g} to {max(ratios):.4g} (spec <= {p.specification.rms_factor}), "
            f"worst max |e| over the window {max(tails):.3g} (spec <= "
            f"{p.specification.max_error:g})"
        )


if __name__ == "__main__":
    main()
