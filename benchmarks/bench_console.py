"""The console (issue 7): the 60 s solve against 100 random recipes scheduled on their own.

Usage: .venv/bin/python benchmarks/bench_console.py [--task console] [--effort 60]
       [--recipes 100] [--per-recipe 30] [--jobs 1] [--seed 0] [--no-layout] [--scene FILE]

1. ``tmp.ranking.rank(task, design, scene, SolveParams(effort=60), top=1)``, the library call behind
   ``coassembly solve TASK --top 1 --effort 60`` (one worker, deterministic), timed
   on the wall clock. With a plan: its makespan, its proven bound and the gap, and the
   plan's own agent loads and longest precedence chain, each checked against the
   bound, and the idle gaps of its busiest agent. Without one: the reason.
2. ``--recipes`` random recipes that have a placement order (``random_recipes``: the
   cheapest under random host costs; uniform random hosts almost never have one),
   each scheduled on its own by ``tmp.by_order.schedule_by_order`` (clingo's order for
   that recipe, greedy and CP-SAT in it, then the recipe's model with the anchor
   free, hinted) in ``--per-recipe`` seconds on one worker, ``--jobs`` recipes at a
   time (one process each). Reports the best, median and worst makespan.
   ``--effort 0`` skips part 1.
3. ``--uniform`` uniformly random recipes (each bracket on a component it joins, as
   ``--sample`` draws them): how many have a placement order (clingo), and the best
   makespan of those that do, each scheduled as in 2.

``--no-layout`` drops the layout after the design is derived: no insertion
directions, so no mating rules. A what-if, not the task: it shows how the rest of
the pipeline copes with the console's size.

``--scene`` is ``scenes/fixture_any.yaml`` by default: every non-flat element a possible
anchor, as BENCHMARKS.md's figures were measured. The default cell's fixture
(``scenes/default.yaml``) holds no anchor of the console.
"""

from __future__ import annotations

import argparse
import random
import statistics
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

from scene_option import add_scene_option, scene_path

from asp.recipes import build_recipe
from asp.sequence import HostCost, find_order
from asp.status import OrderStatus
from cpsat import SolveParams, validate
from tmp import ids
from tmp.bounds import human_idle_bound
from tmp.by_order import schedule_by_order
from tmp.operations import build_operations
from tmp.outputs import waits_for
from tmp.pipeline import load_design
from tmp.ranked import sequential_time
from tmp.ranking import rank
from tmp.scene import load_scene
from tmp.sequence import mating_of, plan_order

ROOT = Path(__file__).resolve().parent.parent
ORDER_CHECK = 100_000
"""clingo's conflicts for the order check of one random recipe (about 5 s of clingo on
the console): it proves there is none in about a second; with an order, it stops at
the best one it has by then."""


def plan_figures(plan) -> tuple[dict[str, float], float]:
    """The plan's own loads (busy seconds per agent) and its longest precedence chain."""
    s = plan.schedule
    loads = {
        a.name: sum(op.seconds for op in s.operations if a.name in op.agents) for a in s.agents
    }
    after = waits_for(plan.scheduled_in, s)
    finish: dict[str, float] = {}
    # What an operation waits for ends before it starts, so by start time is topological.
    for op in sorted(s.operations, key=lambda o: (o.start, o.end)):
        finish[op.id] = op.seconds + max((finish[b] for b in after[op.id]), default=0.0)
    return loads, max(finish.values(), default=0.0)


