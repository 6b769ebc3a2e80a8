"""Benchmarks of drake-osprey. The code lives in :mod:`drake_osprey.bench` (so the installed
`drake-osprey bench` works too); this package is the `python -m benchmarks` entry point, the
home of `results.md`, and holds the measurement scripts (`python -m benchmarks.<name>`) whose
output the README quotes."""
