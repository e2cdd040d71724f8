"""Large-neighbourhood search over time windows: re-solve a window, keep the rest.

A schedule from a greedy scheme or a short CP-SAT run often has a few idle gaps that
no single swap removes, while the whole model is too large for CP-SAT to improve in
the time there is. One window of the schedule is not: :func:`cpsat.reschedule_window`
frees the operations that start in it, keeps those before it, and lets those after it
move earlier together, and CP-SAT solves that quickly, often to the best the window
allows (BENCHMARKS.md). :func:`improve_windows` aims windows at the idle gaps of the agent
with the most work, where a shorter schedule has to come from, keeping each
improvement; after a sweep over the gaps that finds none it widens the windows, since
a gap that one window cannot close may need more operations moved.

Some gaps no window closes, however wide: a short sliver before a joint operation,
when the work of one agent that must fill the other's operation before it comes in
pieces that do not add up to its length. A chain of such gaps can only close by
delaying one short operation in each of many repeated blocks back to where there is
slack, far earlier: a change of order, not of times, that a window around the gap
cannot express and a whole-model solve may not find (BENCHMARKS.md has an instance).
So a sweep of windows
that gains nothing is followed by a sweep of *deferrals* (:func:`deferred`): the
busiest agent's last few operations of one kind before a gap each move, in its
order, to just before the first later operation of its that must follow them, and
:func:`cpsat.retime` looks for a shorter schedule in the new order (every agent's
order fixed: a small search).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from cpsat.greedy import busiest_agent, busiest_ops, gap_ends
from cpsat.model import SchedulingModel
from cpsat.params import DEFAULT_PARAMS, SolveParams, cut
from cpsat.schedule import Schedule, SolveStatus
from cpsat.solve import DETERMINISTIC_UNITS_PER_SECOND, reschedule_window, retime

OPS_PER_WINDOW = 20
"""int: Operations in the first windows of a sweep, on average: small enough that
CP-SAT solves a window to the best it allows in a short solve (BENCHMARKS.md)."""

GROWTH = 1.5
"""float: How much wider the windows of the next sweep are, after a sweep without gain."""

SECONDS_PER_OP = 0.2
"""float: The effort of one window's solve, per operation the window holds on
average (at least MIN_WINDOW_SECONDS)."""

MIN_WINDOW_SECONDS = 1.0
"""float: The least effort of one window's solve; less is left: the search ends."""

SOLVE_SECONDS_PER_OP = 0.001
"""float: What a window or a re-timing costs of the budget beyond its deterministic
time, per operation of the model, in seconds. CP-SAT's presolve takes wall time that
its deterministic count hardly sees (a re-timing that presolve finds infeasible counts
nothing); charging by the model's size keeps the budget near the clock, and
reproducible."""

RETIME_SECONDS = 2.0
"""float: The effort of one deferral's :func:`cpsat.retime`, which looks only for
a shorter schedule with every agent's order fixed (a small search)."""

DEFER_COUNTS = (1, 2, 3, 4, 6, 8, 11, 16, 23, 32)
"""tuple[int, ...]: How many operations of one kind a deferral moves: the last that
many before a gap, in roughly geometric steps."""


@dataclass(frozen=True)
class WindowSearch:
    """What :func:`improve_windows` did: the best schedule and how it got there."""

    schedule: Schedule
    windows: int
    """Neighbourhoods solved: windows and deferrals."""
    improved: int
    """Neighbourhoods that shortened the schedule."""
    width: float
    """The width of the last sweep's windows, in seconds."""


