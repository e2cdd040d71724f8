"""Plans on nominal and on measured robot times, side by side.

    .venv/bin/python benchmarks/bench_robot_times.py [--objects table,chair]
        [--effort quick|default|thorough] [--human 0.8,1,1.2]
        [--times nominal,motion,symmetric] [--markdown]

For each object (the chair in ``scenes/fixture_any.yaml``, whose fixture holds its
rail; the others in the default cell), ``coassembly solve``'s ranking
(:func:`tmp.ranking.rank`) with ``--robot-times nominal`` and ``motion``: the best
plan's recipe, anchor, makespan, the robot's busy time and the operator's idle time,
which agent is the bottleneck (the one idle least; both when equal), the spots the plan
uses, the motion-schedule loop's rounds and how far its replays grew, and the
wall time (with motion, the surveys of every recipe scheduled and the loop's replays:
cold, or from the motion cache at ``$COASSEMBLY_CACHE``). ``symmetric`` is ``motion``
with ``--symmetric-times``. ``--human`` scales every human time of the task's
templates (the joint hold's too) by each factor given, to see whether the bottleneck
moves. See BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from cpsat import SolveParams
from tmp.effort import effort_from_text
from tmp.outputs import plan_document
from tmp.pipeline import load_design
from tmp.ranking import rank
from tmp.robot_times import measured
from tmp.scene import load_scene

REPO = Path(__file__).resolve().parents[1]
SCENES = {"chair": "scenes/fixture_any.yaml"}  # the others: the default cell


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", default="table")
    ap.add_argument("--effort", default="default")
    ap.add_argument("--human", default="1", help="factors for the human times, e.g. 0.8,1,1.2")
    ap.add_argument(
        "--times",
        default="nominal,motion",
        help="robot times to compare: nominal, motion, symmetric (motion with --symmetric-times)",
    )
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args(argv)
    effort = effort_from_text(args.effort)
    rows = []
    for name, factor in itertools.product(args.objects.split(","), args.human.split(",")):
        task, design = load_design(REPO / "tasks" / f"{name}.yaml")
        task = _human_times(task, float(factor))
        base = load_scene(REPO / SCENES.get(name, "scenes/default.yaml"))
        for times in args.times.split(","):
            scene = replace(
                base,
                robot_times="nominal" if times == "nominal" else "motion",
                symmetric_times=times == "symmetric",
            )
            started = time.perf_counter()
            ranking = rank(
                task,
                design,
                scene,
                SolveParams(effort=effort.solve_seconds),
                top=1,
                limit=effort.max_recipes,
                plan_effort=effort.plan_seconds,
                progress=lambda m, t0=started: print(
                    f"[{time.perf_counter() - t0:7.1f} s] {m}", file=sys.stderr, flush=True
                ),
            )
            wall = time.perf_counter() - started
            label = f"{name} (human x{float(factor):g})"
            rows.append(_row(label, times, ranking, wall, task, design, scene))
            print(" | ".join(str(v) for v in rows[-1]), file=sys.stderr, flush=True)
    head = "| object | robot times | recipe | anchor | makespan | robot busy | operator idle | bottleneck | spots | loop | wall |"
    print(head if args.markdown else head.replace("|", " "))
    if args.markdown:
        print("|" + "---|" * 11)
    for r in rows:
        print("| " + " | ".join(str(v) for v in r) + " |")
    return 0


def _human_times(task, factor: float):
    """The task with every template's human seconds times ``factor``."""
    if factor == 1.0:
        return task
    scaled = tuple(
        replace(t, agents=tuple((a, s * factor if a == "human" else s) for a, s in t.agents))
        for t in task.operations
    )
    return replace(task, operations=scaled)


def _row(name: str, times: str, ranking, wall: float, task, design, scene) -> tuple:
    if not ranking.plans:
        return (
            name,
            times,
            "no plan",
            "",
            "",
            "",
            "",
            "",
            ranking.reason[:80],
            "",
            f"{wall:.1f} s",
        )
    plan = ranking.plans[0]
    doc = plan_document(plan)
    busy = {a["kind"]: a for a in doc["agents"]}
    robot, human = busy["robot"], busy["human"]
    neck = (
        "robot"
        if robot["idle"] < human["idle"]
        else "human"
        if human["idle"] < robot["idle"]
        else "both (equal idle)"
    )
    spots = sorted({o["spot"] for o in doc["operations"] if o["spot"]})
    # The motion-schedule loop: rounds, and how far the replays grew past the survey.
    loop = "-"
    if plan.scheduled_in.rounds:
        survey = measured(task, design, scene, plan.recipe)
        grew = []
        for r in plan.scheduled_in.replayed:
            first = [m for m in survey.of(r.op) or () if m.spot == r.spot]
            if first and r.replayed is not None:
                grew.append(r.replayed - first[0].seconds)
        worst = f", up to {max(grew):+.1f} s on the survey" if grew else ""
        loop = f"{plan.scheduled_in.rounds} rounds, {len(grew)} replayed{worst}"
    return (
        name,
        times,
        plan.recipe.id,
        doc["anchor"],
        f"{plan.makespan:.1f} s ({doc['status']})",
        f"{robot['busy']:.1f} s",
        f"{human['idle']:.1f} s",
        neck,
        ", ".join(spots),
        loop,
        f"{wall:.1f} s",
    )


if __name__ == "__main__":
    raise SystemExit(main())
