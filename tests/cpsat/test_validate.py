"""The validator catches each kind of broken schedule.

A solved schedule is valid; each test breaks one thing in a copy of it and expects the
validator to name it. This is what makes the validator a trustworthy oracle for the
other tests: it is seen to fail.
"""

from __future__ import annotations

from dataclasses import replace

import pytest

from cpsat import (
    AfterOneOf,
    Agent,
    AgentOption,
    Choice,
    Forbidden,
    Guard,
    Operation,
    OrderLiteral,
    Precedence,
    Resource,
    Schedule,
    ScheduledOperation,
    ScheduledSpan,
    SchedulingModel,
    SolveStatus,
    Span,
    solve,
    validate,
)

RIGHT = Guard.pick("where", "right")

MODEL = SchedulingModel(
    agents=(Agent("ann", "human"), Agent("bob", "human"), Agent("ur5", "robot")),
    operations=(
        Operation("t", "transfer", (AgentOption("robot", 2),), zones=("spot",)),
        Operation("b", "snap", (AgentOption("human", 3),), zones=("spot",)),
        Operation("m", "move", (AgentOption("robot", 1),), zones=("spot", "object")),
        Operation("h", "hold", (AgentOption(("robot", "human"), 2),), zones=("object",)),
        Operation("x", "check", (AgentOption("ann", 1),), guard=(RIGHT,)),
        Operation("y", "check", (AgentOption("ann", 1),), guard=(~RIGHT,)),
        Operation("u", "tidy", (AgentOption("bob", 1),)),
        Operation("v", "tidy", (AgentOption("bob", 1),)),
    ),
    choices=(Choice("where", ("left", "right")), Choice("colour", ("red", "blue"))),
    precedences=(Precedence("t", "b"), Precedence("b", "m")),
    after_one_of=(AfterOneOf("h", ("m",)),),
    zones=("spot", "object"),
    resources=(Resource("left"), Resource("right")),
    spans=(
        Span("s", ("t",), ("m",), ("left", "right")),
        Span("w", ("u",), ("v",), ("left", "right")),
    ),
    orders=(OrderLiteral("u<v", "u", "v"),),
    forbidden=(
        Forbidden((~RIGHT,), reason="the left spot is broken"),
        Forbidden((Guard.pick("colour", "red"),), reason="no red"),
    ),
)


@pytest.fixture(scope="module")
def solved() -> Schedule:
    schedule = solve(MODEL)
    assert schedule.status is SolveStatus.OPTIMAL
    return schedule


def test_the_solved_schedule_is_valid(solved: Schedule) -> None:
    assert validate(MODEL, solved) == []


def _ops(schedule: Schedule, op_id: str, **changes: object) -> tuple[ScheduledOperation, ...]:
    """The schedule's operations with one of them changed."""
    return tuple(replace(o, **changes) if o.id == op_id else o for o in schedule.operations)


def _shift(schedule: Schedule, op_id: str, start: float) -> tuple[ScheduledOperation, ...]:
    """The schedule's operations with one moved to ``start``, keeping its length."""
    done = schedule.operation(op_id)
    return _ops(schedule, op_id, start=start, end=start + done.seconds)


def _spans(schedule: Schedule, span_id: str, **changes: object) -> tuple[ScheduledSpan, ...]:
    return tuple(replace(s, **changes) if s.id == span_id else s for s in schedule.spans)


