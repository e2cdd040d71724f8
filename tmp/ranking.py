"""The best plans: rank recipes by their optimal schedules, one plan per strategy.

Two ways, chosen by the number of recipes (``docs/outputs.md``):

- **enumerate** (up to ENUMERATE_LIMIT recipes, :mod:`tmp.enumerate`): a best-first
  branch and bound over the recipes, each scheduled on its own
  (:func:`tmp.best_schedule.schedule_one`) from the lowest proven bound up, until no
  recipe left can enter the best plans;
- **choose** (many recipes, the console; :mod:`tmp.choose`): per plan, clingo finds
  the hosts, the anchor and the placement order, the recipe is scheduled from that
  order (:mod:`tmp.by_order`), then CP-SAT solves the model with the hosts as
  choices, hinted with that schedule, for a better plan and a bound over every recipe;
  the plan's effort is shared by these searches (:mod:`tmp.budget`).

The result is a :class:`tmp.ranked.Ranking`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

from asp.design import Design
from asp.recipes import count_without_rules, enumerate_recipes
from asp.status import RecipeStatus
from asp.task import Task
from cpsat import DEFAULT_PARAMS, SolveParams, cut, timeout_of
from tmp.anchoring import fixture_report, no_anchor_reason
from tmp.choose import rank_chosen
from tmp.enumerate import rank_enumerated
from tmp.ranked import Ranking
from tmp.scene import Scene

ENUMERATE_LIMIT = 5000
"""int: Tasks with at most this many recipes are ranked by branch and bound over them."""


def rank(
    task: Task,
    design: Design,
    scene: Scene,
    params: SolveParams = DEFAULT_PARAMS,
    *,
    rules: Sequence[str | Path] = (),
    top: int = 3,
    progress: Callable[[str], None] | None = None,
    method: str | None = None,
    sample: int = 0,
    limit: int | None = None,
    plan_effort: float | None = None,
) -> Ranking:
    """The ``top`` best plans, one per strategy (module docstring), the hosts under the
    user's ``rules``.

    ``params.effort`` is per CP-SAT solve (enumerate, with the rest of ``params``)
    or, unless ``plan_effort`` gives another, per plan (choose, which shares it among
    its searches); ``params.deadline``, the wall-clock cap, only cuts, and the ranking
    says so (``cut``). ``method`` forces ``"enumerate"`` or ``"choose"``; ``sample``
    random recipes are also scheduled on their own, to report the spread; ``limit``
    caps the recipes the enumerate method schedules (a count, so that runs stay
    reproducible). ``progress`` hears what is being done. Only elements the scene's
    fixture holds are anchors (:mod:`tmp.anchoring`); when it holds none, the ranking
    has no plan and its reason names the fixture.
    """
    ranking = _rank(
        task, design, scene, params, rules, top, progress, method, sample, limit, plan_effort
    )
    # Whatever stage the deadline came in, a search may have been cut short.
    return replace(ranking, cut=ranking.cut or cut(params.deadline))


def _rank(
    task: Task,
    design: Design,
    scene: Scene,
    params: SolveParams,
    rules: Sequence[str | Path],
    top: int,
    progress: Callable[[str], None] | None,
    method: str | None,
    sample: int,
    limit: int | None,
    plan_effort: float | None,
) -> Ranking:
    """:func:`rank`, without the last look at the clock."""
    say = progress or (lambda _m: None)
    counted = not rules and task.parts_mode != "manual"
    many = counted and count_without_rules(design) > ENUMERATE_LIMIT
    held = fixture_report(task, design, scene)
    if held is not None and not held.anchors:
        # No element can be the anchor in this cell: no recipe is worth enumerating.
        why = f"cannot be built in this cell: {no_anchor_reason(held)}"
        chosen = method or ("choose" if many else "enumerate")
        return Ranking(task.name, chosen, (), None, None, 0, None, "", reason=why)
    # Without rules the counts are exact at once: do not list recipes the choose method
    # does not use.
    say(f"{task.name}: enumerating the recipes" + (" under the rules" if rules else ""))
    first = enumerate_recipes(
        task,
        design,
        rules,
        limit=1 if many and method != "enumerate" else ENUMERATE_LIMIT + 1,
        timeout=timeout_of(params.deadline),
    )
    if first.status is not RecipeStatus.OK:
        return Ranking(task.name, "enumerate", (), 0, 0, 0, None, "", reason=first.reason)
    few = not many and first.enumerated <= ENUMERATE_LIMIT and not first.truncated
    chosen = method or ("enumerate" if few else "choose")
    if chosen == "choose" and scene.robot_times == "motion":
        # Its whole model has the hosts as choices: no recipe, so no motion to measure.
        why = "not yet: measured robot times with the choose method (a task of many recipes)"
        return Ranking(task.name, chosen, (), None, None, 0, None, "", reason=why)
    if chosen == "enumerate":
        if not few:
            first = enumerate_recipes(
                task, design, rules, limit=0, timeout=timeout_of(params.deadline)
            )
        return rank_enumerated(
            task,
            design,
            scene,
            first.recipes,
            params,
            top=top,
            say=say,
            strategies=first.distinct,
            sample=sample,
            limit=limit,
        )
    per_plan = params if plan_effort is None else replace(params, effort=plan_effort)
    return rank_chosen(
        task, design, scene, per_plan, rules=rules, top=top, say=say, first=first, sample=sample
    )
