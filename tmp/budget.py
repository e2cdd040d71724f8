"""The choose method's budget: a plan's effort in shares, one per search.

The searches of one plan (``docs/outputs.md``, choose) run in this order, each with a
share of the plan's ``effort``: the placement order (ORDER_SHARE), greedy
schedules (SCHEDULE_SHARE), the local search over the greedy priorities
(POLISH_SHARE), time windows (WINDOW_SHARE), the recipe's own model (OWN_SHARE),
windows again (REFINE_SHARE), and the whole model gets the rest. Each share is
counted in reproducible units (conflicts, trial schedules, deterministic seconds),
never on the clock: the only clock is the run's deadline, which cuts
(:attr:`cpsat.SolveParams.deadline`). :class:`Budget` does that arithmetic, always in
the same order, since the results depend on its values to the last bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

ORDER_SHARE = 0.1
"""float: The share of a plan's effort for the placement order search."""

ORDER_CONFLICTS_PER_SECOND = 20_000
"""int: clingo's conflicts per second of that share: the order search stops at this
budget (reproducible); the count is below clingo's rate on the console
(BENCHMARKS.md), so that the search takes about its share."""

SCHEDULE_SHARE = 0.2
"""float: The share for scheduling the recipe found in an order: a better order and
schedule by greedy schemes (GREEDY_PER_SECOND)."""

POLISH_SHARE = 0.25
"""float: The share for the local search over the greedy scheme's priorities from the
best greedy schedule (:func:`tmp.sequence.polish`), POLISH_PER_SECOND trials a second.
On the console it is what closes most short slivers of idle before the holds, which
CP-SAT on the whole recipe does not do in this time (BENCHMARKS.md)."""

POLISH_PER_SECOND = 80
"""int: Trial schedules of that local search per second of its share, a count so that
runs are reproducible."""

WINDOW_SHARE = 0.2
"""float: The share for CP-SAT on time windows of the best schedule, in the best order
(:func:`cpsat.improve_windows`, in deterministic seconds and a charge per solve by
the model's size, so reproducible): it closes slivers the local search leaves, a
window or a change of order at a time."""

OWN_SHARE = 0.1
"""float: The share for the recipe's own model (anchor and order free), hinted with the
best schedule so far. The rest goes to the whole model (hosts and anchor free), hinted
with the best."""

REFINE_SHARE = 0.05
"""float: The share for time windows and changes of order again
(:func:`cpsat.improve_windows`), on the best schedule after the recipe's own model,
when it is not proven: CP-SAT on the own model can shorten the windows' schedule and
leave a sliver that only a change of order closes (BENCHMARKS.md)."""

GREEDY_PER_SECOND = 30
"""int: Greedy schedules of the recipe found (other orders, other priorities) tried per
second of the greedy share, a count so that runs are reproducible, set so that on the
console they take part of the share (BENCHMARKS.md)."""

Stage = Literal["order", "schedule", "polish", "window", "own", "refine"]
"""One share of a plan's effort, by the search it is for."""

STAGES: tuple[Stage, ...] = ("order", "schedule", "polish", "window", "own", "refine")
"""The searches of a plan that have a share, in the order they run; the whole model
comes after them, with the rest."""

_SHARES: dict[Stage, float] = {
    "order": ORDER_SHARE,
    "schedule": SCHEDULE_SHARE,
    "polish": POLISH_SHARE,
    "window": WINDOW_SHARE,
    "own": OWN_SHARE,
    "refine": REFINE_SHARE,
}


def order_conflicts(effort: float, share: float = ORDER_SHARE) -> int:
    """clingo's budget for the placement order search of a plan of ``effort``, or for a
    search that has ``share`` of it (1.0: to prove a recipe has no order at all)."""
    return max(1, round(ORDER_CONFLICTS_PER_SECOND * share * effort))


@dataclass(frozen=True)
class Budget:
    """A plan's effort, shared by its searches (module docstring).

    Shares are summed left to right in the order given, then multiplied by the
    effort: the same floats every time.
    """

    effort: float
    """The plan's effort, in seconds (:attr:`cpsat.SolveParams.effort`)."""
    own: float = OWN_SHARE
    """The recipe's own model's share (:meth:`alone` gives it the whole model's)."""

    @classmethod
    def alone(cls, effort: float) -> Budget:
        """The budget of one recipe scheduled the choose method's way, with no whole
        model after it: the recipe's own model gets its own share and the whole
        model's rest (everything but the order, schedule, polish, window and refine
        shares)."""
        own = 1.0
        for stage in ("order", "schedule", "polish", "window", "refine"):
            own -= _SHARES[stage]
        return cls(effort, own)

    def share(self, stage: Stage) -> float:
        """The share of one stage."""
        return self.own if stage == "own" else _SHARES[stage]

    def seconds(self, *stages: Stage) -> float:
        """The seconds of ``stages`` together."""
        total = 0.0
        for stage in stages:
            total += self.share(stage)
        return total * self.effort

    def count(self, per_second: float, stage: Stage) -> int:
        """A count of ``per_second`` for each second of one stage's share, rounded."""
        return round(per_second * self.share(stage) * self.effort)

    def conflicts(self) -> int:
        """clingo's budget for the placement order search (:func:`order_conflicts`)."""
        return order_conflicts(self.effort, self.share("order"))

    def rest(self) -> float:
        """The whole model's seconds: what the stages before it leave of the plan's."""
        left = 1.0
        for stage in STAGES:
            left -= self.share(stage)
        return left * self.effort
