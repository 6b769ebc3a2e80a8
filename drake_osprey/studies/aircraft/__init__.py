"""Does the paper's controller fly a real aircraft? The linear / nonlinear 6-DOF comparison
(:mod:`drake_osprey.studies.aircraft.comparison`)."""
