"""Ranking figures for BENCHMARKS.md (the best-plans issue): the best 3 strategies.

Usage: .venv/bin/python benchmarks/bench_ranking.py [--effort S] [--workers N]
       [--nondeterministic] [--objects table,shelf,chair] [--top K] [--max-recipes N]
       [--scene FILE]

For each object, ``tmp.ranking.rank`` (what ``coassembly solve`` runs): the best-first
branch and bound over the recipes. Prints each plan (recipe, strategy, makespan,
bound, status), whether the ranking is proven, how many recipes were scheduled,
pruned by their bounds or skipped as mirror images, the spread, and the wall time.
``--scene`` is ``scenes/fixture_any.yaml`` by default: every non-flat element a possible
anchor, as BENCHMARKS.md's figures were measured (``scenes/default.yaml``: the default
cell's fixture, which holds no anchor of the chair).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from scene_option import add_scene_option, scene_path

from cpsat import SolveParams, validate
from tmp.pipeline import load_design
from tmp.ranking import rank
from tmp.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--effort", type=float, default=30.0)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--nondeterministic", action="store_true")
    ap.add_argument("--objects", default="table,shelf,chair")
    ap.add_argument("--top", type=int, default=3)
    ap.add_argument("--max-recipes", type=int, default=None, help="as coassembly solve's")
    add_scene_option(ap)
    args = ap.parse_args()
    scene = load_scene(scene_path(args))
    for name in args.objects.split(","):
        task, design = load_design(ROOT / "tasks" / f"{name}.yaml")
        t0 = time.perf_counter()
        ranking = rank(
            task,
            design,
            scene,
            SolveParams(
                effort=args.effort,
                workers=args.workers,
                deterministic=not args.nondeterministic,
            ),
            top=args.top,
            limit=args.max_recipes,
            progress=lambda m, t0=t0: print(
                f"  [{time.perf_counter() - t0:7.1f} s] {m}", file=sys.stderr
            ),
        )
        wall = time.perf_counter() - t0
        for plan in ranking.plans:
            assert not validate(plan.scheduled_in.model, plan.schedule)
            s = plan.schedule
            print(
                f"{name} plan {plan.rank}: recipe {plan.recipe.id} strategy {plan.strategy}: "
                f"{s.status} makespan {s.makespan:.1f} bound {s.lower_bound:.1f}",
                flush=True,
            )
        spread = (
            f"{ranking.spread[0]:.1f} to {ranking.spread[1]:.1f} s {ranking.spread_note}"
            if ranking.spread
            else "none"
        )
        print(
            f"{name}: {ranking.recipes} recipes, {ranking.strategies} strategies; ranking "
            f"{'proven' if ranking.proven else f'not proven ({len(ranking.unproven)} recipes could still rank)'}; "
            f"{ranking.scheduled} scheduled, {ranking.pruned} pruned by bound, "
            f"{ranking.mirrors} mirror images, {ranking.unscheduled} left at the limit; "
            f"spread {spread}; wall {wall:.1f} s",
            flush=True,
        )


if __name__ == "__main__":
    main()
