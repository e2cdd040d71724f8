"""The geometry bridge (tmp.motion.layout) on the four shipped tasks.

Poses of components and brackets, sites, storage parts, elements at a spot and in the
object, bracket-bay places, and the errors. Designs come from ``tests.shipped.load``
(clingo, cached per run); geometries are cached here.
"""

from __future__ import annotations

import dataclasses
import doctest
import itertools
import math
from functools import cache

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import tmp.motion.layout
from asp.design import derive_designs
from asp.geometry import object_point
from asp.recipes import Element, build_recipe
from asp.task import load_task, parse_task
from tests.shipped import ROOT, load
from tmp.errors import MotionError
from tmp.motion.cell import load_workcell
from tmp.motion.errors import StorageLayoutError
from tmp.motion.layout import (
    SOCKET_DEPTH,
    BayFullError,
    BuildUnit,
    LayoutError,
    ObjectGeometry,
    bay_index,
    bracket_model,
    element_at_spot,
    element_in_object,
    element_parts,
    object_geometry,
)
from tmp.motion.placements import world_from_spot_component
from tmp.motion.storage import layout_storage
from tmp.motion.transforms import from_xyz_rpy, inverse, rot_z, rpy_of
from tmp.pipeline import find_recipe

CELL = load_workcell()
NAMES = ("table", "shelf", "chair", "console")


@cache
def geometry(name: str) -> ObjectGeometry:
    return object_geometry(*load(name))


def _local(m: np.ndarray, point) -> np.ndarray:
    return (inverse(m) @ np.array([*point, 1.0]))[:3]


def _penetration(a_spec, a, b_spec, b) -> float:
    """How deep two boxes overlap along their best separating axis (< 0: apart)."""
    ha, hb = np.asarray(a_spec.size) / 2, np.asarray(b_spec.size) / 2
    ra, rb, t = a[:3, :3], b[:3, :3], b[:3, 3] - a[:3, 3]
    axes = [ra[:, i] for i in range(3)] + [rb[:, i] for i in range(3)]
    for i, j in itertools.product(range(3), repeat=2):
        c = np.cross(ra[:, i], rb[:, j])
        if np.linalg.norm(c) > 1e-9:
            axes.append(c / np.linalg.norm(c))
    return min(float(np.abs(ra.T @ ax) @ ha + np.abs(rb.T @ ax) @ hb - abs(t @ ax)) for ax in axes)


# --------------------------------------------------------------------------- poses


@pytest.mark.parametrize("name", NAMES)
def test_every_component_and_bracket_has_a_rigid_pose(name):
    task, design = load(name)
    g = geometry(name)
    assert [p.name for p in g.components] == [n for n, _k, _c in design.components]
    assert [p.name for p in g.brackets] == [n for n, _t in design.brackets]
    for p in g.components + g.brackets:
        r = p.matrix[:3, :3]
        assert r.T @ r == pytest.approx(np.eye(3), abs=1e-12), p.name
        assert np.linalg.det(r) == pytest.approx(1.0), p.name
        assert g.placed(p.name) is p
        assert g.spec(p.name) is p.spec


@pytest.mark.parametrize("name", NAMES)
def test_sites_agree_with_the_design_geometry(name):
    task, design = load(name)
    g = geometry(name)
    layout = {p.name: p for p in task.layout}
    assert [(s.bracket, s.slot, s.component, s.attach_point) for s in g.sites] == [
        (c.bracket, c.slot, c.component, c.attach_point) for c in design.connections
    ]
    for s in g.sites:
        expected = object_point(task, layout[s.component], s.attach_point)
        assert s.position == pytest.approx(expected, abs=1e-12)
        assert all(np.linalg.norm(v) == pytest.approx(1.0) for v in s.insertions)
        assert s.bracket_type == design.type_of(s.bracket)


