"""Grasp poses per component kind, pre-grasp approaches, and pre-insertion poses.

A :class:`Grasp` is ``component_from_tool``: where the tool frame (TCP between the
finger pads; z out of the flange, y the closing direction) sits on the component. The
tool, moving along its own +z, reaches the grasp from its approach pose.

- **dowel**: ``side_<psi>_<h>`` closes across the dowel at height h along the axis,
  approaching from the angle psi about the axis (psi = 0 comes from the dowel's +x);
  ``end_top_<roll>`` / ``end_bottom_<roll>`` hold it by one end, along the axis.
- **panel**: ``edge_<+x|-x|+y|-y>_<u>`` holds an edge between the fingers (they close
  along the panel normal, one finger on each face), u along the edge, the tool
  ``PANEL_EDGE_DEPTH`` in from the edge; ``edge_<...>_<u>_shallow`` holds it
  ``PANEL_SHALLOW_DEPTH`` in, last, for a narrow panel on a cradle (the finger under it
  stays clear of the rib). A 1/8" panel lying flat on a table cannot be taken this way:
  stand it in a rack or raise it.
- **bracket**: ``socket_<roll>`` closes on the socket tube just below the upper mouth,
  approaching along the socket axis (the tool points down when the bracket rests).

Examples
--------
>>> from tmp.motion.components import DOWEL_6IN
>>> g = grasp_named(DOWEL_6IN, "side_0_0")
>>> [round(float(v), 3) + 0.0 for v in g.matrix[:3, 2]]  # tool z points at the axis, from +x
[-1.0, 0.0, 0.0]
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from tmp.motion.components import ComponentSpec
from tmp.motion.errors import ComponentError
from tmp.motion.transforms import Transform, frame_from_axes, rows, translation
from tmp.motion.urdf import RG2, GripperModel

FINGER_CLEARANCE = 0.010  # m, each side, when the fingers open around a part
DOWEL_END_DEPTH = 0.020  # m from the dowel's end to the TCP in an end grasp
PANEL_EDGE_DEPTH = 0.012  # m from the panel's edge to the TCP
PANEL_SHALLOW_DEPTH = 0.007  # m: the shallow edge grasps (the pads still cover 7 mm of each face)
SOCKET_DEPTH = 0.008  # m from a bracket's upper mouth to the TCP
DOWEL_SIDE_HEIGHTS = (0.0, -0.04, 0.04)  # m along the axis
DOWEL_SIDE_ANGLES = tuple(range(0, 360, 45))  # deg about the axis
ROLLS = (0, 45, 90, 135)  # deg about the tool axis, for grasps symmetric about it


@dataclass(frozen=True)
class Grasp:
    """One way to hold a component: the tool frame in the component frame."""

    name: str
    component_from_tool: tuple[tuple[float, ...], ...]  # 4x4, rows
    width: float  # what the fingers close on, m
    opening: float  # finger opening on the way in, m

    @property
    def matrix(self) -> Transform:
        """``component_from_tool`` as a 4x4 array."""
        return np.array(self.component_from_tool)


def _grasp(name: str, pose: Transform, width: float, gripper: GripperModel) -> Grasp:
    opening = min(gripper.stroke, width + 2 * FINGER_CLEARANCE)
    return Grasp(name, rows(pose), width, opening)


def grasps(spec: ComponentSpec, gripper: GripperModel = RG2) -> tuple[Grasp, ...]:
    """Every candidate grasp of a component kind, the preferred ones first.

    Raises
    ------
    ComponentError
        When the part is wider than the gripper's stroke where it would be held.
    """
    out: list[Grasp] = []
    if spec.shape == "dowel":
        width, half = spec.size[0], spec.length / 2
        for h in DOWEL_SIDE_HEIGHTS:
            for psi in DOWEL_SIDE_ANGLES:
                a = math.radians(psi)
                z = (-math.cos(a), -math.sin(a), 0.0)
                out.append(
                    _grasp(
                        f"side_{psi}_{round(h * 1000)}",
                        frame_from_axes((0.0, 0.0, h), (0, 0, 1), z),
                        width,
                        gripper,
                    )
                )
        for end, sign in (("top", 1.0), ("bottom", -1.0)):
            for roll in ROLLS:
                r = math.radians(roll)
                origin = (0.0, 0.0, sign * (half - DOWEL_END_DEPTH))
                pose = frame_from_axes(origin, (math.cos(r), math.sin(r), 0.0), (0.0, 0.0, -sign))
                out.append(_grasp(f"end_{end}_{roll}", pose, width, gripper))
    elif spec.shape == "panel":
        x, y, t = spec.size
        edges = (("+y", (0, 1), x), ("-y", (0, -1), x), ("+x", (1, 0), y), ("-x", (-1, 0), y))
        for depth, suffix in ((PANEL_EDGE_DEPTH, ""), (PANEL_SHALLOW_DEPTH, "_shallow")):
            for label, (nx, ny), edge_length in edges:
                for u in (0.0, -edge_length / 4, edge_length / 4):
                    along = (-ny, nx, 0.0)
                    origin = (
                        nx * (x / 2 - depth) + along[0] * u,
                        ny * (y / 2 - depth) + along[1] * u,
                        0.0,
                    )
                    pose = frame_from_axes(origin, along, (-nx, -ny, 0.0))
                    name = f"edge_{label}_{round(u * 1000)}{suffix}"
                    out.append(_grasp(name, pose, t, gripper))
    else:
        site = spec.socket
        assert site is not None
        origin = (site.axis_xy[0], site.axis_xy[1], site.up * (spec.size[2] / 2 - SOCKET_DEPTH))
        for roll in ROLLS:
            r = math.radians(roll)
            pose = frame_from_axes(origin, (math.cos(r), math.sin(r), 0.0), (0.0, 0.0, -site.up))
            out.append(_grasp(f"socket_{roll}", pose, site.tube_diameter, gripper))
    too_wide = [g for g in out if g.width > gripper.stroke]
    if too_wide:
        raise ComponentError(
            f"component {spec.kind!r}: {too_wide[0].width * 1000:.1f} mm to hold, "
            f"more than the gripper's {gripper.stroke * 1000:.0f} mm stroke"
        )
    return tuple(out)


def grasp_named(spec: ComponentSpec, name: str, gripper: GripperModel = RG2) -> Grasp:
    """The grasp of ``spec`` called ``name``."""
    for g in grasps(spec, gripper):
        if g.name == name:
            return g
    raise ComponentError(f"component {spec.kind!r} has no grasp {name!r}")


def approach(world_from_tool: Transform, distance: float) -> Transform:
    """The pre-grasp pose: ``distance`` back along the tool's z axis."""
    return world_from_tool @ translation(0.0, 0.0, -distance)


def backed_off(
    world_from_component: Transform, direction_world: np.ndarray, distance: float
) -> Transform:
    """The component moved ``distance`` against a world direction."""
    d = np.asarray(direction_world, dtype=float)
    out = np.array(world_from_component, dtype=float)
    out[:3, 3] -= distance * d / np.linalg.norm(d)
    return out


def pre_insertion(
    world_from_component: Transform, spec: ComponentSpec, attach: str, distance: float = 0.03
) -> Transform:
    """Where the component waits before seating ``attach``: backed off along its insertion."""
    point = spec.attach_point(attach)
    direction = np.asarray(world_from_component)[:3, :3] @ np.asarray(point.insertion)
    return backed_off(world_from_component, direction, distance)


def pre_insertion_poses(
    world_from_component: Transform, spec: ComponentSpec, distance: float = 0.03
) -> Mapping[str, Transform]:
    """``pre_insertion`` for every attach point of the component."""
    return {
        p.name: pre_insertion(world_from_component, spec, p.name, distance)
        for p in spec.attach_points
    }


def world_from_tool(world_from_component: Transform, grasp: Grasp) -> Transform:
    """The tool pose that holds a component at ``world_from_component`` with ``grasp``."""
    return np.asarray(world_from_component) @ grasp.matrix