def improve_windows(
    model: SchedulingModel,
    schedule: Schedule,
    params: SolveParams | None = None,
    *,
    windows: int | None = None,
) -> WindowSearch:
    """Shorten ``schedule`` (of ``model``) by re-solving time windows (module docstring).

    Each window is centred on the start of an idle gap of the busiest agent
    (:func:`cpsat.greedy.busiest_ops`), so that work from before and after the gap
    can move into it. Sweeps take the gaps in time order, starting with windows of
    about OPS_PER_WINDOW operations, and widen them by GROWTH after a sweep without
    gain, until a window spans the whole schedule. The search stops there, when the
    makespan meets the model's bound (status OPTIMAL) or the busiest agent never idles,
    when the solves have used ``params.effort`` seconds in all (the effort:
    deterministic time, as in :func:`cpsat.solve`, and SOLVE_SECONDS_PER_OP per
    operation for each), after ``windows`` solves (None: no such limit), or at
    ``params.deadline`` (the wall-clock cap; a run it stops is not reproducible).
    Without ``params``, no effort limit either, and each solve has the defaults of
    :class:`cpsat.SolveParams`. Each solve takes ``params``' workers, seed and mode
    (deterministic by default, so the search is reproducible), with an effort of
    SECONDS_PER_OP per operation the window holds on average, or what is left of the
    search's.

    A sweep of windows without gain is followed, unless the schedule is the one the
    last such sweep had, by a sweep of deferrals (module docstring): for each gap,
    each kind of operation, and each count of DEFER_COUNTS; each re-timed
    (:func:`cpsat.retime`, RETIME_SECONDS) and counted as a solve. The first that
    shortens the schedule ends it, and windows start again.
    """
    best = schedule
    solved = improved = 0
    left = math.inf if params is None else params.effort
    each = DEFAULT_PARAMS if params is None else params  # workers, seed, mode, deadline
    if not best.status.has_solution or not best.makespan or not best.operations:
        return WindowSearch(best, 0, 0, 0.0)
    width = best.makespan * min(1.0, OPS_PER_WINDOW / len(best.operations))
    deferred_from: Schedule | None = None  # the schedule the last deferral sweep had
    while True:
        gained = False
        k = 0  # the gap of the sweep: an improvement may close it, so k stays then
        while best.status is not SolveStatus.OPTIMAL:
            gaps = idle_gaps(best)
            if k >= len(gaps):
                break
            if _stop(each, left, windows, solved):
                return WindowSearch(best, solved, improved, width)
            end = gaps[k][0] + width / 2
            size = width / (best.makespan or 1.0) * len(best.operations)
            effort = min(max(MIN_WINDOW_SECONDS, SECONDS_PER_OP * size), left)
            new = reschedule_window(
                model,
                best,
                end - width,
                end,
                replace(each, effort=effort),
            )
            solved += 1
            left -= _cost(model, new)
            if new.makespan is not None and new.makespan < (best.makespan or 0.0) - 1e-9:
                best, gained = new, True
                improved += 1
            else:
                best = new if new.status is SolveStatus.OPTIMAL else best
                k += 1
        done = best.status is SolveStatus.OPTIMAL or not idle_gaps(best)
        if not done and not gained and best is not deferred_from:
            deferred_from = best
            agent = busiest_agent(best)
            assert agent is not None  # the schedule has idle gaps, so operations
            for end, kind, count in _deferrals(model, best, agent):
                if _stop(each, left, windows, solved):
                    return WindowSearch(best, solved, improved, width)
                order = deferred(model, best, agent, kind, end, count)
                if order is None:
                    continue
                new = retime(
                    model,
                    best,
                    {agent: order},
                    replace(each, effort=min(RETIME_SECONDS, left)),
                    shorter=True,
                )
                solved += 1
                left -= _cost(model, new)
                if new.makespan is not None and new.makespan < (best.makespan or 0.0) - 1e-9:
                    best, gained = new, True
                    improved += 1
                    break
            done = best.status is SolveStatus.OPTIMAL
        if done or (not gained and width >= (best.makespan or 0.0)):
            return WindowSearch(best, solved, improved, width)
        if not gained:
            width = min(best.makespan or 0.0, width * GROWTH)


