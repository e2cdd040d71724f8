"""Key frames of a survey: for each planned transfer and move, the robot where it grasps
and where it lets go, with the tool's certified path traced (``coassembly motion --out``).

Each picture is rendered offscreen in a fresh simulation of the cell with the task's
parts in storage: the part at its pick pose with the gripper closing on it, then at its
place with the robot at the end of the place or insertion (a move's context standing
in the object). The files of one run are one set (:func:`tmp.io.write_set`), with
``frames.json`` listing them, last.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from asp.design import Design
from asp.recipes import Recipe
from asp.task import Task
from tmp.io import write_set
from tmp.motion.cell import load_workcell
from tmp.motion.layout import object_geometry
from tmp.motion.render import Camera, decorate, png_bytes, render, trace_path
from tmp.motion.requests import Cell
from tmp.motion.results import MotionKey, MotionResult, Q
from tmp.motion.sim import Simulation
from tmp.motion.survey import Survey
from tmp.motion.transforms import Transform
from tmp.scene import Scene

FRAME_CAMERA = Camera(
    eye=(-1.1, -1.45, 1.75), target=(0.35, -0.1, 0.85), fov=38.0, width=640, height=480
)
"""The view of every key frame: the cell from behind the robot."""

MANIFEST = "frames.json"
"""str: The set's manifest, written last."""


def render_frames(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    survey: Survey,
    out: str | Path,
    progress: Callable[[str], None] | None = None,
) -> list[str]:
    """Write one PNG per ok transfer and move of ``survey`` into ``out``: its grasp and
    its release side by side. Returns the names written, the manifest last."""
    say = progress or (lambda _m: None)
    cell = load_workcell(scene)
    files: dict[str, bytes] = {}
    with Simulation(cell) as sim:
        world = Cell(sim, object_geometry(task, design), recipe)
        decorate(sim, cell, human=None)
        for op_id, r in survey.entries:
            if not r.ok or r.key.kind == "retreat":
                continue
            pick, place = _scenes(world, r.key)
            frames = ((_grasp_q(r), pick), (_release_q(r), place))
            images = [_frame(sim, r, q, poses) for q, poses in frames]
            files[_file_name(r.key)] = png_bytes(np.hstack(images))
            say(f"{survey.task}: frames of {op_id} at {r.key.spot}")
    names = sorted(files)
    doc = {"task": survey.task, "recipe": survey.recipe, "files": [*names, MANIFEST]}
    files[MANIFEST] = json.dumps(doc, indent=1, sort_keys=True).encode("utf-8")
    write_set(out, files, MANIFEST)
    return [*names, MANIFEST]


def _scenes(world: Cell, key: MotionKey) -> tuple[dict[str, Transform], dict[str, Transform]]:
    """Where the parts stand when the operation grasps, and when it lets go."""
    part, spot, turn = key.part, key.spot, key.turn
    if key.kind == "move":
        unit = world.units[part]
        standing: dict[str, Transform] = {}
        for other in key.context:
            if other in world.units:
                standing.update(world.unit_in_object(world.units[other]))
        return (
            {**standing, **world.unit_at_spot(unit, spot, turn)},
            {**standing, **world.unit_in_object(unit)},
        )
    if key.bay is not None:  # a bracket into a bay
        context, place = world.bay_scene(part, spot, turn)
        return {**context}, {**context, part: place}
    start = {part: world.storage_pose(part, turn)}
    if spot == "object":
        return start, {part: world.anchor_place(part)}
    return start, {part: world.spot_place(part, spot, turn)}


def _frame(sim: Simulation, r: MotionResult, q: Q | None, poses: dict[str, Transform]):
    """One picture: the parts where ``poses`` say, the robot at ``q``, the path traced."""
    with sim.saved(), sim.scratch():
        for name, pose in poses.items():
            sim.set_pose(name, pose)
        if q is not None:
            sim.set_q(q)
        trace_path(sim, r)
        return render(sim, FRAME_CAMERA)


def _grasp_q(r: MotionResult) -> Q | None:
    """The configuration where the gripper closes on the part."""
    return _before(r, "close") or r.start


def _release_q(r: MotionResult) -> Q | None:
    """The configuration where the gripper opens (or, held, where the move ends)."""
    return _before(r, "open") or r.end


def _before(r: MotionResult, label: str) -> Q | None:
    """The configuration at the start of the first segment called ``label``."""
    last: Q | None = None
    for seg in r.segments:
        if seg.label == label:
            return last
        if seg.edges:
            last = seg.edges[-1].qb
    return None


def _file_name(key: MotionKey) -> str:
    """``move_D_1_spot_2.png``: the operation instance, in a file name."""
    bay = "" if key.bay is None else f"_bay{key.bay}"
    turn = f"_turn{key.turn}" if key.turn else ""
    return f"{key.kind}_{key.part}_{key.spot}{bay}{turn}.png"
