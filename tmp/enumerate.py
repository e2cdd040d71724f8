"""The enumerate method: a best-first branch and bound over the recipes, each scheduled on
its own from the lowest proven bound up, until no recipe left can enter the best plans
(``docs/outputs.md``); each strategy is represented by its best member (members of one
strategy can differ: in mating, later in motion).
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

from asp.design import Design
from asp.recipes import Recipe
from asp.status import OrderStatus
from asp.strategies import automorphisms, strategy_id
from asp.task import Task
from cpsat import Schedule, SolveParams, SolveStatus, cut
from tmp.best_schedule import no_schedule, schedule_replayed
from tmp.bounds import human_work_bound, recipe_bound
from tmp.budget import order_conflicts
from tmp.operations import OperationsModel, build_operations
from tmp.ranked import Plan, Ranking
from tmp.robot_times import MOTION, NOMINAL, measured
from tmp.scene import Scene
from tmp.sequence import plan_order
from tmp.symmetry import mirror


@dataclass(frozen=True)
class Done:
    """What the branch and bound learnt of one recipe."""

    recipe: Recipe
    strategy: str
    bound: float  # recipe_bound of the recipe
    result: tuple[OperationsModel, Schedule] | None = None  # None: not scheduled
    why: str = ""  # why it was not scheduled
    mirror_of: str = ""  # the recipe scheduled whose model is this one's, renamed


def rank_enumerated(
    task: Task,
    design: Design,
    scene: Scene,
    recipes: Sequence[Recipe],
    params: SolveParams,
    *,
    top: int,
    say: Callable[[str], None],
    strategies: int | None,
    sample: int = 0,
    limit: int | None = None,
) -> Ranking:
    """Best-first branch and bound over the recipes, one plan per strategy.

    Every recipe has a proven bound (``recipe_bound``: the human's side or the robots'
    load, cheap). Recipes are taken from the lowest bound up (:func:`breadth_first`).
    The threshold is the ``top``-th best strategy makespan found so far: a recipe whose
    bound reaches it cannot enter the best ``top``, nor can one whose bound reaches its
    own strategy's best, so neither is scheduled. The ranking is proven when the plans
    are optimal and every recipe scheduled but not chosen has a proven bound no better
    than what it had to beat. Each recipe is scheduled by
    :func:`tmp.best_schedule.schedule_replayed` with ``params`` (on measured robot
    times, the motion-schedule loop); ``sample`` recipes drawn at
    random (``params.seed``) are scheduled whatever their bounds, for the spread. With
    ``limit``, at most that many recipes are scheduled (mirror images are free); the
    rest are reported as unproven when their bounds could have let them rank. When
    ``params.deadline`` comes, the recipes not yet bounded or scheduled are left
    (``why`` "cut") and the ranking says it was cut. ``strategies`` is the count of
    strategies to report.
    """
    group = automorphisms(design)
    motion = scene.robot_times == MOTION
    done: list[Done] = []
    full: dict[str, OperationsModel] = {}  # recipe id -> the recipe's own model
    say(f"{task.name}: {len(recipes)} recipes enumerated; bounding each")
    for k, r in enumerate(recipes):
        if cut(params.deadline):
            say(f"{task.name}: the time limit came after {k} of {len(recipes)} recipes bounded")
            break
        sid = r.strategy or strategy_id(design, group, dict(r.hosts))
        if motion:
            # Bounded before its motion is planned, by the human's work alone: only the
            # recipes scheduled are surveyed.
            full[r.id] = build_operations(task, design, replace(scene, robot_times=NOMINAL), r)
            done.append(Done(r, sid, human_work_bound(full[r.id])))
            continue
        full[r.id] = build_operations(task, design, scene, r)
        done.append(Done(r, sid, recipe_bound(full[r.id])))
    say(f"{task.name}: {len(done)} recipes bounded; best-first branch and bound")
    done = breadth_first(done)
    if sample:
        rng = random.Random(params.seed)
        sampled = set(rng.sample(range(len(done)), min(sample, len(done))))
    else:
        sampled = set()
    done, best = _branch_and_bound(
        task, design, scene, done, full, params, top=top, say=say, sampled=sampled, limit=limit
    )
    by_id = {d.recipe.id: d for d in done}
    plans = []
    for k, (sid, (_m, rid)) in enumerate(sorted(best.items(), key=lambda kv: kv[1])[:top], 1):
        d = by_id[rid]
        assert d.result is not None
        om, s = d.result
        members = sum(1 for x in done if x.strategy == sid and x.result is not None)  # mirrors too
        if motion:
            full[rid] = build_operations(task, design, scene, d.recipe)  # on measured times
        plans.append(
            Plan(
                k,
                d.recipe,
                sid,
                recipe_operations=full[rid],
                scheduled_in=om,
                schedule=s,
                members_scheduled=members,
            )
        )
    return _ranking(task, done, plans, top, strategies, len(done) < len(recipes))


def _branch_and_bound(
    task: Task,
    design: Design,
    scene: Scene,
    done: list[Done],
    full: dict[str, OperationsModel],
    params: SolveParams,
    *,
    top: int,
    say: Callable[[str], None],
    sampled: set[int],
    limit: int | None,
) -> tuple[list[Done], dict[str, tuple[float, str]]]:
    """The recipes of ``done`` (in the order taken) with what was learnt of each, and
    the best makespan of each strategy with the recipe that has it
    (:func:`rank_enumerated`); the ``sampled`` positions are scheduled whatever their
    bounds."""
    done = list(done)
    best: dict[str, tuple[float, str]] = {}  # strategy -> (makespan, recipe id)
    count = 0
    for i, d in enumerate(done):
        kth = sorted(v for v in best.values())[top - 1][0] if len(best) >= top else math.inf
        own = best.get(d.strategy, (math.inf, ""))[0]
        if limit is not None and count >= limit:
            done[i] = replace(d, why="limit")
            continue
        if i not in sampled:
            if d.bound >= kth - 1e-9:
                done[i] = replace(d, why="pruned")
                continue
            if d.bound >= own - 1e-9:
                done[i] = replace(d, why="its strategy has a schedule at its bound")
                continue
        # On measured times each recipe's loop replays its own motions: no twin stands in.
        twin = next(
            (
                x
                for x in done[:i]
                if scene.robot_times != MOTION
                and x.strategy == d.strategy
                and x.result is not None
                and not x.mirror_of
                and mirror(design, x.recipe, full[x.recipe.id], d.recipe, full[d.recipe.id])
            ),
            None,
        )
        if twin is not None:
            # The same scheduling problem renamed: the same optimum and bound.
            done[i] = replace(d, result=twin.result, mirror_of=twin.recipe.id)
            continue
        if cut(params.deadline):
            done[i] = replace(d, why="cut")
            continue
        cutoff = math.inf if i in sampled else min(kth, own)
        if scene.robot_times == MOTION:
            structure = full[d.recipe.id]  # the nominal model: the same mating rules
            if _no_order(task, design, structure, params):
                # No placement order under the mating rules (clingo, at once):
                # infeasible, its motion not worth planning, not counted in the limit.
                done[i] = replace(d, result=(structure, no_schedule(structure.model, params)))
                say(f"{task.name}: recipe {d.recipe.id} has no placement order")
                continue
            say(f"{task.name}: the robot's motions of recipe {d.recipe.id} (#{count + 1})")
            times = measured(task, design, scene, d.recipe, say)  # the builds reuse it
            if times is not None and not times.carried_out:
                # The cell cannot carry it out: no schedule to look for. Its survey
                # counts towards the limit, since it is the cost.
                count += 1
                done[i] = replace(d, why=f"{UNCARRIED}: {times.reason}")
                say(f"{task.name}: recipe {d.recipe.id} {UNCARRIED}: {times.reason}")
                continue
        say(
            f"{task.name}: scheduling recipe {d.recipe.id} (#{count + 1}, bound "
            f"{d.bound:.1f}); best so far {_best_so_far(best, top)}"
        )
        result = schedule_replayed(
            task, design, scene, d.recipe, params, cutoff=cutoff, explain=False
        )
        count += 1
        if result is None:
            done[i] = replace(d, why="no anchor beats what it had to")
            continue
        done[i] = replace(d, result=result)
        s = result[1]
        say(
            f"{task.name}: recipe {d.recipe.id} (strategy {d.strategy}, bound {d.bound:.1f}): "
            f"{s.status}, makespan {s.makespan}"
        )
        if s.status.has_solution and (s.makespan, d.recipe.id) < best.get(
            d.strategy, (math.inf, "")
        ):
            best[d.strategy] = (s.makespan, d.recipe.id)
    return done, best


def _no_order(task: Task, design: Design, om: OperationsModel, params: SolveParams) -> bool:
    """Whether clingo proves the recipe of ``om`` has no placement order, whatever the
    anchor (within the effort's conflicts)."""
    order = plan_order(
        task, design, om, conflicts=order_conflicts(params.effort), deadline=params.deadline
    )
    return order.status is OrderStatus.NONE


def _best_so_far(best: dict[str, tuple[float, str]], top: int) -> str:
    """The best strategy makespans found so far, for progress lines."""
    values = sorted(m for m, _r in best.values())[:top]
    return ", ".join(f"{m:.1f}" for m in values) if values else "none"


def _ranking(
    task: Task,
    done: list[Done],
    plans: list[Plan],
    top: int,
    strategies: int | None,
    short: bool,
) -> Ranking:
    """The ranking of the plans found, with what the search learnt of every recipe;
    ``short``: the deadline came before every recipe was bounded."""
    unproven = _unproven(done, plans, top)
    cut_short = short or any(d.why == "cut" for d in done)
    scheduled = [d for d in done if d.result is not None and not d.mirror_of]
    makespans = [d.result[1].makespan for d in scheduled if d.result[1].status.has_solution]
    spread = (min(makespans), max(makespans)) if makespans else None
    return Ranking(
        task.name,
        "enumerate",
        tuple(plans),
        len(done),
        strategies,
        len(scheduled),
        spread,
        f"over the {len(makespans)} recipes scheduled",
        reason="" if plans else _reason(done),
        proven=bool(plans) and not unproven and not cut_short,
        unproven=tuple(sorted(set(unproven))),
        pruned=sum(
            1
            for d in done
            if d.result is None and d.why not in _LEFT and not d.why.startswith(UNCARRIED)
        ),
        unscheduled=sum(1 for d in done if d.why in _LEFT),
        mirrors=sum(1 for d in done if d.mirror_of),
        cut=cut_short,
    )


def _unproven(done: list[Done], plans: list[Plan], top: int) -> list[str]:
    """The recipes that leave the ranking unproven: one not chosen whose proven bound
    (or, not scheduled within the limit, whose recipe bound) is below what it had to
    beat, and every plan not proven optimal."""
    kth = plans[-1].makespan if len(plans) == top else math.inf
    top_value = {p.strategy: p.makespan for p in plans}
    unproven = []
    for d in done:
        if any(p.recipe.id == d.recipe.id for p in plans):
            continue
        needed = top_value.get(d.strategy, kth)
        if d.result is None:
            if d.why in _LEFT and d.bound < needed - 1e-9:
                unproven.append(d.recipe.id)
            continue
        s = d.result[1]
        if s.status is not SolveStatus.INFEASIBLE and s.lower_bound < needed - 1e-9:
            unproven.append(d.recipe.id)
    unproven += [p.recipe.id for p in plans if p.schedule.status is not SolveStatus.OPTIMAL]
    return unproven


def _reason(done: list[Done]) -> str:
    """Why the search found no plan."""
    timed_out = [
        d.recipe.id
        for d in done
        if d.result is not None and d.result[1].status is SolveStatus.TIMEOUT and not d.mirror_of
    ]
    if any(d.why == "cut" for d in done) or not done:
        return "the time limit came before a plan was found"
    uncarried = [d for d in done if d.why.startswith(UNCARRIED)]
    no_order = [
        d for d in done if d.result is not None and d.result[1].status is SolveStatus.INFEASIBLE
    ]
    if uncarried and all(
        d.why.startswith(UNCARRIED) or d.why == "limit" or d in no_order for d in done
    ):
        left = sum(1 for d in done if d.why == "limit")
        tried = (
            "the one recipe tried cannot"
            if len(uncarried) == 1
            else f"none of the {len(uncarried)} recipes tried can"
        )
        why = uncarried[0].why[len(UNCARRIED) + 2 :]
        others = f"; {len(no_order)} more are infeasible" if no_order else ""
        more = f"; {left} more not tried within --max-recipes" if left else ""
        return f"{tried} be carried out in this cell ({why}){others}{more}"
    left = sum(1 for d in done if d.why == "limit")
    if timed_out or left:
        return (
            f"no schedule found: {_count(len(timed_out), 'recipe')} scheduled without a "
            f"schedule or a proof within the effort ({', '.join(timed_out[:3])}"
            f"{', ...' if len(timed_out) > 3 else ''}), {left} not scheduled within "
            "--max-recipes; a higher --effort or a larger --max-recipes may find one"
        )
    return "no recipe has a schedule (every one is infeasible; see coassembly schedule)"


UNCARRIED = "cannot be carried out in this cell"
"""The start of the ``why`` of a recipe whose survey says the cell cannot carry it out."""

_LEFT = ("limit", "cut")
"""The ``why`` of recipes left unscheduled by the search's end, not by their bounds."""


def _count(n: int, noun: str) -> str:
    """``1 recipe``, ``2 recipes``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def breadth_first(done: list[Done]) -> list[Done]:
    """The recipes from the lowest bound up; among equal bounds, one member of each
    strategy before a second of any.

    A strategy whose first member misses its bound would otherwise have every other
    member of that bound scheduled before the next strategy gets a turn, although a
    schedule of that strategy at the bound would prune them all.
    """
    turn: dict[tuple[float, str], int] = {}
    keyed = []
    for d in sorted(done, key=lambda d: (d.bound, d.strategy, d.recipe.id)):
        k = turn.get((d.bound, d.strategy), 0)
        turn[(d.bound, d.strategy)] = k + 1
        keyed.append(((d.bound, k, d.strategy, d.recipe.id), d))
    return [d for _key, d in sorted(keyed, key=lambda kd: kd[0])]