@pytest.mark.parametrize("name", NAMES)
def test_brackets_sit_at_their_attach_points(name):
    """Every attach point a bracket joins lies inside its box (2 mm), near its centre."""
    g = geometry(name)
    for b in g.brackets:
        half = np.asarray(b.spec.size) / 2
        for s in g.sites_of(b.name):
            local = _local(b.matrix, s.position)
            assert np.all(np.abs(local) <= half + 0.002), (b.name, s.component, s.attach_point)
            assert np.linalg.norm(local) < 0.03, (b.name, s.component, s.attach_point)


@pytest.mark.parametrize("name", NAMES)
def test_dowel_ends_are_seated_in_their_sockets(name):
    """A dowel's end lies on its socket's axis, the socket depth in (the layouts were
    written from the STLs independently: S180's upper seat is 0.15 mm off the layout's,
    the chair's rail goes 28.5 mm into CB's side socket, 3.1 mm deeper)."""
    task, _design = load(name)
    g = geometry(name)
    checked = 0
    for s in g.sites:
        if not s.slot.startswith("socket"):
            continue
        b = g.placed(s.bracket)
        seat = bracket_model(task.bracket(b.kind)).socket(s.slot)
        local = _local(b.matrix, s.position)
        along = np.asarray(seat.entry)
        off = local - np.asarray(seat.seat)
        assert np.linalg.norm(off - along * (off @ along)) < 0.0005, (s.bracket, s.slot)
        assert abs(off @ along) < 0.0035, (s.bracket, s.slot)
        # the dowel runs along the socket: its axis is the entry direction
        dowel_axis = g.object_from(s.component)[:3, 2]
        entry = b.matrix[:3, :3] @ along
        tilt = math.degrees(math.acos(min(1.0, abs(float(dowel_axis @ entry)))))
        assert tilt < (16 if b.kind in ("CL", "CR") and s.slot == "socket up" else 1e-6)
        checked += 1
    assert checked == sum(s.slot.startswith("socket") for s in g.sites) > 0


@pytest.mark.parametrize("name", NAMES)
def test_brackets_do_not_overlap_what_they_do_not_join(name):
    g = geometry(name)
    for b in g.brackets:
        joined = {s.component for s in g.sites_of(b.name)}
        for c in g.components:
            if c.name not in joined:
                assert _penetration(b.spec, b.matrix, c.spec, c.matrix) < 0, (b.name, c.name)
            # nor does a box swallow a component it joins
            assert not np.all(
                np.abs(_local(b.matrix, c.matrix[:3, 3])) <= np.asarray(b.spec.size) / 2
            )
    for b1, b2 in itertools.combinations(g.brackets, 2):
        assert _penetration(b1.spec, b1.matrix, b2.spec, b2.matrix) < 0, (b1.name, b2.name)


def test_the_table_layout_reproduces_the_hand_written_model():
    g = geometry("table")
    top = g.object_from("P")
    assert top[:3, 3] == pytest.approx((0.0, 0.0, 0.160337), abs=1e-9)
    assert top[:3, :3] == pytest.approx(np.eye(3))
    legs = sorted(
        tuple(round(float(v), 6) for v in g.object_from(f"D_{i}")[:3, 3]) for i in range(1, 5)
    )
    assert legs == sorted(
        (sx * 0.09725, sy * 0.072, 0.079375) for sx, sy in itertools.product((1, -1), repeat=2)
    )
    # the leg's top goes 25.4 mm into its T, whose lower mouth is then 25.4 mm below it
    t1 = g.placed("T1")
    mouth = t1.matrix[2, 3] - t1.spec.size[2] / 2
    assert mouth == pytest.approx(0.079375 + 0.0762 - SOCKET_DEPTH)
    assert g.object_from("F1")[2, 3] - g.spec("F1").size[2] / 2 == pytest.approx(0.0, abs=1e-9)


def test_the_table_rests_on_its_top_panels_upper_face():
    g = geometry("table")
    assert g.resting_height == pytest.approx(0.160337 + 0.003175 / 2)
    assert g.bracket_height - g.resting_height == pytest.approx(0.003302, abs=1e-6)  # T top layer
    world = g.world_from_object(CELL.object_area)
    pedestal_top = CELL.object_area.pose.xyz[2] + CELL.object_area.pedestal[2]
    assert (world @ g.object_from("P"))[2, 3] == pytest.approx(pedestal_top + 0.003175 / 2)


