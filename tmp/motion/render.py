"""Offscreen pictures of a simulation (pybullet's TinyRenderer, no display needed).

The picture of the default cell with a bill in storage::

    python -m tmp.motion.render                       # the table: docs/img/cell_table.png
    python -m tmp.motion.render --bill dowel_6in=8 panel_6x8=2 T=4 F=4 S90=4 --out shelf.png

Examples
--------
>>> from tmp.motion.sim import Simulation
>>> with Simulation() as sim:
...     image = render(sim, Camera(eye=(1.5, 1.5, 1.0), target=(0, 0, 0.3), width=64, height=48))
>>> image.shape
(48, 64, 3)
"""

from __future__ import annotations

import argparse
import io
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from pathlib import Path

import matplotlib.image
import numpy as np
import pybullet as pb  # noqa: TID251 (the engine's own package)

from tmp.io import atomic_write
from tmp.motion.cell import REPO, Workcell, load_workcell
from tmp.motion.components import MODEL_SET, parts_from_bill
from tmp.motion.results import MotionResult
from tmp.motion.sim import Simulation
from tmp.motion.storage import layout_storage
from tmp.motion.transforms import translation

DEFAULT_PICTURE = REPO / "docs" / "img" / "cell_table.png"
TABLE_BILL = ("dowel_6in=4", "panel_6x8=1", "T=4", "F=4")


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: where it is, what it looks at, its field of view and image size."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    fov: float = 45.0  # vertical, degrees
    width: int = 1280
    height: int = 960
    near: float = 0.05
    far: float = 6.0


# The default view of the default cell: from behind the robot, beside the storage table,
# above, so that storage, robot, workstation and the human are all in sight.
CELL_CAMERA = Camera(eye=(-1.25, -1.55, 1.95), target=(0.32, -0.05, 0.80), fov=42.0)

ZONE_COLORS = {
    "storage": (0.35, 0.55, 0.85, 1.0),
    "object": (0.95, 0.55, 0.20, 1.0),
}
SPOT_COLOR = (0.35, 0.75, 0.40, 1.0)
HUMAN_COLOR = (0.85, 0.45, 0.40, 1.0)


def decorate(
    sim: Simulation, cell: Workcell, human: tuple[float, float] | None = (1.15, 0.0)
) -> None:
    """Visual-only marks for a picture: each zone's footprint, and a stand-in for the human.

    The marks have no collision shape, so they change no query.
    """
    for zone in cell.zones:
        floor = zone.center.matrix @ translation(0.0, 0.0, -zone.size[2] / 2 + 0.0008)
        color = ZONE_COLORS.get(zone.name, SPOT_COLOR)
        sx, sy = zone.size[0], zone.size[1]
        w = 0.008
        for k, (dx, dy, lx, ly) in enumerate(
            ((0, sy / 2, sx, w), (0, -sy / 2, sx, w), (sx / 2, 0, w, sy), (-sx / 2, 0, w, sy))
        ):
            sim.add_marker(
                f"zone:{zone.name}:{k}",
                "box",
                (lx, ly, 0.0015),
                floor @ translation(dx, dy, 0.0),
                color,
            )
    if human is not None:
        x, y = human
        sim.add_marker(
            "human:body", "cylinder", (0.17, 1.05), translation(x, y, 0.525 + 0.2), HUMAN_COLOR
        )
        sim.add_marker("human:head", "sphere", (0.11,), translation(x, y, 1.40), HUMAN_COLOR)


# One colour per kind of segment, for the tool's trace in a path picture.
SEGMENT_COLORS = {
    "neutral-pregrasp": (0.55, 0.55, 0.60, 1.0),
    "approach": (0.15, 0.45, 0.95, 1.0),
    "lift": (0.10, 0.75, 0.85, 1.0),
    "transit": (0.95, 0.75, 0.10, 1.0),
    "place": (0.85, 0.15, 0.15, 1.0),
    "insert": (0.85, 0.15, 0.15, 1.0),
    "retreat": (0.60, 0.25, 0.80, 1.0),
    "neutral-return": (0.30, 0.30, 0.30, 1.0),
}


