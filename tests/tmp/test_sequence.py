"""Placement orders (tmp.sequence, asp.sequence) against a brute force, and the choose
method built on them."""

from __future__ import annotations

import math
import random
from collections import defaultdict
from dataclasses import replace
from functools import cache
from pathlib import Path

import pytest

from asp.recipes import build_recipe, enumerate_recipes
from cpsat import SolveParams, solve, validate
from tests.shipped import ANY, SCENE, load, scene_for
from tmp.budget import Budget, order_conflicts
from tmp.by_order import SWEEP_TRIES, best_anchor
from tmp.enumerate import Done, breadth_first
from tmp.operations import MatingRule, build_operations
from tmp.ranking import rank
from tmp.sequence import (
    COST_UNITS_PER_SECOND,
    approach_in,
    best_order,
    greedy_for,
    hint_for,
    host_costs,
    in_order,
    is_order,
    plan_order,
    polish,
)


def _ordered(task, design, recipe, order):
    return in_order(build_operations(task, design, SCENE, recipe, anchors=(order[0],)), order)


def _neighbours(design, hosts: dict[str, str], unit=lambda c: c) -> dict[str, set[str]]:
    """Element -> its neighbours under ``hosts``; ``unit`` maps a component to the
    element it is placed with (its flat)."""
    out: dict[str, set[str]] = {unit(n): set() for n, _k, _c in design.components}
    for c in design.connections:
        h, o = unit(hosts[c.bracket]), unit(c.component)
        if o != h:
            out[h].add(o)
            out[o].add(h)
    return out


def _applies(rule: MatingRule, hosts: dict[str, str]) -> bool:
    return all(hosts[b] == h for b, h in rule.hosts)


def _has_order(elements, mating, neighbours=None, anchors=None) -> bool:
    """Brute force: can the elements be placed one by one, the first one of ``anchors``
    (when given), the last of every set after the rest, with a neighbour in place (when
    ``neighbours`` is given) and no mating rule broken? Dynamic programming over the
    sets already placed."""
    index = {e: i for i, e in enumerate(elements)}
    rules = [(index[r.element], [index[n] for n in r.neighbours], r.approach) for r in mating]
    approaches: dict[int, set[str]] = defaultdict(set)
    for m, _os, a in rules:
        if a is not None:
            approaches[m].add(a)

    def fits(e: int, placed: int) -> bool:
        if not placed and anchors is not None and elements[e] not in anchors:
            return False
        if (
            neighbours is not None
            and placed
            and not any(placed >> index[n] & 1 for n in neighbours[elements[e]])
        ):
            return False
        # Rules without an approach forbid the move; the others forbid one approach each.
        broken = {a for m, os, a in rules if m == e and all(placed >> o & 1 for o in os)}
        return None not in broken and (not broken or bool(approaches[e] - broken))

    @cache
    def feasible(placed: int) -> bool:
        return placed == 0 or any(
            placed >> e & 1 and fits(e, placed & ~(1 << e)) and feasible(placed & ~(1 << e))
            for e in range(len(elements))
        )

    return feasible((1 << len(elements)) - 1)


@pytest.mark.parametrize("name", ["table", "shelf", "tiny/flat"])
def test_orders_agree_with_brute_force(name: str) -> None:
    """For every table recipe, 30 random shelf recipes and every recipe of the tiny
    flat (approach choices, a flat, host cuts), clingo finds an order exactly when the
    brute force does, and the order it gives keeps every rule; the first element is one
    the fixture holds (the table's and the shelf's top in the default cell, any element
    of the tiny flat in a cell that holds any)."""
    task, design = load(name)
    scene = scene_for(name)
    recipes = list(enumerate_recipes(task, design, limit=0).recipes)
    rng = random.Random(7)
    found = 0
    for recipe in rng.sample(recipes, 30) if name == "shelf" else recipes:
        hosts = dict(recipe.hosts)
        om = build_operations(task, design, scene, recipe)
        neighbours = _neighbours(design, hosts, om.unit)
        elements = sorted(neighbours)
        cut = any(all(hosts[b] == h for b, h in c.hosts) for c in om.cuts)
        order = plan_order(task, design, om)
        brute = not cut and _has_order(elements, om.mating, neighbours, om.options("anchor"))
        assert (order.status == "optimal") == brute
        if order.status != "optimal":
            continue
        found += 1
        assert is_order(om, order.order) and not is_order(om, order.order[::-1])
        assert dict(order.hosts) == hosts and sorted(order.order) == sorted(elements)
        assert order.anchor == order.order[0] and order.anchor in om.options("anchor")
        for k, e in enumerate(order.order[1:], 1):
            placed = set(order.order[:k])
            assert neighbours[e] & placed, e
            assert approach_in(om, e, placed) is not None
    assert found > 0


