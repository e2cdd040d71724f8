"""The scene's workcell section: parsing, errors, zones, the collaborative region."""

from __future__ import annotations

import copy
import itertools
import math

import numpy as np
import pytest
import yaml

from tmp.errors import SceneFileError
from tmp.motion.cell import load_workcell, workcell_from_document
from tmp.scene import DEFAULT_SCENE, load_scene


@pytest.fixture(scope="module")
def doc():
    return yaml.safe_load(DEFAULT_SCENE.read_text(encoding="utf-8"))


def test_default_scene_still_loads_with_the_minimal_loader():
    scene = load_scene()
    assert [s.name for s in scene.build_spots] == ["spot_1", "spot_2", "spot_3"]
    assert scene.collaborative_tcp_speed == 0.25


def test_default_workcell(cell):
    assert cell.robot.model == "ur5e"
    assert cell.robot.urdf.exists()
    assert [t.name for t in cell.tables] == ["robot_table", "storage_table", "workstation"]
    assert [s.name for s in cell.build_spots] == ["spot_1", "spot_2", "spot_3"]
    assert cell.object_area.upside_down is True
    assert cell.collaborative_tcp_speed == 0.25
    assert cell.robot.limits.acceleration == (math.pi,) * 6


def test_robot_base_stands_on_its_table(cell):
    base = cell.robot.base.matrix
    assert base[2, 3] == pytest.approx(cell.table("robot_table").height)


def test_zones_are_the_designs(cell):
    assert [z.name for z in cell.zones] == ["storage", "spot_1", "spot_2", "spot_3", "object"]


def _footprint(zone):
    c = zone.center.matrix[:2, 3]
    return c - np.asarray(zone.size[:2]) / 2, c + np.asarray(zone.size[:2]) / 2


@pytest.mark.parametrize("pair", list(itertools.combinations(range(5), 2)))
def test_zones_do_not_overlap(cell, pair):
    a, b = (cell.zones[i] for i in pair)
    (alo, ahi), (blo, bhi) = _footprint(a), _footprint(b)
    assert (ahi <= blo).any() or (bhi <= alo).any(), f"{a.name} overlaps {b.name}"


def test_workstation_zones_are_collaborative_and_storage_is_not(cell):
    for zone in cell.zones:
        inside = cell.collaborative_region.contains(zone.center.xyz)
        assert inside == (zone.name != "storage"), zone.name
    assert cell.tcp_speed_cap(cell.object_area.pose.xyz) == 0.25
    assert cell.tcp_speed_cap(cell.storage.area.xyz) is None


def test_zones_at_a_point(cell):
    spot = cell.spot("spot_2").pose.xyz
    assert cell.zones_at((spot[0], spot[1], spot[2] + 0.1)) == ("spot_2",)


def test_radians_are_accepted(doc):
    d = copy.deepcopy(doc)
    d["workcell"]["units"]["angle"] = "rad"
    d["workcell"]["robot"]["base"]["rpy"] = [0, 0, math.pi]
    d["workcell"]["robot"]["neutral"] = [math.radians(v) for v in d["workcell"]["robot"]["neutral"]]
    for key in ("position", "velocity", "acceleration"):
        d["workcell"]["robot"]["limits"][key] = math.radians(d["workcell"]["robot"]["limits"][key])
    for spot in d["build_spots"]:
        spot["pose"]["rpy"] = [0, 0, 0]
    a, b = workcell_from_document(d, "x.yaml"), load_workcell()
    assert np.allclose(a.robot.base.matrix, b.robot.base.matrix)
    assert a.robot.neutral == pytest.approx(b.robot.neutral)


def _set(d, path, value):
    keys = path.split(".")
    for k in keys[:-1]:
        d = d[int(k)] if k.isdigit() else d[k]
    last = keys[-1]
    if value is KeyError:
        del d[last]
    else:
        d[int(last) if last.isdigit() else last] = value


BAD = [
    ("workcell", KeyError, "workcell: missing required field"),
    ("workcell.units.length", "mm", "workcell.units.length"),
    ("workcell.robot.model", "ur10", "workcell.robot.model"),
    ("workcell.robot.neutral", [0, 0, 0], "workcell.robot.neutral"),
    ("workcell.robot.neutral", [400, 0, 0, 0, 0, 0], "workcell.robot.neutral: outside"),
    ("workcell.robot.limits.acceleration", 0, "workcell.robot.limits.acceleration"),
    ("workcell.robot.base.xyz", [0, 0], "workcell.robot.base.xyz"),
    ("workcell.robot.base.quat", [0, 0, 0, 1], "workcell.robot.base.quat: unknown field"),
    ("workcell.tables.1.size", [0.5, -1], "workcell.tables[1].size[1]"),
    ("workcell.tables.2.name", "robot_table", "workcell.tables[2].name"),
    ("workcell.storage.table", "nowhere", "workcell.storage.table: unknown table"),
    ("workcell.storage.order", ["dowel", "panel"], "workcell.storage.order"),
    ("workcell.storage.dowel_rack.pitch", "wide", "workcell.storage.dowel_rack.pitch"),
    ("workcell.storage.area.size", [0.6], "workcell.storage.area.size"),
    ("workcell.build_spot.bracket_bay.count", 1.5, "workcell.build_spot.bracket_bay.count"),
    ("workcell.object_area.upside_down", "yes", "workcell.object_area.upside_down"),
    ("workcell.collaborative_region.table", "kitchen", "workcell.collaborative_region.table"),
    ("build_spots.0.pose", KeyError, "build_spots[0].pose: missing"),
    ("workcell.motion.insertion_speed", 0, "workcell.motion.insertion_speed: expected a positive"),
    ("workcell.motion.min_clearance", "2mm", "workcell.motion.min_clearance"),
    ("workcell.motion.speed", 1.0, "workcell.motion.speed: unknown field"),
]


@pytest.mark.parametrize(("path", "value", "message"), BAD, ids=[f"{p}={v}" for p, v, _ in BAD])
def test_bad_fields_are_named(doc, path, value, message):
    d = copy.deepcopy(doc)
    _set(d, path, value)
    with pytest.raises(
        SceneFileError, match=message.replace("[", r"\[").replace("]", r"\]")
    ) as info:
        workcell_from_document(d, "cell.yaml")
    assert str(info.value).startswith("cell.yaml: ")


def test_fixtures_include_tables_cradles_and_pedestal(cell):
    names = [b.name for b in cell.fixtures()]
    assert names == [
        "robot_table",
        "storage_table",
        "workstation",
        "spot_1_cradle",
        "spot_2_cradle",
        "spot_3_cradle",
        "object_pedestal",
    ]


def test_motion_settings_are_read_and_default(doc, cell):
    assert cell.motion.insertion_speed == doc["workcell"]["motion"]["insertion_speed"]
    assert cell.motion.min_clearance == 0.002
    d = copy.deepcopy(doc)
    del d["workcell"]["motion"]
    assert workcell_from_document(d, "cell.yaml").motion == cell.motion
