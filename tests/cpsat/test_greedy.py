"""The greedy scheme (cpsat.greedy): valid schedules of decided models, or None."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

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
    SolveParams,
    SolveStatus,
    Span,
    solve,
    validate,
)
from cpsat.bounds import lower_bound_ticks
from cpsat.greedy import greedy_schedule, improve_priorities
from cpsat.params import deadline_in
from cpsat.time import to_seconds
from tests.cpsat.test_properties import models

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


def test_deadline() -> None:
    """A deadline must be a moment; one far ahead does not change the result, and one
    already past stops the search at once, with what it has (here nothing)."""
    model = _model()
    with pytest.raises(ParameterError, match="deadline"):
        solve(model, SolveParams(deadline=math.inf))
    plain = solve(model, SolveParams()).to_dict(timing=False)
    assert solve(model, SolveParams(deadline=deadline_in(600))).to_dict(timing=False) == plain
    late = solve(model, SolveParams(deadline=deadline_in(-1.0)))
    assert late.status is SolveStatus.TIMEOUT and plain["status"] == "optimal"


def sliver_model() -> SchedulingModel:
    """A move the human's work in threes cannot fill: the object work ``a``, then the
    robot's ten-second move ``m`` and the human's hold ``h`` right after it, then ``b``;
    four three-second builds at a spot, free to go anywhere."""
    ops = [
        Operation("a", "snap", (AgentOption("human", 4.0),), ("object",)),
        Operation("m", "move", (AgentOption("robot", 10.0),), ("object",)),
        Operation("h", "hold", (AgentOption("human", 4.0),), ("object",)),
        Operation("b", "snap", (AgentOption("human", 5.0),), ("object",)),
    ]
    ops += [Operation(f"f{i}", "snap", (AgentOption("human", 3.0),), ("spot",)) for i in range(4)]
    return SchedulingModel(
        agents=AGENTS,
        operations=tuple(ops),
        precedences=(
            Precedence("a", "m"),
            Precedence("m", "h", max_lag=0.0),
            Precedence("h", "b"),
        ),
        zones=("object", "spot"),
    )


def test_improve_priorities_closes_the_sliver_before_a_hold() -> None:
    """The scheme in this order places the move at once, so three builds fill nine of
    its ten seconds and the human idles one second before the hold: 26 s. Placing the
    fourth build first delays the move by two seconds and the human never idles: 25 s,
    the human's load, so optimal."""
    model = sliver_model()
    rank = {op: k for k, op in enumerate(["a", "m", "h", "b", "f0", "f1", "f2", "f3"])}
    start = greedy_schedule(model, {}, {}, rank.__getitem__)
    assert start is not None and not validate(model, start)
    assert start.makespan == 26.0
    better = improve_priorities(model, {}, {}, start, tries=50, seed=0)
    assert not validate(model, better)
    assert better.makespan == 25.0 == to_seconds(lower_bound_ticks(model))
    assert improve_priorities(model, {}, {}, start, tries=50, seed=0) == better  # reproducible
    assert improve_priorities(model, {}, {}, start, tries=0, seed=0) is start


@settings(suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(models(), st.integers(0, 3))
def test_improve_priorities_is_valid_and_never_longer(model: SchedulingModel, seed: int) -> None:
    """On generated models: the result is the start or a valid schedule no longer. The
    scheme leaves false order literals and forbidden combinations to its caller, so
    every order literal is true here (kept as a precedence) and the combinations go."""
    model = replace(model, forbidden=())
    choices = {c.name: c.options[0] for c in model.choices}
    orders = {o.name: True for o in model.orders}
    start = greedy_schedule(model, choices, orders, priority=lambda op: (op,))
    assume(start is not None and not validate(model, start))
    assert start is not None and start.makespan is not None
    better = improve_priorities(model, choices, orders, start, tries=20, seed=seed)
    assert better.makespan is not None and better.makespan <= start.makespan
    assert not validate(model, better)
