"""Component models as primitive shapes: dowels (cylinders), panels and brackets (boxes).

A component kind is a frozen :class:`ComponentSpec`. Frames, as in the task files:

- **dowel**: origin at the centre, z along the axis; attach points ``bottom`` at
  z = -L/2 and ``top`` at z = +L/2.
- **panel**: origin at the centre, x along the long side, z normal; attach points
  ``corner_ne`` (+x, +y), ``corner_nw`` (-x, +y), ``corner_sw`` (-x, -y), ``corner_se``
  (+x, -y) in the mid-plane.
- **bracket**: its bounding box ``size: [x, y, z]`` as in the task files, origin at the
  box centre, z along the socket axis and plate normal (the STL files' y; our x is the
  STL's x, our y the STL's -z). For the grasp we also use where the main dowel socket
  is (:data:`HRC_SOCKETS`, measured from the STLs); a bracket given by its box alone is
  grasped at the box centre, mouth at -z.

An attach point's ``insertion`` is the unit direction, in the component's frame, along
which the component moves to seat that point in its bracket slot (a dowel's bottom end
goes down into a socket; a panel corner slides outwards, along the corner's bisector,
into a 90-degree slot), as in ``docs/task-format.md``.

Plain inputs are enough to build these (:func:`component_from_plain`), so the motion
layer does not depend on the task loader.

Examples
--------
>>> leg = dowel("dowel_6in", length=0.1524, diameter=0.0127)
>>> [p.name for p in leg.attach_points]
['bottom', 'top']
>>> top = panel("panel_6x8", (0.2032, 0.1524, 0.003175))
>>> round(top.attach_point("corner_ne").position[0], 4)
0.1016
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from tmp.motion.errors import ComponentError

SHAPES = ("dowel", "panel", "bracket")
INCH = 0.0254


@dataclass(frozen=True)
class AttachPoint:
    """A named place on a structural component that takes one bracket slot."""

    name: str
    position: tuple[float, float, float]  # in the component frame, m
    insertion: tuple[float, float, float]  # unit direction the component moves to seat it


@dataclass(frozen=True)
class SocketSite:
    """Where a bracket is grasped: its socket's axis and the mouth that faces up at rest.

    ``axis_xy`` is the socket axis in the bracket frame (x, y); ``up`` is +1 or -1, the
    sign of the bracket's z axis that points up when the bracket rests in a tray (the
    mouth at z = up * size_z / 2 is on top); ``tube_diameter`` is what the fingers close on.
    """

    axis_xy: tuple[float, float]
    up: int
    tube_diameter: float


@dataclass(frozen=True)
class ComponentSpec:
    """One kind of component, by shape and size (metres)."""

    kind: str
    shape: str  # "dowel", "panel" or "bracket"
    size: tuple[float, float, float]  # bounding box in the component frame
    attach_points: tuple[AttachPoint, ...] = ()
    socket: SocketSite | None = None  # brackets only

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ComponentError(f"component {self.kind!r}: unknown shape {self.shape!r}")
        if len(self.size) != 3 or any(
            not (isinstance(v, int | float) and v > 0) for v in self.size
        ):
            raise ComponentError(f"component {self.kind!r}: size must be three positive lengths")
        names = [p.name for p in self.attach_points]
        if len(set(names)) != len(names):
            raise ComponentError(f"component {self.kind!r}: duplicate attach point names")

    @property
    def length(self) -> float:
        """A dowel's length (its z extent)."""
        return self.size[2]

    @property
    def radius(self) -> float:
        """A dowel's radius."""
        return self.size[0] / 2.0

    def attach_point(self, name: str) -> AttachPoint:
        """The attach point called ``name``."""
        for p in self.attach_points:
            if p.name == name:
                return p
        known = ", ".join(p.name for p in self.attach_points) or "none"
        raise ComponentError(
            f"component {self.kind!r} has no attach point {name!r} (it has {known})"
        )


@dataclass(frozen=True)
class Part:
    """One physical piece: a name (``dowel_1``) and its kind."""

    name: str
    spec: ComponentSpec


