"""Shared fixtures: one paper run per test session (each takes about half a second)."""

from __future__ import annotations

import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def paper():
    from drake_osprey.scenario import paper_scenario

    return paper_scenario()


@pytest.fixture(scope="session")
def paper_result(paper):
    from drake_osprey.loop.simulate import simulate

    return simulate(paper)


@pytest.fixture(autouse=True)
def _fresh_engine_checks():
    """Every test starts with no structure cross-checked (engine.study checks each
    structure once per process)."""
    from drake_osprey.engine.study import forget_checks

    forget_checks()
