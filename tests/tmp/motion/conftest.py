"""Fixtures of the motion tests: the default workcell and one simulation per module."""

from __future__ import annotations

import pytest

from tmp.motion.cell import Workcell, load_workcell
from tmp.motion.sim import Simulation


@pytest.fixture(scope="session")
def cell() -> Workcell:
    return load_workcell()


@pytest.fixture(scope="module")
def sim(cell: Workcell):
    with Simulation(cell) as s:
        yield s
