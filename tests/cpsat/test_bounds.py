"""Static lower bounds: what every schedule must take, whatever the choices."""

from __future__ import annotations

import pytest

from cpsat import Agent, AgentOption, Choice, Guard, Operation, Precedence, SchedulingModel
from cpsat.bounds import (
    agent_load_bound,
    chain_bound,
    kind_load_bound,
    known_bound,
    lower_bound_ticks,
)

ANN, BOB, UR5 = Agent("ann", "human"), Agent("bob", "human"), Agent("ur5", "robot")


def op(op_id: str, *options: tuple[str | tuple[str, ...], float], **fields: object) -> Operation:
    return Operation(op_id, "k", tuple(AgentOption(who, s) for who, s in options), **fields)


def test_an_agent_carries_what_every_option_gives_it() -> None:
    model = SchedulingModel(
        (ANN, BOB, UR5),
        (
            op("a", ("ann", 2)),
            op("b", (("ann", "ur5"), 3)),  # joint: ann takes part whatever happens
            op("c", ("ann", 4), ("bob", 1)),  # ann only in one option: not certain
        ),
    )
    assert agent_load_bound(model) == 500  # ann: 2 s + 3 s, in ticks


def test_a_kind_shares_its_least_work_among_its_agents() -> None:
    model = SchedulingModel(
        (ANN, BOB, UR5),
        (
            op("a", ("human", 3)),
            op("b", ("human", 4), ("robot", 9)),  # may go to the robot: no human work certain
            op("c", (("human", "human"), 2)),  # two humans at once: 4 s of human work
        ),
    )
    assert kind_load_bound(model) == 350  # (3 s + 4 s) over two humans


def test_the_longest_chain_counts_lags_and_shortest_options() -> None:
    model = SchedulingModel(
        (ANN, UR5),
        (op("a", ("ann", 2), ("ur5", 1)), op("b", ("ann", 3)), op("c", ("ur5", 1))),
        precedences=(Precedence("a", "b", lag=0.5), Precedence("a", "c")),
    )
    assert chain_bound(model) == 450  # a at its shortest (1 s), lag 0.5 s, then b (3 s)


def test_guarded_work_is_not_certain() -> None:
    guard = (Guard.pick("c", "x"),)
    model = SchedulingModel(
        (ANN,),
        (op("a", ("ann", 2)), op("b", ("ann", 5), guard=guard)),
        choices=(Choice("c", ("x", "y")),),
        precedences=(Precedence("a", "b"),),
    )
    assert lower_bound_ticks(model) == 200


def test_a_precedence_cycle_gives_no_chain_bound() -> None:
    model = SchedulingModel(
        (ANN, BOB),
        (op("a", ("ann", 1)), op("b", ("bob", 1))),
        precedences=(Precedence("a", "b"), Precedence("b", "a")),
    )
    assert chain_bound(model) == 0


@pytest.mark.parametrize(("seconds", "ticks"), [(0, 0), (2.5, 250), (2.505, 250), (1.1, 110)])
def test_a_known_bound_is_rounded_down_to_a_tick(seconds: float, ticks: int) -> None:
    model = SchedulingModel((ANN,), (), known_lower_bound=seconds)
    assert known_bound(model) == ticks
