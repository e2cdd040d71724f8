"""Where components rest: in storage racks, on build spots, in bracket bays, in the object.

Resting poses, given a surface frame (z up, on the surface):

- :func:`dowel_lying`: the dowel's axis along the surface's x, its +x up, on the surface;
  its ``side_0_*`` grasps then come from above.
- :func:`panel_flat` and :func:`panel_standing` (on its long edge, +y up; its
  ``edge_+y_*`` grasps come from above).
- :func:`bracket_resting`: a bracket on its plate with the socket mouth up (or, for the
  two-socket S90/S180, standing on its lower tube); ``socket_*`` grasps come from above.

The object frame has z up and the object's floor at z = 0. In an upside-down object
area the object stands on its top: :func:`world_from_object` turns it about x and puts
the face that rests (``resting_height`` in the object frame) on the pedestal.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from tmp.motion.cell import BracketBay, ObjectArea, Workcell
from tmp.motion.components import ComponentSpec
from tmp.motion.errors import ComponentError
from tmp.motion.transforms import Transform, frame_from_axes, rot_x, translation


def dowel_lying(world_from_surface: Transform, spec: ComponentSpec, lift: float = 0.0) -> Transform:
    """A dowel lying along the surface's x, ``lift`` above the surface."""
    local = frame_from_axes((0.0, 0.0, lift + spec.radius), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
    return np.asarray(world_from_surface) @ local


def panel_flat(world_from_surface: Transform, spec: ComponentSpec, lift: float = 0.0) -> Transform:
    """A panel lying flat, its x along the surface's x, ``lift`` above the surface."""
    return np.asarray(world_from_surface) @ translation(0.0, 0.0, lift + spec.size[2] / 2)


def panel_standing(
    world_from_surface: Transform, spec: ComponentSpec, bottom: float = 0.0
) -> Transform:
    """A panel standing on its long edge (x along the surface's x, +y up, normal along -y)."""
    local = frame_from_axes(
        (0.0, 0.0, bottom + spec.size[1] / 2), (1.0, 0.0, 0.0), (0.0, -1.0, 0.0)
    )
    return np.asarray(world_from_surface) @ local


def bracket_resting(
    world_from_surface: Transform, spec: ComponentSpec, lift: float = 0.0
) -> Transform:
    """A bracket at rest, upper mouth up: its z axis is ``socket.up`` times the surface's z."""
    site = spec.socket
    if site is None:
        raise ComponentError(f"component {spec.kind!r} is not a bracket")
    local = frame_from_axes(
        (0.0, 0.0, lift + spec.size[2] / 2), (1.0, 0.0, 0.0), (0.0, 0.0, float(site.up))
    )
    return np.asarray(world_from_surface) @ local


def world_from_spot_component(cell: Workcell, spot: str, spec: ComponentSpec) -> Transform:
    """Where a dowel or a panel rests on a build spot's cradle."""
    surface = cell.spot(spot).pose.matrix @ translation(0.0, 0.0, cell.spot_fixture.cradle[2])
    if spec.shape == "dowel":
        return dowel_lying(surface, spec)
    if spec.shape == "panel":
        return panel_flat(surface, spec)
    raise ComponentError(f"component {spec.kind!r}: a bracket goes to a bracket bay, not a cradle")


def bracket_bay_poses(
    world_from_frame: Transform, bay: BracketBay, spec: ComponentSpec
) -> tuple[Transform, ...]:
    """A bracket's resting pose at each place of a bay."""
    return tuple(bracket_resting(f, spec) for f in bay.frames(world_from_frame))


def world_from_object(area: ObjectArea, resting_height: float = 0.0) -> Transform:
    """``world_from_object`` for an object built in the area.

    Upright, the object's floor (z = 0) sits on the pedestal. Upside down, the object
    is turned by pi about x and the object-frame height ``resting_height`` (the top face
    that rests, e.g. a table's top panel's upper face) sits on the pedestal.
    """
    world_from_top = area.pose.matrix @ translation(0.0, 0.0, area.pedestal[2])
    if not area.upside_down:
        return world_from_top
    return world_from_top @ rot_x(np.pi) @ translation(0.0, 0.0, -resting_height)


def resting_height(layout: Iterable[tuple[ComponentSpec, Transform]]) -> float:
    """The highest point of the structural components (their boxes) in the object frame."""
    top = 0.0
    for spec, object_from_component in layout:
        half = np.asarray(spec.size) / 2
        r = np.abs(np.asarray(object_from_component)[:3, :3])
        top = max(top, float(object_from_component[2, 3] + r[2] @ half))
    return top
