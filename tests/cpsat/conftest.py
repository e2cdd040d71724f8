"""Fixtures of the cpsat tests: every schedule a test obtains is validated."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

from cpsat import DEFAULT_PARAMS, Schedule, SchedulingModel, SolveParams, solve, validate


@pytest.fixture
def solve_valid() -> Callable[..., Schedule]:
    """``solve`` that also asserts the independent validator accepts the result."""

    def run(
        model: SchedulingModel, params: SolveParams = DEFAULT_PARAMS, **options: Any
    ) -> Schedule:
        schedule = solve(model, params, **options)
        if schedule.status.has_solution:
            assert validate(model, schedule) == []
        return schedule

    return run
