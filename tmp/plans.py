"""The best plans: rank recipes by their optimal schedules, one plan per strategy.

Two ways, chosen by the number of recipes (``docs/outputs.md``):

- **enumerate** (up to ENUMERATE_LIMIT recipes): a best-first branch and bound over
  the recipes, each scheduled on its own from the lowest proven bound up, until no
  recipe left can enter the best plans; each strategy is represented by its best
  member (members of one strategy can differ: in mating, later in motion);
- **choose** (many recipes, the console): per plan, clingo first finds the hosts, the
  anchor and the order of placing the elements under the mating rules
  (``tmp.sequence``; none: no plan, and why); the recipe's anchors are swept (clingo's
  order for each, scored by greedy schedules), CP-SAT schedules the recipe in the best
  order, then solves the model with the hosts as choices, hinted with that schedule,
  for a better plan and a bound over every recipe. Hosts that no recipe under the rules
  allows are removed first (the unary rules become domains); a recipe of the whole
  model that the rules reject is cut with clingo's core; the next plans exclude every
  recipe of the strategies already found. ``time_limit`` is per plan there, shared by
  the searches (``ORDER_SHARE``, ``SCHEDULE_SHARE``, ``POLISH_SHARE``,
  ``WINDOW_SHARE``, ``OWN_SHARE``, ``REFINE_SHARE``, the rest).
"""

from __future__ import annotations

import math
import random
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from asp.design import Design
from asp.recipes import (
    Recipe,
    build_recipe,
    check_recipe,
    count_without_rules,
    enumerate_recipes,
    host_domains,
)
from asp.sequence import Order
from asp.strategies import act, automorphisms, strategy_id
from asp.task import Task
from cpsat import (
    Forbidden,
    Guard,
    Schedule,
    SchedulingModel,
    SolveStatus,
    improve_windows,
    solve,
    validate,
)
from tmp.bounds import ramp_up_idle, recipe_bound, with_bound
from tmp.mating import flat_units
from tmp.operations import OperationsModel, build_operations
from tmp.scene import Scene
from tmp.sequence import (
    COST_UNITS_PER_SECOND,
    best_order,
    greedy_for,
    hint_for,
    in_order,
    plan_order,
    polish,
    why_no_order,
)
from tmp.symmetry import canonical, mirror, start_orders, symmetry_group

ENUMERATE_LIMIT = 5000
"""int: Tasks with at most this many recipes are ranked by branch and bound over them."""

ORDER_SHARE = 0.1
"""float: The share of a plan's time limit (choose) for the placement order search."""

ORDER_CONFLICTS_PER_SECOND = 20_000
"""int: clingo's conflicts per second of that share: the order search stops at this
budget (reproducible) or at the share's wall clock, whichever comes first (about
30 000 conflicts a second on the console)."""

SCHEDULE_SHARE = 0.2
"""float: The share for scheduling the recipe found in an order: a better order and
schedule by greedy schemes (GREEDY_PER_SECOND)."""

POLISH_SHARE = 0.25
"""float: The share for the local search over the greedy scheme's priorities from the
best greedy schedule (:func:`tmp.sequence.polish`), POLISH_PER_SECOND trials a second.
On the console it is what closes most one-second slivers of idle before the holds,
which CP-SAT on the whole recipe does not do in this time."""

POLISH_PER_SECOND = 80
"""int: Trial schedules of that local search per second of its share, a count so that
runs are reproducible. A trial takes 11 to 15 ms on the console, so the count can
outrun the share itself; the cap behind it is the share's end on the clock, which
carries over what the order search and the greedy schemes left: on the console's 60 s
plan, 1200 trials take 14.2 s with 20.0 s left to the cap when they start."""

WINDOW_SHARE = 0.2
"""float: The share for CP-SAT on time windows of the best schedule, in the best order
(:func:`cpsat.improve_windows`, in deterministic seconds and a charge per solve by
the model's size, so reproducible; the end of the next share on the clock is a cap
behind it): it closes slivers the local search leaves, a window or a change of order
at a time."""

OWN_SHARE = 0.1
"""float: The share for the recipe's own model (anchor and order free), hinted with the
best schedule so far. The rest goes to the whole model (hosts and anchor free), hinted
with the best. The plan's time limit is also a cap on its wall-clock time (a search it
stops is not reproducible)."""