def dowel(kind: str, length: float, diameter: float) -> ComponentSpec:
    """A dowel: a cylinder along z, centred, with ``bottom`` and ``top`` attach points."""
    half = length / 2.0
    points = (
        AttachPoint("bottom", (0.0, 0.0, -half), (0.0, 0.0, -1.0)),
        AttachPoint("top", (0.0, 0.0, half), (0.0, 0.0, 1.0)),
    )
    return ComponentSpec(kind, "dowel", (diameter, diameter, length), points)


def panel(kind: str, size: Sequence[float]) -> ComponentSpec:
    """A panel: a box, x along the long side, z normal, with four corner attach points."""
    x, y, t = (float(v) for v in size)
    if y > x:
        raise ComponentError(f"panel {kind!r}: x must be the long side, got size {list(size)}")
    d = 1.0 / math.sqrt(2.0)
    corners = (("ne", 1, 1), ("nw", -1, 1), ("sw", -1, -1), ("se", 1, -1))
    points = tuple(
        AttachPoint(f"corner_{n}", (sx * x / 2, sy * y / 2, 0.0), (sx * d, sy * d, 0.0))
        for n, sx, sy in corners
    )
    return ComponentSpec(kind, "panel", (x, y, t), points)


def bracket(kind: str, bbox: Sequence[float], socket: SocketSite | None = None) -> ComponentSpec:
    """A bracket by its bounding box (x, y, z), z the socket axis and plate normal."""
    size = tuple(float(v) for v in bbox)
    if socket is None:
        socket = HRC_SOCKETS.get(kind, SocketSite((0.0, 0.0), -1, min(size[0], size[1])))
    return ComponentSpec(kind, "bracket", (size[0], size[1], size[2]), (), socket)


def _site(
    stl_bbox_mm: tuple[float, float, float], stl_axis_xz_mm: tuple[float, float], up: int
) -> SocketSite:
    # The STL gives the axis at (x, z) from the box's minimum corner; ours is from the
    # box's centre, with our y = the STL's -z.
    x, _, z = stl_bbox_mm
    ax, az = stl_axis_xz_mm
    return SocketSite(((ax - x / 2) / 1000, -(az - z / 2) / 1000), up, 0.01905)


# hrc_model_set.md section 1.3 (measured from the STLs, mm, STL axes x, y, z; y is the
# socket axis). Brackets with one socket rest on their plate, mouth up (the mouth is at
# STL y = 0, our -z: up = -1); those with two (S90, S180) stand on the lower tube, so
# our +z is up and the upper mouth is grasped.
_STL_BBOX_MM: dict[str, tuple[float, float, float]] = {
    "F": (42.924, 28.575, 42.903),
    "T": (41.169, 35.052, 41.169),
    "T180": (57.160, 34.925, 38.100),
    "S90": (41.152, 60.477, 41.152),
    "S180": (57.196, 60.325, 38.057),
    "CR": (41.168, 66.226, 46.445),
    "CL": (47.820, 66.501, 41.168),
    "CB": (19.050, 48.783, 48.783),
}
HRC_SOCKETS: dict[str, SocketSite] = {
    "F": _site(_STL_BBOX_MM["F"], (21.34, 21.41), -1),
    "T": _site(_STL_BBOX_MM["T"], (10.34, 30.49), -1),
    "T180": _site(_STL_BBOX_MM["T180"], (28.63, 29.10), -1),
    "S90": _site(_STL_BBOX_MM["S90"], (10.44, 30.47), 1),
    "S180": _site(_STL_BBOX_MM["S180"], (28.64, 29.10), 1),
}
HRC_BRACKETS: dict[str, ComponentSpec] = {
    name: bracket(name, (x / 1000, z / 1000, y / 1000)) for name, (x, y, z) in _STL_BBOX_MM.items()
}
DOWEL_6IN = dowel("dowel_6in", 6 * INCH, 0.5 * INCH)
PANEL_6X8 = panel("panel_6x8", (8 * INCH, 6 * INCH, INCH / 8))
# The model set's kinds (hrc_model_set.md section 1), named as in tasks/*.yaml.
MODEL_SET: dict[str, ComponentSpec] = {
    "dowel_6in": DOWEL_6IN,
    "dowel_6_75in": dowel("dowel_6_75in", 6.75 * INCH, 0.5 * INCH),
    "panel_6x8": PANEL_6X8,
    "panel_6x16": panel("panel_6x16", (16 * INCH, 6 * INCH, INCH / 8)),
    "panel_6_75x2_5": panel("panel_6_75x2_5", (6.75 * INCH, 2.5 * INCH, INCH / 8)),
    **HRC_BRACKETS,
}


