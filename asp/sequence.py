"""Placement orders: the hosts, the anchor and the order in which elements are put in place.

A schedule exists only if the elements can be placed one after another so that every
element but the first (the anchor) moves after at least one of its neighbours is in
place and breaks none of its mating rules (pairs of neighbours in place that need
different approach directions; where a slot admits several, an approach is chosen
per element and each rule forbids one approach while a neighbour is in place). clingo (``sequence.lp``, loaded with ``recipes.lp``
and the user's rules, so the hosts form a recipe the rules allow) searches the hosts,
the anchor and the order together, minimising what the hosts cost; it proves in well
under a second that the console has no such order at all, which a scheduler searching
start times in a model of 560 operations does not.

The mating rules are given as plain data by the caller (``tmp.sequence`` takes them
from the operations model). When no order exists, the explanation is a set of elements
whose mating rules cannot hold together, whatever the hosts and the anchor: clingo's
core of failed assumptions, shrunk by deletion while time allows.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from asp.design import Design
from asp.recipes import recipe_facts, rule_assumptions
from asp.solver import Atom, Program, fact, iter_atoms, time_left
from asp.status import OrderStatus
from asp.task import Task


@dataclass(frozen=True)
class Mating:
    """``mover`` may not move while all of ``others`` are in place, under ``hosts``
    (and, when ``approach`` is given, while it moves along that approach: a mover with
    such rules takes one approach among those its rules name)."""

    mover: str
    others: tuple[str, ...]  # one or two elements
    hosts: tuple[tuple[str, str], ...] = ()  # (bracket, host) that must all hold
    approach: str | None = None


@dataclass(frozen=True)
class HostCost:
    """What hosting ``bracket`` on ``host`` costs, in integer units, by where it is built."""

    bracket: str
    host: str
    at_spot: int
    as_anchor: int


@dataclass(frozen=True)
class Order:
    """A placement order, or the reason there is none (:class:`OrderStatus`)."""

    status: OrderStatus
    hosts: tuple[tuple[str, str], ...] = ()  # (bracket, host), sorted by bracket
    order: tuple[str, ...] = ()  # elements in placement order; the first is the anchor
    cost: int | None = None
    core: tuple[str, ...] = ()  # when none: elements whose mating rules conflict
    core_minimal: bool = False  # no element can be dropped from the core

    @property
    def anchor(self) -> str:
        """The element placed first."""
        return self.order[0]


def find_order(
    task: Task,
    design: Design,
    mating: Sequence[Mating],
    costs: Sequence[HostCost] = (),
    rules: Sequence[str | Path] = (),
    candidates: dict[str, tuple[str, ...]] | None = None,
    anchors: Sequence[str] | None = None,
    cuts: Sequence[Sequence[tuple[str, str]]] = (),
    timeout: float | None = None,
    units: Mapping[str, str] | None = None,
    conflicts: int | None = None,
) -> Order:
    """The cheapest placement order under the rules (module docstring).

    ``candidates`` narrows each bracket's hosts (default: every component it joins),
    ``anchors`` the anchor, and each cut is a set of (bracket, host) that may not all
    hold. ``units`` maps each component of a flat to the flat (the element it is placed
    with); the mating rules, the anchors and the order are over elements. ``conflicts``
    bounds the search, and each step of shrinking the explanation when there is no
    order, by clingo's conflicts, so that the result is the same on every run (None:
    no bound). ``timeout`` is a wall-clock cap on all of it (None: none); a search it
    cuts is not reproducible.

    Raises
    ------
    RuleFileError
        When a rule file is missing, does not parse, or uses undefined predicates.
    """
    clock = time.monotonic()
    unit = dict(units or {})
    components = [n for n, _k, _c in design.components]
    names = list(dict.fromkeys(unit.get(n, n) for n in components))
    facts = [*recipe_facts(task, design), fact("steps", len(names))]
    facts += [fact("unit", n, unit.get(n, n)) for n in components]
    for b, _t in design.brackets:
        joined = sorted({c.component for c in design.joined(b)})
        hosts = candidates[b] if candidates and b in candidates else joined
        facts += [fact("candidate", b, h) for h in hosts]
    facts += [fact("anchor_ok", e) for e in (anchors if anchors is not None else names)]
    for i, rule in enumerate(mating):
        first, second = rule.others[0], rule.others[-1]
        facts.append(fact("mating", i, rule.mover, first, second))
        facts += [fact("mating_host", i, b, h) for b, h in rule.hosts]
        if rule.approach is not None:
            facts.append(fact("mating_approach", i, rule.approach))
    for c in costs:
        facts += [
            fact("cost", c.bracket, c.host, c.at_spot),
            fact("anchor_cost", c.bracket, c.host, c.as_anchor),
        ]
    for k, cut in enumerate(cuts):
        facts += [fact("cut", k, b, h) for b, h in cut]
    prog = Program(["recipes.lp", "sequence.lp"], facts)
    prog.add_user_rules(rules)
    prog.ground()
    base = rule_assumptions(prog)
    switches: list[Atom] = [("_mating", (e,)) for e in names]
    out = prog.optimize([*base, *switches], timeout=timeout, conflicts=conflicts)
    if out.model is not None:
        hosts = tuple(sorted((str(b), str(h)) for b, h in iter_atoms(out.model, "host")))
        placed = sorted((int(t), str(e)) for e, t in iter_atoms(out.model, "at"))
        return Order(
            OrderStatus.OPTIMAL if out.proven else OrderStatus.FOUND,
            hosts,
            tuple(e for _t, e in placed),
            out.cost[0] if out.cost else 0,
        )
    if out.satisfiable is None:
        return Order(OrderStatus.UNKNOWN)
    core = [a for a in out.core if a[0] == "_mating"]
    minimal = True
    for atom in list(core):
        left = time_left(timeout, clock)
        if left == 0.0:
            minimal = False
            break
        trial = [a for a in core if a != atom]
        found = prog.optimize(
            [*base, *trial], timeout=left, first=True, conflicts=conflicts
        ).satisfiable
        if found is False:
            core = trial
        elif found is None:
            minimal = False
    return Order(OrderStatus.NONE, core=tuple(str(a[1][0]) for a in core), core_minimal=minimal)
