"""The README's table of resample errors ("Results in Python").

``python -m benchmarks.resample_errors`` runs the paper scenario over 5 s twice, with the
default integrator settings and with steps of at most 1 ms, resamples the default run every
10 ms (:meth:`~drake_osprey.result.SimulationResult.resample`, linear interpolation between
the steps) and prints, per signal, the largest difference from the fine run (itself
linearly interpolated onto the same times), in the signal's unit.
"""

from __future__ import annotations

import numpy as np

import drake_osprey as osp

#: final time of both runs, s
FINAL_TIME = 5.0
#: spacing of the resampled times, s
SPACING = 0.01
#: the fine run's maximum step, s
FINE_MAX_STEP = 1e-3
#: the signals of the README's table
SIGNALS = ("pitch_rate", "velocity", "e_roll_rate", "u_thrust", "w_hat_yaw_rate")


def main() -> int:
    base = osp.paper_scenario().replace(final_time=FINAL_TIME)
    coarse = osp.simulate(base)
    fine = osp.simulate(base.with_simulator(max_step_size=FINE_MAX_STEP))
    uniform = coarse.resample(SPACING)
    print(f"default run: {coarse.steps} steps, largest {np.max(np.diff(coarse.t)) * 1e3:.1f} ms")
    print(f"fine run: {fine.steps} steps, largest {np.max(np.diff(fine.t)) * 1e3:.2f} ms")
    print("")
    print(f"| signal | max error of `resample({SPACING:g})` |")
    print("|---|---|")
    for name in SIGNALS:
        truth = np.interp(uniform.t, fine.t, fine[name])
        print(f"| `{name}` | {np.max(np.abs(uniform[name] - truth)):.2g} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
