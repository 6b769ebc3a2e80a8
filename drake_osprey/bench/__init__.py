"""Benchmark: our closed loop against python-control and SciPy on the paper scenario.

Runs in one process, alternating the contenders, several repetitions of:
  1. the paper scenario with our default settings (:func:`drake_osprey.simulate` on the
     Drake path);
  2. the same on the compiled engine (``engine="compiled"``);
  3. the same with the exact signum of eq. (24) at accuracy 1e-4;
  4. the same closed loop as python-control blocks (control.nlsys: plant, reference model,
     controller, gust) joined with control.interconnect and simulated with
     control.input_output_response (solve_ivp RK45, rtol 1e-6, default atol 1e-6), on a
     1 ms grid (20001 points over 20 s);
  5. the same closed loop as one right-hand side in scipy.integrate.solve_ivp (RK45,
     rtol 1e-6, atol 1e-9) on the same grid;
  6. ours at final times 20, 40 and 80 s, to show how the cost grows;

plus the study runner with 1 and 2 workers on 20 runs, the Python callbacks per run, the
Monte Carlo row and the whole ``simulate`` process (:mod:`drake_osprey.bench.engine_bench`).

Prints per contender the median wall time, RHS evaluations, cost per evaluation, RMS error
per output and the ratio to ours; checks that every contender's RMS errors agree with ours
within 0.5% (exit code 1 otherwise). Needs python-control and SciPy (the ``bench`` extra).
Entry points: `drake-osprey bench` and `python -m benchmarks` (same code and options, in
:mod:`drake_osprey.cli.bench`; the options are :mod:`drake_osprey.bench.options`).
"""

from drake_osprey.bench.runner import run_benchmark

__all__ = ["run_benchmark"]
