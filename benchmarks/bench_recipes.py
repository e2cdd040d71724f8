"""Time the recipe stage: design derivation and full enumeration (issue: recipes in clingo).

Usage: .venv/bin/python benchmarks/bench_recipes.py [--repeat N]
Prints one line per object: recipes, elements and assemblies per recipe, and the best
of N wall-clock times for deriving the design and enumerating every recipe.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from asp.design import derive_designs
from asp.recipes import enumerate_recipes
from asp.task import load_task

ROOT = Path(__file__).resolve().parent.parent


def bench(name: str, limit: int, repeat: int) -> None:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        task = load_task(ROOT / "tasks" / f"{name}.yaml")
        design = derive_designs(task).designs[0]
        result = enumerate_recipes(task, design, limit=limit)
        best = min(best, time.perf_counter() - t0)
    r = result.recipes[0]
    print(
        f"{name:8s} count {result.count:>15,d}  enumerated {result.enumerated:>6d}  "
        f"elements {len(r.elements):2d}  assemblies {len(r.assemblies):2d}  time {best:7.3f} s"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    for name in ("table", "shelf", "chair"):
        bench(name, 0, args.repeat)
    bench("console", 1000, args.repeat)


if __name__ == "__main__":
    main()
