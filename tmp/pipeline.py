"""The composition root: task → design → recipe → operations → schedule.

Loading a task and its design, finding a recipe, scheduling one recipe: every function
takes plain arguments and returns frozen results, so the CLI, the benchmarks and the
tests share one path through the stages (the ranking is ``tmp.ranking``).
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from asp.design import Design, derive_designs
from asp.recipes import Recipe, build_recipe, count_without_rules, enumerate_recipes
from asp.sequence import Order
from asp.status import DesignStatus, OrderStatus
from asp.task import Task, load_task
from cpsat import (
    DEFAULT_PARAMS,
    Schedule,
    SolveParams,
    SolveStatus,
    cut,
    plot_gantt,
    validate,
)
from tmp.errors import TmpError
from tmp.operations import OperationsModel
from tmp.scene import DEFAULT_SCENE, Scene, load_scene

RECIPE_SEARCH_LIMIT = 200_000


class RecipeNotFound(TmpError):
    """``--recipe`` names no recipe of the task (bad input: exit status 2)."""


class NoDesign(Exception):
    """The task has no single design to work on (an outcome, exit status 1)."""


def load_design(
    path: str | Path, design: int | None = None, progress: Callable[[str], None] | None = None
) -> tuple[Task, Design]:
    """The task and its design; NoDesign when there is none or several to choose from."""
    task = load_task(path)
    result = derive_designs(task, progress=progress)
    if result.status is DesignStatus.NONE:
        raise NoDesign(result.reason)
    if design is not None:
        if design > len(result.designs):
            raise NoDesign(f"--design {design}: there are only {len(result.designs)} designs")
        return task, result.designs[design - 1]
    if result.status is DesignStatus.AMBIGUOUS:
        raise NoDesign(result.reason)
    return task, result.designs[0]


def find_recipe(task: Task, design: Design, spec: str | None) -> Recipe:
    """The recipe named by ``spec``: an id from ``coassembly recipes`` or a host list
    ``BRACKET=HOST,...`` (every bracket once); when None, the first recipe clingo
    finds (the same on every run).

    Raises
    ------
    RecipeNotFound
        When no recipe has that id, or the host list is not a recipe of the design.
    """
    if spec and "=" in spec:
        hosts = {}
        for part in spec.split(","):
            bracket, _, host = part.partition("=")
            hosts[bracket.strip()] = host.strip()
        brackets = {b for b, _t in design.brackets}
        if set(hosts) != brackets:
            problems = []
            if brackets - set(hosts):
                problems.append("missing " + ", ".join(sorted(brackets - set(hosts))))
            if set(hosts) - brackets:
                problems.append("unknown " + ", ".join(sorted(set(hosts) - brackets)))
            raise RecipeNotFound("--recipe: " + "; ".join(problems))
        for b, h in hosts.items():
            if h not in {c.component for c in design.joined(b)}:
                raise RecipeNotFound(f"--recipe: {b} does not join {h!r}")
        return build_recipe(design, hosts)
    if spec and task.parts_mode != "manual":
        total = count_without_rules(design)
        if total > RECIPE_SEARCH_LIMIT:
            # An id names a hash of the hosts: with this many recipes, no search finds it.
            raise RecipeNotFound(
                f"--recipe: {task.path} has {total} recipes, too many to find {spec!r} by "
                "its id; give the hosts instead (--recipe BRACKET=HOST,..., every bracket "
                "once; plans.json lists them)"
            )
    result = enumerate_recipes(task, design, limit=RECIPE_SEARCH_LIMIT if spec else 1)
    if spec is None:
        if not result.recipes:
            raise NoDesign(result.reason or "the task has no recipe")
        return result.recipes[0]
    for r in result.recipes:
        if r.id == spec:
            return r
    more = (
        f" (searched the first {RECIPE_SEARCH_LIMIT}; give the hosts instead: --recipe T1=P,...)"
        if result.truncated
        else ""
    )
    raise RecipeNotFound(f"--recipe: no recipe {spec!r} in {task.path}{more}")


DEFAULT_RECIPE_SEARCH = 50
"""int: How many recipes, in ``recipes`` order, :func:`default_recipe` looks at."""

DEFAULT_ORDER_CONFLICTS = 20_000
"""int: clingo's conflicts for each recipe's placement order in :func:`default_recipe`."""


def default_recipe(task: Task, design: Design, scene: Scene) -> Recipe:
    """The first recipe, in ``coassembly recipes`` order, that has a placement order
    under the mating rules (clingo, within DEFAULT_ORDER_CONFLICTS): the recipe
    ``coassembly motion`` plans without ``--recipe``. When none of the first
    DEFAULT_RECIPE_SEARCH has one (the chair's first recipes), the recipe of clingo's
    cheapest placement order over every recipe (the choose method's first step).

    Raises
    ------
    NoDesign
        When clingo finds no recipe with a placement order either.
    """
    from tmp.operations import build_operations
    from tmp.sequence import plan_order

    result = enumerate_recipes(task, design, limit=DEFAULT_RECIPE_SEARCH)
    for recipe in result.recipes:
        om = build_operations(task, design, scene, recipe)
        if plan_order(task, design, om, conflicts=DEFAULT_ORDER_CONFLICTS).status.has_order:
            return recipe
    whole = build_operations(task, design, scene)
    order = plan_order(task, design, whole, conflicts=DEFAULT_ORDER_CONFLICTS)
    if order.status.has_order:
        return build_recipe(design, dict(order.hosts))
    raise NoDesign("clingo found no recipe with a placement order; name one with --recipe")


def load_scene_or_default(path: str | Path | None) -> Scene:
    """The scene file, or ``scenes/default.yaml``."""
    return load_scene(path if path is not None else DEFAULT_SCENE)


@dataclass(frozen=True)
class Scheduled:
    """A recipe's schedule with what it takes to report it."""

    operations: OperationsModel
    schedule: Schedule
    violations: tuple[str, ...]
    sequential: float  # the sum of the durations of the scheduled operations
    reason: str = ""  # why there is no schedule, when no placement order exists


LARGE_RECIPE = 300
"""int: Recipes with more candidate operations than this are scheduled from clingo's
placement order (the console's have about 500; the chair's, the largest of the rest,
about 160)."""


def schedule_recipe(
    task: Task,
    design: Design,
    recipe: Recipe,
    scene: Scene,
    params: SolveParams = DEFAULT_PARAMS,
) -> Scheduled:
    """Schedule one recipe and validate the result.

    A recipe with no placement order under the mating rules (tmp.sequence, clingo) has
    no schedule; that is found out first, quickly, and said in words. A
    recipe of up to LARGE_RECIPE operations is scheduled by the branch and bound over
    its anchors (tmp.best_schedule.schedule_replayed, ``params`` per solve; on measured
    robot times with the motion-schedule loop); a larger one
    (the console's) from clingo's placement order (tmp.by_order.schedule_by_order,
    ``params.effort`` in all), since one solve per anchor would take far too long.
    """
    from tmp.best_schedule import no_schedule, schedule_replayed
    from tmp.by_order import schedule_by_order
    from tmp.operations import build_operations
    from tmp.replay import MAX_ROUNDS
    from tmp.robot_times import NOMINAL, measured
    from tmp.sequence import why_no_order

    ordered = False  # a placement order found already
    if scene.robot_times != NOMINAL:
        # Before any motion is planned: no placement order (clingo, quickly), or a
        # survey that says the cell cannot carry the recipe out.
        nominal = build_operations(task, design, replace(scene, robot_times=NOMINAL), recipe)
        empty = no_schedule(nominal.model, params)
        if len(nominal.model.operations) <= LARGE_RECIPE:
            order = _whole_order(task, design, nominal, params)
            if order.status is OrderStatus.NONE:
                return Scheduled(nominal, empty, (), 0.0, why_no_order(nominal, order))
            ordered = True
        times = measured(task, design, scene, recipe)
        if times is not None and not times.carried_out:
            why = f"cannot be carried out in this cell: {times.reason}"
            return Scheduled(nominal, empty, (), 0.0, why)
    whole = build_operations(task, design, scene, recipe)
    if len(whole.model.operations) > LARGE_RECIPE:
        result = schedule_by_order(task, design, scene, recipe, params, own=whole)
        if result is None and cut(params.deadline):
            empty = no_schedule(whole.model, params)
            reason = "the time limit came before a placement order was found"
            return Scheduled(whole, empty, (), 0.0, reason)
        if result is None:
            # Say why: clingo again, now with the whole effort to prove there is none.
            order = _whole_order(task, design, whole, params)
            reason = (
                why_no_order(whole, order)
                if order.status is OrderStatus.NONE
                else "no placement order found within the effort"
            )
            empty = no_schedule(whole.model, params)
            return Scheduled(whole, empty, (), 0.0, reason)
    else:
        order = None if ordered else _whole_order(task, design, whole, params)
        if order is not None and order.status is OrderStatus.NONE:
            empty = no_schedule(whole.model, params)
            return Scheduled(whole, empty, (), 0.0, why_no_order(whole, order))
        result = schedule_replayed(task, design, scene, recipe, params)
    assert result is not None  # without a cutoff there is always a result
    om, schedule = result
    if om.rounds > MAX_ROUNDS and not schedule.status.has_solution:
        why = f"the motion-schedule loop did not settle in {MAX_ROUNDS} rounds"
        return Scheduled(om, schedule, (), 0.0, why)
    violations: tuple[str, ...] = ()
    sequential = 0.0
    if schedule.status in (SolveStatus.OPTIMAL, SolveStatus.FEASIBLE):
        violations = tuple(validate(om.model, schedule))
        sequential = sum(op.end - op.start for op in schedule.operations)
    return Scheduled(om, schedule, violations, sequential)


def _whole_order(task: Task, design: Design, om: OperationsModel, params: SolveParams) -> Order:
    """clingo's placement order for a recipe's model with the whole effort's conflicts
    (to prove there is none, or say why), within the deadline."""
    from tmp.budget import order_conflicts
    from tmp.sequence import plan_order

    conflicts = order_conflicts(params.effort, 1.0)
    return plan_order(task, design, om, conflicts=conflicts, deadline=params.deadline)


def gantt_bytes(schedule: Schedule, formats: tuple[str, ...], title: str) -> dict[str, bytes]:
    """The Gantt chart as PNG or SVG bytes, per format (written atomically by the
    caller); the figure is drawn once."""
    from matplotlib import pyplot as plt
    from matplotlib import rc_context

    figure = plot_gantt(schedule, title=title)
    out = {}
    for fmt in formats:
        buf = io.BytesIO()
        with rc_context({"svg.hashsalt": "coassembly"}):
            figure.savefig(
                buf, format=fmt, dpi=150, metadata={"Date": None} if fmt == "svg" else None
            )
        out[fmt] = buf.getvalue()
    plt.close(figure)
    return out
