"""Orders re-timed: cpsat.retime, cpsat.deferred and the deferral sweep of
cpsat.improve_windows."""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import cpsat.lns
from cpsat import (
    Agent,
    AgentOption,
    Makespan,
    Operation,
    ParameterError,
    Precedence,
    Schedule,
    SchedulingModel,
    SolveParams,
    SolveStatus,
    deferred,
    improve_windows,
    retime,
    solve,
    validate,
)
from cpsat.greedy import greedy_schedule
from tests.cpsat.test_properties import models


def _split_build() -> tuple[SchedulingModel, Schedule]:
    """A build ``x`` → ``y`` → ``z`` → ``w`` (3 s each, at a spot) of which ``y``, ``z``
    and ``w`` fill the robot's 10-s move ``m`` that comes after the human's object work
    ``a``; the hold ``h`` right after the move, then ``b``. Its greedy schedule in the
    order x, a, m, h, b, y, z, w does ``x`` first, so the three builds left fill nine
    seconds of the move and the human idles one second before the hold: 26 s."""
    human, robot = Agent("ann", "human"), Agent("ur5e", "robot")

    def op(name: str, kind: str, who: str, seconds: float, zone: str) -> Operation:
        return Operation(name, kind, (AgentOption(who, seconds),), (zone,))

    model = SchedulingModel(
        agents=(human, robot),
        operations=(
            op("x", "snap", "ann", 3.0, "spot"),
            op("y", "position", "ann", 3.0, "spot"),
            op("z", "fasten", "ann", 3.0, "spot"),
            op("w", "fasten", "ann", 3.0, "spot"),
            op("a", "snap", "ann", 4.0, "object"),
            op("m", "move", "ur5e", 10.0, "object"),
            op("h", "hold", "ann", 4.0, "object"),
            op("b", "snap", "ann", 5.0, "object"),
        ),
        precedences=(
            Precedence("x", "y"),
            Precedence("y", "z"),
            Precedence("z", "w"),
            Precedence("a", "m"),
            Precedence("m", "h", max_lag=0.0),
            Precedence("h", "b"),
        ),
        zones=("object", "spot"),
    )
    rank = {o: k for k, o in enumerate("xamhbyzw")}
    start = greedy_schedule(model, {}, {}, rank.__getitem__)
    assert start is not None and not validate(model, start)
    assert start.makespan == 26.0 and start.operation("x").end == start.operation("a").start
    return model, start


def _order(s: Schedule, agent: str) -> list[str]:
    return [
        o.id
        for o in sorted(s.operations, key=lambda o: (o.start, o.end, o.id))
        if agent in o.agents
    ]


def test_a_deferral_closes_the_sliver() -> None:
    """Deferring the snap ``x`` to just before ``y`` makes the build one run of 12 s: the
    move starts two seconds into it and the hold follows at once: 25 s, the human's
    load, so optimal."""
    model, start = _split_build()
    order = deferred(model, start, "ann", "snap", 26.0, 1)
    assert order == ["a", "x", "y", "z", "w", "h", "b"]
    better = retime(model, start, {"ann": order}, SolveParams(effort=5))
    assert not validate(model, better)
    assert better.makespan == 25.0 and better.status is SolveStatus.OPTIMAL
    assert _order(better, "ann") == order
    # In its own order the schedule is already as short as it can be.
    same = retime(model, start, {}, SolveParams(effort=5))
    assert same.makespan == 26.0 and same.status is SolveStatus.FEASIBLE
    assert same.lower_bound == 25.0
    # Nothing of the kind before 0 s, and only one snap to defer.
    assert deferred(model, start, "ann", "snap", 0.0, 1) is None
    assert deferred(model, start, "ann", "snap", 26.0, 2) is None


def test_retime_rejects_sequences_that_are_not_the_agents_operations() -> None:
    model, start = _split_build()
    with pytest.raises(ParameterError, match="'nobody'"):
        retime(model, start, {"nobody": []})
    with pytest.raises(ParameterError, match="'ann'.*7 operations"):
        retime(model, start, {"ann": ["x", "y"]})
    with pytest.raises(ParameterError, match="'ann'"):
        retime(model, start, {"ann": [*"xyzwahh"]})


def test_an_order_with_no_schedule_keeps_the_schedule() -> None:
    """``b`` before the hold it must follow: no schedule, so the schedule as it was."""
    model, start = _split_build()
    order = ["x", "a", "y", "z", "w", "b", "h"]
    kept = retime(model, start, {"ann": order}, SolveParams(effort=5))
    assert kept.operations == start.operations and kept.makespan == 26.0


def test_improve_windows_defers_when_no_window_helps(monkeypatch: pytest.MonkeyPatch) -> None:
    """With windows that never gain (stubbed to hand the schedule back), the sweep of
    deferrals after them finds the 25-s schedule."""
    model, start = _split_build()

    def no_gain(model: SchedulingModel, schedule: Schedule, *_: object, **__: object) -> Schedule:
        return schedule

    monkeypatch.setattr(cpsat.lns, "reschedule_window", no_gain)
    found = improve_windows(model, start)
    assert found.schedule.makespan == 25.0 and found.schedule.status is SolveStatus.OPTIMAL
    assert found.improved == 1 and not validate(model, found.schedule)
    again = improve_windows(model, start)  # reproducible
    assert again.schedule.operations == found.schedule.operations


@settings(suppress_health_check=[HealthCheck.too_slow], deadline=None)
@given(models(), st.data())
def test_retimed_orders_are_valid_followed_and_never_longer(
    model: SchedulingModel, data: st.DataObject
) -> None:
    """Any agent's order, its own or a deferral of one kind before a random time: the
    result validates, is never longer, keeps the choices and every operation's agents,
    and, when shorter, does each agent's operations in the orders asked for."""
    model = replace(model, objectives=(Makespan(),))
    s = solve(model, SolveParams(effort=2), explain=False)
    assume(s.status.has_solution and s.operations)
    agent = data.draw(st.sampled_from(sorted({a for o in s.operations for a in o.agents})))
    kind = data.draw(st.sampled_from(sorted({o.kind for o in model.operations})))
    end = data.draw(st.floats(0, s.makespan or 0.0))
    order = deferred(model, s, agent, kind, end, data.draw(st.integers(1, 3)))
    asked = {agent: order if order is not None else _order(s, agent)}
    new = retime(model, s, asked, SolveParams(effort=2))
    assert not validate(model, new)
    assert new.makespan is not None and s.makespan is not None
    assert new.makespan <= s.makespan + 1e-9
    assert new.choices == s.choices
    assert {o.id: o.agents for o in new.operations} == {o.id: o.agents for o in s.operations}
    # Zero-length operations may share a start with their neighbours.
    if new.makespan < s.makespan - 1e-9 and all(o.end > o.start for o in new.operations):
        assert _order(new, agent) == asked[agent]
