"""The table and the shelf as plain data: bills of materials and object poses.

The bills of materials are hrc_model_set.md §2.1 (the site's counts); the object poses
follow from the bracket geometry of §1.3 (the object frame: z up, floor at z = 0):

- a dowel's bottom sits in its Foot socket, 3.175 mm above the floor (the Foot's plate);
- a T or S90 bracket's lower socket takes the dowel's top 25.4 mm; the plywood slot of
  both is 28.575-31.750 mm above the lower mouth, so a panel's mid-plane is 30.1625 mm
  above it; the S90's upper socket starts 35.077 mm above its lower mouth;
- the legs stand at (+-0.09725, +-0.0720): a 6x8 panel's corners minus the 4.2-4.5 mm
  by which the socket axis lies inside the panel's corner.
"""

from __future__ import annotations

from dataclasses import dataclass

from tmp.motion.components import (
    DOWEL_6IN,
    HRC_BRACKETS,
    INCH,
    PANEL_6X8,
    ComponentSpec,
    Part,
    parts_from_bill,
)
from tmp.motion.transforms import Transform, translation

FOOT_PLATE = 0.125 * INCH  # 3.175 mm
SOCKET = 1.0 * INCH  # 25.4 mm
SLOT_MID = 0.0301625  # above a T/S90 lower mouth
S90_UPPER = 0.035077  # S90: from the lower mouth to the upper socket's floor
LEGS = tuple((sx * 0.09725, sy * 0.0720) for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)))


@dataclass(frozen=True)
class ObjectModel:
    """A test object: its bill, and each structural component's pose in the object frame."""

    name: str
    bill: tuple[tuple[ComponentSpec, int], ...]
    layout: tuple[tuple[str, ComponentSpec, Transform], ...]  # in build order, upside down

    @property
    def parts(self) -> tuple[Part, ...]:
        return parts_from_bill(self.bill)


def _dowels(prefix: str, bottom: float) -> list[tuple[str, ComponentSpec, Transform]]:
    z = bottom + DOWEL_6IN.length / 2
    return [(f"{prefix}_{i + 1}", DOWEL_6IN, translation(x, y, z)) for i, (x, y) in enumerate(LEGS)]


def table_model() -> ObjectModel:
    """The table: 4 dowels, one 6x8 panel, 4 T, 4 F. Built upside down: panel first."""
    leg_bottom = FOOT_PLATE
    t_mouth = leg_bottom + DOWEL_6IN.length - SOCKET
    top = ("top", PANEL_6X8, translation(0.0, 0.0, t_mouth + SLOT_MID))
    bill = ((DOWEL_6IN, 4), (PANEL_6X8, 1), (HRC_BRACKETS["T"], 4), (HRC_BRACKETS["F"], 4))
    return ObjectModel("table", bill, (top, *_dowels("leg", leg_bottom)))


def shelf_model() -> ObjectModel:
    """The shelf: 8 dowels, two 6x8 panels, 4 T, 4 F, 4 S90. Built upside down: top first."""
    low_bottom = FOOT_PLATE
    s90_mouth = low_bottom + DOWEL_6IN.length - SOCKET
    up_bottom = s90_mouth + S90_UPPER
    t_mouth = up_bottom + DOWEL_6IN.length - SOCKET
    low = ("shelf", PANEL_6X8, translation(0.0, 0.0, s90_mouth + SLOT_MID))
    top = ("top", PANEL_6X8, translation(0.0, 0.0, t_mouth + SLOT_MID))
    bill = (
        (DOWEL_6IN, 8),
        (PANEL_6X8, 2),
        (HRC_BRACKETS["T"], 4),
        (HRC_BRACKETS["F"], 4),
        (HRC_BRACKETS["S90"], 4),
    )
    return ObjectModel(
        "shelf", bill, (top, *_dowels("upper", up_bottom), low, *_dowels("lower", low_bottom))
    )


OBJECTS = {"table": table_model(), "shelf": shelf_model()}
