"""The README's table of resample errors: the paper scenario over 5 s, resampled every 10 ms,
against a run with steps of at most 1 ms (itself linearly interpolated)."""

import numpy as np

import drake_osprey as osp

base = osp.paper_scenario().replace(final_time=5.0)
coarse = osp.simulate(base)
fine = osp.simulate(base.with_simulator(max_step_size=1e-3))
uniform = coarse.resample(0.01)
print(f"default run: {coarse.steps} steps, largest {np.max(np.diff(coarse.t)) * 1e3:.1f} ms")
print(f"fine run: {fine.steps} steps, largest {np.max(np.diff(fine.t)) * 1e3:.2f} ms")
for name in ("pitch_rate", "velocity", "e_roll_rate", "u_thrust", "w_hat_yaw_rate"):
    truth = np.interp(uniform.t, fine.t, fine[name])
    print(f"{name}: {np.max(np.abs(uniform[name] - truth)):.2g}")
