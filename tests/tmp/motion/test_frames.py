"""Key frames (tmp.motion.frames): a picture of each operation's grasp and release, the
files one set with frames.json last."""

from __future__ import annotations

import io
import json
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from tmp.motion.cell import load_workcell
from tmp.motion.frames import FRAME_CAMERA, MANIFEST, render_frames
from tmp.motion.layout import load_geometry
from tmp.motion.requests import Cell
from tmp.motion.sim import Simulation
from tmp.motion.survey import Survey
from tmp.pipeline import find_recipe, load_design
from tmp.scene import load_scene

ROOT = Path(__file__).resolve().parents[3]
TABLE = ROOT / "tasks" / "table.yaml"


@pytest.fixture(scope="module")
def planned():
    """A bracket's transfer into a spot's bay and a leg's move, planned on the table."""
    task, design = load_design(TABLE)
    recipe = find_recipe(task, design, None)
    cell = load_workcell()
    with Simulation(cell) as sim:
        world = Cell(sim, load_geometry(TABLE), recipe)
        transfer = world.transfer_to_bay("T1", "spot_2")
        move, _retreat = world.move("D_4", "spot_3", 180, ("P",), True)
        base = tuple(tuple(float(v) for v in row) for row in sim.world_from_base)
    assert transfer.ok and move.ok, (transfer.reason, move.reason)
    entries = (("transfer:T1", transfer), ("move:D_4", move))
    survey = Survey(task.name, recipe.id, entries, cell, base, (), ("spot_2", "spot_3"), True)
    return task, design, recipe, survey


def test_each_operation_gets_its_grasp_and_release(planned, tmp_path: Path) -> None:
    task, design, recipe, survey = planned
    names = render_frames(task, design, load_scene(), recipe, survey, tmp_path)
    assert names[-1] == MANIFEST and len(names) == 3
    listed = json.loads((tmp_path / MANIFEST).read_text())
    assert listed["files"] == names and listed["recipe"] == recipe.id
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)
    for name in names[:-1]:
        image = mpimg.imread(io.BytesIO((tmp_path / name).read_bytes()), format="png")
        assert image.shape[:2] == (FRAME_CAMERA.height, 2 * FRAME_CAMERA.width)
        grasp, release = image[:, : FRAME_CAMERA.width], image[:, FRAME_CAMERA.width :]
        # The robot and the part are elsewhere in the two frames.
        assert np.abs(grasp - release).mean() > 0.002, name
    assert "move_D_4_spot_3_turn180.png" in names
