"""Time the strategy stage: automorphisms, Burnside counts, and --distinct enumeration.

Usage: .venv/bin/python benchmarks/bench_strategies.py [--repeat N]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from asp.design import derive_designs
from asp.recipes import enumerate_recipes
from asp.strategies import automorphisms, count_strategies
from asp.task import load_task

ROOT = Path(__file__).resolve().parent.parent


def best_of(repeat: int, fn):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    for name in ("table", "shelf", "chair", "console"):
        task = load_task(ROOT / "tasks" / f"{name}.yaml")

        def counts(task=task):
            design = derive_designs(task).designs[0]
            group = automorphisms(design)
            return len(group), count_strategies(design, group)

        t_count, (order, strategies) = best_of(args.repeat, counts)
        line = f"{name:8s} automorphisms {order:3d}  strategies {strategies:>14,d}  counted in {t_count:6.3f} s"
        if name != "console":
            design = derive_designs(task).designs[0]
            t_dist, res = best_of(
                args.repeat,
                lambda task=task, design=design: enumerate_recipes(
                    task, design, limit=0, distinct=True
                ),
            )
            line += f"  --distinct enumerates {res.enumerated} in {t_dist:6.3f} s"
        print(line)


if __name__ == "__main__":
    main()
