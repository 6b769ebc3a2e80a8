"""Gain tuning (issue 12): the online self-tuning workflow (:mod:`.self_tune`) and the
offline CMA-ES search over Monte Carlo draws (:mod:`.search`)."""
