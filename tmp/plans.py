"""The best plans: rank recipes by their optimal schedules, one plan per strategy.

Two ways, chosen by the number of recipes (``docs/outputs.md``):

- **enumerate** (few recipes): schedule every recipe on its own, keep each strategy's
  best member (members of one strategy can differ: in mating, later in motion), rank
  the strategies by makespan;
- **choose** (many recipes, the console): per plan, clingo first finds the hosts, the
  anchor and the order of placing the elements under the mating rules
  (``tmp.sequence``; none: no plan, and why); CP-SAT schedules that recipe in that
  order, then solves the model with the hosts as choices, hinted with that schedule,
  for a better plan and a bound over every recipe. Hosts that no recipe under the rules
  allows are removed first (the unary rules become domains); a recipe of the whole
  model that the rules reject is cut with clingo's core; the next plans exclude every
  recipe of the strategies already found. ``time_limit`` is per plan there, shared by
  the three searches (``ORDER_SHARE``, ``SCHEDULE_SHARE``, the rest).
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
from asp.strategies import act, automorphisms, strategy_id
from asp.task import Task
from cpsat import Forbidden, Guard, Schedule, SolveStatus, solve, validate
from tmp.operations import OperationsModel, build_operations, human_idle_bound
from tmp.scene import Scene
from tmp.sequence import (
    COST_UNITS_PER_SECOND,
    best_order,
    hint_for,
    plan_order,
    why_no_order,
)

ENUMERATE_LIMIT = 64
"""int: Tasks with at most this many recipes are ranked by scheduling every recipe."""

ORDER_SHARE = 0.1
"""float: The share of a plan's time limit (choose) for the placement order search."""

SCHEDULE_SHARE = 0.2
"""float: The share for scheduling the recipe found: half for a better order of it
(greedy schedules, at most ORDER_TRIES), half for CP-SAT in the best order. The rest
goes to the whole model (hosts and anchor free), hinted with that schedule. The plan's
time limit is also a cap on its wall-clock time (a search it stops is not
reproducible)."""

ORDER_TRIES = 200
"""int: Orders of the recipe found that are scheduled greedily in search of a better one."""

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


def _with_bound(om: OperationsModel) -> OperationsModel:
    """The model with the human-side bound (tmp.operations) as a known lower bound."""
    bound = human_idle_bound(om)
    if bound <= 0:
        return om
    return replace(om, model=replace(om.model, known_lower_bound=bound))


def schedule_one(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    time_limit: float,
    workers: int,
    seed: int,
    deterministic: bool = True,
) -> tuple[OperationsModel, Schedule]:
    """The best schedule of one recipe, validated: branch and bound over the anchor.

    Each anchor gives a smaller model with its own proven bound (human_idle_bound);
    anchors are solved from the lowest bound up, each with the whole ``time_limit``,
    and one whose bound is no better than the best makespan found is pruned. The
    result is optimal when every anchor was solved to optimality (or proven
    infeasible) or pruned; its bound is the least of what was proven per anchor.
    """
    anchors = [e.id for e in recipe.elements]
    models = {
        a: _with_bound(build_operations(task, design, scene, recipe, anchors=(a,))) for a in anchors
    }
    order = sorted(anchors, key=lambda a: (models[a].model.known_lower_bound, a))
    best: tuple[OperationsModel, Schedule] | None = None
    proven: list[float] = []
    closed = True
    for a in order:
        om = models[a]
        bound = om.model.known_lower_bound
        if best is not None and best[1].makespan is not None and bound >= best[1].makespan - 1e-9:
            proven.append(bound)
            continue
        s = solve(
            om.model,
            time_limit=time_limit,
            workers=workers,
            seed=seed,
            deterministic=deterministic,
            explain=False,
        )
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
        # No anchor has a schedule: say why with the whole model's conflict.
        om = _with_bound(build_operations(task, design, scene, recipe))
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
) -> Ranking:
    """The ``top`` best plans, one per strategy (module docstring).

    ``time_limit`` is per schedule (enumerate) or per plan (choose); ``sample`` random
    recipes are also scheduled on their own in the choose method, to report the spread.
    """
    say = progress or (lambda _m: None)
    first = enumerate_recipes(task, design, rules, limit=ENUMERATE_LIMIT + 1)
    if first.status != "ok":
        return Ranking(task.name, "enumerate", (), 0, 0, 0, None, "", reason=first.reason)
    few = first.enumerated <= ENUMERATE_LIMIT and not first.truncated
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


