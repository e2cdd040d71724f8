"""Poses in the object frame: where each attach point of the layout lies.

The layout gives each structural component a pose ``object_from_component`` (a position
and roll-pitch-yaw in degrees about fixed axes x, then y, then z). An attach point's
position in the object is ``object_from_component`` applied to its local position.
Two attach points may share a bracket only if they lie within the task's tolerance.
"""

from __future__ import annotations

import math
from itertools import combinations

from asp.task import Placement, Task, Vec3

Matrix3 = tuple[Vec3, Vec3, Vec3]


def rotation_from_rpy(rpy_deg: Vec3) -> Matrix3:
    """The rotation matrix of roll, pitch, yaw (degrees) about fixed x, y, z: Rz Ry Rx."""
    r, p, y = (math.radians(a) for a in rpy_deg)
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return (
        (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        (-sp, cp * sr, cp * cr),
    )


def apply(rot: Matrix3, v: Vec3) -> Vec3:
    """The matrix-vector product ``rot @ v``."""
    return (
        rot[0][0] * v[0] + rot[0][1] * v[1] + rot[0][2] * v[2],
        rot[1][0] * v[0] + rot[1][1] * v[1] + rot[1][2] * v[2],
        rot[2][0] * v[0] + rot[2][1] * v[1] + rot[2][2] * v[2],
    )


def object_point(task: Task, placement: Placement, attach_point: str) -> Vec3:
    """Where ``attach_point`` of the placed component lies in the object frame."""
    ap = task.component(placement.component).attach_point(attach_point)
    if ap is None:
        raise KeyError(attach_point)
    local = apply(rotation_from_rpy(placement.rpy), ap.position)
    return (local[0] + placement.xyz[0], local[1] + placement.xyz[1], local[2] + placement.xyz[2])


def object_direction(placement: Placement, local: Vec3) -> Vec3:
    """A direction of the component's frame expressed in the object frame."""
    return apply(rotation_from_rpy(placement.rpy), local)


def attach_positions(task: Task) -> dict[tuple[str, str], Vec3]:
    """Every attach point of every placed component, in the object frame."""
    assert task.layout is not None
    out = {}
    for pl in task.layout:
        for ap in task.component(pl.component).attach_points:
            out[(pl.name, ap.name)] = object_point(task, pl, ap.name)
    return out


def near_pairs(task: Task) -> list[tuple[tuple[str, str], tuple[str, str], float]]:
    """Pairs of attach points of different placements closer than the tolerance."""
    pos = attach_positions(task)
    out = []
    for (a, pa), (b, pb) in combinations(sorted(pos.items()), 2):
        if a[0] == b[0]:
            continue
        d = math.dist(pa, pb)
        if d <= task.tolerance:
            out.append((a, b, d))
    return out
