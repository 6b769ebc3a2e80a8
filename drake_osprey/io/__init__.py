"""Reading and writing a run's results: output folders published whole
(:mod:`~drake_osprey.io.files`), Figures 1-6 (:mod:`~drake_osprey.io.figures`), the
diagram's Graphviz files (:mod:`~drake_osprey.io.graphviz`) and the 3D replay page
(:mod:`~drake_osprey.io.replay`). Nothing is imported here, so ``import drake_osprey.io``
costs nothing (matplotlib and Meshcat load only when used).
"""
