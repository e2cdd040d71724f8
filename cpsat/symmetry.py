"""Check that a renaming of a model's names is a symmetry of the model.

A caller that knows why its problem is symmetric (the furniture: an automorphism of
the design that keeps the recipe and the anchor) proposes a renaming of names; this
module checks, knowing nothing of where the names come from, that the renamed model
is the model itself: every operation, choice, precedence, zone, span, order literal,
forbidden combination and objective maps onto one of the same kind with the same
durations, agents and lags (an operation's options in order, each with its guard and
zones). Then every schedule renamed is a schedule with the same
makespan, and the caller may break the symmetry with :class:`cpsat.model.StartOrder`.
Labels and reasons are text for people and are not compared.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Hashable

from cpsat.model import GuardWeights, Makespan, SchedulingModel, SumOfEnds

Rename = Callable[[str], str]


def is_symmetry(model: SchedulingModel, rename: Rename) -> bool:
    """Whether renaming every name of ``model`` by ``rename`` gives ``model`` back.

    Examples
    --------
    >>> from cpsat.model import Agent, AgentOption, Operation, SchedulingModel
    >>> model = SchedulingModel(
    ...     agents=(Agent("ann", "human"),),
    ...     operations=(Operation("a", "snap", (AgentOption("human", 2.0),)),
    ...                 Operation("b", "snap", (AgentOption("human", 2.0),))),
    ... )
    >>> is_symmetry(model, {"a": "b", "b": "a"}.get)
    True
    """
    return maps_onto(model, rename, model)


def maps_onto(model: SchedulingModel, rename: Rename, other: SchedulingModel) -> bool:
    """Whether ``model`` with every name renamed by ``rename`` is ``other``.

    Then the two have the same schedules up to renaming, and the same optimum. (A
    ``rename`` that returns None keeps the name.)
    """

    def name(text: str) -> str:
        out = rename(text)
        return text if out is None else out

    if model.agents != other.agents or model.known_lower_bound != other.known_lower_bound:
        return False
    for form in _FORMS:
        if Counter(form(model, name)) != Counter(form(other, lambda t: t)):
            return False
    # Objectives are lexicographic: they must map in place.
    objectives = _objectives(other, lambda t: t)
    return objectives is not None and objectives == _objectives(model, name)


def _guards(guards, name: Rename) -> frozenset:
    return frozenset(
        (name(g.name), None if g.option is None else name(g.option), g.negated) for g in guards
    )


def _operations(model: SchedulingModel, name: Rename) -> list[Hashable]:
    """Each operation with its options in order: agents, duration, and the option's
    guard and zones renamed, so that a duration or zone that follows a choice must
    follow the renamed choice in the image."""
    return [
        (
            name(op.id),
            op.kind,
            tuple(
                (o.agents, o.seconds, _guards(o.guard, name), frozenset(map(name, o.zones)))
                for o in op.options
            ),
            frozenset(map(name, op.zones)),
            _guards(op.guard, name),
        )
        for op in model.operations
    ]


def _choices(model: SchedulingModel, name: Rename) -> list[Hashable]:
    return [(name(c.name), frozenset(map(name, c.options))) for c in model.choices]


def _precedences(model: SchedulingModel, name: Rename) -> list[Hashable]:
    out: list[Hashable] = [
        (name(p.before), name(p.after), _guards(p.guard, name), p.lag, p.max_lag)
        for p in model.precedences
    ]
    out += [
        ("after", name(r.op), frozenset(map(name, r.candidates)), _guards(r.guard, name), r.lag)
        for r in model.after_one_of
    ]
    out += [("start", name(o.first), name(o.then)) for o in model.start_orders]
    return out


def _resources(model: SchedulingModel, name: Rename) -> list[Hashable]:
    out: list[Hashable] = [("zone", name(z)) for z in model.zones]
    out += [("resource", name(r.name), r.capacity) for r in model.resources]
    out += [
        (
            name(s.id),
            frozenset(map(name, s.start_ops)),
            frozenset(map(name, s.end_ops)),
            frozenset(map(name, s.resources)),
            _guards(s.guard, name),
        )
        for s in model.spans
    ]
    return out


def _orders(model: SchedulingModel, name: Rename) -> list[Hashable]:
    out: list[Hashable] = [(name(o.name), name(o.before), name(o.after)) for o in model.orders]
    out += [("forbidden", _guards(f.guards, name)) for f in model.forbidden]
    return out


def _objectives(model: SchedulingModel, name: Rename) -> list[Hashable] | None:
    """The objectives in order; None if one is of a kind this module does not know."""
    out: list[Hashable] = []
    for objective in model.objectives:
        if isinstance(objective, Makespan):
            out.append(("makespan",))
        elif isinstance(objective, SumOfEnds):
            out.append(("ends", frozenset(map(name, objective.ops))))
        elif isinstance(objective, GuardWeights):
            out.append(("weights", frozenset((_guards((g,), name), w) for g, w in objective.terms)))
        else:
            return None
    return out


_FORMS = (_operations, _choices, _precedences, _resources, _orders)