def test_cheapest_hosts() -> None:
    """With the hosts free, the table's order has the least cost over every recipe
    and anchor the fixture holds (its top; every table recipe has an order), and the
    cost is its hosts' own."""
    task, design = load("table")
    om = build_operations(task, design, SCENE)
    costs = {(c.bracket, c.host): c for c in host_costs(om)}
    order = plan_order(task, design, om)
    assert order.status == "optimal"

    def cost(hosts: dict[str, str], anchor: str) -> int:
        return sum(
            costs[b, h].as_anchor if h == anchor else costs[b, h].at_spot for b, h in hosts.items()
        )

    assert om.options("anchor") == ("P",)
    least = min(
        cost(dict(r.hosts), e.id)
        for r in enumerate_recipes(task, design, limit=0).recipes
        for e in r.elements
        if e.id in om.options("anchor")
    )
    assert order.cost == cost(dict(order.hosts), order.anchor) == least


def test_costs_are_the_human_work() -> None:
    """A schedule's human work is its hosts' cost plus a hold per moved element."""
    task, design = load("table")
    om = build_operations(task, design, SCENE)
    order = plan_order(task, design, om)
    recipe = build_recipe(design, dict(order.hosts))
    ordered = _ordered(task, design, recipe, order.order)
    s = greedy_for(ordered, order.order)
    assert s is not None and not validate(ordered.model, s)
    human = sum(op.seconds for op in s.operations if "operator" in op.agents)
    holds = sum(op.seconds for op in s.operations if op.kind == "hold")
    assert order.cost is not None
    assert human == pytest.approx(order.cost / COST_UNITS_PER_SECOND + holds)


def _timed_orders(model, s):
    """``s`` with every order literal of ``model`` valued by its times."""
    starts = {op.id: op.start for op in s.operations}
    ends = {op.id: op.end for op in s.operations}
    orders = tuple(
        (o.name, o.before in ends and o.after in starts and ends[o.before] <= starts[o.after])
        for o in model.orders
    )
    return replace(s, orders=orders)


def test_ordered_schedule_and_hint() -> None:
    """The schedule in the order found places the elements in that order, is a schedule
    of the recipe's own model, and with the choices filled in, of the model with the
    hosts free."""
    task, design = load("table")
    base = build_operations(task, design, SCENE)
    order = plan_order(task, design, base)
    recipe = build_recipe(design, dict(order.hosts))
    ordered = _ordered(task, design, recipe, order.order)
    s = solve(ordered.model, SolveParams(effort=3))
    assert s.status.has_solution and not validate(ordered.model, s)
    assert s.choice("anchor") == order.anchor
    moves = [op.id for op in sorted(s.operations, key=lambda o: o.start) if op.kind == "move"]
    assert moves == [f"move:{e}" for e in order.order[1:]]
    own = build_operations(task, design, SCENE, recipe).model
    assert not validate(own, _timed_orders(own, s))
    hint = hint_for(base, s, recipe, order.order)
    assert not validate(base.model, _timed_orders(base.model, hint))


@pytest.mark.parametrize("name", ["table", "shelf", "chair", "console"])
def test_greedy_and_better_orders(name: str) -> None:
    """The greedy schedule of an order is valid, and hill climbing over the recipe's
    orders keeps valid orders and never makes it longer (the console without its
    layout, so without mating rules: the size of the problem with an order)."""
    task, design = load(name)
    if name == "console":
        task = replace(task, layout=None)
    scene = scene_for(name)
    order = plan_order(task, design, build_operations(task, design, scene), conflicts=15_000)
    assert order.status in ("optimal", "found")
    recipe = build_recipe(design, dict(order.hosts))
    anchored = build_operations(task, design, scene, recipe, anchors=(order.anchor,))
    first = greedy_for(in_order(anchored, order.order), order.order)
    assert first is not None and not validate(in_order(anchored, order.order).model, first)
    # randomised priorities: other schedules of the same order, as valid
    for k in range(3):
        other = greedy_for(in_order(anchored, order.order), order.order, random.Random(k))
        assert other is None or not validate(in_order(anchored, order.order).model, other)
    better, om, s = best_order(anchored, order.order, 20, 0, math.inf)
    assert is_order(anchored, better) and better[0] == order.anchor
    assert s is not None and s.makespan <= first.makespan and not validate(om.model, s)
    # the local search over priorities: valid, never longer, the same for one seed
    polished = polish(om, better, s, 30, 0, math.inf)
    assert polished.makespan <= s.makespan and not validate(om.model, polished)
    assert polish(om, better, s, 30, 0, math.inf) == polished


def test_console_orders_with_flats() -> None:
    """The console's levels are flats of three panels; with them a recipe has a
    placement order, and the order clingo gives is one for that recipe's own model (in
    the cell that holds any element: the default fixture holds none of the console's)."""
    task, design = load("console")
    base = build_operations(task, design, ANY)
    flats = defaultdict(set)
    for c, u in base.units:
        flats[u].add(c)
    assert dict(flats) == {
        "P_bottom_mid": {"P_bottom_left", "P_bottom_mid", "P_bottom_right"},
        "P_top_mid": {"P_top_left", "P_top_mid", "P_top_right"},
    }
    order = plan_order(task, design, base, conflicts=50_000)
    assert order.status in ("optimal", "found") and len(order.order) == 28
    recipe = build_recipe(design, dict(order.hosts))
    om = build_operations(task, design, ANY, recipe)
    assert is_order(om, order.order)
    assert not any(all(dict(order.hosts)[b] == h for b, h in c.hosts) for c in base.cuts)


