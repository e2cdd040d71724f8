"""The generic API on classic job shops with proven optima."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from cpsat import Schedule, SchedulingModel, SolveStatus
from cpsat.jobshop import FT06_OPTIMUM, LA01_OPTIMUM, ft06, jobshop, la01


@pytest.mark.parametrize(
    ("instance", "optimum"), [(ft06, FT06_OPTIMUM), (la01, LA01_OPTIMUM)], ids=["ft06", "la01"]
)
def test_known_optima_are_found_and_proven(
    solve_valid: Callable[..., Schedule], instance: Callable[[], SchedulingModel], optimum: int
) -> None:
    schedule = solve_valid(instance())
    assert schedule.status is SolveStatus.OPTIMAL
    assert schedule.makespan == optimum
    assert schedule.lower_bound == optimum
    assert schedule.gap == 0


def test_a_job_shop_has_one_agent_per_machine_and_a_chain_per_job() -> None:
    model = jobshop([[(0, 3), (1, 2)], [(1, 4), (0, 1)]])
    assert [a.name for a in model.agents] == ["m0", "m1"]
    assert [(p.before, p.after) for p in model.precedences] == [("j0.0", "j0.1"), ("j1.0", "j1.1")]
    assert model.operation("j1.0").options[0].agents == ("m1",)


def test_steps_of_a_job_run_in_order_on_their_machines(
    solve_valid: Callable[..., Schedule],
) -> None:
    schedule = solve_valid(jobshop([[(0, 3), (1, 2)], [(0, 2), (1, 4)]]))
    # Job 1 first on m0 (2 s) lets its long step on m1 start early: 8, against 9 the other way.
    assert schedule.makespan == 8
    assert schedule.operation("j0.1").start >= schedule.operation("j0.0").end
