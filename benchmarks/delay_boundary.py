"""The linear delay margin against the simulated boundary of a true transport delay.

``python -m benchmarks.delay_boundary`` linearizes the paper's loop at the end of the run
(plant input), and for each loop (the others closed, undelayed) bisects the true delay in
that channel at which the linearized loop, simulated by the method of steps (RK4 with the
delayed input read from the stored history), stops decaying; prints the delay margin
(PM / w_c), the bracket of the simulated boundary and their ratio.
"""

from __future__ import annotations

import math

import numpy as np


def grows(A, B, C, channel: int, delay: float, steps_per_delay: int = 40) -> bool:
    """True when the loop x' = A x + B u, u = C x with u[channel] delayed by ``delay`` [s],
    started by an impulse into that channel, oscillates more over its last 0.3 s of 1.5 s
    than over 0.1-0.4 s."""
    h = delay / steps_per_delay
    n_steps = int(1.5 / h)
    history = np.zeros((n_steps + 1, C.shape[0]))
    x = 1e-3 * B[:, channel]
    history[0] = C @ x

    def rhs(x, k_half):
        u = C @ x
        k = k_half - steps_per_delay
        if k < 0:
            u[channel] = history[0, channel]
        else:
            lo = int(math.floor(k))
            hi = min(lo + 1, n_steps)
            u[channel] = history[lo, channel] + (k - lo) * (
                history[hi, channel] - history[lo, channel]
            )
        return A @ x + B @ u

    for k in range(n_steps):
        k1 = rhs(x, k)
        k2 = rhs(x + 0.5 * h * k1, k + 0.5)
        k3 = rhs(x + 0.5 * h * k2, k + 0.5)
        k4 = rhs(x + h * k3, k + 1.0)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        history[k + 1] = C @ x
    signal = np.abs(history[:, channel])
    t = h * np.arange(n_steps + 1)
    return signal[t >= t[-1] - 0.3].max() > signal[(t >= 0.1) & (t <= 0.4)].max()


def main() -> int:
    import control

    import drake_osprey as osp
    from drake_osprey.analysis.linearization import linearize
    from drake_osprey.analysis.margins import siso_margins
    from drake_osprey.analysis.operating_point import operating_point

    scenario = osp.paper_scenario()
    point = operating_point(scenario, "end")
    model = linearize(scenario, point=point)
    print("| loop | delay margin [ms] | simulated boundary [ms] | ratio |")
    print("|---|---|---|---|")
    for i, channel in enumerate(model.channels):
        one = linearize(scenario, channels=channel, point=point)
        margin = siso_margins(control.ss(*one.loop_matrices())).delay_margin
        lo, hi = 0.8 * margin, 1.2 * margin
        if grows(model.A, model.B, model.C, i, lo) or not grows(model.A, model.B, model.C, i, hi):
            print(f"| {channel} | {1e3 * margin:.4f} | not bracketed by [0.8, 1.2] x | |")
            continue
        for _ in range(8):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if grows(model.A, model.B, model.C, i, mid) else (mid, hi)
        print(
            f"| {channel} | {1e3 * margin:.4f} | [{1e3 * lo:.4f}, {1e3 * hi:.4f}] | "
            f"[{lo / margin:.4f}, {hi / margin:.4f}] |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
