"""Large-neighbourhood search over time windows: re-solve a window, keep the rest.

A schedule from a greedy scheme or a short CP-SAT run often has a few idle gaps that
no single swap removes, while the whole model is too large for CP-SAT to improve in
the time there is. One window of the schedule is not: :func:`cpsat.reschedule_window`
frees the operations that start in it, keeps those before it, and lets those after it
move earlier together, and CP-SAT solves that in a second or two, often to the best
the window allows. :func:`improve_windows` aims windows at the idle gaps of the agent
with the most work, where a shorter schedule has to come from, keeping each
improvement; after a sweep over the gaps that finds none it widens the windows, since
a gap that one window cannot close may need more operations moved.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from cpsat.greedy import busiest_ops, gap_ends
from cpsat.model import SchedulingModel
from cpsat.schedule import Schedule, SolveStatus
from cpsat.solve import DEFAULT_SEED, DETERMINISTIC_UNITS_PER_SECOND, reschedule_window

OPS_PER_WINDOW = 20
"""int: Operations in the first windows of a sweep, on average: CP-SAT solves such a
window of the console's schedule to the best it allows in under a second."""

GROWTH = 1.5
"""float: How much wider the windows of the next sweep are, after a sweep without gain."""

SECONDS_PER_OP = 0.2
"""float: The time limit of one window's solve, per operation the window holds on
average (at least MIN_WINDOW_SECONDS)."""

MIN_WINDOW_SECONDS = 1.0
"""float: The least time limit of one window's solve; less is left: the search ends."""


@dataclass(frozen=True)
class WindowSearch:
    """What :func:`improve_windows` did: the best schedule and how it got there."""

    schedule: Schedule
    windows: int
    """Windows solved."""
    improved: int
    """Windows that shortened the schedule."""
    width: float
    """The width of the last sweep's windows, in seconds."""


def improve_windows(
    model: SchedulingModel,
    schedule: Schedule,
    *,
    time_limit: float | None = None,
    windows: int | None = None,
    deadline: float = math.inf,
    seed: int = DEFAULT_SEED,
    workers: int = 1,
) -> WindowSearch:
    """Shorten ``schedule`` (of ``model``) by re-solving time windows (module docstring).

    Each window is centred on the start of an idle gap of the busiest agent
    (:func:`cpsat.greedy.busiest_ops`), so that work from before and after the gap
    can move into it. Sweeps take the gaps in time order, starting with windows of
    about OPS_PER_WINDOW operations, and widen them by GROWTH after a sweep without
    gain, until a window spans the whole schedule. The search stops there, when the
    makespan meets the model's bound (status OPTIMAL) or the busiest agent never idles,
    when the solves have used ``time_limit`` seconds in all (deterministic time, as in
    :func:`cpsat.solve`), after ``windows`` solves, or at ``deadline`` on
    :func:`time.perf_counter` (a backstop; a run it stops is not reproducible). None:
    no such limit. Each solve is deterministic, with a time limit of SECONDS_PER_OP per
    operation the window holds on average, or what is left of ``time_limit``.
    """
    best = schedule
    solved = improved = 0
    left = math.inf if time_limit is None else time_limit
    if not best.status.has_solution or not best.makespan or not best.operations:
        return WindowSearch(best, 0, 0, 0.0)
    width = best.makespan * min(1.0, OPS_PER_WINDOW / len(best.operations))
    while True:
        gained = False
        k = 0  # the gap of the sweep: an improvement may close it, so k stays then
        while best.status is not SolveStatus.OPTIMAL:
            gaps = idle_gaps(best)
            if k >= len(gaps):
                break
            wall = deadline - time.perf_counter()
            out = wall <= 0 or left < MIN_WINDOW_SECONDS
            if out or (windows is not None and solved >= windows):
                return WindowSearch(best, solved, improved, width)
            end = gaps[k][0] + width / 2
            size = width / (best.makespan or 1.0) * len(best.operations)
            new = reschedule_window(
                model,
                best,
                end - width,
                end,
                time_limit=min(max(MIN_WINDOW_SECONDS, SECONDS_PER_OP * size), left),
                workers=workers,
                seed=seed,
                wall_limit=wall if math.isfinite(wall) else None,
            )
            solved += 1
            left -= new.deterministic_time / DETERMINISTIC_UNITS_PER_SECOND
            if new.makespan is not None and new.makespan < (best.makespan or 0.0) - 1e-9:
                best, gained = new, True
                improved += 1
            else:
                best = new if new.status is SolveStatus.OPTIMAL else best
                k += 1
        done = best.status is SolveStatus.OPTIMAL or not idle_gaps(best)
        if done or (not gained and width >= (best.makespan or 0.0)):
            return WindowSearch(best, solved, improved, width)
        if not gained:
            width = min(best.makespan or 0.0, width * GROWTH)


def idle_gaps(s: Schedule) -> list[tuple[float, float]]:
    """The idle gaps, (start, end) in time order, of the agent with the most work in
    ``s`` between 0 and the makespan, the one after its last operation included."""
    ops = busiest_ops(s)
    if not ops or s.makespan is None:
        return []
    gaps = [(free, ops[i].start) for i, free in gap_ends(ops)]
    last = max(op.end for op in ops)
    if s.makespan > last + 1e-9:
        gaps.append((last, s.makespan))
    return gaps
