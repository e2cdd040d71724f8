"""Which anchors the object area's fixture can hold (tmp.motion.anchors), and the
scene field ``workcell.object_area.fixture`` that says so."""

from __future__ import annotations

import doctest
import subprocess
import sys
from functools import cache

import numpy as np
import pytest
import yaml

import tmp.motion.anchors
from tests.shipped import ROOT, load
from tmp.errors import SceneFileError
from tmp.mating import flat_units
from tmp.motion.anchors import anchor_report, possible_anchors
from tmp.motion.cell import Workcell, load_workcell, workcell_from_document
from tmp.motion.layout import ObjectGeometry, object_geometry
from tmp.motion.transforms import inverse
from tmp.scene import DEFAULT_SCENE

NAMES = ("table", "shelf", "chair", "console")
EXPECTED = {"table": ("P",), "shelf": ("P_top",), "chair": (), "console": ()}
CELL = load_workcell()


@cache
def geometry(name: str) -> ObjectGeometry:
    return object_geometry(*load(name))


def _doc() -> dict:
    return yaml.safe_load(DEFAULT_SCENE.read_text(encoding="utf-8"))


def _cell_with(**object_area) -> Workcell:
    doc = _doc()
    doc["workcell"]["object_area"].update(object_area)
    return workcell_from_document(doc, "cell.yaml")


def _report(name: str, cell=CELL):
    return anchor_report(*load(name), cell, geometry(name))


# --------------------------------------------------------------------------- the field


def test_default_scene_sets_the_fixture_explicitly():
    assert _doc()["workcell"]["object_area"]["fixture"] == "resting_panel"
    assert CELL.object_area.fixture == "resting_panel"


def test_fixture_defaults_to_resting_panel():
    doc = _doc()
    del doc["workcell"]["object_area"]["fixture"]
    assert workcell_from_document(doc, "cell.yaml").object_area.fixture == "resting_panel"


def test_fixture_any_is_read():
    assert _cell_with(fixture="any").object_area.fixture == "any"


@pytest.mark.parametrize("value", ["floating", "Any", "", 1, True, None, ["any"]])
def test_bad_fixture_is_a_scene_error_naming_the_field(value):
    doc = _doc()
    doc["workcell"]["object_area"]["fixture"] = value
    with pytest.raises(SceneFileError, match=r"workcell\.object_area\.fixture") as info:
        workcell_from_document(doc, "cell.yaml")
    assert str(info.value).startswith("cell.yaml: workcell.object_area.fixture: ")
    assert "resting_panel or any" in str(info.value)
    assert info.value.field == "workcell.object_area.fixture"


# --------------------------------------------------------------------------- shipped tasks


@pytest.mark.parametrize("name", NAMES)
def test_shipped_anchors_under_the_default_scene(name):
    assert possible_anchors(*load(name), CELL) == EXPECTED[name]
    report = _report(name)
    assert report.anchors == EXPECTED[name]
    assert report.fixture == "resting_panel"
    names = sorted(p.name for p in geometry(name).components)
    assert sorted([*report.anchors, *(r.component for r in report.rejected)]) == names


@pytest.mark.parametrize("name", NAMES)
def test_upside_down_the_object_rests_on_the_pedestal_top(name):
    report = _report(name)
    assert report.pedestal_top == pytest.approx(CELL.object_area.pedestal[2])
    assert report.resting_plane == pytest.approx(report.pedestal_top, abs=1e-9)


def test_table_legs_are_not_panels():
    reasons = dict((r.component, r.reason) for r in _report("table").rejected)
    assert reasons == {f"D_{i}": "not a panel" for i in range(1, 5)}


def test_shelf_geometry_not_kind_decides():
    g = geometry("shelf")
    assert g.placed("P_top").kind == g.placed("P_low").kind == "panel_6x8"
    reasons = dict((r.component, r.reason) for r in _report("shelf").rejected)
    assert reasons["P_low"].startswith("its face is not in the resting plane")


def _lowest_components(name: str) -> list[str]:
    g = geometry(name)
    area = CELL.object_area
    area_from_object = inverse(area.pose.matrix) @ g.world_from_object(area)
    low = {}
    for p in g.components:
        m = area_from_object @ p.matrix
        low[p.name] = float(m[2, 3] - np.abs(m[:3, :3])[2] @ (np.asarray(p.spec.size) / 2))
    bottom = min(low.values())
    return sorted(n for n, z in low.items() if z < bottom + 1e-4)