def solve_60(task, design, scene, effort: float) -> None:
    t0 = time.perf_counter()
    ranking = rank(task, design, scene, SolveParams(effort=effort), top=1)
    wall = time.perf_counter() - t0
    base = build_operations(task, design, scene)
    print(f"{task.name}: rank(top=1, effort={effort:g}): {wall:.1f} s wall", flush=True)
    print(
        f"  human-side bound over all recipes (tmp.bounds.human_idle_bound): "
        f"{human_idle_bound(base):.1f} s",
        flush=True,
    )
    if not ranking.plans:
        print(f"  no plan: {ranking.reason}", flush=True)
        return
    plan = ranking.plans[0]
    s = plan.schedule
    loads, chain = plan_figures(plan)
    print(
        f"  plan {plan.recipe.id}, anchor {s.choice(ids.ANCHOR)}: {s.status}, makespan "
        f"{s.makespan:.1f} s, bound {s.lower_bound:.1f} s, gap {100 * (s.gap or 0):.2f} %",
        flush=True,
    )
    print(
        f"  sequential lead time (every operation one after another) "
        f"{sequential_time(s):.1f} s: {sequential_time(s) / s.makespan:.2f}x",
        flush=True,
    )
    for agent, load in loads.items():
        ok = "yes" if s.lower_bound >= load - 1e-9 else "NO"
        print(f"  {agent} busy {load:.1f} s in the plan; bound >= it: {ok}", flush=True)
    ok = "yes" if s.lower_bound >= chain - 1e-9 else "NO"
    print(f"  longest precedence chain in the plan {chain:.1f} s; bound >= it: {ok}", flush=True)
    print(f"  {idle_line(s, max(loads, key=loads.__getitem__))}", flush=True)


def idle_line(s, agent: str) -> str:
    """Every idle gap of ``agent`` in schedule ``s``, the last one up to the makespan
    included, in one line: the total, the count, and each gap's length and start."""
    gaps, free = [], 0.0
    for op in sorted((o for o in s.operations if agent in o.agents), key=lambda o: o.start):
        if op.start > free + 1e-9:
            gaps.append((free, op.start - free))
        free = max(free, op.end)
    if s.makespan > free + 1e-9:
        gaps.append((free, s.makespan - free))
    return f"{agent} idle {sum(g for _t, g in gaps):.1f} s in {len(gaps)} gaps: " + ", ".join(
        f"{g:g} s at {t:g}" for t, g in gaps
    )


_WORKER: dict = {}


def _init_worker(task_name: str, no_layout: bool, scene_file: Path) -> None:
    """Load the task once per worker process of ``--jobs``."""
    task, _WORKER["design"] = load_design(ROOT / "tasks" / f"{task_name}.yaml")
    _WORKER["task"] = replace(task, layout=None) if no_layout else task
    _WORKER["scene"] = load_scene(scene_file)


def _schedule_hosts(hosts: tuple, per_recipe: float, seed: int) -> tuple:
    """One random recipe scheduled on its own, in a worker: (recipe id, status,
    makespan, bound), the schedule checked by the validator."""
    task, design, scene = _WORKER["task"], _WORKER["design"], _WORKER["scene"]
    recipe = build_recipe(design, dict(hosts))
    params = SolveParams(effort=per_recipe, seed=seed)
    result = schedule_by_order(task, design, scene, recipe, params)
    if result is None:
        return recipe.id, "no order for the recipe alone", None, None
    own, s = result
    if s.status.has_solution:
        assert not validate(own.model, s)
    return recipe.id, str(s.status), s.makespan, s.lower_bound


