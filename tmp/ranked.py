"""What ranking the recipes gives (:func:`tmp.ranking.rank`): the best plans, each a
recipe with its schedule, and what the choice of recipe is worth."""

from __future__ import annotations

import math
from dataclasses import dataclass

from asp.recipes import Recipe
from cpsat import Schedule
from tmp.operations import OperationsModel


@dataclass(frozen=True)
class Plan:
    """One ranked plan: a recipe, its strategy and its schedule."""

    rank: int
    recipe: Recipe
    strategy: str
    recipe_operations: OperationsModel
    """The recipe's own operations model, every anchor allowed and no placement order
    imposed: what the planning graph of the plan draws."""
    scheduled_in: OperationsModel
    """The operations model that ``schedule`` is a schedule of, which the validator, the
    operations' waits and zones and the build spots read: the recipe's with one anchor
    (enumerate), or (choose) the recipe's in its placement order, the recipe's own, or
    the whole model with the hosts as choices (``recipe`` is None there)."""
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
    unscheduled: int = 0  # recipes left when the limit on schedules or the deadline came
    cut: bool = False  # the deadline (SolveParams.deadline) came before the search ended


def sequential_time(schedule: Schedule) -> float:
    """The seed's lead time: every operation one after another."""
    return math.fsum(op.end - op.start for op in schedule.operations)
