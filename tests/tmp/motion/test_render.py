"""Offscreen rendering."""

from __future__ import annotations

import matplotlib.image
import numpy as np

from tmp.motion.render import Camera, decorate, render, render_png
from tmp.motion.sim import Simulation

SMALL = Camera(eye=(-1.25, -1.55, 1.95), target=(0.32, -0.05, 0.80), width=96, height=72)


def test_render_gives_an_rgb_image_of_the_cell(cell):
    with Simulation(cell) as sim:
        decorate(sim, cell)
        image = render(sim, SMALL)
    assert image.shape == (72, 96, 3) and image.dtype == np.uint8
    assert image.std() > 10  # not a blank frame


def test_render_png_writes_a_file(cell, tmp_path):
    with Simulation(cell) as sim:
        path = render_png(sim, tmp_path / "cell.png", SMALL)
    assert matplotlib.image.imread(path).shape[:2] == (72, 96)


def test_a_traced_path_marks_the_tool_point_along_each_segment(cell):
    from tmp.motion.render import trace_path
    from tmp.motion.results import Edge, MotionKey, MotionResult, MotionStatus, Segment

    with Simulation(cell) as sim:
        q0 = np.asarray(sim.neutral, dtype=float)
        q1 = q0 + np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])  # the base turns: the tool sweeps an arc
        edge = Edge(tuple(q0), tuple(q1), 1.0, (0.0, 1.0), (0.0, 0.0))
        still = Segment("close", 0.5, gripper=(0.05, 0.03))
        result = MotionResult(
            MotionKey("transfer", "X", "X", "spot_1"),
            MotionStatus.OK,
            segments=(Segment("transit", 1.0, (edge,)), still),
        )
        before = set(sim.bodies)
        lengths = trace_path(sim, result, step=0.01)
        marks = set(sim.bodies) - before
        a, b = sim.world_from_tool(q0)[:3, 3], sim.world_from_tool(q1)[:3, 3]
        radius = np.linalg.norm((a - sim.world_from_base[:3, 3])[:2])
    arc = 0.3 * radius  # the tool's horizontal distance from the base axis, turned 0.3 rad
    assert set(lengths) == {"transit"}
    assert abs(lengths["transit"] - arc) < 0.005 * arc
    assert abs(len(marks) - arc / 0.01) <= 2
    assert np.linalg.norm(b - a) < lengths["transit"]  # an arc, longer than its chord
