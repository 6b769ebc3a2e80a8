"""`python -m benchmarks`: the same benchmark as `drake-osprey bench` (see drake_osprey.bench)."""

import sys

from drake_osprey.cli.bench import main

if __name__ == "__main__":
    sys.exit(main())
