"""Benchmarks of drake-osprey. The code lives in :mod:`drake_osprey.bench` (so the installed
`drake-osprey bench` works too); this package is the `python -m benchmarks` entry point and
the home of `results.md`."""
