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
