"""Plan, certify and time every robot operation of a task's default recipe.

    .venv/bin/python benchmarks/bench_motion.py [--task table] [--json] [--samples HZ]

The default recipe is the first in ``coassembly recipes`` order whose operations model
CP-SAT schedules. Every robot operation of it is planned over every candidate spot:
each body's transfer to each build spot and, as the anchor, onto the pedestal; each
bracket's transfer to its host's bay at each spot and, for an anchor's brackets, to the
object's bay; each element's move from each spot, with its retreat when the robot holds
it (``fixtures_hold: false``). An element's turn on its cradle is one choice for its
transfer, its brackets and its move: the first of 0 and 180 degrees for which both its
transfer and its move work. A move's context is one neighbour in place, the first in
recipe order (the optimistic context of the motion-schedule loop).

It prints a table (or with ``--json`` one document) and exits 0 once it is written,
impossible entries included. See BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from asp.errors import AspError
from asp.recipes import enumerate_recipes
from asp.templates import DEFAULT_OPERATIONS
from cpsat import SolveParams, SolveStatus, solve
from tmp import ids
from tmp.errors import MotionError, SceneFileError
from tmp.motion.cell import load_workcell
from tmp.motion.certify import world_box
from tmp.motion.layout import object_geometry
from tmp.motion.plan import trajectory
from tmp.motion.requests import Cell
from tmp.motion.results import MotionResult
from tmp.motion.sim import Simulation
from tmp.operations import build_operations
from tmp.pipeline import NoDesign, load_design
from tmp.scene import DEFAULT_SCENE, load_scene

REPO = Path(__file__).resolve().parents[1]


def default_recipe(task, design, scene):
    """The first recipe, in ``recipes`` order, whose operations model CP-SAT schedules."""
    result = enumerate_recipes(task, design, limit=50)
    for recipe in result.recipes:
        om = build_operations(task, design, scene, recipe)
        outcome = solve(om.model, SolveParams(effort=5.0))
        if outcome.status in (SolveStatus.OPTIMAL, SolveStatus.FEASIBLE):
            return recipe, om
    raise SystemExit(f"bench_motion.py: {task.path}: no recipe of the first 50 could be scheduled")


def plan_all(task_path: str, progress) -> tuple[list[tuple[str, MotionResult]], dict]:
    """Every robot operation of the default recipe: (operation id, result) pairs."""
    scene = load_scene(DEFAULT_SCENE)
    cell = load_workcell(scene)
    task, design = load_design(task_path)
    recipe, om = default_recipe(task, design, scene)
    geo = object_geometry(task, design)
    hold = not cell.fixtures_hold
    spots = [s.name for s in cell.build_spots]
    out: list[tuple[str, MotionResult]] = []
    infos = [i for i in om.info if i.kind in ("transfer", "move")]
    with Simulation(cell) as sim:
        world = Cell(sim, geo, recipe)
        neighbours = element_neighbours(world)
        turns: dict[tuple[str, str], int] = {}
        for body in world.units:
            context = neighbours[body][:1]
            for spot in spots:
                chosen = None
                for turn in (0, 180):
                    t = world.transfer_to_spot(body, spot, turn)
                    m = world.move(body, spot, turn, context, hold)
                    progress(
                        f"{body}@{spot} turn {turn}: transfer {t.status.value}, move {m[0].status.value}"
                    )
                    # turn 0 unless a later turn is the first that works for both
                    if chosen is None or (t.ok and m[0].ok):
                        chosen = (turn, t, m)
                    if t.ok and m[0].ok:
                        break
                turn, t, m = chosen
                turns[(body, spot)] = turn
                out.append((ids.transfer_op(body, ids.SPOT), t))
                out.append((ids.move_op(body), m[0]))
                if hold:
                    out.append((f"retreat:{body}", m[1]))  # the hold's robot part (no id yet)
            out.append((ids.transfer_op(body, ids.OBJECT), world.transfer_anchor(body)))
            progress(f"{body}: anchor transfer done")
        for info in infos:
            if info.kind != "transfer" or info.bracket is None:
                continue
            if info.where == "object":
                out.append((info.id, world.transfer_to_bay(info.bracket, "object")))
                continue
            for spot in spots:
                host = world.unit_of[dict(recipe.hosts)[info.bracket]]
                r = world.transfer_to_bay(info.bracket, spot, turns[(host, spot)])
                out.append((info.id, r))
            progress(f"{info.bracket}: bay transfers done")
    meta = {"task": task.name, "recipe": recipe.id, "cell": cell, "sim_base": sim.world_from_base}
    return out, meta


def element_neighbours(world: Cell) -> dict[str, list[str]]:
    """Each element's neighbours (elements it makes an assembly with), in recipe order."""
    order = list(world.units)
    out: dict[str, list[str]] = {b: [] for b in order}
    for site in world.geo.sites:
        a = world.unit_of[site.component]
        b = world.unit_of[world.host[site.bracket]]
        if a != b:
            out[a].append(b)
            out[b].append(a)
    return {k: sorted(set(v), key=order.index) for k, v in out.items()}