REFINE_SHARE = 0.05
"""float: The share for time windows and changes of order again
(:func:`cpsat.improve_windows`), on the best schedule after the recipe's own model,
when it is not proven: on the console CP-SAT on the own model takes the windows'
schedule a few seconds shorter, and its last one-second sliver is one that only a
change of order closes."""

GREEDY_PER_SECOND = 30
"""int: Greedy schedules of the recipe found (other orders, other priorities) tried per
second of the greedy share, a count so that runs are reproducible: about a third of
that share on the console (a greedy schedule of its 500 operations takes about 10 ms);
the share's wall clock is a cap behind it."""

SWEEP_TRIES = 8
"""int: At most this many greedy schedules with random priorities per anchor when a
recipe's anchors are swept, besides one with the default priorities; the sweep takes
at most half of the greedy share's count, the rest goes to the hill climb from the
anchor it keeps. The anchor clingo finds cheapest is often not the one that schedules
best."""

CHECK_SHARE = 0.05
"""float: The share of a plan's wall-clock cap kept for reading and validating schedules."""

MIN_WALL = 1.0
"""float: The least wall-clock seconds the whole model gets, even past the plan's limit."""


@dataclass(frozen=True)
class Plan:
    """One ranked plan: a recipe, its strategy and its schedule."""

    rank: int
    recipe: Recipe
    strategy: str
    operations: OperationsModel
    schedule: Schedule
    members_scheduled: int  # how many recipes of the strategy were scheduled

    @property
    def makespan(self) -> float:
        assert self.schedule.makespan is not None
        return self.schedule.makespan


@dataclass(frozen=True)
class Ranking:
    """The best plans and what the choice of recipe is worth."""

    task: str
    method: str  # "enumerate" or "choose"
    plans: tuple[Plan, ...]
    recipes: int | None
    strategies: int | None
    scheduled: int  # schedules solved
    spread: tuple[float, float] | None  # best and worst makespan over the recipes scheduled
    spread_note: str
    cuts: int = 0  # recipes the rules rejected and cut from the model
    reason: str = ""  # why there is no plan, when there is none
    proven: bool = False  # the plans are the best ``top`` strategies, each optimal
    unproven: tuple[str, ...] = ()  # recipes whose schedules leave the ranking unproven
    pruned: int = 0  # recipes not scheduled: their bounds show they cannot rank
    mirrors: int = 0  # recipes not scheduled: the model of one scheduled, renamed
    unscheduled: int = 0  # recipes left when the limit on schedules was reached


def no_schedule(model: SchedulingModel, seed: int, workers: int, time_limit: float) -> Schedule:
    """The result for a model proven to have no schedule without solving it (clingo
    found no placement order)."""
    return Schedule(
        status=SolveStatus.INFEASIBLE,
        makespan=None,
        lower_bound=0.0,
        gap=None,
        wall_time=0.0,
        deterministic_time=0.0,
        agents=model.agents,
        choices=(),
        orders=(),
        operations=(),
        spans=(),
        objectives=(),
        conflict=(),
        seed=seed,
        workers=workers,
        time_limit=float(time_limit),
    )


def _solve_anchor(
    design: Design,
    recipe: Recipe,
    om: OperationsModel,
    anchor: str,
    time_limit: float,
    workers: int,
    seed: int,
    deterministic: bool,
) -> Schedule:
    """One anchor's model, solved; if not closed, solved again with its symmetries broken.

    Before that, the human-side bound is sharpened with the ramp-up idle
    (tmp.bounds.ramp_up_idle), which may close the gap at once. Breaking symmetries
    first would make good schedules harder to find; once one is in hand, its canonical
    image (tmp.symmetry) is the hint of the second solve, which only has to refute the
    mirror images of one schedule per orbit. Both bounds are bounds of the same
    optimum: the better is kept.
    """
    s = solve(
        om.model,
        time_limit=time_limit,
        workers=workers,
        seed=seed,
        deterministic=deterministic,
        explain=False,
    )
    if s.status in (SolveStatus.OPTIMAL, SolveStatus.INFEASIBLE):
        return s
    # A sharper human-side bound, worth its short solves only now.
    ramped = recipe_bound(om, ramp_up_idle(om))
    if ramped > om.model.known_lower_bound:
        om = replace(om, model=replace(om.model, known_lower_bound=ramped))
        s = replace(s, lower_bound=max(s.lower_bound, ramped))
        if s.makespan is not None and s.lower_bound >= s.makespan - 1e-9:
            return replace(s, status=SolveStatus.OPTIMAL, lower_bound=s.makespan, gap=0.0)
    group = symmetry_group(design, recipe, om, anchor)
    if len(group) < 2:
        return s
    broken = replace(om.model, start_orders=start_orders(design, om, group))
    hint = canonical(s, design, om, group) if s.status.has_solution else None
    t = solve(
        broken,
        time_limit=time_limit,
        workers=workers,
        seed=seed,
        deterministic=deterministic,
        hint=hint,
        explain=False,
    )
    if t.status is SolveStatus.INFEASIBLE:
        return t
    best = (
        t if t.status.has_solution and (not s.status.has_solution or t.makespan < s.makespan) else s
    )
    bound = max(s.lower_bound, t.lower_bound)
    if best.makespan is None:
        return replace(best, lower_bound=bound)
    closed = t.status is SolveStatus.OPTIMAL or bound >= best.makespan - 1e-9
    return replace(
        best,
        status=SolveStatus.OPTIMAL if closed else SolveStatus.FEASIBLE,
        lower_bound=min(bound, best.makespan),
        gap=(best.makespan - min(bound, best.makespan)) / best.makespan if best.makespan else 0.0,
        wall_time=s.wall_time + t.wall_time,
    )


