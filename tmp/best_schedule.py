"""A recipe's best schedule: branch and bound over its anchors, each anchor's model
solved by CP-SAT (the enumerate method's step, ``docs/operations.md``), and the small
helpers every way of scheduling a recipe shares.
"""

from __future__ import annotations

import math
from dataclasses import replace

from asp.design import Design
from asp.recipes import Recipe
from asp.status import OrderStatus
from asp.task import Task
from cpsat import Schedule, SchedulingModel, SolveParams, SolveStatus, solve, validate
from tmp.anchoring import fixture_anchors
from tmp.bounds import ramp_up_idle, recipe_bound, with_bound
from tmp.budget import order_conflicts
from tmp.mating import flat_units
from tmp.operations import OperationsModel, build_operations
from tmp.replay import MAX_ROUNDS, Replay, motion_replay, raised, requests_of
from tmp.robot_times import RobotTimes, measured
from tmp.scene import Scene
from tmp.sequence import plan_order
from tmp.symmetry import canonical, mirror, orbit_max, start_orders, symmetry_group


def no_schedule(model: SchedulingModel, params: SolveParams) -> Schedule:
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
        seed=params.seed,
        workers=params.workers,
        effort=float(params.effort),
    )


def schedule_one(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    params: SolveParams,
    *,
    cutoff: float = math.inf,
    explain: bool = True,
    robot_times: RobotTimes | None = None,
) -> tuple[OperationsModel, Schedule] | None:
    """The best schedule of one recipe, validated: branch and bound over the anchor.

    Each anchor gives a smaller model with its own proven bound (tmp.bounds.recipe_bound);
    anchors are solved from the lowest bound up, each with the whole ``params`` (twice
    when the symmetry-broken second solve runs; clingo's search for the anchor's
    placement order gets :func:`tmp.budget.order_conflicts` of its ``effort``),
    skipping an anchor whose model is the mirror image of one solved
    (tmp.symmetry.mirror); one whose bound is no better than the best makespan found,
    or than ``cutoff`` (a makespan the caller already has elsewhere), is pruned. The
    result is optimal when every anchor was solved to optimality (or proven
    infeasible) or pruned; its bound is the least of what was proven per anchor. None
    when ``cutoff`` pruned every anchor: no schedule of this recipe beats it. Without
    ``explain``, a recipe with no schedule is not explained (the ranking does not need
    to know why). ``robot_times``: the measured times to build on (None: the scene's,
    :func:`tmp.robot_times.measured`).
    """
    elements = anchors(task, design, scene, recipe)
    models = {
        a: with_bound(
            build_operations(task, design, scene, recipe, anchors=(a,), robot_times=robot_times)
        )
        for a in elements
    }
    order = sorted(elements, key=lambda a: (models[a].model.known_lower_bound, a))
    best: tuple[OperationsModel, Schedule] | None = None
    bounds: list[float] = []
    closed = True
    solved: list[str] = []
    last: Schedule | None = None
    for a in order:
        om = models[a]
        bound = om.model.known_lower_bound
        incumbent = min(cutoff, best[1].makespan if best is not None else math.inf)
        if bound >= incumbent - 1e-9:
            bounds.append(bound)
            continue
        # An anchor whose model is the mirror image of one solved has the same optimum.
        if any(mirror(design, recipe, models[x], recipe, om, (x, a)) for x in solved):
            continue
        solved.append(a)
        order = plan_order(
            task, design, om, conflicts=order_conflicts(params.effort), deadline=params.deadline
        )
        if order.status is OrderStatus.NONE:
            # Proven by clingo: no placement order with this anchor.
            last = no_schedule(om.model, params)
            continue
        s = last = _solve_anchor(design, recipe, om, a, params)
        closed &= s.status in (SolveStatus.OPTIMAL, SolveStatus.INFEASIBLE)
        if s.status == SolveStatus.INFEASIBLE:
            continue
        bounds.append(s.lower_bound if s.status.has_solution else bound)
        if s.status.has_solution:
            problems = validate(om.model, s)
            if problems:
                raise AssertionError(
                    f"the schedule of {recipe.id} breaks its model: {problems[:3]}"
                )
            if best is None or s.makespan < best[1].makespan:
                best = (om, s)
    if best is None:
        if bounds and closed and min(bounds) >= cutoff - 1e-9:
            return None
        om = with_bound(build_operations(task, design, scene, recipe, robot_times=robot_times))
        if not explain and last is not None:
            return om, replace(
                last, status=SolveStatus.INFEASIBLE if closed else SolveStatus.TIMEOUT
            )
        # No anchor has a schedule: say why with the whole model's conflict.
        return om, solve(om.model, params)
    om, s = best
    assert s.makespan is not None
    bound = min([*bounds, s.makespan])
    status = SolveStatus.OPTIMAL if closed or bound >= s.makespan - 1e-9 else SolveStatus.FEASIBLE
    gap = (s.makespan - bound) / s.makespan if s.makespan else 0.0
    return om, replace(s, status=status, lower_bound=bound, gap=gap)


