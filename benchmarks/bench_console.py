"""The console (issue 7): the 60 s solve against 100 random recipes scheduled on their own.

Usage: .venv/bin/python benchmarks/bench_console.py [--task console] [--time-limit 60]
       [--recipes 100] [--per-recipe 20] [--seed 0] [--no-layout]

1. ``tmp.plans.rank(task, top=1, time_limit=60)``, the library call behind
   ``coassembly solve TASK --top 1 --time-limit 60`` (one worker, deterministic), timed
   on the wall clock. With a plan: its makespan, its proven bound and the gap, and the
   plan's own agent loads and longest precedence chain, each checked against the
   bound. Without one: the reason.
2. ``--recipes`` random recipes (each bracket on a component it joins, drawn with
   ``random.Random(seed)``, as ``--sample`` does), each scheduled on its own: the
   recipe's operations model with the anchor free, CP-SAT's portfolio on 2 workers
   with a wall-clock limit of ``--per-recipe`` seconds. Counts feasible, infeasible and
   timeout, and the best makespan; each recipe's placement order is also checked by
   clingo (``tmp.sequence.plan_order``), which decides every recipe, as a cross-check.

``--no-layout`` drops the layout after the design is derived: no insertion
directions, so no mating rules. A what-if, not the task: it shows how the rest of
the pipeline copes with the console's size.
"""

from __future__ import annotations

import argparse
import random
import time
from collections import Counter
from dataclasses import replace
from pathlib import Path

from asp.design import derive_designs
from asp.recipes import build_recipe
from asp.task import load_task
from cpsat import solve, validate
from tmp.operations import build_operations, human_idle_bound
from tmp.outputs import waits_for
from tmp.plans import rank
from tmp.scene import load_scene
from tmp.sequence import plan_order

ROOT = Path(__file__).resolve().parent.parent
ORDER_CHECK = 5.0
"""Seconds for clingo's order check of one random recipe: it proves there is none in
about a second; with an order, it stops at the first good one it has by then."""


def plan_figures(plan) -> tuple[dict[str, float], float]:
    """The plan's own loads (busy seconds per agent) and its longest precedence chain."""
    s = plan.schedule
    loads = {a.name: sum(op.seconds for op in s.operations if a.name in op.agents) for a in s.agents}
    after = waits_for(plan.operations, s)
    finish: dict[str, float] = {}
    # What an operation waits for ends before it starts, so by start time is topological.
    for op in sorted(s.operations, key=lambda o: (o.start, o.end)):
        finish[op.id] = op.seconds + max((finish[b] for b in after[op.id]), default=0.0)
    return loads, max(finish.values(), default=0.0)


def solve_60(task, design, scene, time_limit: float) -> None:
    t0 = time.perf_counter()
    ranking = rank(task, design, scene, top=1, time_limit=time_limit)
    wall = time.perf_counter() - t0
    base = build_operations(task, design, scene)
    print(f"{task.name}: rank(top=1, time_limit={time_limit:g}): {wall:.1f} s wall", flush=True)
    print(
        f"  human-side bound over all recipes (tmp.operations.human_idle_bound): "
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
        f"  plan {plan.recipe.id}, anchor {s.choice('anchor')}: {s.status}, makespan "
        f"{s.makespan:.1f} s, bound {s.lower_bound:.1f} s, gap {100 * (s.gap or 0):.2f} %",
        flush=True,
    )
    for agent, load in loads.items():
        ok = "yes" if s.lower_bound >= load - 1e-9 else "NO"
        print(f"  {agent} busy {load:.1f} s in the plan; bound >= it: {ok}", flush=True)
    ok = "yes" if s.lower_bound >= chain - 1e-9 else "NO"
    print(f"  longest precedence chain in the plan {chain:.1f} s; bound >= it: {ok}", flush=True)


def random_recipes(task, design, scene, n: int, per_recipe: float, seed: int) -> None:
    rng = random.Random(seed)
    counts: Counter[str] = Counter()
    orders: Counter[str] = Counter()
    best = None
    t0 = time.perf_counter()
    for i in range(n):
        hosts = {
            b: rng.choice(sorted({c.component for c in design.joined(b)}))
            for b, _t in design.brackets
        }
        recipe = build_recipe(design, hosts)
        om = build_operations(task, design, scene, recipe)
        order = plan_order(task, design, om, timeout=ORDER_CHECK)
        orders[order.status] += 1
        model = replace(om.model, known_lower_bound=human_idle_bound(om))
        s = solve(
            model,
            time_limit=per_recipe,
            workers=2,
            seed=seed,
            deterministic=False,
            explain=False,
        )
        counts[str(s.status) if not s.status.has_solution else "feasible"] += 1
        if s.status.has_solution:
            assert not validate(model, s)
            best = s.makespan if best is None else min(best, s.makespan)
        # A proof of either kind must agree with the other solver.
        assert not (s.status.has_solution and order.status == "none"), recipe.id
        assert not (str(s.status) == "infeasible" and order.status != "none"), recipe.id
        print(
            f"recipe {i + 1:3d} {recipe.id}: CP-SAT {s.status} ({s.wall_time:.1f} s), "
            f"makespan {s.makespan}; placement order: {order.status}",
            flush=True,
        )
    total = time.perf_counter() - t0
    print(
        f"{n} random recipes, each scheduled on its own (anchor free, CP-SAT portfolio, 2 "
        f"workers, {per_recipe:g} s wall each): feasible {counts['feasible']}, infeasible "
        f"{counts['infeasible']}, timeout {counts['timeout']}; best makespan "
        f"{'none' if best is None else f'{best:.1f} s'}; total {total:.1f} s",
        flush=True,
    )
    print(
        "placement orders (clingo): " + ", ".join(f"{k} {v}" for k, v in sorted(orders.items())),
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="console")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--recipes", type=int, default=100)
    ap.add_argument("--per-recipe", type=float, default=20.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-layout", action="store_true", help="what-if: no mating rules")
    args = ap.parse_args()
    task = load_task(ROOT / "tasks" / f"{args.task}.yaml")
    design = derive_designs(task).designs[0]
    if args.no_layout:
        task = replace(task, layout=None)
    scene = load_scene()
    solve_60(task, design, scene, args.time_limit)
    if args.recipes:
        random_recipes(task, design, scene, args.recipes, args.per_recipe, args.seed)


if __name__ == "__main__":
    main()