def test_the_chair_elbow_takes_the_rail_and_the_upright():
    """CB's roll comes from its second socket: the side socket runs along the rail."""
    g = geometry("chair")
    for cb, end in (("CB1", "bottom"), ("CB2", "top")):
        m = g.object_from(cb)
        rail = next(s for s in g.sites_of(cb) if s.component == "R")
        assert rail.attach_point == end
        side = m[:3, :3] @ (0.0, -1.0, 0.0)
        assert side == pytest.approx(rail.insertion, abs=1e-9)


def test_console_edge_brackets_lie_under_both_panels():
    g = geometry("console")
    for b in (p for p in g.brackets if p.kind in ("T180", "S180")):
        panels = [s for s in g.sites_of(b.name) if s.slot == "edge"]
        assert len(panels) == 2
        inward = b.matrix[:3, :3] @ (0.0, 1.0, 0.0)
        for s in panels:
            assert inward @ np.asarray(s.insertion) == pytest.approx(-1.0)


@given(
    yaw=st.floats(-math.pi, math.pi),
    shift=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
    name=st.sampled_from(NAMES),
)
def test_poses_move_with_the_layout(yaw, shift, name):
    """Turn and shift the whole layout: every pose turns and shifts with it."""
    task, design = load(name)
    move = from_xyz_rpy(shift, (0.0, 0.0, yaw))
    placements = []
    for p in task.layout:
        m = move @ from_xyz_rpy(p.xyz, tuple(math.radians(a) for a in p.rpy))
        rpy = tuple(math.degrees(a) for a in rpy_of(m))
        placements.append(dataclasses.replace(p, xyz=tuple(m[:3, 3]), rpy=rpy))
    moved = object_geometry(dataclasses.replace(task, layout=tuple(placements)), design)
    g = geometry(name)
    for p in g.components + g.brackets:
        assert moved.object_from(p.name) == pytest.approx(move @ p.matrix, abs=1e-9), p.name


# --------------------------------------------------------------------------- storage


@pytest.mark.parametrize("name", ["table", "shelf", "chair"])
def test_storage_holds_every_part_by_its_instance_name(name):
    g = geometry(name)
    assert sorted(p.name for p in g.parts) == sorted(p.name for p in g.components + g.brackets)
    layout = layout_storage(g.parts, CELL.storage)
    for p in g.components + g.brackets:
        assert layout.slot(p.name).part.spec == p.spec
    assert layout.depth <= CELL.storage.size[1]


def test_the_console_does_not_fit_the_default_storage_area():
    g = geometry("console")
    assert len(g.parts) == 64
    with pytest.raises(StorageLayoutError, match=r"the bill needs 1\.\d+ m of depth"):
        layout_storage(g.parts, CELL.storage)


def test_model_set_brackets_use_the_model_set_specs():
    from tmp.motion.components import HRC_BRACKETS

    for name in NAMES:
        for b in geometry(name).brackets:
            assert b.spec == HRC_BRACKETS[b.kind]


# --------------------------------------------------------------------------- elements


@cache
def recipe(name: str):
    return find_recipe(*load(name), None)


def _units(name: str) -> list[BuildUnit]:
    return list(geometry(name).units(recipe(name)))


UNITS = [(n, u.body) for n in NAMES for u in _units(n)]