def test_rank_console_says_why_at_once(tmp_path: Path) -> None:
    """With the straight brackets kept off the panels (a user rule), the console's flats
    cannot be joined, so no recipe has a placement order, which clingo says at once."""
    task, design = load("console")
    rule = tmp_path / "off_panels.lp"
    rule.write_text(
        ':- host(X,I), bracket(X,"S180"), not component(I,"dowel_6in").\n'
        ':- host(X,I), bracket(X,"T180"), not component(I,"dowel_6in").\n'
    )
    ranking = rank(task, design, ANY, SolveParams(effort=30), top=1, rules=[rule])
    assert not ranking.plans and ranking.method == "choose"
    assert "cannot be joined at its spot" in ranking.reason and ranking.scheduled == 0


def test_rank_choose_on_the_table() -> None:
    task, design = load("table")
    ranking = rank(task, design, SCENE, SolveParams(effort=2), top=2, method="choose")
    assert len(ranking.plans) == 2 and ranking.plans[0].strategy != ranking.plans[1].strategy
    for plan in ranking.plans:
        s = plan.schedule
        assert not validate(plan.scheduled_in.model, s)
        assert 0 < s.lower_bound <= s.makespan
        assert s.gap == pytest.approx((s.makespan - s.lower_bound) / s.makespan)


def test_a_conflict_budget_makes_the_order_reproducible() -> None:
    """The console's cheapest order is not proven within a small budget; stopped by
    clingo's conflicts rather than the clock, the order found is the same each time."""
    task, design = load("console")
    base = build_operations(task, design, ANY)
    first = plan_order(task, design, base, conflicts=15_000)
    again = plan_order(task, design, base, conflicts=15_000)
    assert first.status == "found" and first == again


@pytest.mark.parametrize("name", ["shelf", "tiny/flat"])
def test_the_anchor_sweep_keeps_the_best_greedy_anchor(name: str) -> None:
    """The sweep's anchor and order are an order of its anchored model, and no anchor's
    clingo order schedules better greedily (each anchor redone here with the sweep's
    budgets: clingo's conflicts, the default priorities and SWEEP_TRIES random ones), in
    the cell that holds any element (the default fixture holds only the shelf's top)."""
    task, design = load(name)
    order = plan_order(task, design, build_operations(task, design, ANY), conflicts=50_000)
    recipe = build_recipe(design, dict(order.hosts))
    om, found, swept, spent = best_anchor(
        task, design, ANY, recipe, order, Budget(10.0), tries=1000, params=SolveParams()
    )
    assert om.options("anchor") == (found.anchor,) and is_order(om, found.order)
    assert swept is not None and not validate(in_order(om, found.order).model, swept)
    anchors = build_operations(task, design, ANY, recipe).options("anchor")
    conflicts = max(1, order_conflicts(10.0) // len(anchors))

    def best_greedy(anchor: str) -> float:
        anchored = build_operations(task, design, ANY, recipe, anchors=(anchor,))
        o = order
        if anchor != order.anchor:
            o = plan_order(task, design, anchored, conflicts=conflicts)
            if o.status not in ("optimal", "found"):
                return math.inf
        model = in_order(anchored, o.order)
        rng = random.Random(0)
        runs = [greedy_for(model, o.order)]
        runs += [greedy_for(model, o.order, rng) for _ in range(SWEEP_TRIES)]
        return min((s.makespan for s in runs if s is not None), default=math.inf)

    makespans = {a: best_greedy(a) for a in anchors}
    assert len(makespans) > 1 and math.isfinite(makespans[found.anchor])
    assert swept.makespan == makespans[found.anchor] == min(makespans.values())
    assert spent == (1 + SWEEP_TRIES) * sum(math.isfinite(m) for m in makespans.values())


def test_equal_bounds_take_one_member_of_each_strategy_first() -> None:
    """Among recipes of one bound, every strategy gets a turn before any gets a second:
    a strategy whose first member misses the bound cannot hold the others back."""
    task, design = load("table")
    recipes = enumerate_recipes(task, design, limit=0).recipes
    done = [Done(r, "A" if k < 3 else "B", 479.0) for k, r in enumerate(recipes[:5])]
    done += [Done(recipes[5], "C", 476.0), Done(recipes[6], "C", 476.0)]
    order = [(d.strategy, d.bound) for d in breadth_first(done)]
    assert order == [
        ("C", 476.0),
        ("C", 476.0),
        ("A", 479.0),
        ("B", 479.0),
        ("A", 479.0),
        ("B", 479.0),
        ("A", 479.0),
    ]
