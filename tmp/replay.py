"""The motion-schedule loop: a plan's robot motions replayed with everything in place.

The survey plans each move, and each bracket's transfer to the object's bay, in an
optimistic context: the fewest elements it can join (:func:`tmp.motion.survey.move_context`).
A plan has more in place by then, which can lengthen a path or block it. So a recipe
scheduled on measured times (:func:`tmp.best_schedule.schedule_replayed`) is replayed:
each such operation is planned again with the elements the schedule has in the object
at its start (:func:`requests_of`); what grew is raised (in every context: coarser
than the order that caused it, but safe), what became impossible is forbidden after
the placements that stood (and so with more standing), and the recipe is solved again
(:func:`raised`). Durations only
rise and options only go, over finitely many contexts, so the loop ends; when a round
changes nothing, every scheduled duration is at least its replayed one.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from cpsat import Schedule
from tmp import ids
from tmp.robot_times import Blocked, Measured, RobotTimes, scheduled_seconds

if TYPE_CHECKING:
    from asp.design import Design
    from asp.recipes import Recipe
    from asp.task import Task
    from tmp.operations import OperationsModel
    from tmp.scene import Scene

MAX_ROUNDS = 12
"""int: Rounds of the loop before a recipe is given up as unsettled (a count, so runs
stay reproducible; the shipped tasks settle in a few)."""


@dataclass(frozen=True)
class Request:
    """One robot motion of a plan to replay: its operations (a move and its retreat, or
    a bracket's transfer into the object), where, and what stands in the object."""

    ops: tuple[str, ...]
    spot: str | None  # None: into the object
    context: tuple[str, ...]  # the anchor first
    motion: tuple[str, tuple]  # the request as tmp.motion.survey.replay takes it


@dataclass(frozen=True)
class Replayed:
    """One operation of a plan, as scheduled and as replayed (None: impossible there)."""

    op: str
    spot: str | None
    context: tuple[str, ...]
    scheduled: float
    replayed: float | None
    reason: str = ""


Replay = Callable[[Sequence[Request]], list[tuple[tuple[Measured | None, str], ...]]]
"""Plans requests; per request, per operation, its measured result (None: impossible)
and why not."""


def requests_of(om: OperationsModel, s: Schedule, times: RobotTimes) -> list[Request]:
    """The measured moves and object-bay transfers of schedule ``s``, each with the
    elements in the object at its start: the anchor and every element whose move has
    ended (in the elements' order)."""
    choices = dict(s.choices)
    anchor = choices[ids.ANCHOR]
    elements = [e for e, _n in om.neighbours]
    ends = {op.id: op.end for op in s.operations}
    present = {op.id for op in s.operations}

    def standing(t: float, leave: str) -> tuple[str, ...]:
        placed = {e for e in elements if ends.get(ids.move_op(e), t + 1) <= t + 1e-9}
        return (anchor, *(e for e in elements if e in placed and e not in (leave, anchor)))

    out = []
    for op in s.operations:
        meaning = om.op(op.id)
        if om.source(op.id, op.option).source != "motion":
            continue
        if meaning.kind == "move":
            e = meaning.element
            spot = choices[ids.spot_choice(e)]
            (m,) = [m for m in times.of(op.id) or () if m.spot == spot]
            retreat = ids.retreat_op(e)
            held = retreat in present and times.of(retreat) is not None
            context = standing(op.start, e)
            motion = ("move", (e, spot, m.key.turn, context, held))
            out.append(Request((op.id, *((retreat,) if held else ())), spot, context, motion))
        elif meaning.kind == "transfer" and meaning.where == "object" and meaning.bracket:
            # Its host is the anchor, there with its own brackets in the bay already.
            others = standing(op.start, om.unit(meaning.element))[1:]
            if others:  # with nothing but its host in place it is what the survey planned
                motion = ("bay-replay", (meaning.bracket, others))
                out.append(Request((op.id,), None, (anchor, *others), motion))
    return out


def raised(
    times: RobotTimes,
    requests: Sequence[Request],
    results: Sequence[tuple[tuple[Measured | None, str], ...]],
    s: Schedule,
) -> tuple[RobotTimes, tuple[Replayed, ...], bool]:
    """``times`` with what the replay found: a duration that grew past its scheduled
    seconds raised (the zones its path enters added), an operation impossible in its
    context blocked (:class:`tmp.robot_times.Blocked`); the replays; whether anything
    changed."""
    seconds = {op.id: op.end - op.start for op in s.operations}
    by_id = {op: list(ms) for op, ms in times.results}
    report: list[Replayed] = []
    blocked: list[Blocked] = []
    changed = False
    for req, found in zip(requests, results, strict=True):
        for op, (m, why) in zip(req.ops, found, strict=True):
            report.append(Replayed(op, req.spot, req.context, seconds[op], m and m.seconds, why))
        failed = [why for m, why in found if m is None]
        if failed:
            # A move (or its retreat) impossible: the move is blocked in this context.
            blocked.append(_blocked(req, req.ops[0], failed[0]))
            changed = True
            continue
        for op, (m, _why) in zip(req.ops, found, strict=True):
            assert m is not None
            k = next(k for k, x in enumerate(by_id[op]) if x.spot == req.spot)
            old = by_id[op][k]
            zones = tuple(dict.fromkeys((*old.zones, *m.zones)))
            if scheduled_seconds(m.seconds) > seconds[op] + 1e-9 or set(zones) != set(old.zones):
                # The longer of the two, with its own key; the zones of both.
                by_id[op][k] = replace(m if m.seconds >= old.seconds else old, zones=zones)
                changed = True
    results_out = tuple((op, tuple(ms)) for op, ms in by_id.items())
    out = replace(times, results=results_out, blocked=(*times.blocked, *blocked))
    return out, tuple(report), changed


def _blocked(req: Request, op: str, why: str) -> Blocked:
    """An operation impossible with what stands: forbidden after those placements (the
    anchor is always there)."""
    anchor, *others = req.context
    return Blocked(op, req.spot, anchor, tuple(ids.move_op(e) for e in others), why)


def motion_replay(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    progress: Callable[[str], None] | None = None,
) -> Replay:
    """The replay in the simulated cell (:func:`tmp.motion.survey.replay`, through the
    motion cache)."""

    def run(requests: Sequence[Request]) -> list[tuple[tuple[Measured | None, str], ...]]:
        from tmp.motion.cache import MotionCache
        from tmp.motion.survey import replay

        motion = [r.motion for r in requests]
        jobs = min(len(os.sched_getaffinity(0)), len(motion))
        done = replay(task, design, scene, recipe, motion, progress, MotionCache(), jobs)
        return [
            tuple((Measured.of_result(r), "") if r.ok else (None, r.reason) for r in results)
            for results in done
        ]

    return run