def schedule_one(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    time_limit: float,
    workers: int,
    seed: int,
    deterministic: bool = True,
    cutoff: float = math.inf,
    explain: bool = True,
) -> tuple[OperationsModel, Schedule] | None:
    """The best schedule of one recipe, validated: branch and bound over the anchor.

    Each anchor gives a smaller model with its own proven bound (tmp.bounds.recipe_bound);
    anchors are solved from the lowest bound up, each with the whole ``time_limit``
    (twice when the symmetry-broken second solve runs), skipping an anchor whose model
    is the mirror image of one solved (tmp.symmetry.mirror),
    and one whose bound is no better than the best makespan found, or than ``cutoff``
    (a makespan the caller already has elsewhere), is pruned. The result is optimal
    when every anchor was solved to optimality (or proven infeasible) or pruned; its
    bound is the least of what was proven per anchor. None when ``cutoff`` pruned
    every anchor: no schedule of this recipe beats it. Without ``explain``, a recipe with
    no schedule is not explained (the ranking does not need to know why).
    """
    anchors = _anchors(design, recipe)
    models = {
        a: with_bound(build_operations(task, design, scene, recipe, anchors=(a,))) for a in anchors
    }
    order = sorted(anchors, key=lambda a: (models[a].model.known_lower_bound, a))
    best: tuple[OperationsModel, Schedule] | None = None
    proven: list[float] = []
    closed = True
    solved: list[str] = []
    last: Schedule | None = None
    for a in order:
        om = models[a]
        bound = om.model.known_lower_bound
        incumbent = min(cutoff, best[1].makespan if best is not None else math.inf)
        if bound >= incumbent - 1e-9:
            proven.append(bound)
            continue
        # An anchor whose model is the mirror image of one solved has the same optimum.
        if any(mirror(design, recipe, models[x], recipe, om, (x, a)) for x in solved):
            continue
        solved.append(a)
        if plan_order(task, design, om, timeout=time_limit).status == "none":
            # Proven by clingo: no placement order with this anchor.
            last = no_schedule(om.model, seed, workers, time_limit)
            continue
        s = last = _solve_anchor(design, recipe, om, a, time_limit, workers, seed, deterministic)
        closed &= s.status in (SolveStatus.OPTIMAL, SolveStatus.INFEASIBLE)
        if s.status == SolveStatus.INFEASIBLE:
            continue
        proven.append(s.lower_bound if s.status.has_solution else bound)
        if s.status.has_solution:
            problems = validate(om.model, s)
            if problems:
                raise AssertionError(
                    f"the schedule of {recipe.id} breaks its model: {problems[:3]}"
                )
            if best is None or s.makespan < best[1].makespan:
                best = (om, s)
    if best is None:
        if proven and closed and min(proven) >= cutoff - 1e-9:
            return None
        om = with_bound(build_operations(task, design, scene, recipe))
        if not explain and last is not None:
            return om, replace(
                last, status=SolveStatus.INFEASIBLE if closed else SolveStatus.TIMEOUT
            )
        # No anchor has a schedule: say why with the whole model's conflict.
        return om, solve(
            om.model, time_limit=time_limit, workers=workers, seed=seed, deterministic=deterministic
        )
    om, s = best
    assert s.makespan is not None
    bound = min([*proven, s.makespan])
    status = SolveStatus.OPTIMAL if closed or bound >= s.makespan - 1e-9 else SolveStatus.FEASIBLE
    gap = (s.makespan - bound) / s.makespan if s.makespan else 0.0
    return om, replace(s, status=status, lower_bound=bound, gap=gap)


