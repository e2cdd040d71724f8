"""The storage layout, generated from a bill of materials and the scene's storage section.

The storage area (``workcell.storage.area``: a frame at its centre on the table top, x
along the rows) is filled in sections, in ``order`` from the area's +y edge towards -y,
``gap`` apart:

- **bracket**: a tray; brackets rest mouth up in a square grid of ``pitch``.
- **dowel**: racks of two ribs; dowels lie across them, ``pitch`` apart, axis along y.
- **panel**: slotted bases; panels stand on their long edge (a 1/8" panel lying flat
  cannot be picked up), ``pitch`` apart in y, in columns ``column_gap`` apart.

Every slot comes with the grasp that takes its part from above. An area too small for
the bill raises :class:`StorageLayoutError`, naming what would be needed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tmp.motion.cell import Block, StorageConfig, block
from tmp.motion.components import Part
from tmp.motion.errors import StorageLayoutError
from tmp.motion.grasps import Grasp, grasp_named
from tmp.motion.placements import bracket_resting, dowel_lying, panel_standing
from tmp.motion.transforms import Transform, rows, translation
from tmp.motion.urdf import RG2, GripperModel

ROW_GAP = 0.02  # m between two rows of dowels
SUPPORT_COLOR = (0.45, 0.45, 0.50, 1.0)
STORAGE_GRASPS = {"dowel": "side_0_0", "panel": "edge_+y_0", "bracket": "socket_0"}


@dataclass(frozen=True)
class StorageSlot:
    """One part's place in storage and the grasp that picks it."""

    part: Part
    section: str
    world_from_component: tuple[tuple[float, ...], ...]
    grasp: Grasp

    @property
    def matrix(self) -> Transform:
        """``world_from_component`` as a 4x4 array."""
        return np.array(self.world_from_component)

    @property
    def world_from_tool(self) -> Transform:
        """The tool pose of the grasp."""
        return self.matrix @ self.grasp.matrix


@dataclass(frozen=True)
class StorageLayout:
    """The slots and the racks and trays that hold them."""

    slots: tuple[StorageSlot, ...]
    supports: tuple[Block, ...]
    depth: float  # m of the area's y used

    def slot(self, part: str) -> StorageSlot:
        """The slot of the part called ``part``."""
        for s in self.slots:
            if s.part.name == part:
                return s
        raise KeyError(part)


def _rows(seq: Sequence[Part], per_row: int) -> list[list[Part]]:
    return [list(seq[i : i + per_row]) for i in range(0, len(seq), per_row)]


def layout_storage(
    parts: Sequence[Part], config: StorageConfig, gripper: GripperModel = RG2
) -> StorageLayout:
    """Place every part of a bill in the storage area.

    The sections (bracket tray, dowel rack, panel rack) follow ``config.order`` from the
    area's +y edge, ``config.gap`` apart; each takes as many rows as its parts need.

    Parameters
    ----------
    parts
        The pieces, e.g. from :func:`tmp.motion.components.parts_from_bill`.
    config
        The scene's storage section (:attr:`tmp.motion.cell.Workcell.storage`).

    Raises
    ------
    StorageLayoutError
        When a section row cannot hold one part, or the sections need more depth than
        the area has.
    """
    sy = config.size[1]
    cursor = sy / 2  # the +y edge of what is left, area frame
    slots: list[StorageSlot] = []
    supports: list[Block] = []
    sections = {"bracket": _bracket_section, "dowel": _dowel_section}
    first = True
    for section in config.order:
        mine = [p for p in parts if p.spec.shape == section]
        if not mine:
            continue
        if not first:
            cursor -= config.gap
        first = False
        lay = sections.get(section, _panel_section)
        cursor -= lay(mine, config, cursor, gripper, slots, supports)
    depth = sy / 2 - cursor
    if depth > sy + 1e-9:
        raise _too_small(
            f"the bill needs {depth:.3f} m of depth, the area has {sy:.3f} m "
            f"(enlarge the area or reduce the pitches)"
        )
    return StorageLayout(tuple(slots), tuple(supports), depth)


def _too_small(what: str) -> StorageLayoutError:
    return StorageLayoutError(f"workcell.storage.area.size: {what}")