def random_recipes(args, task, design, scene) -> None:
    """``--recipes`` random recipes that have a placement order, each scheduled on its
    own in ``--per-recipe`` seconds, ``--jobs`` at a time (one process each, one
    worker each).

    Uniform random hosts almost never give the console a placement order, so each
    recipe is the cheapest one clingo finds (``asp.sequence.find_order``, the whole
    model's mating rules and flat cuts) under random costs per (bracket, host), drawn
    with ``random.Random(seed)``; repeats are skipped. The recipes are drawn first, in
    this process, so ``--jobs`` does not change which.
    """
    n, per_recipe, seed = args.recipes, args.per_recipe, args.seed
    rng = random.Random(seed)
    base = build_operations(task, design, scene)
    anchors = base.options(ids.ANCHOR)
    counts: Counter[str] = Counter()
    seen: list[tuple] = []
    t0 = time.perf_counter()
    draws = 0
    while len(seen) < n and draws < 10 * n:
        draws += 1
        costs = []
        for b, hs in base.candidates:
            for h in hs:
                c = rng.randrange(1000)
                costs.append(HostCost(b, h, c, c))
        order = find_order(
            task,
            design,
            mating_of(base),
            costs,
            candidates=dict(base.candidates),
            anchors=anchors,
            cuts=[c.hosts for c in base.cuts],
            conflicts=ORDER_CHECK,
            units=dict(base.units),
        )
        if not order.status.has_order or order.hosts in seen:
            counts["repeat or no order"] += not order.status.has_order
            continue
        seen.append(order.hosts)
    makespans = []
    with ProcessPoolExecutor(
        args.jobs, initializer=_init_worker, initargs=(args.task, args.no_layout, scene_path(args))
    ) as pool:
        jobs = [pool.submit(_schedule_hosts, hosts, per_recipe, seed) for hosts in seen]
        for k, job in enumerate(jobs, 1):
            rid, status, makespan, bound = job.result()
            counts["scheduled" if makespan is not None else status] += 1
            if makespan is not None:
                makespans.append(makespan)
            best = min(makespans, default=None)
            print(
                f"recipe {k:3d} {rid}: {status}, makespan {makespan}, bound {bound}; "
                f"best so far {best}",
                flush=True,
            )
    total = time.perf_counter() - t0
    spread = (
        f"best makespan {min(makespans):.1f} s, median {statistics.median(makespans):.2f} s, "
        f"worst {max(makespans):.1f} s"
        if makespans
        else "no makespan"
    )
    print(
        f"{len(seen)} random recipes with a placement order ({draws} draws), each "
        f"scheduled on its own (tmp.by_order.schedule_by_order, {per_recipe:g} s each, one "
        f"worker, {args.jobs} at a time): "
        + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        + f"; {spread}; total {total:.1f} s",
        flush=True,
    )


def uniform_recipes(task, design, scene, n: int, per_recipe: float, seed: int) -> None:
    """``n`` uniformly random recipes (each bracket on a component it joins), each
    scheduled on its own when clingo finds a placement order for it."""
    rng = random.Random(seed)
    counts: Counter[str] = Counter()
    best = None
    t0 = time.perf_counter()
    for _ in range(n):
        hosts = {
            b: rng.choice(sorted({c.component for c in design.joined(b)}))
            for b, _t in design.brackets
        }
        recipe = build_recipe(design, hosts)
        own = build_operations(task, design, scene, recipe)
        order = plan_order(task, design, own, conflicts=ORDER_CHECK)
        counts[f"placement order {order.status}"] += 1
        if order.status is OrderStatus.NONE:
            continue
        params = SolveParams(effort=per_recipe, seed=seed)
        result = schedule_by_order(task, design, scene, recipe, params)
        if result is not None and result[1].status.has_solution:
            assert not validate(result[0].model, result[1])
            best = result[1].makespan if best is None else min(best, result[1].makespan)
    print(
        f"{n} uniformly random recipes: "
        + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        + f"; best makespan {'none' if best is None else f'{best:.1f} s'}; "
        f"{time.perf_counter() - t0:.1f} s",
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="console")
    ap.add_argument("--effort", type=float, default=60.0)
    ap.add_argument("--recipes", type=int, default=100)
    ap.add_argument("--per-recipe", type=float, default=30.0)
    ap.add_argument(
        "--jobs", type=int, default=1, help="random recipes scheduled at a time, one process each"
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-layout", action="store_true", help="what-if: no mating rules")
    ap.add_argument("--uniform", type=int, default=100, help="uniformly random recipes")
    add_scene_option(ap)
    args = ap.parse_args()
    if args.jobs < 1:
        ap.error(f"--jobs must be at least 1, not {args.jobs}")
    task, design = load_design(ROOT / "tasks" / f"{args.task}.yaml")
    if args.no_layout:
        task = replace(task, layout=None)
    scene = load_scene(scene_path(args))
    if args.effort > 0:
        solve_60(task, design, scene, args.effort)
    if args.uniform:
        uniform_recipes(task, design, scene, args.uniform, args.per_recipe, args.seed)
    if args.recipes:
        random_recipes(args, task, design, scene)


if __name__ == "__main__":
    main()