def trace_path(
    sim: Simulation, result: MotionResult, step: float = 0.01, name: str = "trace"
) -> dict[str, float]:
    """Mark the tool point along a motion result's certified joint lines, a small sphere
    about every ``step`` metres, coloured by segment (:data:`SEGMENT_COLORS`); visual
    only, the markers named ``name:k``. Returns each traced segment's tool-path length
    (m)."""
    lengths: dict[str, float] = {}
    k = 0
    for seg in result.segments:
        color = SEGMENT_COLORS.get(seg.label, (0.0, 0.0, 0.0, 1.0))
        for edge in seg.edges:
            qa, qb = np.asarray(edge.qa), np.asarray(edge.qb)
            pa, pb_ = sim.world_from_tool(qa)[:3, 3], sim.world_from_tool(qb)[:3, 3]
            n = max(2, int(np.ceil(np.linalg.norm(pb_ - pa) / step)) * 4)
            points = [sim.world_from_tool(qa + (qb - qa) * u)[:3, 3] for u in np.linspace(0, 1, n)]
            length = float(sum(np.linalg.norm(b - a) for a, b in pairwise(points)))
            lengths[seg.label] = lengths.get(seg.label, 0.0) + length
            walked = step
            for a, b in pairwise(points):
                walked += float(np.linalg.norm(b - a))
                if walked >= step:
                    sim.add_marker(f"{name}:{k}", "sphere", (0.005,), translation(*b), color)
                    k += 1
                    walked = 0.0
    return lengths


def render(sim: Simulation, camera: Camera) -> np.ndarray:
    """An RGB image (height x width x 3, uint8) of the simulation."""
    c = sim.client
    view = pb.computeViewMatrix(camera.eye, camera.target, camera.up, physicsClientId=c)
    projection = pb.computeProjectionMatrixFOV(
        camera.fov, camera.width / camera.height, camera.near, camera.far, physicsClientId=c
    )
    _, _, rgba, _, _ = pb.getCameraImage(
        camera.width,
        camera.height,
        viewMatrix=view,
        projectionMatrix=projection,
        lightDirection=[1.0, 0.6, 2.0],
        shadow=1,
        renderer=pb.ER_TINY_RENDERER,
        physicsClientId=c,
    )
    pixels = np.reshape(np.asarray(rgba, dtype=np.uint8), (camera.height, camera.width, 4))
    return pixels[:, :, :3].copy()


def png_bytes(image: np.ndarray) -> bytes:
    """An RGB image as the bytes of a PNG file."""
    buffer = io.BytesIO()
    matplotlib.image.imsave(buffer, image, format="png")
    return buffer.getvalue()


def save_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an RGB image as a PNG, atomically."""
    return atomic_write(path, png_bytes(image))


def render_png(sim: Simulation, path: str | Path, camera: Camera = CELL_CAMERA) -> Path:
    """Render the simulation and save it as a PNG."""
    return save_png(render(sim, camera), path)


def main(argv: Sequence[str] | None = None) -> int:
    """Render the default cell with a bill of materials in storage."""
    parser = argparse.ArgumentParser(prog="python -m tmp.motion.render", description=main.__doc__)
    parser.add_argument(
        "--bill",
        nargs="+",
        default=list(TABLE_BILL),
        metavar="KIND=COUNT",
        help=f"model-set kinds ({', '.join(MODEL_SET)}); default: the table's bill",
    )
    parser.add_argument("--scene", default=None, help="scene file (default: scenes/default.yaml)")
    parser.add_argument(
        "--out", default=str(DEFAULT_PICTURE), help="PNG to write (default: %(default)s)"
    )
    args = parser.parse_args(argv)
    bill = []
    for item in args.bill:
        kind, _, count = item.partition("=")
        if kind not in MODEL_SET or not count.isdigit():
            parser.error(
                f"bad bill item {item!r}: expected KIND=COUNT with KIND one of {', '.join(MODEL_SET)}"
            )
        bill.append((MODEL_SET[kind], int(count)))
    cell = load_workcell(args.scene)
    layout = layout_storage(parts_from_bill(bill), cell.storage)
    with Simulation(cell) as sim:
        sim.add_storage(layout)
        decorate(sim, cell)
        print(render_png(sim, args.out))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
