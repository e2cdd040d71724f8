"""Time windows re-solved: cpsat.reschedule_window and cpsat.improve_windows."""

from __future__ import annotations

from dataclasses import replace

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from cpsat import (
    AgentOption,
    Makespan,
    Operation,
    Schedule,
    SchedulingModel,
    SolveParams,
    SolveStatus,
    improve_windows,
    reschedule_window,
    solve,
    validate,
)
from cpsat.greedy import greedy_schedule
from tests.cpsat.test_greedy import sliver_model
from tests.cpsat.test_properties import models


def _slivered() -> tuple[SchedulingModel, Schedule]:
    """The sliver model (tests/cpsat/test_greedy.py) with a fifth build, and its greedy
    schedule: the object work ``a`` until 4 s, the move from 4 s with three builds in
    it, so the human idles one second before the hold (13 to 14 s), then the hold, the
    last snap and the two other builds: 29 s."""
    base = sliver_model()
    model = replace(
        base,
        operations=(
            *base.operations,
            Operation("f4", "snap", (AgentOption("human", 3.0),), ("spot",)),
        ),
    )
    ranks = ["a", "m", "h", "b", "f0", "f1", "f2", "f3", "f4"]
    rank = {op: k for k, op in enumerate(ranks)}
    start = greedy_schedule(model, {}, {}, rank.__getitem__)
    assert start is not None and start.makespan == 29.0 and not validate(model, start)
    assert start.operation("f3").start == 23.0
    return model, start


def test_a_window_closes_the_gap_and_pulls_the_rest_in() -> None:
    """Freeing what starts in [4, 24) (the move, the hold, the snap and four builds)
    lets four builds fill the move; the fifth build, after the window, comes one second
    earlier: 28 s, the human's load, so optimal."""
    model, start = _slivered()
    better = reschedule_window(model, start, 4.0, 24.0, SolveParams(effort=5))
    assert not validate(model, better)
    assert better.makespan == 28.0 and better.status is SolveStatus.OPTIMAL
    assert better.operation("a") == start.operation("a")  # before the window: kept
    assert better.operation("f4").start - start.operation("f4").start == -1.0


def test_a_window_without_the_gap_changes_nothing() -> None:
    model, start = _slivered()
    same = reschedule_window(model, start, 0.0, 4.0, SolveParams(effort=5))
    assert same.makespan == 29.0 and same.status is SolveStatus.FEASIBLE
    assert same.lower_bound == 28.0  # the model's bound, not the window's


def test_improve_windows_reaches_the_bound_and_is_reproducible() -> None:
    model, start = _slivered()
    found = improve_windows(model, start)
    assert found.schedule.makespan == 28.0 and found.schedule.status is SolveStatus.OPTIMAL
    assert found.improved >= 1 and not validate(model, found.schedule)
    again = improve_windows(model, start)  # reproducible
    assert (again.schedule.operations, again.windows) == (found.schedule.operations, found.windows)
    assert improve_windows(model, start, windows=0).schedule is start
    assert (
        improve_windows(model, start, SolveParams(effort=0.5)).windows == 0
    )  # under a window's least


@settings(suppress_health_check=[HealthCheck.too_slow], deadline=None)
@given(models(), st.floats(0, 6), st.floats(0.5, 6))
def test_reschedule_window_is_valid_keeps_the_past_and_never_longer(
    model: SchedulingModel, start: float, width: float
) -> None:
    model = replace(model, objectives=(Makespan(),))
    s = solve(model, SolveParams(effort=2), explain=False)
    assume(s.status.has_solution)
    new = reschedule_window(model, s, start, start + width, SolveParams(effort=2))
    assert not validate(model, new)
    assert new.makespan is not None and s.makespan is not None
    assert new.makespan <= s.makespan + 1e-9
    assert new.choices == s.choices
    for op in s.operations:
        if op.start < start:
            assert new.operation(op.id) == op