def _bracket_section(mine, config, cursor, gripper, slots, supports) -> float:
    """The bracket tray's rows from ``cursor``: slots and the tray; returns its depth."""
    area, (sx, _sy) = config.area.matrix, config.size
    tray = config.bracket_tray
    per_row = int(math.floor(sx / tray.pitch + 1e-9))
    widest = max(max(p.spec.size[0], p.spec.size[1]) for p in mine)
    if per_row < 1 or widest > tray.pitch:
        raise _too_small(
            f"bracket tray pitch {tray.pitch} m holds no {widest * 1000:.0f} mm bracket"
        )
    rows = _rows(mine, per_row)
    depth = len(rows) * tray.pitch
    used_x = min(len(mine), per_row) * tray.pitch
    centre = translation(-sx / 2 + used_x / 2, cursor - depth / 2, tray.height / 2)
    supports.append(
        block("bracket_tray", (used_x, depth, tray.height), area @ centre, SUPPORT_COLOR)
    )
    for r, row in enumerate(rows):
        y = cursor - tray.pitch * (r + 0.5)
        for c, part in enumerate(row):
            surface = area @ translation(-sx / 2 + tray.pitch * (c + 0.5), y, tray.height)
            pose = bracket_resting(surface, part.spec)
            slots.append(_slot(part, "bracket", pose, gripper))
    return depth


def _dowel_section(mine, config, cursor, gripper, slots, supports) -> float:
    """The dowel rack's rows from ``cursor``: slots and two ribs a row; returns its depth."""
    area, (sx, _sy) = config.area.matrix, config.size
    rack = config.dowel_rack
    per_row = int(math.floor(sx / rack.pitch + 1e-9))
    if per_row < 1:
        raise _too_small(f"dowel pitch {rack.pitch} m is wider than the area")
    length = max(p.spec.length for p in mine)
    if rack.rib_spacing >= length:
        raise StorageLayoutError(
            f"workcell.storage.dowel_rack.rib_spacing: {rack.rib_spacing} m is not shorter than a "
            f"{length} m dowel"
        )
    rows = _rows(mine, per_row)
    row_depth = length + ROW_GAP
    for r, row in enumerate(rows):
        y = cursor - row_depth * (r + 0.5)
        used_x = len(row) * rack.pitch
        for side in (-1, 1):
            rib = translation(
                -sx / 2 + used_x / 2, y + side * rack.rib_spacing / 2, rack.rib_height / 2
            )
            supports.append(
                block(
                    f"dowel_rack_{r + 1}_{'ab'[side > 0]}",
                    (used_x, rack.rib_width, rack.rib_height),
                    area @ rib,
                    SUPPORT_COLOR,
                )
            )
        for c, part in enumerate(row):
            # Lying across the ribs: axis along the area's y, the dowel's +x up.
            surface = area @ translation(-sx / 2 + rack.pitch * (c + 0.5), y, rack.rib_height)
            surface = surface @ np.array(
                [[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]
            )
            slots.append(_slot(part, "dowel", dowel_lying(surface, part.spec), gripper))
    return len(rows) * row_depth


def _panel_section(mine, config, cursor, gripper, slots, supports) -> float:
    """The panel rack's rows from ``cursor``: panels on edge in slotted bases; returns
    its depth."""
    area, (sx, _sy) = config.area.matrix, config.size
    rack = config.panel_rack
    column = max(p.spec.size[0] for p in mine) + rack.column_gap
    per_row = int(math.floor(sx / column + 1e-9))
    if per_row < 1:
        raise _too_small(
            f"a {column - rack.column_gap} m panel does not fit the area's {sx} m width"
        )
    rows = _rows(mine, per_row)
    for r, row in enumerate(rows):
        y = cursor - rack.pitch * (r + 0.5)
        used_x = len(row) * column
        base = translation(-sx / 2 + used_x / 2, y, rack.base_height / 2)
        supports.append(
            block(
                f"panel_rack_{r + 1}",
                (used_x, min(0.6 * rack.pitch, 0.03), rack.base_height),
                area @ base,
                SUPPORT_COLOR,
            )
        )
        for c, part in enumerate(row):
            surface = area @ translation(-sx / 2 + column * (c + 0.5), y, 0.0)
            pose = panel_standing(surface, part.spec, bottom=rack.base_height - rack.slot_depth)
            slots.append(_slot(part, "panel", pose, gripper))
    return len(rows) * rack.pitch


def _slot(
    part: Part, section: str, world_from_component: Transform, gripper: GripperModel
) -> StorageSlot:
    grasp = grasp_named(part.spec, STORAGE_GRASPS[section], gripper)
    return StorageSlot(part, section, rows(world_from_component), grasp)
