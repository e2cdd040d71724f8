"""Measured robot times: each robot operation's duration from its planned motion.

With ``--robot-times motion`` (``Scene.robot_times == "motion"``) the operations model
takes each robot operation's duration from the motion layer instead of the nominal
template: :func:`measured` runs :func:`tmp.motion.survey.survey` for the recipe (every
transfer, move and retreat over every spot, from the motion cache when it has them)
and keeps the ``ok`` results as :class:`RobotTimes`, one :class:`Measured` per
operation and spot. The builder (:func:`tmp.operations.build_operations`) turns them
into agent options that follow the element's spot choice (``docs/operations.md``,
Measured robot times).

A measured duration is scheduled rounded up to :data:`STEP` (:func:`scheduled_seconds`):
the scheduler's grain stays that of the human templates, and a robot that is done
early waits, so every schedule stays valid for the motion as measured.

:func:`measured` keeps one result per task, design, scene and recipe for the process:
the ranking builds a recipe's model many times.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

from tmp.memo import ObjectMemo

if TYPE_CHECKING:
    from asp.design import Design
    from asp.recipes import Recipe
    from asp.task import Task
    from tmp.motion.results import MotionKey, MotionResult
    from tmp.scene import Scene

NOMINAL, MOTION = "nominal", "motion"
"""str: The sources of robot times ``--robot-times`` takes."""

STEP = 0.5
"""float: Seconds: a measured duration is scheduled rounded up to a multiple of this."""


def scheduled_seconds(seconds: float) -> float:
    """A measured duration as the scheduler takes it: rounded up to :data:`STEP` (a
    float's last bit of noise above a multiple does not round up)."""
    return math.ceil(seconds / STEP - 1e-9) * STEP


@dataclass(frozen=True)
class Measured:
    """One robot operation's motion at one spot (None: into the object)."""

    spot: str | None
    seconds: float  # as measured
    key: MotionKey
    zones: tuple[str, ...]  # the zones its swept volume enters

    @classmethod
    def of_result(cls, r: MotionResult) -> Measured:
        """An ok motion result as the schedule takes it (spot None: into the object)."""
        spot = None if r.key.spot == "object" else r.key.spot
        return cls(spot, r.duration, r.key, tuple(r.zones))


@dataclass(frozen=True)
class Blocked:
    """A robot operation found impossible (by the motion-schedule loop, tmp.replay) once
    the operations ``before`` have put their elements in place, with ``anchor`` the
    anchor, at ``spot`` (None: into the object): forbidden then, and whenever more
    stands (more in the way never frees a path)."""

    op: str
    spot: str | None
    anchor: str
    before: tuple[str, ...]
    reason: str


@dataclass(frozen=True)
class RobotTimes:
    """A recipe's measured robot operations: operation id -> its ok results by spot.

    ``carried_out`` and ``reason`` say whether the recipe can be carried out in the
    cell (:func:`tmp.motion.survey.why_not_carried_out`)."""

    recipe: str
    results: tuple[tuple[str, tuple[Measured, ...]], ...]
    spots: tuple[str, ...]
    reason: str = ""
    blocked: tuple[Blocked, ...] = ()  # learnt by the motion-schedule loop

    def of(self, op_id: str) -> tuple[Measured, ...] | None:
        """The ok results of one operation (() when it is impossible everywhere), or None
        when it was not measured (a nominal time stands)."""
        return self._by_id.get(op_id)

    @property
    def carried_out(self) -> bool:
        return not self.reason

    @cached_property
    def _by_id(self) -> dict[str, tuple[Measured, ...]]:
        return dict(self.results)


MEMO_SIZE = 64
"""int: How many recipes' measured times :func:`measured` keeps."""

_memo: ObjectMemo[RobotTimes] = ObjectMemo(MEMO_SIZE)


def measured(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    progress: Callable[[str], None] | None = None,
) -> RobotTimes | None:
    """The recipe's measured robot times when the scene asks for them
    (``scene.robot_times == "motion"``), else None (the nominal templates)."""
    if scene.robot_times != MOTION:
        return None
    return _memo.get(
        (task, design, scene), recipe.id, lambda: _survey(task, design, scene, recipe, progress)
    )


def _survey(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    progress: Callable[[str], None] | None,
) -> RobotTimes:
    """Plan (or read from the motion cache) every robot operation of the recipe."""
    from tmp.anchoring import fixture_anchors
    from tmp.motion.cache import MotionCache
    from tmp.motion.survey import survey, why_not_carried_out

    anchors = fixture_anchors(task, design, scene)
    s = survey(
        task,
        design,
        scene,
        recipe,
        progress,
        cache=MotionCache(),
        anchors=anchors,
        jobs=os.cpu_count() or 1,
    )
    found: dict[str, list[Measured]] = {}
    for op_id, r in s.entries:
        results = found.setdefault(op_id, [])
        if r.ok:
            results.append(Measured.of_result(r))
    return RobotTimes(
        recipe.id,
        tuple((k, tuple(v)) for k, v in found.items()),
        s.spots,
        why_not_carried_out(s, anchors),
    )
