"""What the loop does past the linear limit of a Pade input delay: a bounded oscillation.

``python -m benchmarks.pade_limit_cycle`` runs the paper scenario with the continuous
controller and a first-order Pade input delay T (``imperfections.input_delay``, the
robustness envelope's delay dimension) on the compiled engine, and prints per T the
largest |e| of the roll-rate channel over 10-15 s and over 15-20 s, the other outputs'
largest tail |e|, and the frequency of the roll-rate oscillation in the last 5 s. The
linear Pade limit of the aileron loop (2 tan(PM/2) / w_c, docs/margins) is 2.448 ms.
"""

from __future__ import annotations

import numpy as np


def main() -> int:
    import drake_osprey as osp
    from drake_osprey.scenario import load_scenario

    print("| T [ms] | roll max abs e, 10-15 s | roll, 15-20 s | others, 15-20 s | f [rad/s] |")
    print("|---|---|---|---|---|")
    for T in (0.0020, 0.0024, 0.0025, 0.002572, 0.0027, 0.0030):
        scenario = load_scenario(None, overrides=[("imperfections.input_delay", T)])
        result = osp.simulate(scenario, engine="compiled")
        t, e = result.t, result.e
        roll = result.output_names.index("roll_rate")
        mid = np.abs(e[(t >= 10) & (t < 15), roll]).max()
        late = (t >= 15) & (t <= 20)
        tail = np.abs(e[late]).max(axis=0)
        others = max(tail[i] for i in range(e.shape[1]) if i != roll)
        grid = np.linspace(15.0, 20.0, 2**15)
        signal = np.interp(grid, t, e[:, roll])
        spectrum = np.abs(np.fft.rfft(signal - signal.mean()))
        omega = 2 * np.pi * np.fft.rfftfreq(grid.size, grid[1] - grid[0])
        peak = omega[int(np.argmax(spectrum[1:])) + 1]
        print(f"| {1e3 * T:.3f} | {mid:.3e} | {tail[roll]:.3e} | {others:.3e} | {peak:.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