LOOP_EFFORT = 0.25
"""float: The share of the effort of each round of the motion-schedule loop between its
first and its last (a fraction of a deterministic budget, so runs stay reproducible)."""


def schedule_replayed(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    params: SolveParams,
    *,
    cutoff: float = math.inf,
    explain: bool = True,
    robot_times: RobotTimes | None = None,
    replay: Replay | None = None,
) -> tuple[OperationsModel, Schedule] | None:
    """:func:`schedule_one`, and on measured robot times the motion-schedule loop
    (:mod:`tmp.replay`): the plan's moves and object-bay transfers replayed with what it
    has in place, raised or forbidden where they changed, and the recipe solved again,
    until a round at the whole effort changes nothing; the plan is the best schedule of
    any round whose replays all stayed within it. The model returned carries its replays
    and the number of rounds. With ``scene.symmetric_times`` each round's times are
    rounded up over the symmetry orbits (:func:`tmp.symmetry.orbit_max`). A recipe
    still changing after :data:`tmp.replay.MAX_ROUNDS` rounds has no schedule
    (``timeout``, its model's ``rounds`` one more than that: the rounds are part of the
    effort). The first round and the one that confirms the last have the whole effort,
    the rounds between :data:`LOOP_EFFORT` of it. The status and bound are those of the
    first round's optimistic times (:func:`_optimistic_bound`). ``robot_times`` (default: the
    scene's) and ``replay`` (default: in the simulated cell) are for tests."""
    times = robot_times or measured(task, design, scene, recipe)
    if times is None:
        return schedule_one(task, design, scene, recipe, params, cutoff=cutoff, explain=explain)
    run = replay or motion_replay(task, design, scene, recipe)
    first: float | None = None  # the first round's bound: that of the optimistic times
    report: tuple = ()
    last: tuple[OperationsModel, Schedule] | None = None  # the last round's, replayed
    settled: tuple[OperationsModel, Schedule] | None = None  # the best that replayed within
    # The first round and the last have the whole effort; those between, which only
    # find what the replays change, a fraction of it.
    light = replace(params, effort=params.effort * LOOP_EFFORT)
    current = params

    def solve_with(p: SolveParams) -> tuple[OperationsModel, Schedule] | None:
        return schedule_one(
            task, design, scene, recipe, p, cutoff=cutoff, explain=explain, robot_times=times
        )

    for round_ in range(1, MAX_ROUNDS + 1):
        if scene.symmetric_times:
            times = orbit_max(design, recipe, times)
        result = solve_with(current)
        if current is light and result is not None and not result[1].status.has_solution:
            current = params  # the whole effort may find one
            result = solve_with(params)
        if result is None or not result[1].status.has_solution:
            if round_ == 1 or settled is not None:
                break
            # A later round's bound is the raised times': only the first round's holds.
            assert last is not None
            return last[0], _without_plan(last[0], params, first)
        om, s = result
        om = replace(om, rounds=round_)
        first = s.lower_bound if first is None else first
        requests = requests_of(om, s, times)
        times, report, changed = raised(times, requests, run(requests), s)
        last = (replace(om, replayed=report), s)
        if not changed and (settled is None or s.makespan < settled[1].makespan):
            settled = last  # every replay within its scheduled seconds: a plan
        if not changed and current is params:
            break
        current = params if not changed else light
    if settled is not None:
        assert first is not None
        return settled[0], _optimistic_bound(settled[1], first)
    if last is None:
        return result  # the first round: no schedule, or pruned by the cutoff
    # Unsettled: the last schedule is below some replayed duration, so it is no plan.
    return replace(last[0], rounds=MAX_ROUNDS + 1), _without_plan(last[0], params, first)


