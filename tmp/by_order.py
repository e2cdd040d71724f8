"""A recipe scheduled from a placement order, the choose method's way (``docs/outputs.md``):
clingo's order, the recipe's anchors swept, greedy schemes, the local search over their
priorities, CP-SAT on time windows, on the recipe's own model, and on windows again,
each search within its share of the plan's effort (:class:`tmp.budget.Budget`).
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable
from dataclasses import replace

from asp.design import Design
from asp.recipes import Recipe
from asp.sequence import Order
from asp.task import Task
from cpsat import DEFAULT_PARAMS, Schedule, SolveParams, cut, improve_windows, solve
from tmp.best_schedule import anchors, check_schedule, no_schedule, proven
from tmp.bounds import with_bound
from tmp.budget import GREEDY_PER_SECOND, POLISH_PER_SECOND, Budget
from tmp.operations import OperationsModel, build_operations
from tmp.scene import Scene
from tmp.sequence import best_order, greedy_for, hint_for, in_order, plan_order, polish


def _silent(_message: str) -> None:
    """No progress lines."""


SWEEP_TRIES = 8
"""int: At most this many greedy schedules with random priorities per anchor when a
recipe's anchors are swept, besides one with the default priorities; the sweep takes
at most half of the greedy share's count, the rest goes to the hill climb from the
anchor it keeps. The anchor clingo finds cheapest is often not the one that schedules
best."""


def schedule_by_order(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    params: SolveParams = DEFAULT_PARAMS,
    *,
    own: OperationsModel | None = None,
) -> tuple[OperationsModel, Schedule] | None:
    """One recipe scheduled the way the choose method schedules the recipe it finds,
    for recipes too large for :func:`tmp.best_schedule.schedule_one`'s search over
    anchors; ``own`` is the recipe's operations model when the caller has built it
    already.

    clingo finds the recipe's cheapest anchor and placement order; the recipe is
    scheduled from it (:func:`recipe_schedules`: the anchor sweep, greedy schemes and
    CP-SAT in the best order, then the recipe's model with the anchor and the order
    free, hinted), the last search getting what the choose method gives the whole model
    (:meth:`tmp.budget.Budget.alone`). ``params.effort`` is the plan's effort.
    Returns the model and the best schedule, its bound the
    better of CP-SAT's and the recipe bound, or None when no placement order was found.
    """
    own = with_bound(own or build_operations(task, design, scene, recipe))
    budget = Budget.alone(params.effort)
    order = plan_order(task, design, own, conflicts=budget.conflicts(), deadline=params.deadline)
    if not order.status.has_order:
        return None
    _placed, options, bound = recipe_schedules(
        task, design, scene, recipe, own=own, order=order, budget=budget, params=params
    )
    if not options:
        return own, no_schedule(own.model, params)
    om, best = min(options, key=lambda o: o[1].makespan or math.inf)
    return om, proven(best, bound)


def recipe_schedules(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    *,
    own: OperationsModel,
    order: Order,
    budget: Budget,
    params: SolveParams,
    say: Callable[[str], None] = _silent,
) -> tuple[tuple[str, ...], list[tuple[OperationsModel, Schedule]], float]:
    """A recipe scheduled from a placement order, from the end of the budget's order
    share: the schedules in the best order (:func:`_ordered_schedules`), then CP-SAT on
    the recipe's own model ``own`` (with its bound, :func:`tmp.bounds.with_bound`), the
    anchor and the order free, hinted with the best (the own share), then time windows
    and changes of order again on the best of all, unless proven (the refine share).
    ``params`` gives the workers, the seed and the mode; ``say`` hears each stage.
    Returns the order, the schedules found with their models, each checked by the
    validator, and the best bound proven for the recipe (its own model's, or the
    recipe bound)."""
    placed, found = _ordered_schedules(task, design, scene, recipe, order, budget, params, say)
    bound = own.model.known_lower_bound
    if found and budget.own > 0 and not cut(params.deadline):
        say(f"{task.name}: CP-SAT on the recipe's model, anchor and order free; {_best(found)}")
        hint = hint_for(own, found[0][1], recipe, placed)
        settings = replace(params, effort=budget.seconds("own"))
        free = solve(own.model, settings, hint=hint, explain=False)
        if free.status.has_solution:
            found.append((own, free))
            bound = max(bound, free.lower_bound or 0.0)
    if found:
        om, best = min(found, key=lambda o: o[1].makespan or math.inf)
        if (best.makespan or 0.0) > bound + 1e-9:
            say(f"{task.name}: time windows again; {_best(found)}, bound {bound}")
            refined = improve_windows(
                om.model, best, _windows(params, budget.seconds("refine"))
            ).schedule
            if refined.makespan is not None and refined.makespan < (best.makespan or 0.0):
                found.append((om, refined))
    for om, s in found:
        check_schedule(om, s)
    return placed, found, bound


def _ordered_schedules(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    order: Order,
    budget: Budget,
    params: SolveParams,
    say: Callable[[str], None],
) -> tuple[tuple[str, ...], list[tuple[OperationsModel, Schedule]]]:
    """The recipe's schedules in its best placement order: the anchor sweep
    (:func:`best_anchor`), greedy schemes over orders and priorities from the anchor it
    keeps (the schedule share), the local search over the greedy scheme's priorities
    from the best (the polish share), CP-SAT on time windows of that schedule in the
    best order (the window share); CP-SAT alone in the windows' time when no greedy
    schedule is found. Returns the order and the schedule found, if any, with its
    model."""
    tries = budget.count(GREEDY_PER_SECOND, "schedule")
    anchored, order, swept, spent = best_anchor(
        task,
        design,
        scene,
        recipe,
        order,
        budget,
        tries=tries // 2,
        params=params,
    )
    say(f"{task.name}: anchor {order.anchor}; greedy schemes over orders and priorities")
    placed, ordered, start = best_order(
        anchored, order.order, max(0, tries - spent), params.seed, params.deadline, swept
    )
    ordered = with_bound(ordered)
    if start is not None:
        trials = budget.count(POLISH_PER_SECOND, "polish")
        say(
            f"{task.name}: local search over the priorities, {trials} trials; best {start.makespan}"
        )
        start = polish(ordered, placed, start, trials, params.seed, params.deadline)
        say(f"{task.name}: CP-SAT on time windows; best {start.makespan}")
        windows = improve_windows(ordered.model, start, _windows(params, budget.seconds("window")))
        return placed, [(ordered, windows.schedule)]
    # No greedy schedule in this order: CP-SAT alone, in the windows' time.
    fixed = solve(ordered.model, replace(params, effort=budget.seconds("window")), explain=False)
    return placed, [(ordered, fixed)] if fixed.status.has_solution else []


def _best(found: list[tuple[OperationsModel, Schedule]]) -> str:
    """The best makespan found so far, for progress lines."""
    return f"best {min(s.makespan or math.inf for _om, s in found)}"


def _windows(params: SolveParams, seconds: float) -> SolveParams:
    """The settings of a time-window search of ``seconds``: the plan's workers, seed and
    deadline, deterministic whatever the plan's mode (its effort is counted in
    deterministic seconds, so it is reproducible)."""
    return SolveParams(
        effort=seconds, workers=params.workers, seed=params.seed, deadline=params.deadline
    )


def best_anchor(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    order: Order,
    budget: Budget,
    *,
    tries: int,
    params: SolveParams,
) -> tuple[OperationsModel, Order, Schedule | None, int]:
    """The recipe's anchor and placement order that schedule best greedily: clingo's
    cheapest order for each anchor (``order`` for its own), one greedy schedule with the
    default priorities and up to SWEEP_TRIES with random ones
    (:func:`tmp.sequence.greedy_for`), at most ``tries`` greedy schedules in all.

    clingo's cost is the human's work, which ties for many anchors (every bare dowel of
    the console) and says nothing of how well the robot's moves and the human's work
    interleave; a schedule does. Each anchor's order search has an equal part of one
    order search's conflict budget. Once one anchor has a schedule, the sweep stops at
    ``params.deadline``, keeping what it has; the seed is ``params.seed``. Returns the
    anchored model, its order, its best greedy schedule (None if none) and the greedy
    schedules spent.
    """
    elements = sorted(anchors(task, design, scene, recipe), key=lambda a: (a != order.anchor, a))
    conflicts = max(1, budget.conflicts() // len(elements))
    each = max(0, min(SWEEP_TRIES, tries // len(elements) - 1))
    best: tuple[float, OperationsModel, Order, Schedule] | None = None
    first: OperationsModel | None = None  # clingo's anchor's model, the fallback
    spent = 0
    for a in elements:
        if best is not None and cut(params.deadline):
            break
        om = build_operations(task, design, scene, recipe, anchors=(a,))
        found = order
        if a == order.anchor:
            first = om
        else:
            found = plan_order(task, design, om, conflicts=conflicts, deadline=params.deadline)
            if not found.status.has_order:
                continue
        model = in_order(om, found.order)
        rng = random.Random(params.seed)
        runs = [greedy_for(model, found.order)]
        runs += [greedy_for(model, found.order, rng) for _ in range(each)]
        spent += len(runs)
        for s in runs:
            if s is not None and s.makespan is not None and (best is None or s.makespan < best[0]):
                best = (s.makespan, om, found, s)
    if best is None:
        om = first or build_operations(task, design, scene, recipe, anchors=(order.anchor,))
        return om, order, None, spent
    return best[1], best[2], best[3], spent
