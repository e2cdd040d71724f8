"""Precedences with a max lag: the solver keeps them and the validator checks them."""

from __future__ import annotations

from dataclasses import replace

import pytest

from cpsat import (
    Agent,
    AgentOption,
    ModelError,
    Operation,
    Precedence,
    SchedulingModel,
    solve,
    validate,
)


def _model(max_lag: float | None) -> SchedulingModel:
    # The robot would rather do b between a and c; a max lag of 0 forbids that.
    return SchedulingModel(
        agents=(Agent("r", "robot"), Agent("h", "human")),
        operations=(
            Operation("a", "move", (AgentOption("robot", 2.0),)),
            Operation("b", "transfer", (AgentOption("robot", 3.0),)),
            Operation("c", "hold", (AgentOption(("robot", "human"), 1.0),)),
            Operation("d", "snap", (AgentOption("human", 4.0),)),
        ),
        precedences=(
            Precedence("a", "c", max_lag=max_lag),
            Precedence("d", "c"),
        ),
    )


def test_max_lag_is_kept() -> None:
    free = solve(_model(None))
    tight = solve(_model(0.0))
    assert not validate(_model(None), free) and not validate(_model(0.0), tight)
    a, c = tight.operation("a"), tight.operation("c")
    assert c.start == a.end
    assert tight.makespan >= free.makespan


def test_validator_flags_a_broken_max_lag() -> None:
    loose = solve(_model(None))
    a, c = loose.operation("a"), loose.operation("c")
    if c.start == a.end:  # make sure the schedule breaks the tight model
        loose = replace(
            loose,
            operations=tuple(
                replace(op, start=op.start + 1, end=op.end + 1) if op.id == "c" else op
                for op in loose.operations
            ),
        )
    assert any("more than 0 s after" in v for v in validate(_model(0.0), loose))


def test_max_lag_below_lag_is_a_model_error() -> None:
    model = replace(_model(None), precedences=(Precedence("a", "c", lag=2.0, max_lag=1.0),))
    with pytest.raises(ModelError, match="max_lag"):
        model.check()
