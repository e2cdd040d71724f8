"""The choose method's time budget: a plan's time limit in shares, one per search.

The searches of one plan (``docs/outputs.md``, choose) run in this order, each with a
share of the plan's ``time_limit``: the placement order (ORDER_SHARE), greedy
schedules (SCHEDULE_SHARE), the local search over the greedy priorities
(POLISH_SHARE), time windows (WINDOW_SHARE), the recipe's own model (OWN_SHARE),
windows again (REFINE_SHARE), and the whole model gets the rest. Each share is
counted in reproducible units (conflicts, trial schedules, deterministic seconds),
and the end of the shares on the clock, from the plan's start, is a cap behind them.
:class:`Budget` does that arithmetic, always in the same order, since the results
depend on its values to the last bit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Literal

ORDER_SHARE = 0.1
"""float: The share of a plan's time limit for the placement order search."""

ORDER_CONFLICTS_PER_SECOND = 20_000
"""int: clingo's conflicts per second of that share: the order search stops at this
budget (reproducible) or at the share's wall clock, whichever comes first; the count
is below clingo's rate on the console (BENCHMARKS.md), so that the budget comes
first."""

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
runs are reproducible. The count can outrun the share itself on the console
(BENCHMARKS.md); the cap behind it is the share's end on the clock, which carries over
what the order search and the greedy schemes left."""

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
when it is not proven: CP-SAT on the own model can shorten the windows' schedule and
leave a sliver that only a change of order closes (BENCHMARKS.md)."""

GREEDY_PER_SECOND = 30
"""int: Greedy schedules of the recipe found (other orders, other priorities) tried per
second of the greedy share, a count so that runs are reproducible, set so that on the
console they take part of the share (BENCHMARKS.md); the share's wall clock is a cap
behind it."""

CHECK_SHARE = 0.05
"""float: The share of a plan's wall-clock cap kept for reading and validating schedules."""

MIN_WALL = 1.0
"""float: The least wall-clock seconds the whole model gets, even past the plan's limit."""

Stage = Literal["order", "schedule", "polish", "window", "own", "refine", "check"]
"""One share of a plan's time limit, by the search it is for (``check``: the part of
the wall-clock cap kept for reading and validating schedules)."""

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
    "check": CHECK_SHARE,
}


def order_conflicts(time_limit: float) -> int:
    """clingo's budget for the placement order search of a plan of ``time_limit``."""
    return max(1, round(ORDER_CONFLICTS_PER_SECOND * ORDER_SHARE * time_limit))


@dataclass(frozen=True)
class Budget:
    """A plan's time limit and when it began, shared by its searches (module docstring).

    Shares are summed left to right in the order given, then multiplied by the time
    limit, and added to ``clock``: the same floats every time.
    """

    time_limit: float
    """The plan's time limit, in seconds."""
    clock: float
    """When the plan began, on :func:`time.perf_counter`."""
    own: float = OWN_SHARE
    """The recipe's own model's share (:meth:`alone` gives it the whole model's)."""

    @classmethod
    def alone(cls, time_limit: float, clock: float) -> Budget:
        """The budget of one recipe scheduled the choose method's way, with no whole
        model after it: the recipe's own model gets its own share and the whole
        model's rest (everything but the order, schedule, polish, window, refine and
        check shares)."""
        own = 1.0
        for stage in ("order", "schedule", "polish", "window", "refine", "check"):
            own -= _SHARES[stage]
        return cls(time_limit, clock, own)

    def share(self, stage: Stage) -> float:
        """The share of one stage."""
        return self.own if stage == "own" else _SHARES[stage]

    def seconds(self, *stages: Stage) -> float:
        """The seconds of ``stages`` together."""
        total = 0.0
        for stage in stages:
            total += self.share(stage)
        return total * self.time_limit

    def count(self, per_second: float, stage: Stage) -> int:
        """A count of ``per_second`` for each second of one stage's share, rounded."""
        return round(per_second * self.share(stage) * self.time_limit)

    def conflicts(self) -> int:
        """clingo's budget for the placement order search (:func:`order_conflicts`)."""
        return order_conflicts(self.time_limit)

    def until(self, stage: Stage) -> float:  # a stage of STAGES ("check" has no end)
        """When ``stage`` ends on the clock: the plan's start and every share up to it."""
        return self.clock + self.seconds(*STAGES[: STAGES.index(stage) + 1])

    def cap(self, stage: Stage) -> float:
        """The wall-clock seconds from now to the end of ``stage``, at least MIN_WALL."""
        return max(self.until(stage) - time.perf_counter(), MIN_WALL)

    def rest(self) -> float:
        """The whole model's seconds: what the stages before it leave of the plan's."""
        left = 1.0
        for stage in STAGES:
            left -= self.share(stage)
        return left * self.time_limit

    def rest_cap(self) -> float:
        """The whole model's wall-clock seconds from now: the plan's time limit less
        the check share and the time spent since the plan began, at least MIN_WALL."""
        return max(
            (1 - CHECK_SHARE) * self.time_limit - (time.perf_counter() - self.clock), MIN_WALL
        )
