"""Homogeneous transforms as 4x4 numpy arrays, named ``a_from_b``.

``a_from_b`` maps coordinates in frame ``b`` to frame ``a``, so chains read by eye:
``world_from_tool = world_from_base @ base_from_flange @ flange_from_tool``.

Examples
--------
>>> import numpy as np
>>> world_from_a = translation(1.0, 0.0, 0.0) @ rot_z(np.pi / 2)
>>> bool(np.allclose(world_from_a @ [1, 0, 0, 1], [1, 1, 0, 1]))
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

Transform = np.ndarray  # 4x4 float array, rigid
Rows = tuple[tuple[float, ...], ...]  # a transform as nested tuples, for frozen dataclasses


def rows(m: Transform) -> Rows:
    """A transform (or any matrix) as nested tuples of floats."""
    return tuple(tuple(float(v) for v in row) for row in np.asarray(m))


def translation(x: float, y: float, z: float) -> Transform:
    """A pure translation."""
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def rot_x(angle: float) -> Transform:
    """A rotation about x by ``angle`` radians."""
    c, s = math.cos(angle), math.sin(angle)
    t = np.eye(4)
    t[1:3, 1:3] = ((c, -s), (s, c))
    return t


def rot_y(angle: float) -> Transform:
    """A rotation about y by ``angle`` radians."""
    c, s = math.cos(angle), math.sin(angle)
    t = np.eye(4)
    t[0, 0], t[0, 2], t[2, 0], t[2, 2] = c, s, -s, c
    return t


def rot_z(angle: float) -> Transform:
    """A rotation about z by ``angle`` radians."""
    c, s = math.cos(angle), math.sin(angle)
    t = np.eye(4)
    t[:2, :2] = ((c, -s), (s, c))
    return t


def from_xyz_rpy(xyz: Sequence[float], rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> Transform:
    """A transform from a position and fixed-axis roll, pitch, yaw in radians (URDF order).

    The rotation is ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``, as in URDF ``<origin rpy>``.
    """
    return translation(*xyz) @ rot_z(rpy[2]) @ rot_y(rpy[1]) @ rot_x(rpy[0])


def rpy_of(a_from_b: Transform) -> tuple[float, float, float]:
    """Roll, pitch, yaw (URDF order) of a transform's rotation, in radians."""
    r = a_from_b[:3, :3]
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if abs(math.cos(pitch)) < 1e-9:  # gimbal lock: put everything in yaw
        return 0.0, pitch, math.atan2(-r[0, 1], r[1, 1])
    return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])


def inverse(a_from_b: Transform) -> Transform:
    """``b_from_a`` for a rigid ``a_from_b``."""
    r = a_from_b[:3, :3]
    out = np.eye(4)
    out[:3, :3] = r.T
    out[:3, 3] = -r.T @ a_from_b[:3, 3]
    return out


def frame_from_axes(
    origin: Sequence[float], x_axis: Sequence[float], z_axis: Sequence[float]
) -> Transform:
    """A frame at ``origin`` with the given z axis and x axis (x is made orthogonal to z)."""
    z = np.asarray(z_axis, dtype=float)
    z = z / np.linalg.norm(z)
    x = np.asarray(x_axis, dtype=float)
    x = x - z * float(x @ z)
    norm = np.linalg.norm(x)
    if norm < 1e-9:
        raise ValueError("x_axis is parallel to z_axis")
    x = x / norm
    out = np.eye(4)
    out[:3, 0], out[:3, 1], out[:3, 2] = x, np.cross(z, x), z
    out[:3, 3] = origin
    return out


def pose_error(a_from_b: Transform, a_from_c: Transform) -> tuple[float, float]:
    """Distance in metres and rotation angle in radians between two frames."""
    dp = float(np.linalg.norm(a_from_b[:3, 3] - a_from_c[:3, 3]))
    r = a_from_b[:3, :3].T @ a_from_c[:3, :3]
    # atan2 of sine and cosine stays accurate near 0, where acos of the trace does not.
    sin = 0.5 * math.sqrt(
        (r[2, 1] - r[1, 2]) ** 2 + (r[0, 2] - r[2, 0]) ** 2 + (r[1, 0] - r[0, 1]) ** 2
    )
    cos = (float(np.trace(r)) - 1.0) / 2.0
    return dp, math.atan2(sin, cos)


def quaternion_xyzw(a_from_b: Transform) -> tuple[float, float, float, float]:
    """The rotation of a transform as a unit quaternion (x, y, z, w), pybullet's order."""
    r = a_from_b[:3, :3]
    tr = float(np.trace(r))
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        w, x, y, z = (
            0.25 * s,
            (r[2, 1] - r[1, 2]) / s,
            (r[0, 2] - r[2, 0]) / s,
            (r[1, 0] - r[0, 1]) / s,
        )
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2.0
        w, x, y, z = (
            (r[2, 1] - r[1, 2]) / s,
            0.25 * s,
            (r[0, 1] + r[1, 0]) / s,
            (r[0, 2] + r[2, 0]) / s,
        )
    elif r[1, 1] > r[2, 2]:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2.0
        w, x, y, z = (
            (r[0, 2] - r[2, 0]) / s,
            (r[0, 1] + r[1, 0]) / s,
            0.25 * s,
            (r[1, 2] + r[2, 1]) / s,
        )
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2.0
        w, x, y, z = (
            (r[1, 0] - r[0, 1]) / s,
            (r[0, 2] + r[2, 0]) / s,
            (r[1, 2] + r[2, 1]) / s,
            0.25 * s,
        )
    return float(x), float(y), float(z), float(w)


def from_position_quaternion(position: Sequence[float], xyzw: Sequence[float]) -> Transform:
    """A transform from a position and a quaternion (x, y, z, w)."""
    x, y, z, w = xyzw
    out = np.eye(4)
    out[:3, :3] = (
        (1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )
    out[:3, 3] = position
    return out