NOMINAL = {t.kind: dict(t.agents)["robot"] for t in DEFAULT_OPERATIONS if "robot" in dict(t.agents)}


def _nominal(kind: str) -> float | None:
    """The nominal robot time of a kind (the hold's robot share for a retreat: none)."""
    return NOMINAL.get(kind) if kind != "retreat" else None


def document(entries, meta, samples: float | None) -> dict:
    cell = meta["cell"]
    lo, hi = world_box(cell.collaborative_region)
    ops = []
    for op_id, r in entries:
        e = {
            "id": op_id,
            "kind": r.key.kind,
            "part": r.key.part,
            "spot": r.key.spot,
            "bay": r.key.bay,
            "turn": r.key.turn,
            "context": list(r.key.context),
            "status": r.status.value,
            "reason": r.reason,
            "duration": round(r.duration, 4),
            "segments": [{"label": s.label, "duration": round(s.duration, 4)} for s in r.segments],
            "zones": list(r.zones),
            "neutral_time": round(r.neutral_time, 4),
            "grasp": r.grasp,
            "bound": round(r.bound, 4),
            "checks": {
                "velocity": r.checks.velocity,
                "acceleration": r.checks.acceleration,
                "cap": r.checks.cap,
                "retimed": r.checks.retimed,
                "excess": r.checks.excess,
            },
            "compute": {
                "planning": round(r.compute.planning, 4),
                "timing": round(r.compute.timing, 4),
                "certification": round(r.compute.certification, 4),
            },
        }
        if samples and r.ok:
            t, q = trajectory(r, samples)
            e["trajectory"] = {"t": [round(float(v), 6) for v in t], "q": np.round(q, 6).tolist()}
        ops.append(e)
    return {
        "task": meta["task"],
        "recipe": meta["recipe"],
        "world_from_base": np.round(meta["sim_base"], 9).tolist(),
        "limits": {
            "velocity": list(cell.robot.limits.velocity),
            "acceleration": list(cell.robot.limits.acceleration),
        },
        "collaborative_tcp_speed": cell.collaborative_tcp_speed,
        "collaborative_region": {"min": lo.tolist(), "max": hi.tolist()},
        "insertion_speed": cell.motion.insertion_speed,
        "operations": ops,
    }


