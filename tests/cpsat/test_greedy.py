"""The greedy scheme (cpsat.greedy): valid schedules of decided models, or None."""

from __future__ import annotations

import pytest

from cpsat import (
    AfterOneOf,
    Agent,
    AgentOption,
    Choice,
    Guard,
    Operation,
    OrderLiteral,
    ParameterError,
    Precedence,
    Resource,
    SchedulingModel,
    Span,
    solve,
    validate,
)
from cpsat.greedy import greedy_schedule

AGENTS = (Agent("r", "robot"), Agent("h", "human"))


def _model() -> SchedulingModel:
    """Two builds on a pool of one spot, each a transfer then a snap, then a move that
    the robot must hold at once; a guarded operation and an order literal."""
    ops = []
    precs = []
    spans = []
    for e in ("x", "y"):
        ops += [
            Operation(f"t{e}", "transfer", (AgentOption("robot", 2.0),), (f"z{e}",)),
            Operation(f"s{e}", "snap", (AgentOption("human", 3.0),), (f"z{e}",)),
            Operation(f"m{e}", "move", (AgentOption("robot", 1.0),), ("object",)),
            Operation(f"h{e}", "hold", (AgentOption(("robot", "human"), 1.5),), ("object",)),
        ]
        precs += [
            Precedence(f"t{e}", f"s{e}"),
            Precedence(f"s{e}", f"m{e}"),
            Precedence(f"m{e}", f"h{e}", max_lag=0.0),
        ]
        spans.append(Span(f"spot:{e}", (f"t{e}",), (f"m{e}",), ("spots",)))
    ops.append(
        Operation("extra", "snap", (AgentOption("human", 1.0),), guard=(Guard.pick("c", "on"),))
    )
    return SchedulingModel(
        agents=AGENTS,
        operations=tuple(ops),
        choices=(Choice("c", ("on", "off")),),
        precedences=tuple(precs),
        after_one_of=(AfterOneOf("my", ("hx",)),),
        zones=("zx", "zy", "object"),
        resources=(Resource("spots", 1),),
        spans=tuple(spans),
        orders=(OrderLiteral("hx<my", "hx", "my"),),
    )


def test_greedy_is_valid() -> None:
    model = _model()
    s = greedy_schedule(model, {"c": "off"}, {"hx<my": True}, priority=lambda op: (op,))
    assert s is not None and not validate(model, s)
    assert "extra" not in {op.id for op in s.operations}
    # One spot: y's transfer waits until x has moved; each hold right after its move.
    assert s.operation("ty").start >= s.operation("mx").end
    for e in ("x", "y"):
        assert s.operation(f"h{e}").start == s.operation(f"m{e}").end
    assert s.makespan >= solve(model).makespan


def test_greedy_stuck() -> None:
    """An after-one-of rule whose candidates are all absent: no schedule."""
    model = SchedulingModel(
        agents=AGENTS,
        operations=(
            Operation("a", "snap", (AgentOption("human", 1.0),), guard=(Guard.order("b<c"),)),
            Operation("b", "snap", (AgentOption("human", 1.0),)),
            Operation("c", "snap", (AgentOption("human", 1.0),)),
        ),
        after_one_of=(AfterOneOf("c", ("a",)),),
        orders=(OrderLiteral("b<c", "b", "c"),),
    )
    assert greedy_schedule(model, {}, {"b<c": False}, priority=lambda op: (op,)) is None


def test_wall_limit() -> None:
    model = _model()
    with pytest.raises(ParameterError, match="wall_limit"):
        solve(model, wall_limit=0)
    assert solve(model, wall_limit=5).status.has_solution
