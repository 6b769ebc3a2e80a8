"""`drake-osprey bench`: the benchmark against python-control and SciPy."""

from __future__ import annotations

import argparse
import sys


def add(sub) -> None:
    from drake_osprey import bench

    p = sub.add_parser(
        "bench",
        help="benchmark against python-control and SciPy (pip install -e '.[bench]')",
        description=bench.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    bench.runner.add_arguments(p)
    p.set_defaults(
        run=lambda args: bench.runner.run(args, " ".join(["drake-osprey"] + sys.argv[1:]))
    )
