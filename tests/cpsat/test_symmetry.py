"""Symmetry checks and start orders: a renaming is accepted only when the model maps
onto itself, and breaking a real symmetry keeps the optimum. And the IdleBefore objective
that the ramp-up bound uses."""

from __future__ import annotations

import itertools
from dataclasses import replace

import pytest
from hypothesis import given
from hypothesis import strategies as st

from cpsat import (
    Agent,
    AgentOption,
    IdleBefore,
    ModelError,
    Operation,
    Precedence,
    SchedulingModel,
    SolveParams,
    SolveStatus,
    StartOrder,
    is_symmetry,
    solve,
    validate,
)


def _jobs(durations: list[tuple[float, float]]) -> SchedulingModel:
    """A two-machine flow shop: job i is a robot operation then a human one."""
    ops, prec = [], []
    for i, (a, b) in enumerate(durations):
        ops.append(Operation(f"r{i}", "transfer", (AgentOption("robot", a),), zones=(f"z{i}",)))
        ops.append(Operation(f"h{i}", "snap", (AgentOption("human", b),), zones=(f"z{i}",)))
        prec.append(Precedence(f"r{i}", f"h{i}"))
    return SchedulingModel(
        agents=(Agent("ann", "human"), Agent("ur5", "robot")),
        operations=tuple(ops),
        precedences=tuple(prec),
        zones=tuple(f"z{i}" for i in range(len(durations))),
    )


def _swap(i: int, j: int):
    names = {}
    for prefix in ("r", "h", "z"):
        names[f"{prefix}{i}"], names[f"{prefix}{j}"] = f"{prefix}{j}", f"{prefix}{i}"
    return lambda text: names.get(text, text)


def test_swapping_equal_jobs_is_a_symmetry() -> None:
    model = _jobs([(2, 3), (2, 3), (1, 5)])
    assert is_symmetry(model, _swap(0, 1))
    assert not is_symmetry(model, _swap(0, 2))  # other durations
    # Swapping the robot halves alone breaks the precedences r0 -> h0, r1 -> h1.
    assert not is_symmetry(model, lambda t: {"r0": "r1", "r1": "r0"}.get(t, t))


def test_a_symmetry_must_keep_precedences() -> None:
    model = _jobs([(2, 3), (2, 3)])
    chained = replace(model, precedences=(*model.precedences, Precedence("h0", "r1")))
    assert is_symmetry(model, _swap(0, 1))
    assert not is_symmetry(chained, _swap(0, 1))


def test_start_order_is_checked_and_enforced() -> None:
    model = _jobs([(2, 3), (2, 3)])
    with pytest.raises(ModelError):
        replace(model, start_orders=(StartOrder("r0", "nope"),)).check()
    forced = replace(model, start_orders=(StartOrder("r1", "r0"),))
    s = solve(forced, SolveParams(effort=5))
    assert s.status is SolveStatus.OPTIMAL
    assert validate(forced, s) == []
    start = {op.id: op.start for op in s.operations}
    assert start["r0"] >= start["r1"]
    # The validator sees a broken start order.
    broken = replace(model, start_orders=(StartOrder("r0", "r1"),))
    if start["r1"] < start["r0"]:
        assert any("starts no earlier" in v or "before" in v for v in validate(broken, s))


@given(st.lists(st.tuples(st.integers(1, 4), st.integers(1, 4)), min_size=2, max_size=5))
def test_breaking_symmetries_keeps_the_optimum(pairs: list[tuple[int, int]]) -> None:
    """Order the robot starts of every pair of identical jobs: the optimum stays."""
    model = _jobs([(float(a), float(b)) for a, b in pairs])
    orders = []
    for i, j in itertools.combinations(range(len(pairs)), 2):
        if pairs[i] == pairs[j] and is_symmetry(model, _swap(i, j)):
            orders.append(StartOrder(f"r{i}", f"r{j}"))
    plain = solve(model, SolveParams(effort=5))
    broken = replace(model, start_orders=tuple(orders))
    s = solve(broken, SolveParams(effort=5))
    assert plain.status is s.status is SolveStatus.OPTIMAL
    assert s.makespan == plain.makespan
    assert validate(broken, s) == []


def test_idle_before_is_the_idle_time_before_that_much_work_is_done() -> None:
    """Job 0: robot 2 s then human 3 s; job 1: robot 1 s then human 5 s. With job 1
    first the human starts at 1 s and never idles again: 1 s of idle before 2, 3 or
    8 s of work, and none before 0 s. The earliest time by which 2 s are done is 5 s
    (job 0 first, idle 2 s), and 5 - 2 = 3 s would overstate the idle that every
    schedule has: the objective is the idle itself."""
    model = _jobs([(2, 3), (1, 5)])
    for seconds, expected in ((0, 0.0), (2, 1.0), (3, 1.0), (8, 1.0)):
        s = solve(replace(model, objectives=(IdleBefore("ann", seconds),)), SolveParams(effort=5))
        assert s.status is SolveStatus.OPTIMAL
        assert s.objectives[0].value == s.objectives[0].bound == expected
    with pytest.raises(ModelError, match="no agent named"):
        replace(model, objectives=(IdleBefore("human", 1),)).check()