def _rank_enumerated(
    task, design, scene, recipes, top, time_limit, workers, seed, say, strategies, deterministic
) -> Ranking:
    group = automorphisms(design)
    best: dict[str, tuple[OperationsModel, Schedule, Recipe]] = {}
    members: dict[str, int] = {}
    makespans = []
    for i, r in enumerate(recipes, 1):
        om, s = schedule_one(task, design, scene, r, time_limit, workers, seed, deterministic)
        say(f"{task.name}: recipe {i}/{len(recipes)} {r.id}: {s.status}, makespan {s.makespan}")
        if not s.status.has_solution:
            continue
        makespans.append(s.makespan)
        sid = r.strategy or strategy_id(design, group, dict(r.hosts))
        members[sid] = members.get(sid, 0) + 1
        if sid not in best or (s.makespan, r.id) < (best[sid][1].makespan, best[sid][2].id):
            best[sid] = (om, s, r)
    ordered = sorted(best.items(), key=lambda kv: (kv[1][1].makespan, kv[1][2].id))[:top]
    plans = tuple(
        Plan(k, r, sid, om, s, members[sid]) for k, (sid, (om, s, r)) in enumerate(ordered, 1)
    )
    spread = (min(makespans), max(makespans)) if makespans else None
    reason = (
        ""
        if plans
        else "no recipe has a schedule (every one is infeasible; see coassembly schedule)"
    )
    return Ranking(
        task.name,
        "enumerate",
        plans,
        len(recipes),
        strategies,
        len(recipes),
        spread,
        f"over all {len(recipes)} recipes",
        reason=reason,
    )


def _rank_chosen(
    task, design, scene, rules, top, time_limit, workers, seed, say, first, sample, deterministic
) -> Ranking:
    clock = time.perf_counter()  # each plan's wall clock; the first's counts the model
    group = automorphisms(design)
    checked = bool(rules) or task.parts_mode == "manual"
    domains = host_domains(task, design, rules) if checked else None
    say(f"{task.name}: choosing the recipe: its placement order by clingo, then CP-SAT")
    base = build_operations(task, design, scene, candidates=domains)
    bound = human_idle_bound(base)
    cuts: list[Forbidden] = []  # for CP-SAT: rejected recipes, strategies found
    excluded: list[tuple[tuple[str, str], ...]] = []  # for clingo: strategies found
    variable = [b for b, hs in base.candidates if len(hs) > 1]
    plans: list[Plan] = []
    solved = 0
    cut_count = 0
    reason = ""
    while len(plans) < top:
        order = plan_order(task, design, base, rules, excluded, ORDER_SHARE * time_limit)
        if order.status == "none":
            reason = why_no_order(base, order)
            break
        if order.status == "unknown":
            reason = f"no placement order found within {ORDER_SHARE * time_limit:.1f} s"
            break
        assert order.cost is not None
        say(
            f"{task.name}: placement order ({order.status}, the hosts' human work "
            f"{order.cost / COST_UNITS_PER_SECOND:.1f} s), anchor {order.anchor}"
        )
        recipe = build_recipe(design, dict(order.hosts))
        anchored = build_operations(task, design, scene, recipe, anchors=(order.anchor,))
        half = SCHEDULE_SHARE * time_limit / 2
        placed, ordered, start = best_order(
            anchored, order.order, ORDER_TRIES, seed, clock + ORDER_SHARE * time_limit + half
        )
        ordered = _with_bound(ordered)
        fixed = solve(
            ordered.model,
            time_limit=half,
            workers=workers,
            seed=seed,
            deterministic=deterministic,
            hint=start,
            explain=False,
            wall_limit=half,
        )
        solved += 1
        found: list[tuple[OperationsModel, Schedule, Recipe]] = []
        hint = None
        for s in (start, fixed):
            if s is not None and s.status.has_solution:
                _check(ordered, s)
                found.append((ordered, s, recipe))
        if found:
            hint = hint_for(base, min(found, key=lambda f: f[1].makespan)[1], recipe, placed)
            say(
                f"{task.name}: in that order: greedy {start and start.makespan}, "
                f"CP-SAT {fixed.status} {fixed.makespan}"
            )
        # The whole model, hosts and anchor free, from that schedule: a better plan or a
        # bound over every recipe not excluded.
        model = replace(
            base.model, forbidden=(*base.model.forbidden, *cuts), known_lower_bound=bound
        )
        whole = solve(
            model,
            time_limit=(1 - ORDER_SHARE - SCHEDULE_SHARE) * time_limit,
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
        proven = max(bound, whole.lower_bound)
        s = replace(
            s,
            status=SolveStatus.OPTIMAL if proven >= s.makespan - 1e-9 else SolveStatus.FEASIBLE,
            lower_bound=proven,
            gap=(s.makespan - proven) / s.makespan if s.makespan else 0.0,
        )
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


def _check(om: OperationsModel, s: Schedule) -> None:
    """Stop if a schedule breaks its model (a bug, never an outcome)."""
    problems = validate(om.model, s)
    if problems:
        raise AssertionError(f"the schedule breaks its model: {problems[:3]}")


def sequential_time(schedule: Schedule) -> float:
    """The seed's lead time: every operation one after another."""
    return math.fsum(op.end - op.start for op in schedule.operations)