BREAKS = {
    "no option": (lambda s: replace(s, choices=(("colour", "blue"),)), "'where' takes no option"),
    "unknown option": (
        lambda s: replace(s, choices=(("where", "up"), ("colour", "blue"))),
        "unknown option 'up'",
    ),
    "two options": (
        lambda s: replace(s, choices=(*s.choices, ("colour", "blue"))),
        "'colour' takes 2 options",
    ),
    "unknown choice": (
        lambda s: replace(s, choices=(*s.choices, ("size", "big"))),
        "'size' is not in the model",
    ),
    "missing order value": (lambda s: replace(s, orders=()), "'u<v' has no value"),
    "wrong order value": (
        lambda s: replace(s, orders=(("u<v", not dict(s.orders)["u<v"]),)),
        "order literal 'u<v' is",
    ),
    "missing operation": (
        lambda s: replace(s, operations=tuple(o for o in s.operations if o.id != "x")),
        "'x' is present but not scheduled",
    ),
    "operation twice": (
        lambda s: replace(s, operations=(*s.operations, s.operation("x"))),
        "'x' is scheduled 2 times",
    ),
    "absent operation": (
        lambda s: replace(s, operations=(*s.operations, replace(s.operation("x"), id="y"))),
        "'y' is scheduled but its guard does not hold",
    ),
    "unknown operation": (
        lambda s: replace(s, operations=(*s.operations, replace(s.operation("x"), id="z"))),
        "'z' is not in the model",
    ),
    "wrong agent kind": (
        lambda s: replace(s, operations=_ops(s, "b", agents=("ur5",))),
        "'b': agents ['ur5'] do not fit",
    ),
    "agent missing from a joint operation": (
        lambda s: replace(s, operations=_ops(s, "h", agents=("ur5",))),
        "'h': agents ['ur5'] do not fit",
    ),
    "unknown option index": (
        lambda s: replace(s, operations=_ops(s, "b", option=3)),
        "no option 3",
    ),
    "too long": (
        lambda s: replace(s, operations=_ops(s, "u", end=s.operation("u").end + 0.01)),
        "'u' lasts",
    ),
    "too short": (
        lambda s: replace(s, operations=_ops(s, "u", end=s.operation("u").end - 0.01)),
        "'u' lasts",
    ),
    "negative start": (lambda s: replace(s, operations=_shift(s, "x", -1)), "starts before 0"),
    "agent overlap": (
        lambda s: replace(s, operations=_shift(s, "v", s.operation("u").start + 0.5)),
        "agent 'bob' does",
    ),
    "zone overlap": (
        lambda s: replace(s, operations=_shift(s, "b", s.operation("t").start + 1)),
        "zone 'spot'",
    ),
    "precedence": (
        lambda s: replace(s, operations=_shift(s, "m", s.operation("b").end - 0.5)),
        "precedence b -> m",
    ),
    "after one of": (
        lambda s: replace(s, operations=_shift(s, "h", s.operation("m").start)),
        "h after one of m",
    ),
    "loose span": (
        lambda s: replace(s, spans=_spans(s, "s", end=s.operation("m").end + 1)),
        "span 's' runs",
    ),
    "span on a foreign resource": (
        lambda s: replace(s, spans=_spans(s, "s", resource="moon")),
        "not one of its resources",
    ),
    "missing span": (
        lambda s: replace(s, spans=tuple(x for x in s.spans if x.id != "s")),
        "'s' is present but not reported",
    ),
    "forbidden": (lambda s: replace(s, choices=(("where", "right"), ("colour", "red"))), "no red"),
    "makespan": (lambda s: replace(s, makespan=s.makespan + 1), "makespan"),
}


@pytest.mark.parametrize(("name"), list(BREAKS))
def test_a_broken_schedule_is_caught(solved: Schedule, name: str) -> None:
    breaking, message = BREAKS[name]
    violations = validate(MODEL, breaking(solved))
    assert any(message in v for v in violations), violations


def test_a_resource_over_capacity_is_caught(solved: Schedule) -> None:
    # Put both spans on one resource at once.
    s, w = (next(x for x in solved.spans if x.id == i) for i in ("s", "w"))
    start = solved.operation("t").start
    broken = replace(
        solved,
        operations=_shift(replace(solved, operations=_shift(solved, "u", start)), "v", start + 1),
        spans=(
            replace(s, resource="left"),
            replace(w, resource="left", start=start, end=start + 2),
        ),
        orders=(("u<v", True),),
    )
    assert any("'left' holds 2 spans at once" in v for v in validate(MODEL, broken))


def test_a_schedule_without_a_solution_has_nothing_to_check(solved: Schedule) -> None:
    empty = replace(solved, status=SolveStatus.INFEASIBLE, operations=(), makespan=None)
    assert validate(MODEL, empty) == ["status infeasible: there is no schedule to check"]