def _stop(params: SolveParams, left: float, windows: int | None, solved: int) -> bool:
    """Whether the search stops before another solve: the deadline has come, less than
    MIN_WINDOW_SECONDS of the effort is left, or ``windows`` solves are done."""
    return (
        cut(params.deadline)
        or left < MIN_WINDOW_SECONDS
        or (windows is not None and solved >= windows)
    )


def _cost(model: SchedulingModel, s: Schedule) -> float:
    """What one neighbourhood's solve ``s`` costs of the budget, in seconds: its
    deterministic time and SOLVE_SECONDS_PER_OP per operation of ``model``."""
    used = s.deterministic_time / DETERMINISTIC_UNITS_PER_SECOND
    return used + SOLVE_SECONDS_PER_OP * len(model.operations)


def deferred(
    model: SchedulingModel, schedule: Schedule, agent: str, kind: str, end: float, count: int
) -> list[str] | None:
    """``agent``'s operations in ``schedule``, in order, with the last ``count`` of kind
    ``kind`` that it does alone, that start before ``end`` and that can move, each moved
    to just before the first later operation of the agent that a precedence of
    ``model`` puts after it (one can move when that operation is not already next);
    None when fewer can. The order, not the times: :func:`cpsat.retime` times it.

    Examples
    --------
    >>> from cpsat import Agent, AgentOption, Operation, Precedence, SchedulingModel
    >>> from cpsat.greedy import greedy_schedule
    >>> ann = (AgentOption("ann", 1.0),)
    >>> model = SchedulingModel(
    ...     (Agent("ann", "human"),),
    ...     (Operation("a", "snap", ann), Operation("b", "fasten", ann),
    ...      Operation("c", "fasten", ann)),
    ...     precedences=(Precedence("a", "c"),),
    ... )
    >>> s = greedy_schedule(model, {}, {}, "abc".index)  # a, b, c
    >>> deferred(model, s, "ann", "snap", 3.0, 1)
    ['b', 'a', 'c']
    >>> deferred(model, s, "ann", "snap", 3.0, 2) is None
    True
    """
    kinds = {op.id: op.kind for op in model.operations}
    ops = sorted(
        (o for o in schedule.operations if agent in o.agents), key=lambda o: (o.start, o.end, o.id)
    )
    order = [o.id for o in ops]
    at = {o.id: o for o in ops}
    after: dict[str, list[str]] = {}
    for p in model.precedences:
        if p.before in at and p.after in at:
            after.setdefault(p.before, []).append(p.after)
    rank = {op_id: k for k, op_id in enumerate(order)}
    movable = []
    for o in ops:
        if o.agents != (agent,) or kinds.get(o.id) != kind or o.start >= end:
            continue
        later = [at[n] for n in after.get(o.id, ()) if at[n].start >= o.end - 1e-9]
        if not later:
            continue
        then = min(later, key=lambda n: (n.start, n.end, n.id)).id
        if rank[then] != rank[o.id] + 1:
            movable.append((o.id, then))
    if count < 1 or len(movable) < count:
        return None
    for op_id, then in movable[-count:]:
        order.remove(op_id)
        order.insert(order.index(then), op_id)
    return order


def _deferrals(model: SchedulingModel, s: Schedule, agent: str) -> list[tuple[float, str, int]]:
    """The deferrals a sweep tries on ``s``: (end, kind, count) for each gap of the
    busiest agent ``agent`` that has work before and after it, the latest first (where
    slivers that no window closes gather, near the end); for each, the kinds of operation
    the agent does alone before it, by name; for each, the counts of DEFER_COUNTS."""
    kinds = {op.id: op.kind for op in model.operations}
    found = []
    for gap_start, end in reversed(idle_gaps(s)):
        if gap_start <= 0 or end >= (s.makespan or 0.0):
            continue
        there = {
            kinds[o.id]
            for o in s.operations
            if o.agents == (agent,) and o.start < end and o.id in kinds
        }
        found += [(end, k, c) for k in sorted(there) for c in DEFER_COUNTS]
    return found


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
