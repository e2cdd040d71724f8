"""The choose method, for many recipes (the console; ``docs/outputs.md``): the recipe is
chosen inside the model rather than enumerated.

Per plan, clingo first finds the hosts, the anchor and the order of placing the
elements under the mating rules (``tmp.sequence``; none: no plan, and why); the
recipe is scheduled from that order (:func:`tmp.by_order.recipe_schedules`: its
anchors swept, greedy schemes, CP-SAT in the best order and on its own model), then
CP-SAT solves the model with the hosts as choices, hinted with the best schedule, for
a better plan and a bound over every recipe. Hosts that no recipe under the rules
allows are removed first (the unary rules become domains); a recipe of the whole
model that the rules reject is cut with clingo's core; the next plans exclude every
recipe of the strategies already found. ``effort`` is per plan, shared by the
searches (:class:`tmp.budget.Budget`).
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

from asp.design import Design
from asp.recipes import (
    Recipe,
    RecipeResult,
    build_recipe,
    check_recipe,
    count_without_rules,
    host_domains,
)
from asp.sequence import Order
from asp.status import OrderStatus
from asp.strategies import Automorphism, act, automorphisms, strategy_id
from asp.task import Task
from cpsat import Forbidden, Guard, Schedule, SolveParams, cut, solve, timeout_of
from tmp import ids
from tmp.best_schedule import check_schedule, proven, schedule_one
from tmp.bounds import recipe_bound, with_bound
from tmp.budget import Budget
from tmp.by_order import recipe_schedules
from tmp.operations import OperationsModel, build_operations
from tmp.ranked import Plan, Ranking
from tmp.scene import Scene
from tmp.sequence import COST_UNITS_PER_SECOND, hint_for, plan_order, why_no_order

Found = tuple[OperationsModel, Schedule, Recipe]
"""A schedule found for a plan, with the model it is a schedule of and its recipe."""


def rank_chosen(
    task: Task,
    design: Design,
    scene: Scene,
    params: SolveParams,
    *,
    rules: Sequence[str | Path],
    top: int,
    say: Callable[[str], None],
    first: RecipeResult,
    sample: int = 0,
) -> Ranking:
    """The ``top`` best plans, one per strategy, by choosing the recipe (module
    docstring); ``params.effort`` is per plan, ``params.deadline`` cuts.
    ``first`` is the first enumeration of the recipes, for the counts; ``sample``
    random recipes are also scheduled on their own, to report the spread."""
    budget = Budget(params.effort)
    group = automorphisms(design)
    checked = bool(rules) or task.parts_mode == "manual"
    domains = host_domains(task, design, rules, timeout_of(params.deadline)) if checked else None
    say(f"{task.name}: choosing the recipe: its placement order by clingo, then CP-SAT")
    base = build_operations(task, design, scene, candidates=domains)
    bound = recipe_bound(base)
    cuts: list[Forbidden] = []  # for CP-SAT: rejected recipes, strategies found
    excluded: list[tuple[tuple[str, str], ...]] = []  # for clingo: strategies found
    variable = [b for b, hs in base.candidates if len(hs) > 1]
    plans: list[Plan] = []
    solved = 0
    cut_count = 0
    reason = ""
    while len(plans) < top:
        if cut(params.deadline):
            reason = "the time limit came before a plan was found"
            break
        order, reason = _placement_order(task, design, base, rules, excluded, budget, params, say)
        if order is None:
            break
        recipe = build_recipe(design, dict(order.hosts))
        found, hint = _from_order(task, design, scene, base, recipe, order, budget, params, say)
        solved += 2
        # The whole model, hosts and anchor free, from that schedule: a better plan or a
        # bound over every recipe not excluded.
        model = replace(
            base.model, forbidden=(*base.model.forbidden, *cuts), known_lower_bound=bound
        )
        say(f"{task.name}: CP-SAT on every recipe at once (hosts and anchor free), hinted")
        whole, kept = _whole(
            task, design, rules, checked, replace(base, model=model), budget, params, hint
        )
        solved += 1
        if isinstance(kept, Forbidden):
            cut_count += 1
            cuts.append(kept)
        elif kept is not None:
            found.append(kept)
        if not found:
            reason = (
                "the time limit came before a schedule of the placement order was found"
                if cut(params.deadline)
                else "no schedule of the placement order found within the effort"
            )
            break
        plan = _plan(
            task, design, scene, group, len(plans) + 1, found, max(bound, whole.lower_bound)
        )
        plans.append(plan)
        s = plan.schedule
        say(
            f"{task.name}: plan {len(plans)}: {s.status}, makespan {s.makespan}, bound {s.lower_bound}"
        )
        # The next plan comes from another strategy: exclude every image of this recipe.
        hosts = dict(plan.recipe.hosts)
        for image in sorted({tuple(sorted(act(sigma, hosts).items())) for sigma in group}):
            forbid, picks = _excluded(dict(image), variable, f"strategy {plan.strategy} found")
            cuts.append(forbid)
            excluded.append(picks)
    spread, note = None, ""
    if sample:
        spread, note, sampled = _spread(task, design, scene, rules, checked, params, sample, say)
        solved += sampled
    count = (
        first.count
        if first.count is not None
        else (count_without_rules(design) if not rules else None)
    )
    return Ranking(
        task.name,
        "choose",
        tuple(plans),
        count,
        first.distinct,
        solved,
        spread,
        note,
        cut_count,
        "" if plans else reason,
    )


def _placement_order(
    task: Task,
    design: Design,
    base: OperationsModel,
    rules: Sequence[str | Path],
    excluded: Sequence[Sequence[tuple[str, str]]],
    budget: Budget,
    params: SolveParams,
    say: Callable[[str], None],
) -> tuple[Order | None, str]:
    """clingo's cheapest hosts, anchor and placement order in the whole model ``base``
    under the rules, none of the ``excluded`` recipes, within the order share's
    conflicts; None and why when there is none or none was found."""
    conflicts = budget.conflicts()
    order = plan_order(
        task, design, base, rules, excluded, conflicts=conflicts, deadline=params.deadline
    )
    if order.status is OrderStatus.NONE:
        return None, why_no_order(base, order)
    if order.status is OrderStatus.UNKNOWN:
        if cut(params.deadline):
            return None, "the time limit came before a placement order was found"
        return None, (
            f"no placement order found within {conflicts} conflicts of clingo "
            "(a higher --effort searches longer)"
        )
    assert order.cost is not None
    say(
        f"{task.name}: placement order ({order.status}, the hosts' human work "
        f"{order.cost / COST_UNITS_PER_SECOND:.1f} s), anchor {order.anchor}; "
        "sweeping the recipe's anchors"
    )
    return order, ""


def _from_order(
    task: Task,
    design: Design,
    scene: Scene,
    base: OperationsModel,
    recipe: Recipe,
    order: Order,
    budget: Budget,
    params: SolveParams,
    say: Callable[[str], None],
) -> tuple[list[Found], Schedule | None]:
    """The schedules of clingo's recipe from its placement order
    (:func:`tmp.by_order.recipe_schedules`, the own share OWN_SHARE), and the best of
    them as a hint for the whole model ``base`` (None if there is none)."""
    own = with_bound(build_operations(task, design, scene, recipe))
    placed, schedules, _bound = recipe_schedules(
        task, design, scene, recipe, own=own, order=order, budget=budget, params=params, say=say
    )
    found: list[Found] = [(om, s, recipe) for om, s in schedules]
    if not found:
        return found, None
    best = min((s for _om, s in schedules), key=lambda s: s.makespan or math.inf)
    hint = hint_for(base, best, recipe, placed)
    say(f"{task.name}: that recipe: " + ", ".join(f"{s.makespan}" for _om, s in schedules))
    return found, hint


def _whole(
    task: Task,
    design: Design,
    rules: Sequence[str | Path],
    checked: bool,
    whole_om: OperationsModel,
    budget: Budget,
    params: SolveParams,
    hint: Schedule | None,
) -> tuple[Schedule, Found | Forbidden | None]:
    """CP-SAT on the whole model ``whole_om`` (hosts and anchor free) from ``hint``, with
    the rest of the plan's budget: its schedule, checked, and the recipe it chose with
    it when the rules allow that recipe (``checked``), else the cut that excludes it
    (from clingo's core), or None without a schedule."""
    settings = replace(params, effort=budget.rest())
    whole = solve(whole_om.model, settings, hint=hint, explain=False)
    if not whole.status.has_solution:
        return whole, None
    check_schedule(whole_om, whole)
    hosts = {b: hs[0] for b, hs in whole_om.candidates if len(hs) == 1}
    hosts.update(ids.hosts_chosen(whole.choices))
    ok, core = (
        check_recipe(task, design, rules, hosts, timeout_of(params.deadline))
        if checked
        else (True, ())
    )
    if ok:
        return whole, (whole_om, whole, build_recipe(design, hosts))
    return whole, Forbidden(
        tuple(Guard.pick(ids.host_choice(b), h) for b, h in core), "rejected by the rules"
    )


def _plan(
    task: Task,
    design: Design,
    scene: Scene,
    group: Sequence[Automorphism],
    rank: int,
    found: Sequence[Found],
    bound: float,
) -> Plan:
    """The plan of rank ``rank``: the shortest schedule found, with ``bound`` proven, its
    recipe named by its strategy under the design's automorphisms ``group``, and that
    recipe's own operations model (for the planning graph)."""
    om, s, recipe = min(found, key=lambda f: f[1].makespan)
    sid = strategy_id(design, group, dict(recipe.hosts))
    recipe = replace(recipe, strategy=sid)
    return Plan(
        rank,
        recipe,
        sid,
        recipe_operations=build_operations(task, design, scene, recipe),
        scheduled_in=om,
        schedule=proven(s, bound),
        members_scheduled=1,
    )


def _excluded(
    hosts: dict[str, str], variable: Sequence[str], why: str
) -> tuple[Forbidden, tuple[tuple[str, str], ...]]:
    """The cut of CP-SAT and of clingo that exclude the recipe of ``hosts``: the hosts of
    the ``variable`` brackets, together."""
    forbid = Forbidden(tuple(Guard.pick(ids.host_choice(b), hosts[b]) for b in variable), why)
    return forbid, tuple((b, hosts[b]) for b in variable)


def _spread(
    task: Task,
    design: Design,
    scene: Scene,
    rules: Sequence[str | Path],
    checked: bool,
    params: SolveParams,
    sample: int,
    say: Callable[[str], None],
) -> tuple[tuple[float, float] | None, str, int]:
    """The best and worst makespan of ``sample`` random recipes (``params.seed``), each
    scheduled on its own (:func:`tmp.best_schedule.schedule_one`) when the rules allow
    it and clingo does not prove it has no placement order within the order share's
    conflicts; None if none has a schedule. Returns it with a note of what it is over
    and the schedules solved."""
    rng = random.Random(params.seed)
    makespans = []
    unordered = 0
    solved = 0
    conflicts = Budget(params.effort).conflicts()
    for i in range(sample):
        if cut(params.deadline):
            break
        hosts = {
            b: rng.choice(sorted({c.component for c in design.joined(b)}))
            for b, _t in design.brackets
        }
        r = build_recipe(design, hosts)
        if checked:
            ok, _core = check_recipe(task, design, rules, hosts, timeout_of(params.deadline))
            if not ok:
                continue
        own = build_operations(task, design, scene, r)
        order = plan_order(task, design, own, conflicts=conflicts, deadline=params.deadline)
        if order.status is OrderStatus.NONE:
            unordered += 1
            say(f"{task.name}: random recipe {i + 1}/{sample}: no placement order")
            continue
        result = schedule_one(task, design, scene, r, params)
        assert result is not None  # without a cutoff there is always a result
        s = result[1]
        solved += 1
        if s.status.has_solution:
            makespans.append(s.makespan)
        say(f"{task.name}: random recipe {i + 1}/{sample}: {s.status}, makespan {s.makespan}")
    if not makespans:
        return None, "", solved
    note = (
        f"over {len(makespans)} random recipes, each scheduled on its own "
        f"({unordered} of {sample} have no placement order)"
    )
    return (min(makespans), max(makespans)), note, solved