def table(doc: dict) -> str:
    lines = [
        f"{doc['task']}: recipe {doc['recipe']}, {len(doc['operations'])} operation instances",
        f"{'id':<24} {'spot':<8} {'bay':>3} {'turn':>4} {'status':<10} {'s':>7} {'nominal':>7} "
        f"{'neutral':>7} {'ratio':>5} {'compute':>7}  zones / reason",
    ]
    for e in doc["operations"]:
        nominal = _nominal(e["kind"])
        comp = sum(e["compute"].values())
        ratio = e["duration"] / e["bound"] if e["bound"] else 0.0
        tail = " ".join(e["zones"]) if e["status"] == "ok" else e["reason"][:140]
        lines.append(
            f"{e['id']:<24} {e['spot']:<8} {'' if e['bay'] is None else e['bay']:>3} {e['turn']:>4} "
            f"{e['status']:<10} {e['duration']:>7.2f} {nominal or 0:>7.1f} {e['neutral_time']:>7.2f} "
            f"{ratio:>5.2f} {comp:>7.2f}  {tail}"
        )
    lines.extend(summary(doc))
    return "\n".join(lines)


def summary(doc: dict) -> list[str]:
    ops = doc["operations"]
    ok = [e for e in ops if e["status"] == "ok"]
    out = [f"ok {len(ok)} of {len(ops)}; impossible {len(ops) - len(ok)}"]
    if not ok:
        return out
    comp = [sum(e["compute"].values()) for e in ops if sum(e["compute"].values()) > 0]
    for stage in ("planning", "timing", "certification"):
        vals = [e["compute"][stage] for e in ops if sum(e["compute"].values()) > 0]
        out.append(
            f"compute {stage}: median {statistics.median(vals):.3f} s, worst {max(vals):.3f} s"
        )
    out.append(
        f"compute per operation: median {statistics.median(comp):.3f} s, worst {max(comp):.3f} s"
    )
    for key in ("velocity", "acceleration", "cap"):
        out.append(f"worst sampled {key} ratio: {max(e['checks'][key] for e in ok):.6f}")
    retimed = sum(e["checks"]["retimed"] for e in ok)
    excess = max(e["checks"]["excess"] for e in ok)
    out.append(f"edges re-timed: {retimed}; largest first-timing excess {excess * 100:.3f} %")
    share = sum(e["neutral_time"] for e in ok) / sum(e["duration"] for e in ok)
    out.append(f"share of time to and from neutral: {share * 100:.1f} %")
    ratios = [e["duration"] / e["bound"] for e in ok if e["bound"]]
    out.append(
        f"duration / joint-limit bound: median {statistics.median(ratios):.2f}, "
        f"min {min(ratios):.2f}, max {max(ratios):.2f}"
    )
    for kind in ("transfer", "move", "retreat"):
        d = [e["duration"] for e in ok if e["kind"] == kind]
        if d:
            out.append(
                f"{kind}: {len(d)} ok, {min(d):.2f}-{max(d):.2f} s, median {statistics.median(d):.2f} s"
                + (f" (nominal {_nominal(kind):.1f} s)" if _nominal(kind) else "")
            )
    return out


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="table", help="a shipped task name or a task file")
    ap.add_argument("--json", action="store_true", help="print one JSON document")
    ap.add_argument("--samples", type=float, default=None, metavar="HZ")
    ap.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = ap.parse_args(argv)
    if args.samples is not None and not args.samples > 0:
        ap.error("--samples must be positive")
    path = args.task if args.task.endswith(".yaml") else str(REPO / "tasks" / f"{args.task}.yaml")
    started = time.perf_counter()

    def progress(msg: str) -> None:
        if not args.quiet:
            print(f"[{time.perf_counter() - started:6.1f} s] {msg}", file=sys.stderr, flush=True)

    try:
        entries, meta = plan_all(path, progress)
    except (AspError, SceneFileError) as e:  # the input is wrong
        print(f"bench_motion.py: {e}", file=sys.stderr)
        return 2
    except (NoDesign, MotionError) as e:  # well formed, but nothing to plan in this cell
        print(f"bench_motion.py: {e}", file=sys.stderr)
        return 1
    doc = document(entries, meta, args.samples)
    doc["wall_seconds"] = round(time.perf_counter() - started, 1)
    if args.json:
        json.dump(doc, sys.stdout, indent=1)
        print()
    else:
        print(table(doc))
        print(f"wall {doc['wall_seconds']} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