def test_chair_rests_on_its_back_rail_not_its_seat():
    assert _lowest_components("chair") == ["R"]  # the rail, a dowel
    reasons = dict((r.component, r.reason) for r in _report("chair").rejected)
    assert reasons["R"] == "not a panel"
    assert reasons["S"].startswith("its face is not in the resting plane")
    assert "tilted 75.0 deg" in reasons["B"]


def test_console_top_face_is_a_flat():
    assert _lowest_components("console") == ["P_top_left", "P_top_mid", "P_top_right"]
    reasons = dict((r.component, r.reason) for r in _report("console").rejected)
    assert reasons["P_top_mid"].startswith("belongs to a flat")
    for side in ("P_top_left", "P_top_right"):  # beside the pedestal
        assert reasons[side].startswith("its face does not cover the pedestal's top")


@pytest.mark.parametrize("name", NAMES)
def test_fixture_any_gives_every_non_flat_component(name):
    cell = _cell_with(fixture="any")
    task, design = load(name)
    flats = flat_units(design)
    expected = tuple(sorted(p.name for p in geometry(name).components if p.name not in flats))
    assert possible_anchors(task, design, cell) == expected
    report = _report(name, cell)
    assert {r.component for r in report.rejected} == set(flats)
    assert all(r.reason.startswith("belongs to a flat") for r in report.rejected)


def test_console_any_excludes_exactly_the_two_flats():
    report = _report("console", _cell_with(fixture="any"))
    assert sorted(r.component for r in report.rejected) == sorted(
        f"P_{level}_{side}" for level in ("bottom", "top") for side in ("left", "mid", "right")
    )
    assert "P_middle_left" in report.anchors and "D_left_outer_n_1" in report.anchors


# --------------------------------------------------------------------------- hand-made cases


@pytest.mark.parametrize(
    ("pedestal", "covered"),
    [
        ([0.09, 0.06, 0.08], True),
        ([0.2032, 0.1524, 0.08], True),  # exactly the panel: still within it
        ([0.21, 0.06, 0.08], False),  # wider than the 8 in side
        ([0.09, 0.16, 0.08], False),  # deeper than the 6 in side
    ],
)
def test_a_panel_that_does_not_cover_the_pedestal_is_rejected(pedestal, covered):
    cell = _cell_with(pedestal=pedestal)
    report = _report("table", cell)
    assert report.anchors == (("P",) if covered else ())
    if not covered:
        reasons = dict((r.component, r.reason) for r in report.rejected)
        assert reasons["P"].startswith("its face does not cover the pedestal's top")


def test_cover_is_in_the_area_frame():
    """Turning the area turns the object with it: the top still covers the pedestal."""
    cell = _cell_with(pose={"xyz": [0.62, 0.0, 0.75], "rpy": [0, 0, 90]})
    assert _report("table", cell).anchors == ("P",)


def test_upright_the_table_stands_on_its_legs():
    cell = _cell_with(upside_down=False)
    report = _report("table", cell)
    assert report.anchors == ()
    assert report.resting_plane > report.pedestal_top  # the dowels' ends, above the feet
    reasons = dict((r.component, r.reason) for r in report.rejected)
    assert reasons["P"].startswith("its face is not in the resting plane")


def test_shelf_on_a_pedestal_wider_than_a_panel_has_no_anchor():
    cell = _cell_with(pedestal=[0.25, 0.06, 0.08])
    assert possible_anchors(*load("shelf"), cell) == ()


def test_report_as_json():
    doc = _report("table").to_json()
    assert doc["fixture"] == "resting_panel"
    assert doc["anchors"] == ["P"]
    assert doc["rejected"][0] == {"component": "D_1", "reason": "not a panel"}
    assert _report("table").reasons()[0] == "D_1: not a panel"


def test_geometry_is_computed_when_not_given():
    assert anchor_report(*load("shelf"), CELL) == _report("shelf")


# --------------------------------------------------------------------------- the module


def test_module_is_pure():
    code = (
        "import sys, tmp.motion.anchors; "
        "sys.exit(any(m.split('.')[0] in ('pybullet', 'toppra') for m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=False)
    assert done.returncode == 0


def test_doctests():
    assert doctest.testmod(tmp.motion.anchors).failed == 0