@pytest.mark.parametrize(("name", "body"), UNITS, ids=[f"{n}-{b}" for n, b in UNITS])
def test_an_element_at_a_spot_keeps_its_shape(name, body):
    g = geometry(name)
    unit = g.unit(recipe(name), body)
    rest = world_from_spot_component(CELL, "spot_1", g.spec(unit.body))
    at0 = element_at_spot(g, unit, CELL, "spot_1")
    assert [n for n, _s, _m in at0] == [*unit.components, *unit.brackets]
    assert at0[0][2] == pytest.approx(rest, abs=1e-12)  # the body on its cradle
    turned = element_at_spot(g, unit, CELL, "spot_1", turn=math.pi)
    for (n, spec, m0), (n1, spec1, m1) in zip(at0, turned, strict=True):
        assert (n, spec) == (n1, spec1)
        assert inverse(at0[0][2]) @ m0 == pytest.approx(g.body_from(unit.body, n), abs=1e-9)
        # turned by pi about the body's z: the part goes to the other side of the axis
        p0, p1 = ((inverse(rest) @ m)[:3, 3] for m in (m0, m1))
        assert p1 == pytest.approx((-p0[0], -p0[1], p0[2]), abs=1e-9)


def test_flats_are_built_as_one_unit():
    g = geometry("console")
    assert [base for base, _m in g.flats] == ["P_bottom_mid", "P_top_mid"]
    units = g.units(recipe("console"))
    flat = next(u for u in units if u.body == "P_bottom_mid")
    assert set(flat.members) == {"P_bottom_left", "P_bottom_right"}
    assert sorted(c for u in units for c in u.components) == sorted(p.name for p in g.components)
    assert sorted(b for u in units for b in u.brackets) == sorted(p.name for p in g.brackets)
    assert g.unit(recipe("console"), "P_bottom_left") == flat


