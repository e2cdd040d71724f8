"""How far the shelf's D_up_4 insertion is from the arm's reach, as the object area moves.

    .venv/bin/python benchmarks/study_shelf_reach.py

The default cell cannot build the shelf: D_up_4's insertion pose is out of reach from
every spot (BENCHMARKS.md). For a few object-area positions, yaws and pedestal heights (scene
copies, the default otherwise), it plans D_up_4's move from spot_2 with its first
neighbour in place and prints the status and, when out of reach, how far the wrist-1
axis would be from the shoulder axis for each grasp tried (the arm reaches 0.8172 m).
"""

from __future__ import annotations

import copy
import re
import tempfile
from pathlib import Path

import yaml

from tmp.motion.cell import load_workcell
from tmp.motion.layout import object_geometry
from tmp.motion.requests import Cell
from tmp.motion.sim import Simulation
from tmp.motion.survey import element_neighbours
from tmp.pipeline import default_recipe, load_design
from tmp.scene import DEFAULT_SCENE, load_scene

ROOT = Path(__file__).resolve().parent.parent
HALF = 3.141592653589793
VARIANTS = (
    ("the default: x 0.62 m, yaw 0, pedestal 0.08 m", [0.62, 0.0, 0.75], 0.0, None),
    ("x 0.55 m", [0.55, 0.0, 0.75], 0.0, None),
    ("x 0.50 m", [0.50, 0.0, 0.75], 0.0, None),
    ("x 0.45 m", [0.45, 0.0, 0.75], 0.0, None),
    ("pedestal 0.02 m", [0.62, 0.0, 0.75], 0.0, 0.02),
    ("yaw 90", [0.62, 0.0, 0.75], HALF / 2, None),
    ("yaw 180", [0.62, 0.0, 0.75], HALF, None),
    ("x 0.55 m, yaw 180", [0.55, 0.0, 0.75], HALF, None),
    ("x 0.50 m, yaw 180", [0.50, 0.0, 0.75], HALF, None),
)


def main() -> None:
    base = yaml.safe_load(Path(DEFAULT_SCENE).read_text())
    task, design = load_design(ROOT / "tasks" / "shelf.yaml")
    recipe = default_recipe(task, design, load_scene())
    geometry = object_geometry(task, design)
    with tempfile.TemporaryDirectory() as tmp:
        for name, xyz, yaw, pedestal in VARIANTS:
            doc = copy.deepcopy(base)
            doc["workcell"]["object_area"]["pose"]["xyz"] = xyz
            doc["workcell"]["object_area"]["pose"]["rpy"] = [0.0, 0.0, yaw]
            if pedestal is not None:
                doc["workcell"]["object_area"]["pedestal"][2] = pedestal
            path = Path(tmp) / "scene.yaml"
            path.write_text(yaml.safe_dump(doc))
            with Simulation(load_workcell(path)) as sim:
                world = Cell(sim, geometry, recipe)
                context = element_neighbours(world)["D_up_4"][:1]
                move = world.move("D_up_4", "spot_2", 0, context, True)[0]
            far = re.findall(r"would be ([0-9.]+) m", move.reason)
            print(
                f"{name}: {move.status.value}" + (f"; wrist-1 at {', '.join(far)} m" if far else "")
            )


if __name__ == "__main__":
    main()
