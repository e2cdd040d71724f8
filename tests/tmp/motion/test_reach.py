"""Every pose the table and the shelf need is reachable and collision-free at the goal.

- each storage slot's grasp, and its pre-grasp 5 cm above;
- each build spot, with a dowel and with a panel on its cradle, and each bracket-bay place;
- each structural component's pose in the object area (built upside down, in build order,
  with the components placed before it present), and, for all but the anchor (which is
  put down, not inserted), its pre-insertion poses with the same grasp.

"At the goal" the held part and what it rests on touch by design, so the held part is
left out of the check; everything else (tables, racks, fixtures, other parts) is in.
"""

from __future__ import annotations

import contextlib
import dataclasses

import numpy as np
import pytest

from tests.shipped import load
from tmp.motion.cell import load_workcell
from tmp.motion.grasps import approach, grasps, pre_insertion_poses
from tmp.motion.layout import object_geometry
from tmp.motion.placements import (
    bracket_bay_poses,
    world_from_object,
    world_from_spot_component,
)
from tmp.motion.sim import Simulation
from tmp.motion.storage import layout_storage

CELL = load_workcell()
# The objects from their task files (tmp.motion.layout): parts named as in the layout
# and the design, the structural components in build order (upside down: top first).
OBJECTS = {name: object_geometry(*load(name)) for name in ("table", "shelf")}
BUILD_ORDER = {name: g.top_down() for name, g in OBJECTS.items()}
LAYOUTS = {name: layout_storage(g.parts, CELL.storage) for name, g in OBJECTS.items()}


@pytest.fixture(scope="module")
def worlds():
    """One simulation per object, with the object's bill in storage."""
    with contextlib.ExitStack() as stack:
        out = {}
        for name in OBJECTS:
            sim = stack.enter_context(Simulation(CELL))
            sim.add_storage(LAYOUTS[name])
            out[name] = sim
        yield out


@contextlib.contextmanager
def placed(sim, items):
    """Parts added for one check and removed after it."""
    with sim.scratch():
        for name, spec, pose in items:
            sim.add_part(name, spec, pose)
        yield


STORAGE = [(o, s.part.name) for o, layout in LAYOUTS.items() for s in layout.slots]


@pytest.mark.parametrize(("obj", "part"), STORAGE, ids=[f"{o}-{p}" for o, p in STORAGE])
def test_storage_slot_grasp_is_reachable(worlds, obj, part):
    sim = worlds[obj]
    slot = LAYOUTS[obj].slot(part)
    result = sim.ik(slot.world_from_tool, ignore=[part], opening=slot.grasp.opening)
    assert result.ok, result.reason
    pre = sim.ik(approach(slot.world_from_tool, 0.05), seed=result.q, opening=slot.grasp.opening)
    assert pre.ok, f"pre-grasp: {pre.reason}"


SPOTS = [
    (o, spot.name, shape)
    for o in OBJECTS
    for spot in CELL.build_spots
    for shape in ("dowel", "panel")
]


@pytest.mark.parametrize(("obj", "spot", "shape"), SPOTS, ids=[f"{o}-{s}-{k}" for o, s, k in SPOTS])
def test_build_spot_pose_is_reachable(worlds, obj, spot, shape):
    sim = worlds[obj]
    spec = next(p.spec for p in OBJECTS[obj].parts if p.spec.shape == shape)
    pose = world_from_spot_component(CELL, spot, spec)
    with placed(sim, [("held", spec, pose)]):
        result = sim.reach(pose, grasps(spec), ignore=["held"])
    assert result.ok, result.reason


def _bays():
    out = []
    for o, obj in OBJECTS.items():
        kinds = sorted({p.spec.kind for p in obj.parts if p.spec.shape == "bracket"})
        for where in [s.name for s in CELL.build_spots] + ["object"]:
            for kind in kinds:
                out.append((o, where, kind))
    return out


BAYS = _bays()


@pytest.mark.parametrize(("obj", "where", "kind"), BAYS, ids=[f"{o}-{w}-{k}" for o, w, k in BAYS])
def test_bracket_bay_places_are_reachable(worlds, obj, where, kind):
    sim = worlds[obj]
    spec = next(p.spec for p in OBJECTS[obj].parts if p.spec.kind == kind)
    if where == "object":
        frame, bay = CELL.object_area.pose.matrix, CELL.object_area.bracket_bay
    else:
        frame, bay = CELL.spot(where).pose.matrix, CELL.spot_fixture.bracket_bay
    for i, pose in enumerate(bracket_bay_poses(frame, bay, spec)):
        result = sim.reach(pose, grasps(spec))
        assert result.ok, f"place {i}: {result.reason}"


def _object_poses(obj, area):
    """The structural components in the object, in build order; named ``object_<name>``
    (the part itself is still in storage)."""
    world_from_obj = world_from_object(area, OBJECTS[obj].resting_height)
    return [(f"object_{p.name}", p.spec, world_from_obj @ p.matrix) for p in BUILD_ORDER[obj]]


OBJECT_CASES = [(o, i) for o, order in BUILD_ORDER.items() for i in range(len(order))]


@pytest.mark.parametrize(
    ("obj", "index"), OBJECT_CASES, ids=[f"{o}-{BUILD_ORDER[o][i].name}" for o, i in OBJECT_CASES]
)
def test_object_pose_and_its_pre_insertion_poses_are_reachable(worlds, obj, index):
    sim = worlds[obj]
    poses = _object_poses(obj, CELL.object_area)
    name, spec, goal = poses[index]
    with placed(sim, poses[:index]):  # the components placed before this one
        result = sim.reach(goal, grasps(spec))
        assert result.ok, result.reason
        if index == 0:
            return  # the anchor is put on the pedestal, not inserted: brackets come to it
        # The part keeps its grasp on the way in: each attach point's pre-insertion pose.
        for attach, pre in pre_insertion_poses(goal, spec, 0.03).items():
            back = sim.ik(pre @ result.grasp.matrix, seed=result.ik.q, opening=result.grasp.opening)
            assert back.ok, f"{name}.{attach}: {back.reason}"


def test_object_is_upside_down_on_the_pedestal():
    poses = _object_poses("table", CELL.object_area)
    top = next(pose for name, _, pose in poses if name == "object_P")
    pedestal_top = CELL.object_area.pose.xyz[2] + CELL.object_area.pedestal[2]
    assert top[2, 3] == pytest.approx(pedestal_top + 0.003175 / 2)
    assert top[:3, 2] == pytest.approx((0.0, 0.0, -1.0))  # the object's z points down
    legs = [pose for name, _, pose in poses if name.startswith("object_D_")]
    assert len(legs) == 4
    assert all(leg[2, 3] > top[2, 3] for leg in legs)


@pytest.mark.parametrize("index", range(len(BUILD_ORDER["table"])))
def test_an_upright_table_is_reachable_too(worlds, index):
    upright = dataclasses.replace(CELL.object_area, upside_down=False)
    poses = _object_poses("table", upright)
    order = poses[1:] + poses[:1]  # legs first, the top last
    name, spec, goal = order[index]
    with placed(worlds["table"], order[:index]):
        result = worlds["table"].reach(goal, grasps(spec))
    assert result.ok, f"{name}: {result.reason}"
    assert np.isfinite(result.ik.residual[0])