def _without_plan(om: OperationsModel, params: SolveParams, first: float | None) -> Schedule:
    """No schedule (``timeout``), with the first round's bound."""
    empty = replace(no_schedule(om.model, params), status=SolveStatus.TIMEOUT)
    return replace(empty, lower_bound=first or 0.0)


def _optimistic_bound(s: Schedule, first: float) -> Schedule:
    """The loop's plan with the first round's bound: raises apply in every context and
    blocks whenever as much stands, whatever order caused them, so a later round's bound
    (and its "optimal") holds only for the times as raised; the first round's, on the survey's
    optimistic times, holds for every schedule the loop can give."""
    assert s.makespan is not None
    bound = min(first, s.makespan)
    if bound >= s.makespan - 1e-9:
        return replace(s, status=SolveStatus.OPTIMAL, lower_bound=bound, gap=0.0)
    gap = (s.makespan - bound) / s.makespan if s.makespan else 0.0
    return replace(s, status=SolveStatus.FEASIBLE, lower_bound=bound, gap=gap)


def _solve_anchor(
    design: Design, recipe: Recipe, om: OperationsModel, anchor: str, params: SolveParams
) -> Schedule:
    """One anchor's model, solved; if not closed, solved again with its symmetries broken.

    Before that, the human-side bound is sharpened with the ramp-up idle
    (tmp.bounds.ramp_up_idle), which may close the gap at once. Breaking symmetries
    first would make good schedules harder to find; once one is in hand, its canonical
    image (tmp.symmetry) is the hint of the second solve, which only has to refute the
    mirror images of one schedule per orbit. Both bounds are bounds of the same
    optimum: the better is kept.
    """
    s = solve(om.model, params, explain=False)
    if s.status in (SolveStatus.OPTIMAL, SolveStatus.INFEASIBLE):
        return s
    # A sharper human-side bound, worth its short solves only now.
    ramped = recipe_bound(om, ramp_up_idle(om, deadline=params.deadline))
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
    t = solve(broken, params, hint=hint, explain=False)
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


def anchors(task: Task, design: Design, scene: Scene, recipe: Recipe) -> list[str]:
    """The elements of a recipe that may be its anchor, in the recipe's order: those the
    scene's fixture holds (:func:`tmp.anchoring.fixture_anchors`; every element when it
    cannot be judged), never the members of flats, which are joined at a spot and
    placed with their flat."""
    flats = flat_units(design)
    held = fixture_anchors(task, design, scene)
    return [e.id for e in recipe.elements if e.id not in flats and (held is None or e.id in held)]


def proven(s: Schedule, bound: float) -> Schedule:
    """A schedule with ``bound`` as its proven bound: optimal when it reaches the
    makespan, with the gap."""
    assert s.makespan is not None
    return replace(
        s,
        status=SolveStatus.OPTIMAL if bound >= s.makespan - 1e-9 else SolveStatus.FEASIBLE,
        lower_bound=bound,
        gap=(s.makespan - bound) / s.makespan if s.makespan else 0.0,
    )


def check_schedule(om: OperationsModel, s: Schedule) -> None:
    """Stop if a schedule breaks its model (a bug, never an outcome)."""
    problems = validate(om.model, s)
    if problems:
        raise AssertionError(f"the schedule breaks its model: {problems[:3]}")
