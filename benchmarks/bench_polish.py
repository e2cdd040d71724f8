"""The local search over the greedy scheme's priorities and the time windows against
CP-SAT, in one order (docs/scheduler.md, BENCHMARKS.md).

Usage: .venv/bin/python benchmarks/bench_polish.py [--task console] [--tries 300,1000,2000]
       [--cpsat 6,30] [--windows 12,60] [--scene FILE]

The recipe and placement order that clingo finds cheapest for the task (the choose
method's first step, ``tmp.sequence.plan_order`` on the whole model, 6 s and its
conflict budget), scheduled in that order (``tmp.sequence.in_order``): the greedy
scheme with the default priorities, then ``tmp.sequence.polish`` from it with each
``--tries`` count (seed 0), then CP-SAT (one worker, deterministic, seed 0) from the
greedy schedule for each ``--cpsat`` time limit, then ``cpsat.improve_windows`` from
the schedule of the last ``--tries`` count with each ``--windows`` count of windows
(one worker, seed 0). Every schedule is checked by the validator. Prints makespan, the
recipe bound and the wall time of each. ``--scene`` is ``scenes/fixture_any.yaml`` by
default: every non-flat element a possible anchor, as BENCHMARKS.md's figures were
measured (``scenes/default.yaml``: the default cell's fixture, which holds no anchor
of the console).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from scene_option import add_scene_option, scene_path

from asp.recipes import build_recipe
from cpsat import SolveParams, improve_windows, solve, validate
from tmp.bounds import recipe_bound
from tmp.budget import order_conflicts
from tmp.operations import build_operations
from tmp.pipeline import load_design
from tmp.scene import load_scene
from tmp.sequence import greedy_for, in_order, plan_order, polish

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="console")
    ap.add_argument("--tries", default="300,1000,2000")
    ap.add_argument("--cpsat", default="6,30", help="CP-SAT time limits, in seconds")
    ap.add_argument("--windows", default="12,60", help="counts of windows re-solved")
    add_scene_option(ap)
    args = ap.parse_args()
    task, design = load_design(ROOT / "tasks" / f"{args.task}.yaml")
    scene = load_scene(scene_path(args))
    base = build_operations(task, design, scene)
    order = plan_order(task, design, base, conflicts=order_conflicts(60.0))
    if not order.status.has_order:
        print(f"{task.name}: no placement order ({order.status})")
        return
    recipe = build_recipe(design, dict(order.hosts))
    om = build_operations(task, design, scene, recipe, anchors=(order.anchor,))
    ordered = in_order(om, order.order)
    bound = recipe_bound(om)
    t0 = time.perf_counter()
    start = greedy_for(ordered, order.order)
    assert start is not None and not validate(ordered.model, start)
    head = f"{task.name} {recipe.id}, anchor {order.anchor}, {len(ordered.model.operations)} ops"
    print(
        f"{head}: greedy {start.makespan} (bound {bound:.1f}); "
        f"wall {time.perf_counter() - t0:.2f} s",
        flush=True,
    )
    polished = start
    for tries in (int(x) for x in args.tries.split(",")):
        t0 = time.perf_counter()
        polished = polish(ordered, order.order, start, tries, 0, float("inf"))
        wall = time.perf_counter() - t0
        assert not validate(ordered.model, polished)
        print(f"{head}: polish {tries} trials: {polished.makespan}; wall {wall:.1f} s", flush=True)
    for limit in (float(x) for x in args.cpsat.split(",")):
        t0 = time.perf_counter()
        s = solve(ordered.model, SolveParams(effort=limit), hint=start, explain=False)
        wall = time.perf_counter() - t0
        assert not s.status.has_solution or not validate(ordered.model, s)
        print(
            f"{head}: CP-SAT effort {limit:g}: {s.status} {s.makespan}; wall {wall:.1f} s",
            flush=True,
        )
    for count in (int(x) for x in args.windows.split(",")):
        t0 = time.perf_counter()
        found = improve_windows(ordered.model, polished, windows=count)
        wall = time.perf_counter() - t0
        assert not validate(ordered.model, found.schedule)
        print(
            f"{head}: windows from the last polish, {count} at most: {found.schedule.makespan} "
            f"({found.schedule.status}; {found.windows} solved, {found.improved} shorter, "
            f"last width {found.width:.0f} s); wall {wall:.1f} s",
            flush=True,
        )


if __name__ == "__main__":
    main()
