"""Render one planned robot operation: the cell, the robot where the motion ends, and
the tool point's certified path, coloured by segment, from two views.

    .venv/bin/python benchmarks/picture_motion.py [--task table] [--body D_2]
        [--spot spot_2] [--turn 180] [--kind move|transfer] [--out PNG]

A move is planned as the default cell does it (``fixtures_hold: false``: the move ends at
the insertion pose with the gripper closed, its retreat follows) with the element's
first neighbour standing in the object; the picture shows the move and its retreat.
A transfer takes the body from storage onto the spot's cradle. The operation is
planned exactly as ``coassembly motion`` plans it. Exit 1 when it is impossible (the
reason on stderr).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from tmp.io import atomic_write  # noqa: E402
from tmp.motion.cell import load_workcell  # noqa: E402
from tmp.motion.layout import object_geometry  # noqa: E402
from tmp.motion.render import SEGMENT_COLORS, Camera, decorate, render, trace_path  # noqa: E402
from tmp.motion.requests import Cell  # noqa: E402
from tmp.motion.sim import Simulation  # noqa: E402
from tmp.motion.survey import element_neighbours  # noqa: E402
from tmp.pipeline import default_recipe, load_design  # noqa: E402
from tmp.scene import DEFAULT_SCENE, load_scene  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
VIEWS = (
    (
        "the cell, from behind the robot",
        Camera(eye=(-1.1, -1.45, 1.75), target=(0.35, -0.1, 0.85), fov=38.0),
    ),
    (
        "the spot and the object, from the far side",
        Camera(eye=(1.25, -0.85, 1.3), target=(0.5, -0.12, 0.82), fov=36.0),
    ),
)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="table")
    ap.add_argument("--body", default="D_2", help="the element's body (a move) or the part")
    ap.add_argument("--spot", default="spot_2")
    ap.add_argument("--turn", type=int, default=180, choices=(0, 180))
    ap.add_argument("--kind", default="move", choices=("move", "transfer"))
    ap.add_argument("--out", default=str(REPO / "docs" / "img" / "path_move_table_D_2.png"))
    args = ap.parse_args(argv)
    path = args.task if args.task.endswith(".yaml") else str(REPO / "tasks" / f"{args.task}.yaml")
    scene = load_scene(DEFAULT_SCENE)
    cell = load_workcell(scene)
    task, design = load_design(path)
    recipe = default_recipe(task, design, scene)
    geo = object_geometry(task, design)
    with Simulation(cell) as sim:
        world = Cell(sim, geo, recipe)
        if args.body not in world.units:
            ap.error(f"--body: {args.body!r} is not an element's body ({', '.join(world.units)})")
        context = element_neighbours(world)[args.body][:1]
        if args.kind == "move":
            results = world.move(args.body, args.spot, args.turn, context, hold=True)
            unit = world.units[args.body]
            end = {**world.unit_in_object(unit)}
            for other in context:
                end.update(world.unit_in_object(world.units[other]))
        else:
            results = (world.transfer_to_spot(args.body, args.spot, args.turn),)
            end = {
                args.body: world.unit_at_spot(world.units[args.body], args.spot, args.turn)[
                    args.body
                ]
            }
        first = results[0]
        if not first.ok:
            print(f"picture_motion.py: {first.key.id}: {first.reason}", file=sys.stderr)
            return 1
        for name, pose in end.items():
            sim.set_pose(name, pose)
        sim.set_q(first.end)
        close = [s for s in first.segments if s.gripper]
        if close:
            sim.set_opening(close[0].gripper[1])
        decorate(sim, cell, human=None)
        lengths: dict[str, float] = {}
        for i, r in enumerate(results):
            for label, m in trace_path(sim, r, name=f"trace{i}").items():
                lengths[label] = lengths.get(label, 0.0) + m
        images = [(title, render(sim, cam)) for title, cam in VIEWS]
    fig, axes = plt.subplots(1, 2, figsize=(16, 6.6), dpi=100)
    for ax, (title, image) in zip(axes, images, strict=True):
        ax.imshow(image)
        ax.set_title(title)
        ax.axis("off")
    handles = [
        Patch(color=SEGMENT_COLORS[label][:3], label=f"{label} ({lengths[label] * 100:.0f} cm)")
        for label in SEGMENT_COLORS
        if label in lengths
    ]
    total = sum(r.duration for r in results)
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
    fig.suptitle(
        f"{task.name}: {' + '.join(r.key.id for r in results)}, {total:.2f} s "
        f"(grasp {first.grasp}); the robot where the {first.key.kind} ends"
    )
    fig.tight_layout(rect=(0, 0.06, 1, 0.95))
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    print(atomic_write(args.out, buffer.getvalue()))
    for r in results:
        print(
            f"{r.key.id}: {r.status.value} {r.duration:.2f} s; "
            + ", ".join(f"{s.label} {s.duration:.2f}" for s in r.segments)
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