def rank(
    task: Task,
    design: Design,
    scene: Scene,
    rules: Sequence[str | Path] = (),
    top: int = 3,
    time_limit: float = 10.0,
    workers: int = 1,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
    method: str | None = None,
    sample: int = 0,
    deterministic: bool = True,
    limit: int | None = None,
) -> Ranking:
    """The ``top`` best plans, one per strategy (module docstring).

    ``time_limit`` is per CP-SAT solve (enumerate) or per plan (choose); ``sample``
    random recipes are also scheduled on their own, to report the spread; ``limit``
    caps the recipes the enumerate method schedules (a count, so that runs stay
    reproducible).
    """
    say = progress or (lambda _m: None)
    counted = not rules and task.parts_mode != "manual"
    many = counted and count_without_rules(design) > ENUMERATE_LIMIT
    # Without rules the counts are exact at once: do not list recipes the choose method
    # does not use.
    first = enumerate_recipes(
        task, design, rules, limit=1 if many and method != "enumerate" else ENUMERATE_LIMIT + 1
    )
    if first.status != "ok":
        return Ranking(task.name, "enumerate", (), 0, 0, 0, None, "", reason=first.reason)
    few = not many and first.enumerated <= ENUMERATE_LIMIT and not first.truncated
    chosen = method or ("enumerate" if few else "choose")
    if chosen == "enumerate":
        if not few:
            first = enumerate_recipes(task, design, rules, limit=0)
        return _rank_enumerated(
            task,
            design,
            scene,
            first.recipes,
            top,
            time_limit,
            workers,
            seed,
            say,
            first.distinct,
            deterministic,
            sample,
            limit,
        )
    return _rank_chosen(
        task,
        design,
        scene,
        rules,
        top,
        time_limit,
        workers,
        seed,
        say,
        first,
        sample,
        deterministic,
    )


@dataclass(frozen=True)
class _Done:
    """What the branch and bound learnt of one recipe."""

    recipe: Recipe
    strategy: str
    bound: float  # recipe_bound of the recipe
    result: tuple[OperationsModel, Schedule] | None = None  # None: not scheduled
    why: str = ""  # why it was not scheduled
    mirror_of: str = ""  # the recipe scheduled whose model is this one's, renamed


