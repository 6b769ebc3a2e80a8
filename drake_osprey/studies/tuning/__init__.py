"""Gain tuning: the online self-tuning workflow (:mod:`drake_osprey.studies.tuning.self_tune`)
and the offline CMA-ES search over Monte Carlo draws
(:mod:`drake_osprey.studies.tuning.gain_search`, scored by
:mod:`drake_osprey.studies.tuning.scoring`)."""
