"""The model dataclasses: normalisation, agent sets, and the checks of ``check()``."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from cpsat import (
    AfterOneOf,
    Agent,
    AgentOption,
    Choice,
    Forbidden,
    Guard,
    GuardWeights,
    ModelError,
    Operation,
    OrderLiteral,
    Precedence,
    Resource,
    SchedulingModel,
    Span,
    SumOfEnds,
)

HUMAN = AgentOption("human", 2.0)

BASE = SchedulingModel(
    agents=(Agent("ann", "human"), Agent("bob", "human"), Agent("ur5", "robot")),
    operations=(
        Operation("a", "transfer", (AgentOption("robot", 1.0),), zones=("spot",)),
        Operation("b", "snap", (HUMAN,), zones=("spot",), guard=(Guard.pick("where", "left"),)),
        Operation("c", "snap", (HUMAN,)),
    ),
    choices=(Choice("where", ("left", "right")),),
    precedences=(Precedence("a", "b"),),
    after_one_of=(AfterOneOf("c", ("a", "b")),),
    zones=("spot",),
    resources=(Resource("left"),),
    spans=(Span("s", ("a",), ("b",), ("left",)),),
    orders=(OrderLiteral("a<c", "a", "c"),),
    forbidden=(Forbidden((Guard.order("a<c"), Guard.pick("where", "right"))),),
)


def test_the_base_model_is_valid() -> None:
    BASE.check()


def test_lists_are_stored_as_tuples_so_models_hash() -> None:
    op = Operation("x", "k", [AgentOption(["ann", "ur5"], 1.0)], zones=["spot"])
    assert op.options == (AgentOption(("ann", "ur5"), 1.0),)
    assert op.zones == ("spot",)
    assert hash(op) == hash(Operation("x", "k", (AgentOption(("ann", "ur5"), 1.0),), ("spot",)))


def test_an_agent_option_may_name_one_agent_or_kind_as_a_string() -> None:
    assert AgentOption("human", 1.0).agents == ("human",)


def test_guards_print_and_negate() -> None:
    guard = Guard.pick("where", "left")
    assert str(guard) == "where=left"
    assert str(~guard) == "not where=left"
    assert ~~guard == guard
    assert str(Guard.order("a<c")) == "a<c"


@pytest.mark.parametrize(
    ("entries", "expected"),
    [
        (("ur5",), (("ur5",),)),
        (("human",), (("ann",), ("bob",))),
        (("robot", "human"), (("ann", "ur5"), ("bob", "ur5"))),
        (("human", "human"), (("ann", "bob"),)),  # a pair, counted once
        (("ann", "human"), (("ann", "bob"),)),  # ann cannot be both
        (("robot", "robot"), ()),  # there is one robot
    ],
)
def test_agent_sets_expand_kinds_without_using_an_agent_twice(
    entries: tuple[str, ...], expected: tuple[tuple[str, ...], ...]
) -> None:
    assert BASE.agent_sets(AgentOption(entries, 1.0)) == expected


def test_operation_lookup_names_the_missing_id() -> None:
    assert BASE.operation("b").kind == "snap"
    with pytest.raises(KeyError, match="nope"):
        BASE.operation("nope")


def _op(op_id: str, **changes: object) -> Operation:
    """A copy of one base operation with some fields changed."""
    return replace(BASE.operation(op_id), **changes)


def _with_op(op: Operation) -> SchedulingModel:
    """The base model with one operation replaced."""
    return replace(BASE, operations=tuple(op if o.id == op.id else o for o in BASE.operations))


BAD_MODELS = [
    ("duplicate agent", replace(BASE, agents=(*BASE.agents, Agent("ann", "robot"))), "twice"),
    ("agent named as a kind", replace(BASE, agents=(*BASE.agents, Agent("robot", "x"))), "kind"),
    ("empty kind", replace(BASE, agents=(Agent("ann", ""),)), "kind must be"),
    ("choice without option", replace(BASE, choices=(Choice("where", ()),)), "no option"),
    ("duplicate option", replace(BASE, choices=(Choice("where", ("l", "l")),)), "twice"),
    ("duplicate operation", replace(BASE, operations=(*BASE.operations, _op("a"))), "twice"),
    ("no agent option", _with_op(_op("c", options=())), "no agent option"),
    ("unknown agent", _with_op(_op("c", options=(AgentOption("eve", 1),))), "'eve'"),
    ("empty agent option", _with_op(_op("c", options=(AgentOption((), 1),))), "names no"),
    ("too few agents", _with_op(_op("c", options=(AgentOption(("robot",) * 2, 1),))), "more"),
    ("negative seconds", _with_op(_op("c", options=(AgentOption("human", -1),))), "seconds"),
    ("infinite seconds", _with_op(_op("c", options=(AgentOption("human", math.inf),))), "finite"),
    ("unknown zone", _with_op(_op("c", zones=("moon",))), "zone 'moon'"),
    ("unknown choice", _with_op(_op("c", guard=(Guard.pick("how", "x"),))), "unknown choice"),
    ("unknown option", _with_op(_op("c", guard=(Guard.pick("where", "up"),))), "no option 'up'"),
    ("unknown order", _with_op(_op("c", guard=(Guard.order("x<y"),))), "unknown order"),
    ("precedence to nowhere", replace(BASE, precedences=(Precedence("a", "z"),)), "'z'"),
    ("self precedence", replace(BASE, precedences=(Precedence("a", "a"),)), "itself"),
    ("negative lag", replace(BASE, precedences=(Precedence("a", "b", lag=-1),)), "seconds"),
    ("after nothing", replace(BASE, after_one_of=(AfterOneOf("c", ()),)), "no candidate"),
    ("after itself", replace(BASE, after_one_of=(AfterOneOf("c", ("c",)),)), "itself"),
    ("zero capacity", replace(BASE, resources=(Resource("left", 0),)), "capacity"),
    ("span without end", replace(BASE, spans=(Span("s", ("a",), (), ("left",)),)), "end_ops"),
    ("span on nothing", replace(BASE, spans=(Span("s", ("a",), ("b",), ()),)), "no resource"),
    ("unknown resource", replace(BASE, spans=(Span("s", ("a",), ("b",), ("r",)),)), "'r'"),
    ("order on itself", replace(BASE, orders=(OrderLiteral("a<c", "a", "a"),)), "itself"),
    ("order named as choice", replace(BASE, orders=(OrderLiteral("where", "a", "c"),)), "choice"),
    ("empty forbidden", replace(BASE, forbidden=(Forbidden(()),)), "no guard"),
    ("no objective", replace(BASE, objectives=()), "at least one"),
    ("sum of unknown ends", replace(BASE, objectives=(SumOfEnds(("q",)),)), "'q'"),
    (
        "fractional weight",
        replace(BASE, objectives=(GuardWeights(((Guard.pick("where", "left"), 0.5),)),)),
        "integer",
    ),
    ("negative known bound", replace(BASE, known_lower_bound=-1.0), "known_lower_bound"),
    (
        "horizon too long",
        _with_op(_op("c", options=(AgentOption("human", 2e7),))),
        "horizon",
    ),
]


@pytest.mark.parametrize(
    ("model", "message"),
    [(model, message) for _, model, message in BAD_MODELS],
    ids=[name for name, _, _ in BAD_MODELS],
)
def test_check_names_the_bad_item(model: SchedulingModel, message: str) -> None:
    with pytest.raises(ModelError, match=message):
        model.check()


def test_a_guard_holds_under_the_values_given():
    from cpsat.model import Guard

    pick, order = Guard.pick("spot", "left"), Guard.order("a<b")
    choices, orders = {"spot": "left"}, {"a<b": False}
    assert pick.holds(choices, orders) and not (~pick).holds(choices, orders)
    assert not pick.holds({"spot": "right"}, orders)
    assert not order.holds(choices, orders) and (~order).holds(choices, orders)
    assert order.holds(choices, {"a<b": True})


def test_an_unset_literal_is_false_and_is_set_says_so():
    from cpsat.model import Guard

    pick, order = Guard.pick("spot", "left"), Guard.order("a<b")
    assert not pick.holds({}, {}) and (~pick).holds({}, {})
    assert not order.holds({}, {}) and (~order).holds({}, {})
    assert not pick.is_set({}, {"spot": True}) and pick.is_set({"spot": "x"}, {})
    assert not order.is_set({"a<b": "x"}, {}) and order.is_set({}, {"a<b": False})
