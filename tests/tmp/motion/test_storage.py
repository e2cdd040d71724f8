"""The storage layout generated from a bill of materials."""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np
import pytest

from tmp.motion.components import DOWEL_6IN, HRC_BRACKETS, PANEL_6X8, panel, parts_from_bill
from tmp.motion.errors import StorageLayoutError
from tmp.motion.layout import load_geometry
from tmp.motion.storage import layout_storage

TASKS = Path(__file__).resolve().parents[3] / "tasks"
PARTS = {name: load_geometry(TASKS / f"{name}.yaml").parts for name in ("table", "shelf")}


def _corners(spec, world_from_component):
    half = np.asarray(spec.size) / 2
    pts = np.array(
        [
            [sx * half[0], sy * half[1], sz * half[2], 1.0]
            for sx, sy, sz in itertools.product((-1, 1), repeat=3)
        ]
    )
    return (np.asarray(world_from_component) @ pts.T).T[:, :3]


@pytest.mark.parametrize("name", sorted(PARTS))
def test_every_part_of_the_bill_has_a_slot(cell, name):
    parts = PARTS[name]
    layout = layout_storage(parts, cell.storage)
    assert [s.part for s in layout.slots] == sorted(
        parts, key=lambda p: cell.storage.order.index(p.spec.shape)
    )
    assert layout.depth <= cell.storage.size[1]


@pytest.mark.parametrize("name", sorted(PARTS))
def test_slots_are_on_the_storage_table_inside_the_area(cell, name):
    layout = layout_storage(PARTS[name], cell.storage)
    area_from_world = np.linalg.inv(cell.storage.area.matrix)
    sx, sy = cell.storage.size
    for slot in layout.slots:
        pts = (area_from_world @ np.c_[_corners(slot.part.spec, slot.matrix), np.ones(8)].T).T
        assert np.all(np.abs(pts[:, 0]) <= sx / 2 + 1e-9), slot.part.name
        assert np.all(np.abs(pts[:, 1]) <= sy / 2 + 1e-9), slot.part.name
        assert np.all(pts[:, 2] >= -1e-9), slot.part.name  # above the table top


@pytest.mark.parametrize("name", sorted(PARTS))
def test_parts_do_not_overlap(cell, name):
    layout = layout_storage(PARTS[name], cell.storage)
    boxes = [
        (_corners(s.part.spec, s.matrix).min(0), _corners(s.part.spec, s.matrix).max(0))
        for s in layout.slots
    ]
    for (alo, ahi), (blo, bhi) in itertools.combinations(boxes, 2):
        assert (ahi <= blo + 1e-9).any() or (bhi <= alo + 1e-9).any()


def test_panels_stand_and_every_grasp_comes_from_above(cell):
    layout = layout_storage(PARTS["shelf"], cell.storage)
    for slot in layout.slots:
        assert slot.world_from_tool[:3, 2] == pytest.approx((0.0, 0.0, -1.0), abs=1e-9), (
            slot.part.name
        )
        if slot.section == "panel":
            assert abs(slot.matrix[2, 1]) == pytest.approx(1.0)  # the panel's y is vertical


def test_order_is_configurable(cell):
    config = dataclasses.replace(cell.storage, order=("panel", "dowel", "bracket"))
    layout = layout_storage(PARTS["table"], config)
    y = {s.section: s.matrix[1, 3] for s in layout.slots}
    assert y["panel"] > y["dowel"] > y["bracket"]  # from the area's +y edge


def test_rows_wrap_when_a_section_is_full(cell):
    layout = layout_storage(parts_from_bill([(DOWEL_6IN, 20)]), cell.storage)
    rows = {round(s.matrix[1, 3], 6) for s in layout.slots}
    assert len(rows) == 2


def test_too_small_an_area_names_the_field(cell):
    small = dataclasses.replace(cell.storage, size=(0.62, 0.20))
    with pytest.raises(
        StorageLayoutError, match=r"workcell.storage.area.size: the bill needs 0.\d+ m"
    ):
        layout_storage(PARTS["shelf"], small)


def test_a_panel_wider_than_the_area_is_an_error(cell):
    wide = parts_from_bill([(panel("panel_6x30", (0.762, 0.1524, 0.003175)), 1)])
    with pytest.raises(StorageLayoutError, match="does not fit"):
        layout_storage(wide, cell.storage)


def test_console_bill_does_not_fit_the_default_area(cell):
    console = [
        (DOWEL_6IN, 24),
        (PANEL_6X8, 6),
        (panel("panel_6x16", (0.4064, 0.1524, 0.003175)), 2),
        (HRC_BRACKETS["T"], 4),
        (HRC_BRACKETS["F"], 8),
        (HRC_BRACKETS["S90"], 12),
        (HRC_BRACKETS["S180"], 4),
        (HRC_BRACKETS["T180"], 4),
    ]
    with pytest.raises(StorageLayoutError):
        layout_storage(parts_from_bill(console), cell.storage)
