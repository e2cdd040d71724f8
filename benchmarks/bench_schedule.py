"""Scheduling figures for BENCHMARKS.md (the scheduler issue).

Usage: .venv/bin/python benchmarks/bench_schedule.py [--effort S] [--skip-table]
       [--workers N] [--nondeterministic] [--console-effort S]
       [--console-workers N] [--objects table,shelf,chair,console] [--scene FILE]

1. Every table recipe scheduled on its own, default settings (deterministic, one
   worker, seed 0): status, makespan, bound, wall time, and the totals.
2. The shelf recipe with every T on the top panel and every S90 on the lower panel.
3. One recipe per object: the concurrent makespan against the sequential lead time
   (the sum of all durations, the seed's measure); the console's recipe scheduled by
   ``tmp.by_order.schedule_by_order`` in ``--console-effort`` seconds (default
   CONSOLE_TIME_LIMIT), with ``--console-workers`` (default 1).

``--objects`` limits parts 2 (the shelf) and 3 to the objects listed. ``--scene`` is
``scenes/fixture_any.yaml`` by default: every non-flat element a possible anchor, as
BENCHMARKS.md's figures were measured (``scenes/default.yaml``: the default cell's fixture).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from bench_console import idle_line
from scene_option import add_scene_option, scene_path

from asp.recipes import build_recipe, enumerate_recipes
from asp.status import OrderStatus
from cpsat import SolveParams
from tmp.by_order import schedule_by_order
from tmp.operations import build_operations
from tmp.pipeline import load_design, schedule_recipe
from tmp.ranked import sequential_time
from tmp.scene import load_scene
from tmp.sequence import plan_order, why_no_order

ROOT = Path(__file__).resolve().parent.parent
CONSOLE_TIME_LIMIT = 60.0


def run(name, recipe, effort, scene_file, workers=1, deterministic=True):
    task, design = load_design(ROOT / "tasks" / f"{name}.yaml")
    t0 = time.perf_counter()
    params = SolveParams(effort=effort, workers=workers, deterministic=deterministic)
    res = schedule_recipe(task, design, recipe, load_scene(scene_file), params)
    wall = time.perf_counter() - t0
    assert not res.violations, res.violations
    return res, wall


def panel_hosted(design):
    """Every bracket on the first panel it joins (the chair's back elbows on the rail),
    else on its dowel: the shelf-like way to build, whose moves can all be made."""
    hosts = {}
    for b, t in design.brackets:
        joined = sorted({c.component for c in design.joined(b)})
        panels = [c for c in joined if design.kind_of(c).startswith("panel")]
        hosts[b] = "R" if t == "CB" else (panels[0] if panels else joined[0])
    return build_recipe(design, hosts)


def shelf_recipe(effort: float, scene_file, opts: dict) -> None:
    """Part 2: the shelf recipe with every T on the top panel, every S90 on the lower."""
    shelf, sdesign = load_design(ROOT / "tasks" / "shelf.yaml")
    hosts = {}
    for b, t in sdesign.brackets:
        joined = {c.component for c in sdesign.joined(b)}
        hosts[b] = "P_top" if t == "T" else "P_low" if t == "S90" else next(iter(joined))
    recipe = build_recipe(sdesign, hosts)
    res, wall = run("shelf", recipe, effort, scene_file, **opts)
    s = res.schedule
    print(
        f"shelf T on P_top, S90 on P_low ({recipe.id}): {s.status} makespan {s.makespan} bound {s.lower_bound:.1f} wall {wall:.1f} s",
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--effort", type=float, default=10.0)
    ap.add_argument("--skip-table", action="store_true")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--nondeterministic", action="store_true", help="CP-SAT's parallel portfolio")
    ap.add_argument(
        "--console-effort",
        type=float,
        default=CONSOLE_TIME_LIMIT,
        help="seconds for the console's recipe, in all (schedule_by_order)",
    )
    ap.add_argument(
        "--console-workers", type=int, default=1, help="workers for the console's recipe"
    )
    ap.add_argument("--objects", default="table,shelf,chair,console")
    add_scene_option(ap)
    args = ap.parse_args()
    objects = args.objects.split(",")
    scene_file = scene_path(args)
    opts = {"workers": args.workers, "deterministic": not args.nondeterministic}
    table, tdesign = load_design(ROOT / "tasks" / "table.yaml")
    if not args.skip_table:
        total, proven = 0.0, 0
        for r in enumerate_recipes(table, tdesign, limit=0).recipes:
            res, wall = run("table", r, args.effort, scene_file, **opts)
            s = res.schedule
            total += wall
            proven += str(s.status) == "optimal"
            print(
                f"table {r.id}: {s.status:8s} makespan {s.makespan:6.1f} bound {s.lower_bound:6.1f} wall {wall:5.1f} s",
                flush=True,
            )
        print(f"table: 16 recipes, {proven} proven optimal, total wall {total:.1f} s", flush=True)
    if "shelf" in objects:
        shelf_recipe(args.effort, scene_file, opts)
    for name in objects:
        task, design = load_design(ROOT / "tasks" / f"{name}.yaml")
        r = (
            panel_hosted(design)
            if name != "table"
            else enumerate_recipes(task, design, limit=1).recipes[0]
        )
        om = build_operations(task, design, load_scene(scene_file), r)
        order = plan_order(task, design, om)
        if order.status is OrderStatus.NONE:
            # No placement order under the mating rules: no schedule, and clingo says why.
            print(
                f"{name}: recipe {r.id}: no placement order: {why_no_order(om, order)[:300]}",
                flush=True,
            )
            continue
        if name == "console":
            # Too large for the search over its 27 anchors: scheduled from clingo's
            # order as the choose method does (tmp.by_order.schedule_by_order),
            # --console-effort seconds in all, with --console-workers.
            t0 = time.perf_counter()
            params = SolveParams(effort=args.console_effort, workers=args.console_workers)
            result = schedule_by_order(task, design, load_scene(scene_file), r, params)
            wall = time.perf_counter() - t0
            assert result is not None
            s = result[1]
            seq = sequential_time(s)
            print(
                f"{name}: recipe {r.id}: {s.status} makespan {s.makespan:.1f} s (bound "
                f"{s.lower_bound:.1f}) vs sequential {seq:.1f} s: {seq / s.makespan:.2f}x; "
                f"wall {wall:.1f} s",
                flush=True,
            )
            print(f"{name}: {idle_line(s, 'operator')}", flush=True)
            continue
        res, wall = run(name, r, args.effort, scene_file, **opts)
        s = res.schedule
        if s.makespan is None:
            print(
                f"{name}: recipe {r.id}: {s.status}; conflict: {'; '.join(map(str, s.conflict))[:300]}",
                flush=True,
            )
            continue
        print(
            f"{name}: recipe {r.id}: {s.status} makespan {s.makespan:.1f} s (bound {s.lower_bound:.1f}) vs sequential "
            f"{res.sequential:.1f} s: {res.sequential / s.makespan:.2f}x; wall {wall:.1f} s",
            flush=True,
        )


if __name__ == "__main__":
    main()
