"""The multi-loop disk margin's mu bound: this package's D-scaling against slycot's AB13MD.

``python -m benchmarks.disk_margins [--frequencies 6]`` linearizes the paper's loop at the
end of the run (plant input, all four channels), forms the balanced sensitivity
S(jw) - I/2 at a few frequencies and prints, side by side, the bound and the wall time of
:func:`drake_osprey.analysis.disk.mu_upper_bound` and of slycot's ``ab13md`` (what
python-control's ``disk_margins`` calls for a MIMO loop), and their relative difference.
Needs python-control and slycot.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frequencies", type=int, default=6, help="how many (log-spaced)")
    args = parser.parse_args(argv)
    import control
    from slycot import ab13md

    import drake_osprey as osp
    from drake_osprey.analysis.disk import mu_upper_bound

    L = osp.loop_transfer(osp.paper_scenario(), at="end")
    m = L.ninputs
    eye = np.eye(m)
    S = control.ss([], [], [], eye).feedback(L)
    print("| w [rad/s] | D-scaling bound | time [s] | AB13MD bound | time [s] | rel. diff |")
    print("|---|---|---|---|---|---|")
    for w in np.logspace(-2, 4, args.frequencies):
        M = S(1j * w) - 0.5 * eye
        start = time.perf_counter()
        ours = mu_upper_bound(M)
        middle = time.perf_counter()
        theirs = ab13md(M, np.ones(m, dtype=int), 2 * np.ones(m, dtype=int))[0]
        end = time.perf_counter()
        print(
            f"| {w:.3g} | {ours:.9g} | {middle - start:.4f} | {theirs:.9g} | "
            f"{end - middle:.3f} | {abs(ours - theirs) / theirs:.1e} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