def component_from_plain(kind: str, shape: str, dims: Mapping[str, Any]) -> ComponentSpec:
    """A component kind from plain values, as a task file states it.

    ``dims`` holds ``length`` and ``diameter`` for a dowel, ``size`` ([x, y, thickness])
    for a panel, and ``size`` or ``bbox`` ([x, y, z], z the socket axis) for a bracket, as
    in the task files; an optional ``attach_points`` mapping ``name: {position,
    insertion}`` adds points or replaces the defaults of the same name.

    Raises
    ------
    ComponentError
        When the shape is unknown or a dimension is missing or not a positive number.
    """

    def number(key: str) -> float:
        value = dims.get(key)
        if isinstance(value, bool) or not isinstance(value, int | float) or value <= 0:
            raise ComponentError(
                f"component {kind!r}: {key} must be a positive number, got {value!r}"
            )
        return float(value)

    def triple(*keys: str) -> tuple[float, float, float]:
        for key in keys:
            if key in dims:
                value = dims[key]
                ok = isinstance(value, list | tuple) and len(value) == 3
                if not ok or any(
                    isinstance(v, bool) or not isinstance(v, int | float) or v <= 0 for v in value
                ):
                    raise ComponentError(
                        f"component {kind!r}: {key} must be three positive numbers"
                    )
                return (float(value[0]), float(value[1]), float(value[2]))
        raise ComponentError(f"component {kind!r}: missing {' or '.join(keys)}")

    if shape == "dowel":
        spec = dowel(kind, number("length"), number("diameter"))
    elif shape == "panel":
        spec = panel(kind, triple("size"))
    elif shape == "bracket":
        spec = bracket(kind, triple("bbox", "size"))
    else:
        raise ComponentError(
            f"component {kind!r}: unknown shape {shape!r} (expected one of {', '.join(SHAPES)})"
        )
    if "attach_points" in dims:
        points = {p.name: p for p in spec.attach_points}
        entries = dims["attach_points"]
        if not isinstance(entries, Mapping):
            raise ComponentError(
                f"component {kind!r}: attach_points must map names to position and insertion"
            )
        for name, entry in entries.items():
            direction = [float(v) for v in entry["insertion"]]
            norm = math.sqrt(sum(v * v for v in direction))
            if norm == 0.0:
                raise ComponentError(
                    f"component {kind!r}: attach point {name!r} has a zero insertion"
                )
            x, y, z = (float(v) for v in entry["position"])
            dx, dy, dz = (v / norm for v in direction)
            points[str(name)] = AttachPoint(str(name), (x, y, z), (dx, dy, dz))
        spec = ComponentSpec(spec.kind, spec.shape, spec.size, tuple(points.values()), spec.socket)
    return spec


def parts_from_bill(bill: Sequence[tuple[ComponentSpec, int]]) -> tuple[Part, ...]:
    """Name the pieces of a bill of materials: ``<kind>_<i>``, 1-based, in bill order."""
    parts: list[Part] = []
    for spec, count in bill:
        if count < 0:
            raise ComponentError(f"bill of materials: negative count {count} for {spec.kind!r}")
        parts.extend(Part(f"{spec.kind}_{i + 1}", spec) for i in range(count))
    return tuple(parts)
