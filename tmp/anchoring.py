"""Which elements may be the anchor in a scene: those the object area's fixture holds.

The anchor is built in place on the object area's pedestal and never moved, so only an
element the scene's fixture holds can be one (``workcell.object_area.fixture``,
``docs/scene-format.md``; :mod:`tmp.motion.anchors` decides it from the task's layout).
:func:`fixture_anchors` is what the operations model offers as the anchor choice
(:func:`tmp.operations.build_operations`) and what the scheduler sweeps
(:func:`tmp.best_schedule.anchors`), so every schedule, plan and ranking honours it.

When the scene has no ``workcell`` section, or the task no layout, the fixture cannot
be judged: every element not in a flat may be the anchor, as before the fixture was
modelled (:func:`fixture_report` gives None).

The report is computed once per task, design and scene (the same objects): the
operations model is built many times per ranking, and each build asks.

Examples
--------
>>> from tmp.pipeline import load_design
>>> from tmp.scene import DEFAULT_SCENE, load_scene
>>> tasks = DEFAULT_SCENE.parent.parent / "tasks"
>>> task, design = load_design(tasks / "table.yaml")
>>> fixture_anchors(task, design, load_scene())
('P',)
>>> pair, rods = load_design(tasks / "tiny" / "pair.yaml")  # no layout: unrestricted
>>> fixture_anchors(pair, rods, load_scene()) is None
True
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from tmp.memo import ObjectMemo

if TYPE_CHECKING:
    from asp.design import Design
    from asp.task import Task
    from tmp.motion.anchors import AnchorReport
    from tmp.scene import Scene

MEMO_SIZE = 32
"""int: How many (task, design, scene) reports :func:`fixture_report` keeps."""

_memo: ObjectMemo[AnchorReport | None] = ObjectMemo(MEMO_SIZE)


def fixture_report(task: Task, design: Design, scene: Scene) -> AnchorReport | None:
    """The anchors the scene's fixture holds, with why each other component is not one
    (:func:`tmp.motion.anchors.anchor_report`); None when the scene has no ``workcell``
    section or the task no layout (every non-flat element may be the anchor).

    Raises
    ------
    SceneFileError
        When the scene's ``workcell`` section is malformed.
    LayoutError
        When the task's layout cannot be turned into poses.
    """
    return _memo.get((task, design, scene), None, lambda: _report(task, design, scene))


def fixture_anchors(task: Task, design: Design, scene: Scene) -> tuple[str, ...] | None:
    """The components the scene's fixture holds as the anchor (sorted; never a member of
    a flat), or None when it cannot be judged (:func:`fixture_report`)."""
    report = fixture_report(task, design, scene)
    return None if report is None else report.anchors


def no_anchor_reason(report: AnchorReport) -> str:
    """In words, that the fixture holds none of the elements, with the first reasons
    (those about panels first: that a dowel is not a panel says little)."""
    reasons = sorted(report.reasons(), key=lambda r: "not a panel" in r)
    more = ", ..." if len(reasons) > 4 else ""
    return (
        f"the object area's fixture ({report.fixture}) holds none of its elements "
        f"({'; '.join(reasons[:4])}{more})"
    )


def _report(task: Task, design: Design, scene: Scene) -> AnchorReport | None:
    """:func:`fixture_report`, computed."""
    if task.layout is None or not isinstance(scene.raw, dict) or "workcell" not in scene.raw:
        return None
    from tmp.motion.anchors import anchor_report
    from tmp.motion.cell import load_workcell

    return anchor_report(task, design, load_workcell(scene))
