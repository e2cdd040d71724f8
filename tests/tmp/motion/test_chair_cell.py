"""The chair in a cell whose fixture holds its back rail (``scenes/fixture_any.yaml``):
the cell changes that let it be built, each on the operation that needed it.

- the back B, a 2.5 in panel flat on the cradle, is taken by its shallow edge grasp
  (the finger under it clears the rib) and moved by the edge that is on top in the
  object (the wrist above it), not by the first edge grasp at the spot;
- the seat's brackets go into the bay beside the 8 in seat on the cradle, far enough
  out that the gripper clears it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tmp.motion.cell import load_workcell
from tmp.motion.grasps import grasps
from tmp.motion.layout import object_geometry
from tmp.motion.requests import Cell, _all_grasps
from tmp.motion.sim import Simulation
from tmp.pipeline import default_recipe, load_design, load_scene_or_default

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def chair():
    scene = load_scene_or_default(ROOT / "scenes" / "fixture_any.yaml")
    task, design = load_design(ROOT / "tasks" / "chair.yaml")
    recipe = default_recipe(task, design, scene)
    with Simulation(load_workcell(scene)) as sim:
        yield Cell(sim, object_geometry(task, design), recipe)


def test_a_move_tries_first_the_grasps_from_above_at_the_place(chair: Cell) -> None:
    """Flat on the cradle every edge grasp of B is level; in the object B stands with
    its -y edge up, so the edge_-y grasps come first."""
    unit = chair.units["B"]
    at_spot = chair.unit_at_spot(unit, "spot_2", 0)["B"]
    in_object = chair.unit_in_object(unit)["B"]
    first = _all_grasps(chair.geo.spec("B"), at_spot, in_object)[0]
    assert first.name.startswith("edge_-y")
    assert (in_object @ first.matrix)[2, 2] < -0.9  # the tool points down at the place
    # The shallow grasps exist, after the others.
    names = [g.name for g in grasps(chair.geo.spec("B"))]
    assert names.index("edge_+y_0_shallow") > names.index("edge_-x_0")


def test_the_back_panel_is_transferred_and_moved_in(chair: Cell) -> None:
    transfer = chair.transfer_to_spot("B", "spot_2", 0)
    assert transfer.ok, transfer.reason
    assert transfer.grasp is not None and transfer.grasp.endswith("_shallow")
    move, retreat = chair.move("B", "spot_2", 0, ("R",), True)
    assert move.ok and retreat.ok, move.reason
    assert move.grasp is not None and move.grasp.startswith("edge_-y")


def test_the_seats_brackets_go_into_the_bay_beside_it(chair: Cell) -> None:
    hosted = [x for x, h in chair.recipe.hosts if chair.unit_of[h] == "S"]
    assert hosted
    for x in hosted:
        r = chair.transfer_to_bay(x, "spot_2", 0)
        assert r.ok, r.reason
        bay = chair.bay_scene(x, "spot_2")[1]
        seat = chair.spot_place("S", "spot_2")
        # The bracket's place is beyond the seat's edge, seen from the spot's centre.
        half = chair.geo.spec("S").size[1] / 2
        assert abs(float((np.linalg.inv(seat) @ bay)[1, 3])) > half
