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