def _rank_enumerated(
    task,
    design,
    scene,
    recipes,
    top,
    time_limit,
    workers,
    seed,
    say,
    strategies,
    deterministic,
    sample=0,
    limit=None,
) -> Ranking:
    """Best-first branch and bound over the recipes, one plan per strategy.

    Every recipe has a proven bound (``recipe_bound``: the human's side or the robots' load, cheap). Recipes are taken
    from the lowest bound up. The threshold is the ``top``-th best strategy makespan
    found so far: a recipe whose bound reaches it cannot enter the best ``top``, nor
    can one whose bound reaches its own strategy's best, so neither is scheduled. The
    ranking is proven when the plans are optimal and every recipe scheduled but not
    chosen has a proven bound no better than what it had to beat. With ``limit``, at
    most that many recipes are scheduled (mirror images are free); the rest are reported
    as unproven when their bounds could have let them rank.
    """
    group = automorphisms(design)
    done: list[_Done] = []
    full: dict[str, OperationsModel] = {}
    for r in recipes:
        sid = r.strategy or strategy_id(design, group, dict(r.hosts))
        full[r.id] = build_operations(task, design, scene, r)
        done.append(_Done(r, sid, recipe_bound(full[r.id])))
    say(f"{task.name}: {len(recipes)} recipes bounded; best-first branch and bound")
    done = _breadth_first(done)
    best: dict[str, tuple[float, str]] = {}  # strategy -> (makespan, recipe id)
    if sample:
        rng = random.Random(seed)
        sampled = set(rng.sample(range(len(done)), min(sample, len(done))))
    else:
        sampled = set()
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
        twin = next(
            (
                x
                for x in done[:i]
                if x.strategy == d.strategy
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
        cutoff = math.inf if i in sampled else min(kth, own)
        result = schedule_one(
            task,
            design,
            scene,
            d.recipe,
            time_limit,
            workers,
            seed,
            deterministic,
            cutoff=cutoff,
            explain=False,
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
    by_id = {d.recipe.id: d for d in done}
    ordered = sorted(best.items(), key=lambda kv: kv[1])[:top]
    plans = []
    for k, (sid, (_m, rid)) in enumerate(ordered, 1):
        d = by_id[rid]
        assert d.result is not None
        om, s = d.result
        members = sum(1 for x in done if x.strategy == sid and x.result is not None)  # mirrors too
        plans.append(Plan(k, d.recipe, sid, om, s, members))
    kth = plans[-1].makespan if len(plans) == top else math.inf
    top_value = {p.strategy: p.makespan for p in plans}
    unproven = []
    for d in done:
        if any(p.recipe.id == d.recipe.id for p in plans):
            continue
        needed = top_value.get(d.strategy, kth)
        if d.result is None:
            if d.why == "limit" and d.bound < needed - 1e-9:
                unproven.append(d.recipe.id)
            continue
        s = d.result[1]
        if s.status is not SolveStatus.INFEASIBLE and s.lower_bound < needed - 1e-9:
            unproven.append(d.recipe.id)
    unproven += [p.recipe.id for p in plans if p.schedule.status is not SolveStatus.OPTIMAL]
    scheduled = [d for d in done if d.result is not None and not d.mirror_of]
    makespans = [d.result[1].makespan for d in scheduled if d.result[1].status.has_solution]
    spread = (min(makespans), max(makespans)) if makespans else None
    timed_out = [
        d.recipe.id
        for d in done
        if d.result is not None and d.result[1].status is SolveStatus.TIMEOUT and not d.mirror_of
    ]
    left = sum(1 for d in done if d.why == "limit")
    if plans:
        reason = ""
    elif timed_out or left:
        reason = (
            f"no schedule found: {_count(len(timed_out), 'recipe')} scheduled without a "
            f"schedule or a proof within --time-limit ({', '.join(timed_out[:3])}"
            f"{', ...' if len(timed_out) > 3 else ''}), {left} not scheduled within "
            "--max-recipes; a longer --time-limit or a larger --max-recipes may find one"
        )
    else:
        reason = "no recipe has a schedule (every one is infeasible; see coassembly schedule)"
    return Ranking(
        task.name,
        "enumerate",
        tuple(plans),
        len(recipes),
        strategies,
        len(scheduled),
        spread,
        f"over the {len(makespans)} recipes scheduled",
        reason=reason,
        proven=bool(plans) and not unproven,
        unproven=tuple(sorted(set(unproven))),
        pruned=sum(1 for d in done if d.result is None and d.why != "limit"),
        unscheduled=sum(1 for d in done if d.why == "limit"),
        mirrors=sum(1 for d in done if d.mirror_of),
    )


def _count(n: int, noun: str) -> str:
    """``1 recipe``, ``2 recipes``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _breadth_first(done: list[_Done]) -> list[_Done]:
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


def _rank_chosen(
    task, design, scene, rules, top, time_limit, workers, seed, say, first, sample, deterministic
) -> Ranking:
    clock = time.perf_counter()  # each plan's wall clock; the first's counts the model
    group = automorphisms(design)
    checked = bool(rules) or task.parts_mode == "manual"
    domains = host_domains(task, design, rules) if checked else None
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
        order = plan_order(
            task, design, base, rules, excluded, ORDER_SHARE * time_limit, _conflicts(time_limit)
        )
        if order.status == "none":
            reason = why_no_order(base, order)
            break
        if order.status == "unknown":
            reason = f"no placement order found within {ORDER_SHARE * time_limit:.1f} s"
            break
        assert order.cost is not None
        say(
            f"{task.name}: placement order ({order.status}, the hosts' human work "
            f"{order.cost / COST_UNITS_PER_SECOND:.1f} s), anchor {order.anchor}; "
            "sweeping the recipe's anchors"
        )
        recipe = build_recipe(design, dict(order.hosts))
        placed, schedules, _bound = _recipe_schedules(
            task,
            design,
            scene,
            recipe,
            with_bound(build_operations(task, design, scene, recipe)),
            order,
            clock,
            time_limit,
            OWN_SHARE,
            workers,
            seed,
            deterministic,
        )
        solved += 2
        found: list[tuple[OperationsModel, Schedule, Recipe]] = [
            (om, s, recipe) for om, s in schedules
        ]
        hint = None
        if found:
            best = min((s for _om, s in schedules), key=lambda s: s.makespan or math.inf)
            hint = hint_for(base, best, recipe, placed)
            say(f"{task.name}: that recipe: " + ", ".join(f"{s.makespan}" for _om, s in schedules))
        # The whole model, hosts and anchor free, from that schedule: a better plan or a
        # bound over every recipe not excluded.
        model = replace(
            base.model, forbidden=(*base.model.forbidden, *cuts), known_lower_bound=bound
        )
        whole = solve(
            model,
            time_limit=(
                1
                - ORDER_SHARE
                - SCHEDULE_SHARE
                - POLISH_SHARE
                - WINDOW_SHARE
                - OWN_SHARE
                - REFINE_SHARE
            )
            * time_limit,
            workers=workers,
            seed=seed,
            deterministic=deterministic,
            hint=hint,
            explain=False,
            wall_limit=max(
                (1 - CHECK_SHARE) * time_limit - (time.perf_counter() - clock), MIN_WALL
            ),
        )
        solved += 1
        if whole.status.has_solution:
            _check(replace(base, model=model), whole)
            hosts = {b: hs[0] for b, hs in base.candidates if len(hs) == 1}
            hosts.update({n[len("host:") :]: o for n, o in whole.choices if n.startswith("host:")})
            ok, core = check_recipe(task, design, rules, hosts) if checked else (True, ())
            if ok:
                found.append((replace(base, model=model), whole, build_recipe(design, hosts)))
            else:
                cut_count += 1
                cuts.append(
                    Forbidden(
                        tuple(Guard.pick(f"host:{b}", h) for b, h in core), "rejected by the rules"
                    )
                )
        if not found:
            reason = "no schedule of the placement order found within the time limit"
            break
        om, s, recipe = min(found, key=lambda f: f[1].makespan)
        s = _proven(s, max(bound, whole.lower_bound))
        hosts = dict(recipe.hosts)
        sid = strategy_id(design, group, hosts)
        recipe = replace(recipe, strategy=sid)
        plans.append(Plan(len(plans) + 1, recipe, sid, replace(om, recipe=recipe), s, 1))
        say(
            f"{task.name}: plan {len(plans)}: {s.status}, makespan {s.makespan}, bound {s.lower_bound}"
        )
        # The next plan comes from another strategy: exclude every image of this recipe.
        clock = time.perf_counter()
        images = {tuple(sorted(act(sigma, hosts).items())) for sigma in group}
        for image in sorted(images):
            img = dict(image)
            cuts.append(
                Forbidden(
                    tuple(Guard.pick(f"host:{b}", img[b]) for b in variable),
                    f"strategy {sid} found",
                )
            )
            excluded.append(tuple((b, img[b]) for b in variable))
    spread = None
    note = ""
    if sample:
        rng = random.Random(seed)
        makespans = []
        unordered = 0
        for i in range(sample):
            hosts = {
                b: rng.choice(sorted({c.component for c in design.joined(b)}))
                for b, _t in design.brackets
            }
            r = build_recipe(design, hosts)
            if checked:
                ok, _core = check_recipe(task, design, rules, hosts)
                if not ok:
                    continue
            own = build_operations(task, design, scene, r)
            if plan_order(task, design, own, timeout=ORDER_SHARE * time_limit).status == "none":
                unordered += 1
                say(f"{task.name}: random recipe {i + 1}/{sample}: no placement order")
                continue
            _om, s2 = schedule_one(task, design, scene, r, time_limit, workers, seed, deterministic)
            solved += 1
            if s2.status.has_solution:
                makespans.append(s2.makespan)
            say(f"{task.name}: random recipe {i + 1}/{sample}: {s2.status}, makespan {s2.makespan}")
        if makespans:
            spread = (min(makespans), max(makespans))
            note = (
                f"over {len(makespans)} random recipes, each scheduled on its own "
                f"({unordered} of {sample} have no placement order)"
            )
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


def _recipe_schedules(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    own: OperationsModel,
    order: Order,
    clock: float,
    time_limit: float,
    own_share: float,
    workers: int,
    seed: int,
    deterministic: bool,
) -> tuple[tuple[str, ...], list[tuple[OperationsModel, Schedule]], float]:
    """A recipe scheduled from a placement order, from ``clock`` + ORDER_SHARE of
    ``time_limit``: the anchor sweep (:func:`_best_anchor`), greedy schemes over orders
    and priorities from the anchor it keeps (SCHEDULE_SHARE), the local search over the
    greedy scheme's priorities from the best (POLISH_SHARE), CP-SAT on time windows of
    that schedule in the best order (WINDOW_SHARE), then CP-SAT on the recipe's own
    model ``own`` (with its bound, :func:`tmp.bounds.with_bound`), the anchor and the order free,
    hinted with the best (``own_share``), then time windows and changes of order again
    on the best of all, unless proven (REFINE_SHARE). Returns the order, the schedules
    found with their models, each checked by the validator, and the best bound proven
    for the recipe (its own model's, or the recipe bound)."""
    greedy_until = clock + (ORDER_SHARE + SCHEDULE_SHARE) * time_limit
    tries = round(GREEDY_PER_SECOND * SCHEDULE_SHARE * time_limit)
    anchored, order, swept, spent = _best_anchor(
        task, design, scene, recipe, order, time_limit, tries // 2, seed, greedy_until
    )
    placed, ordered, start = best_order(
        anchored, order.order, max(0, tries - spent), seed, greedy_until, swept
    )
    ordered = with_bound(ordered)
    found: list[tuple[OperationsModel, Schedule]] = []
    if start is not None:
        polish_until = clock + (ORDER_SHARE + SCHEDULE_SHARE + POLISH_SHARE) * time_limit
        trials = round(POLISH_PER_SECOND * POLISH_SHARE * time_limit)
        start = polish(ordered, placed, start, trials, seed, polish_until)
        windows = improve_windows(
            ordered.model,
            start,
            time_limit=WINDOW_SHARE * time_limit,
            # A backstop: what the own model's stage would have, after the share.
            deadline=polish_until + (WINDOW_SHARE + own_share) * time_limit,
            seed=seed,
            workers=workers,
        )
        found.append((ordered, windows.schedule))
    else:
        # No greedy schedule in this order: CP-SAT alone, in the windows' time.
        fixed = solve(
            ordered.model,
            time_limit=WINDOW_SHARE * time_limit,
            workers=workers,
            seed=seed,
            deterministic=deterministic,
            explain=False,
            wall_limit=WINDOW_SHARE * time_limit,
        )
        if fixed.status.has_solution:
            found.append((ordered, fixed))
    bound = own.model.known_lower_bound
    wall = (
        clock
        + (ORDER_SHARE + SCHEDULE_SHARE + POLISH_SHARE + WINDOW_SHARE + own_share) * time_limit
    )
    if found and own_share > 0:
        best = found[0][1]
        free = solve(
            own.model,
            time_limit=own_share * time_limit,
            workers=workers,
            seed=seed,
            deterministic=deterministic,
            hint=hint_for(own, best, recipe, placed),
            explain=False,
            wall_limit=max(wall - time.perf_counter(), MIN_WALL),
        )
        if free.status.has_solution:
            found.append((own, free))
            bound = max(bound, free.lower_bound or 0.0)
    if found:
        om, best = min(found, key=lambda o: o[1].makespan or math.inf)
        if (best.makespan or 0.0) > bound + 1e-9:
            refined = improve_windows(
                om.model,
                best,
                time_limit=REFINE_SHARE * time_limit,
                # A backstop: what the check share adds to the refinement's own.
                deadline=max(wall, time.perf_counter()) + (REFINE_SHARE + CHECK_SHARE) * time_limit,
                seed=seed,
                workers=workers,
            ).schedule
            if refined.makespan is not None and refined.makespan < (best.makespan or 0.0):
                found.append((om, refined))
    for om, s in found:
        _check(om, s)
    return placed, found, bound


def _best_anchor(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    order: Order,
    time_limit: float,
    tries: int,
    seed: int,
    deadline: float,
) -> tuple[OperationsModel, Order, Schedule | None, int]:
    """The recipe's anchor and placement order that schedule best greedily: clingo's
    cheapest order for each anchor (``order`` for its own), one greedy schedule with the
    default priorities and up to SWEEP_TRIES with random ones
    (:func:`tmp.sequence.greedy_for`), at most ``tries`` greedy schedules in all.

    clingo's cost is the human's work, which ties for many anchors (every bare dowel of
    the console) and says nothing of how well the robot's moves and the human's work
    interleave; a schedule does. Each anchor's order search has an equal part of one
    order search's conflict budget (reproducible; one order share of the clock as a
    backstop). Once one anchor has a schedule, the sweep stops at ``deadline`` on the
    clock, keeping what it has. Returns the anchored model, its order, its best greedy
    schedule (None if none) and the greedy schedules spent.
    """
    anchors = sorted(_anchors(design, recipe), key=lambda a: (a != order.anchor, a))
    conflicts = max(1, _conflicts(time_limit) // len(anchors))
    each = max(0, min(SWEEP_TRIES, tries // len(anchors) - 1))
    best: tuple[float, OperationsModel, Order, Schedule] | None = None
    first: OperationsModel | None = None  # clingo's anchor's model, the fallback
    spent = 0
    for a in anchors:
        if best is not None and time.perf_counter() > deadline:
            break
        om = build_operations(task, design, scene, recipe, anchors=(a,))
        found = order
        if a == order.anchor:
            first = om
        else:
            found = plan_order(
                task, design, om, timeout=ORDER_SHARE * time_limit, conflicts=conflicts
            )
            if found.status in ("none", "unknown"):
                continue
        model = in_order(om, found.order)
        rng = random.Random(seed)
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


def _anchors(design: Design, recipe: Recipe) -> list[str]:
    """The elements of a recipe that may be its anchor: all but the members of flats,
    which are joined at a spot and placed with their flat."""
    flats = flat_units(design)
    return [e.id for e in recipe.elements if e.id not in flats]


def schedule_by_order(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    time_limit: float = 10.0,
    workers: int = 1,
    seed: int = 0,
    deterministic: bool = True,
    own: OperationsModel | None = None,
) -> tuple[OperationsModel, Schedule] | None:
    """One recipe scheduled the way the choose method schedules the recipe it finds,
    for recipes too large for :func:`schedule_one`'s search over anchors; ``own`` is
    the recipe's operations model when the caller has built it already.

    clingo finds the recipe's cheapest anchor and placement order; the recipe is
    scheduled from it (:func:`_recipe_schedules`: the anchor sweep, greedy schemes and
    CP-SAT in the best order, then the recipe's model with the anchor and the order free, hinted), the
    last search getting what the choose method gives the whole model. ``time_limit``
    is also a wall-clock cap. Returns the model and the best schedule, its bound the
    better of CP-SAT's and the recipe bound, or None when no placement order was found.
    """
    clock = time.perf_counter()
    own = with_bound(own or build_operations(task, design, scene, recipe))
    order = plan_order(
        task, design, own, timeout=ORDER_SHARE * time_limit, conflicts=_conflicts(time_limit)
    )
    if order.status in ("none", "unknown"):
        return None
    _placed, options, proven = _recipe_schedules(
        task,
        design,
        scene,
        recipe,
        own,
        order,
        clock,
        time_limit,
        1 - ORDER_SHARE - SCHEDULE_SHARE - POLISH_SHARE - WINDOW_SHARE - REFINE_SHARE - CHECK_SHARE,
        workers,
        seed,
        deterministic,
    )
    if not options:
        return own, no_schedule(own.model, seed, workers, time_limit)
    om, best = min(options, key=lambda o: o[1].makespan or math.inf)
    return om, _proven(best, proven)


def _proven(s: Schedule, bound: float) -> Schedule:
    """A schedule with ``bound`` as its proven bound: optimal when it reaches the
    makespan, with the gap."""
    assert s.makespan is not None
    return replace(
        s,
        status=SolveStatus.OPTIMAL if bound >= s.makespan - 1e-9 else SolveStatus.FEASIBLE,
        lower_bound=bound,
        gap=(s.makespan - bound) / s.makespan if s.makespan else 0.0,
    )


def _conflicts(time_limit: float) -> int:
    """clingo's budget for the placement order search of a plan."""
    return max(1, round(ORDER_CONFLICTS_PER_SECOND * ORDER_SHARE * time_limit))


def _check(om: OperationsModel, s: Schedule) -> None:
    """Stop if a schedule breaks its model (a bug, never an outcome)."""
    problems = validate(om.model, s)
    if problems:
        raise AssertionError(f"the schedule breaks its model: {problems[:3]}")


def sequential_time(schedule: Schedule) -> float:
    """The seed's lead time: every operation one after another."""
    return math.fsum(op.end - op.start for op in schedule.operations)
