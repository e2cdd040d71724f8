"""The placement order first: hosts, anchor and order, then the schedule of that order.

Whether a plan exists at all is decided by the order in which elements are put in
place: every element but the anchor moves after one of its neighbours is in place and
makes every assembly with the neighbours already there, along one approach direction
(``docs/operations.md``, Mating). That is a small problem (one element per step) next
to the schedule of every operation, so it is solved first and apart, by clingo
(:func:`asp.sequence.find_order`), from the mating rules of the operations model and
the human's work for each host (the cheapest recipe first). The schedule of the recipe
found, with its anchor and its order fixed (:func:`in_order`), comes at once from a
greedy scheme (:func:`greedy_for`), which also scores other orders of the recipe for a
better one (:func:`best_order`); CP-SAT improves it, and it serves as a hint to the
model where the hosts and the anchor are free (:func:`hint_for`).
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from asp.design import Design
from asp.recipes import Recipe
from asp.sequence import HostCost, Mating, Order, find_order
from asp.task import Task
from cpsat import Precedence, Schedule, cut, timeout_of
from cpsat.greedy import greedy_schedule, improve_priorities
from tmp import ids
from tmp.bounds import host_work
from tmp.operations import OperationsModel

EARLY_BUILDS = 0.3
"""float: In a randomised greedy schedule, the share of builds taken one element early."""

COST_UNITS_PER_SECOND = 100
"""int: Host costs go to clingo as integers: human seconds in hundredths."""


def mating_of(om: OperationsModel) -> tuple[Mating, ...]:
    """The mating rules of an operations model, once each, as plain data for clingo."""
    rules = dict.fromkeys(Mating(r.element, r.neighbours, r.hosts, r.approach) for r in om.mating)
    return tuple(rules)


def host_costs(om: OperationsModel) -> tuple[HostCost, ...]:
    """The human's work that each (bracket, host) brings (:func:`tmp.bounds.host_work`),
    in hundredths of a second, for clingo.

    A bracket on host H costs its build on H (at a spot, or in the object when H is the
    anchor) and its assemblies to the other components it joins; everything else the
    human does (holds) is the same for every recipe, so it is left out.
    """
    out = []
    for w in host_work(om):
        joined = w.hosted + w.assemblies
        out.append(
            HostCost(
                w.bracket,
                w.host,
                round(COST_UNITS_PER_SECOND * (w.at_spot + joined)),
                round(COST_UNITS_PER_SECOND * (w.in_object + joined)),
            )
        )
    return tuple(out)


def plan_order(
    task: Task,
    design: Design,
    om: OperationsModel,
    rules: Sequence[str | Path] = (),
    cuts: Sequence[Sequence[tuple[str, str]]] = (),
    *,
    conflicts: int | None = None,
    deadline: float | None = None,
) -> Order:
    """The cheapest placement order for the hosts and anchors that ``om`` allows.

    The hosts satisfy the user's ``rules``; each cut is a set of (bracket, host) that
    may not all hold. ``conflicts``, a budget in clingo's conflicts (for the search,
    and for each step of shrinking an explanation), makes an unproven result
    reproducible (None: search until proven, for small models); ``deadline``
    (:attr:`cpsat.SolveParams.deadline`) only cuts.
    """
    anchors = om.options(ids.ANCHOR)
    return find_order(
        task,
        design,
        mating_of(om),
        host_costs(om),
        rules,
        dict(om.candidates),
        anchors,
        (*(c.hosts for c in om.cuts), *cuts),
        timeout_of(deadline),
        dict(om.units),
        conflicts,
    )


def why_no_order(om: OperationsModel, order: Order) -> str:
    """In words, why no recipe has a placement order (``order.status == "none"``)."""
    if not order.core:
        fixed = {b: hs[0] for b, hs in om.candidates if len(hs) == 1}
        cut = next((c for c in om.cuts if all(fixed.get(b) == h for b, h in c.hosts)), None)
        if cut is not None:
            return cut.reason
        flats = (
            f", and the host choices under which a flat cannot be joined (for example, "
            f"{om.cuts[0].reason})"
            if om.cuts
            else ""
        )
        return (
            "no further recipe has a placement order: whatever the mating rules, the rules "
            f"and the strategies already found exclude the rest{flats}"
        )
    core = set(order.core)
    example = next(
        (r.reason for r in om.mating if r.element in core and core.issuperset(r.neighbours)), ""
    )
    shrunk = "" if order.core_minimal else " (not shrunk to a minimum within the effort)"
    head = (
        "no recipe has a placement order: whatever the hosts and the anchor"
        if any(len(hs) > 1 for _b, hs in om.candidates)
        else "the recipe has no placement order: whatever the anchor"
    )
    return (
        f"{head}, {', '.join(order.core)} cannot be placed one after another without one of them "
        f"moving onto neighbours that need different approach directions{shrunk}; "
        f"for example, {example}"
    )


def in_order(om: OperationsModel, order: Sequence[str]) -> OperationsModel:
    """A recipe's operations model, its anchor ``order[0]``, with its elements placed
    in ``order``: every element moves after the previous one is in place (its move, or
    the anchor's transfer into the object), so every order literal is decided."""
    placement = {i.element: i.id for i in om.info if i.kind == "move"}
    placement[order[0]] = next(
        i.id
        for i in om.info
        if i.kind == "transfer" and i.where == "object" and i.element == order[0] and not i.bracket
    )
    chain = tuple(
        Precedence(placement[a], placement[b], reason=f"{b} is placed after {a} (the order chosen)")
        for a, b in zip(order, order[1:], strict=False)
    )
    return replace(om, model=replace(om.model, precedences=(*om.model.precedences, *chain)))


def is_order(om: OperationsModel, order: Sequence[str]) -> bool:
    """Whether a recipe's elements can be placed in ``order``: each after a neighbour,
    none while a forbidden set of its neighbours is in place."""
    neighbours = dict(om.neighbours)
    placed = {order[0]}
    for e in order[1:]:
        if placed.isdisjoint(neighbours[e]) or approach_in(om, e, placed) is None:
            return False
        placed.add(e)
    return True


def approach_in(om: OperationsModel, element: str, placed: set[str]) -> str | None:
    """An approach along which ``element`` can move with ``placed`` in place: ``""`` when
    its approach is no choice, None when no move is possible."""
    rules = [r for r in om.rules_of(element) if placed.issuperset(r.neighbours)]
    options = om.options(ids.approach_choice(element))
    if not options:
        return None if rules else ""
    return next((a for a in options if all(r.approach not in (None, a) for r in rules)), None)


def best_order(
    om: OperationsModel,
    order: Sequence[str],
    tries: int,
    seed: int,
    deadline: float | None = None,
    start: Schedule | None = None,
) -> tuple[tuple[str, ...], OperationsModel, Schedule | None]:
    """A better order for a recipe (``om``, its anchor ``order[0]``) by hill climbing.

    A step either moves one element (not the anchor) elsewhere in the order, or keeps
    the order and schedules it greedily with random priorities (:func:`greedy_for`
    with ``rng``); a valid order or schedule that is no longer replaces the current
    one. ``tries`` steps are scheduled, with ``random.Random(seed)``, or fewer when
    ``deadline`` (the wall-clock cap, :attr:`cpsat.SolveParams.deadline`) comes
    first. The climb starts from ``start``, a schedule of ``order`` already in hand,
    else from the greedy schedule with the default priorities. Returns the order, its model and its best greedy schedule (None
    when the greedy scheme gets stuck).
    """
    rng = random.Random(seed)
    best = tuple(order)
    best_om = in_order(om, best)
    best_s = start if start is not None else greedy_for(best_om, best)
    done = 0
    while done < tries and best_s is not None and not cut(deadline):
        if rng.random() < 0.5:
            done += 1
            s = greedy_for(best_om, best, rng)
            if s is not None and s.makespan <= best_s.makespan:
                best_s = s
            continue
        i, j = rng.randrange(1, len(best)), rng.randrange(1, len(best))
        trial = list(best)
        trial.insert(j, trial.pop(i))
        if i == j or not is_order(om, trial):
            continue
        done += 1
        trial_om = in_order(om, trial)
        s = greedy_for(trial_om, trial)
        if s is not None and s.makespan <= best_s.makespan:
            best, best_om, best_s = tuple(trial), trial_om, s
    return best, best_om, best_s


def hint_for(
    base: OperationsModel, schedule: Schedule, recipe: Recipe, order: Sequence[str]
) -> Schedule:
    """``schedule`` (of :func:`in_order`'s model) with the choices of ``base`` filled in.

    ``base`` has the hosts as choices: each gets the recipe's host, each element the
    first neighbour placed before it as the one it follows, and an element without a
    route in ``schedule`` (it hosts a bracket there) is built at a spot.
    """
    chosen = dict(schedule.choices)
    hosts = dict(recipe.hosts)
    rank = {e: k for k, e in enumerate(order)}
    neighbours: dict[str, set[str]] = {e: set() for e in order}
    for a in recipe.assemblies:
        h, c = (base.unit(x) for x in a.elements)
        if h != c:
            neighbours[h].add(c)
            neighbours[c].add(h)
    for choice in base.model.choices:
        kind, what = ids.choice_kind(choice.name)
        if choice.name in chosen:
            continue
        if kind == ids.HOST:
            chosen[choice.name] = hosts[what]
        elif kind == ids.PARENT:
            earlier = [n for n in neighbours[what] if rank[n] < rank[what]]
            chosen[choice.name] = min(earlier, key=rank.__getitem__) if earlier else ids.NO_PARENT
        elif kind == ids.ROUTE:
            chosen[choice.name] = ids.ROUTE_SPOT
    return replace(schedule, choices=tuple(sorted(chosen.items())))


def greedy_for(
    om: OperationsModel, order: Sequence[str], rng: random.Random | None = None
) -> Schedule | None:
    """A first schedule of :func:`in_order`'s model, at once (cpsat.greedy).

    Elements that may go straight from storage do; the order literals take the values
    the order gives them. Operations are taken element by element in the order: an
    element's build, then its move and hold, then the assemblies its move makes. With
    ``rng``, ties within those groups break at random, and some builds are taken one
    element early (the robot brings parts for the next element before it moves this
    one): other schedules of the same order, for a search to pick from.
    """
    rank = {e: k for k, e in enumerate(order)}
    choices, orders = _decided(om, order)
    if _forbidden_now(om, choices, orders):
        return None  # e.g. the anchor's motion onto the pedestal is impossible
    mover = {
        a.id: max((om.unit(a.host or ""), om.unit(a.other)), key=lambda e: rank.get(e, -1))
        for a in om.assemblies
    }
    index: dict[str, float] = {op.id: k for k, op in enumerate(om.model.operations)}
    early: set[str] = set()
    if rng is not None:
        index = {op_id: rng.random() for op_id in index}
        early = {e for e in order[1:] if rng.random() < EARLY_BUILDS}

    def priority(op_id: str) -> tuple[int, float]:
        meaning = om.op(op_id)
        e = om.unit(meaning.element)
        if meaning.assembly is not None and meaning.where == "object":
            group = 3 * rank[mover[meaning.assembly]] + 2
        elif meaning.kind in ("move", "hold", "retreat"):
            group = 3 * rank[e] + 1
        else:
            group = 3 * (rank[e] - (e in early))
        return group, index[op_id]

    return greedy_schedule(om.model, choices, orders, priority)


def polish(
    om: OperationsModel,
    order: Sequence[str],
    start: Schedule,
    tries: int,
    seed: int,
    deadline: float | None = None,
) -> Schedule:
    """``start``, a greedy schedule of :func:`in_order`'s model for ``order``, improved
    by the local search over the greedy scheme's priorities
    (:func:`cpsat.greedy.improve_priorities`) with the choices and order values that
    :func:`greedy_for` gives it: never longer."""
    choices, orders = _decided(om, order)
    return improve_priorities(om.model, choices, orders, start, tries, seed, deadline)


def _forbidden_now(om: OperationsModel, choices: dict[str, str], orders: dict[str, bool]) -> bool:
    """Whether a forbidden combination already holds under the choices and orders the
    greedy scheme takes as given (it checks only those it decides itself)."""
    return any(
        all(g.is_set(choices, orders) and g.holds(choices, orders) for g in rule.guards)
        for rule in om.model.forbidden
    )


def _decided(om: OperationsModel, order: Sequence[str]) -> tuple[dict[str, str], dict[str, bool]]:
    """The choices and order literals of :func:`in_order`'s model that the greedy scheme
    takes as given: elements that may go straight from storage do, each element takes
    the approach the elements placed before it allow, and an order literal holds when
    its ``before`` element comes first in ``order``. The other elements' spot choices
    (measured times) are left to the greedy: it tries each spot."""
    rank = {e: k for k, e in enumerate(order)}
    choices = {c.name: c.options[0] for c in om.model.choices if len(c.options) == 1}
    choices.update(
        {c.name: ids.ROUTE_DIRECT for c in om.model.choices if ids.is_route_choice(c.name)}
    )
    for k, e in enumerate(order):
        approach = approach_in(om, e, set(order[:k]))
        if approach:
            choices[ids.approach_choice(e)] = approach
    # The anchor is built in place and a direct element at no spot: their spot choices
    # (measured times) guard nothing present.
    direct = [ids.choice_kind(c)[1] for c, o in choices.items() if o == ids.ROUTE_DIRECT]
    for e in (order[0], *direct):
        spot = ids.spot_choice(e)
        if om.options(spot):
            choices[spot] = om.options(spot)[0]
    element = {i.id: om.unit(i.element) for i in om.info}
    # Only "P ends before E moves" follows from the order; the loop's literals before a
    # transfer into the object (tmp.replay) are the greedy's to find out.
    orders = {
        o.name: rank[element[o.before]] < rank[element[o.after]]
        for o in om.model.orders
        if om.op(o.after).kind == "move"
    }
    return choices, orders