@given(
    turn=st.floats(-2 * math.pi, 2 * math.pi),
    spot=st.sampled_from([s.name for s in CELL.build_spots]),
    index=st.integers(0, len(UNITS) - 1),
)
def test_at_a_spot_the_body_turns_about_its_own_z(turn, spot, index):
    name, body = UNITS[index]
    g = geometry(name)
    unit = g.unit(recipe(name), body)
    parts = element_at_spot(g, unit, CELL, spot, turn)
    rest = world_from_spot_component(CELL, spot, g.spec(body))
    assert parts[0][2] == pytest.approx(rest @ rot_z(turn), abs=1e-12)
    for n, _spec, m in parts:
        assert inverse(parts[0][2]) @ m == pytest.approx(g.body_from(body, n), abs=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_an_element_in_the_object_is_at_its_object_pose(name):
    g = geometry(name)
    world = g.world_from_object(CELL.object_area)
    for unit in g.units(recipe(name)):
        for n, spec, m in element_in_object(g, unit, world):
            assert m == pytest.approx(world @ g.object_from(n))
            assert spec is g.spec(n)
        # the same as building it at the body's object pose
        body_world = world @ g.object_from(unit.body)
        for (_n, _s, a), (_n2, _s2, b) in zip(
            element_in_object(g, unit, world), element_parts(g, unit, body_world), strict=True
        ):
            assert a == pytest.approx(b, abs=1e-12)


def test_a_recipe_element_is_a_unit_too():
    g = geometry("table")
    r = recipe("table")
    element = next(e for e in r.elements if e.brackets)
    a = element_at_spot(g, element, CELL, "spot_2")
    b = element_at_spot(g, BuildUnit.of(element), CELL, "spot_2")
    assert [n for n, _s, _m in a] == [n for n, _s, _m in b] == [element.body, *element.brackets]


# --------------------------------------------------------------------------- bracket bays


@st.composite
def host_choices(draw, name):
    _task, design = load(name)
    return {
        b: draw(st.sampled_from(sorted({c.component for c in design.joined(b)})))
        for b, _t in design.brackets
    }


@given(data=st.data(), name=st.sampled_from(NAMES))
def test_bay_places_are_distinct_per_host_and_fixed(data, name):
    _task, design = load(name)
    hosts = data.draw(host_choices(name))
    r = build_recipe(design, hosts)
    for element in r.elements:
        places = [bay_index(r, b) for b in element.brackets]
        assert sorted(places) == list(range(len(element.brackets)))
        assert [bay_index(element, b) for b in element.brackets] == places
        shuffled = dataclasses.replace(
            element, brackets=tuple(data.draw(st.permutations(element.brackets)))
        )
        assert [bay_index(shuffled, b) for b in element.brackets] == places


def test_bay_order_is_natural_and_a_full_bay_is_an_error():
    bay = CELL.spot_fixture.bracket_bay
    element = Element("P", "P", "panel_6x8", ("T10", "T2", "T1", "T3"))
    assert [bay_index(element, b, bay) for b in ("T1", "T2", "T3", "T10")] == [0, 1, 2, 3]
    crowded = dataclasses.replace(element, brackets=(*element.brackets, "T4"))
    with pytest.raises(BayFullError, match="P hosts 5 brackets .* 4 places"):
        bay_index(crowded, "T1", bay)
    with pytest.raises(LayoutError, match="does not host bracket 'F1'"):
        bay_index(element, "F1")


def test_a_flat_shares_one_bay():
    g = geometry("console")
    r = recipe("console")
    for unit in g.units(r):
        places = [bay_index(unit, b) for b in unit.brackets]
        assert sorted(places) == list(range(len(unit.brackets)))


# --------------------------------------------------------------------------- errors and rules


def test_a_task_without_a_layout_is_an_error_naming_the_file():
    task = load_task(ROOT / "tasks" / "tiny" / "pair.yaml")
    design = derive_designs(task).designs[0]
    with pytest.raises(LayoutError, match=r"pair\.yaml: the task has no layout") as err:
        object_geometry(task, design)
    assert isinstance(err.value, MotionError)


def test_unknown_names_and_a_design_off_the_layout_are_errors():
    task, design = load("table")
    g = geometry("table")
    with pytest.raises(LayoutError, match=r"table\.yaml: no component or bracket called 'X'"):
        g.placed("X")
    with pytest.raises(LayoutError, match="T1 is a bracket"):
        element_parts(g, BuildUnit("T1", (), ()), np.eye(4))
    short = dataclasses.replace(task, layout=task.layout[:-1])
    with pytest.raises(LayoutError, match=r"table\.yaml: component D_4 of the design has no pose"):
        object_geometry(short, design)


EDGE_ONLY = {
    "task": "edge_only",
    "components": {"panel": {"shape": "panel", "size": [0.2032, 0.1524, 0.003175]}},
    "brackets": {"E": {"slots": {"edge": {"takes": "panel", "count": 2}}}},
    "bill_of_materials": {"panel": 2, "E": 2},
    "configurations": [
        {
            "name": "half",
            "component": "panel",
            "recurrence": 2,
            "attach": {
                "corner_ne": {"bracket": "E", "slot": "edge", "insertion": [0, 1, 0]},
                "corner_se": {"bracket": "E", "slot": "edge", "insertion": [0, -1, 0]},
            },
        }
    ],
    "layout": {
        "A": {"component": "panel", "xyz": [-0.1016, 0, 0.2]},
        "B": {"component": "panel", "xyz": [0.1016, 0, 0.2], "rpy": [0, 0, 180]},
    },
}


def test_a_bracket_without_a_socket_is_centred_on_its_attach_points():
    task = parse_task(EDGE_ONLY, "edge_only.yaml")
    g = object_geometry(task, derive_designs(task).designs[0])
    assert len(g.brackets) == 2
    for b in g.brackets:
        points = np.array([s.position for s in g.sites_of(b.name)])
        assert b.matrix[:3, 3] == pytest.approx(points.mean(axis=0))
        assert b.matrix[:3, 2] == pytest.approx((0.0, 0.0, 1.0))  # the panels' normal
        # its inward +y points where the panels lie: towards the object's centre line
        inward = b.matrix[:3, 1]
        assert inward @ (-np.sign(b.matrix[1, 3]) * np.array([0.0, 1.0, 0.0])) == pytest.approx(1.0)


def test_the_docstring_examples_run_as_written():
    result = doctest.testmod(tmp.motion.layout)
    assert result.attempted > 0 and result.failed == 0
