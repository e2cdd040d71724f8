"""The motion layer: the UR5e and its gripper, the workcell, kinematics, grasps, the
geometry of a task's object, and the planned, certified and timed motion of one robot
operation.

Pure modules (no pybullet): :mod:`~tmp.motion.transforms`, :mod:`~tmp.motion.kinematics`
(DH forward kinematics and the analytic IK), :mod:`~tmp.motion.urdf` (the URDF generator),
:mod:`~tmp.motion.components`, :mod:`~tmp.motion.grasps`, :mod:`~tmp.motion.cell` (the
scene's ``workcell:`` section), :mod:`~tmp.motion.placements`, :mod:`~tmp.motion.storage`,
:mod:`~tmp.motion.anchors` (what the fixture holds), :mod:`~tmp.motion.cache` (results on
disk). :mod:`~tmp.motion.survey` plans every robot operation of a recipe.
pybullet is loaded only by :mod:`~tmp.motion.sim` (the :class:`Simulation` context
manager) and :mod:`~tmp.motion.render`, toppra only by :mod:`~tmp.motion.timing`, and
only when one of their names is used.
See ``docs/motion.md``.
"""

from __future__ import annotations

import importlib
from typing import Any

# Every public name, imported on first use: ``import tmp.motion`` loads nothing, so the
# modules' ``python -m`` entry points run cleanly and pybullet loads only when needed.
_LAZY = {
    "Workcell": "tmp.motion.cell",
    "load_workcell": "tmp.motion.cell",
    "ComponentSpec": "tmp.motion.components",
    "Part": "tmp.motion.components",
    "component_from_plain": "tmp.motion.components",
    "parts_from_bill": "tmp.motion.components",
    "ComponentError": "tmp.motion.errors",
    "StorageLayoutError": "tmp.motion.errors",
    "Grasp": "tmp.motion.grasps",
    "grasps": "tmp.motion.grasps",
    "pre_insertion_poses": "tmp.motion.grasps",
    "IKResult": "tmp.motion.kinematics",
    "fk": "tmp.motion.kinematics",
    "solve_ik": "tmp.motion.kinematics",
    "StorageLayout": "tmp.motion.storage",
    "layout_storage": "tmp.motion.storage",
    "Simulation": "tmp.motion.sim",
    "ReachResult": "tmp.motion.sim",
    "Collision": "tmp.motion.sim",
    "ObjectGeometry": "tmp.motion.layout",
    "object_geometry": "tmp.motion.layout",
    "load_geometry": "tmp.motion.layout",
    "certify_segment": "tmp.motion.certify",
    "plan_path": "tmp.motion.planner",
    "PlanResult": "tmp.motion.planner",
    "time_segment": "tmp.motion.timing",
    "timed_segment": "tmp.motion.timing",
    "trapezoid_time": "tmp.motion.timing",
    "Request": "tmp.motion.plan",
    "plan_operation": "tmp.motion.plan",
    "trajectory": "tmp.motion.plan",
    "Cell": "tmp.motion.requests",
    "MotionKey": "tmp.motion.results",
    "MotionResult": "tmp.motion.results",
    "MotionStatus": "tmp.motion.results",
    "Camera": "tmp.motion.render",
    "render_png": "tmp.motion.render",
}
__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    """Import a public name's module on first use."""
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'tmp.motion' has no attribute {name!r}")
