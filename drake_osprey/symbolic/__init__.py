"""Drake's symbolic form of a Diagram, written as code: the expression writers
(:mod:`~drake_osprey.symbolic.codegen`) and the after-the-run signal readout
(:mod:`~drake_osprey.symbolic.readout`), shared by the ``fused`` loop backend and the
compiled engine."""
