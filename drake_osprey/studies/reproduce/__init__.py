"""Reproduce the paper: Figures 1-6 and Tables 1-4 of section 5, with a report.

``drake-osprey reproduce --out DIR`` writes

- ``DIR/paper_run/``: Figures 1-6, trajectory.csv and summary.json of the paper scenario;
- ``DIR/tables/table_*.md`` and ``.csv``: each table with the paper's value, ours and the
  ratio ours / paper (Table 3 twice: absolute J and J divided by its Q = R = I value);
- ``DIR/runs/*.json``: one record per simulation of the study (resumable, see
  :mod:`drake_osprey.studies.runner`);
- ``DIR/report.md``: figures, tables, every assumption, where and why our numbers differ
  from the paper's, and the wall time.

The runs: Tables 1-2 are ``monte_carlo.runs`` runs from initial states drawn around the
paper's x(0) (:class:`MonteCarloParameters`, seeded per run from (seed, run index));
Table 3 runs the paper's five (Q, R) = (q I, I / q) pairs; Table 4 the robust controller
(eq. 23 without the -D R^-1 e term) and the robust optimal controller for its three pairs.
The paper's published values are read from ``drake_osprey/scenario/data/paper_tables.yaml``.
"""

from drake_osprey.studies.reproduce.parameters import (
    MonteCarloParameters,
    PaperTables,
    ReproductionParameters,
    load_parameters,
    paper_tables,
    parameters_yaml,
)
from drake_osprey.studies.reproduce.report import Reproduction, reproduce, write_docs_copy
from drake_osprey.studies.reproduce.study import (
    build_variations,
    monte_carlo_initial_states,
    reproduction_metrics,
)
from drake_osprey.studies.reproduce.tables import Table, compute_tables

__all__ = [
    "MonteCarloParameters",
    "ReproductionParameters",
    "PaperTables",
    "Table",
    "Reproduction",
    "paper_tables",
    "load_parameters",
    "monte_carlo_initial_states",
    "build_variations",
    "reproduction_metrics",
    "compute_tables",
    "parameters_yaml",
    "reproduce",
    "write_docs_copy",
]
