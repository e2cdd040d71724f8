"""Time the CP-SAT scheduler on classic job shops with proven optima (issue: scheduling).

Usage: .venv/bin/python benchmarks/bench_cpsat.py [--effort S] [--workers N] [--repeat N]
Prints one line per instance: the known optimum, the status, makespan and lower bound
found, and the best of N wall-clock times with the deterministic time spent. Compare
with ../shared/reference/anchors.md §0.1 (ft06 in 0.009 s, la01 in 0.031 s on 2 cores).
"""

from __future__ import annotations

import argparse
import time

from cpsat import SolveParams, solve
from cpsat.jobshop import FT06_OPTIMUM, LA01_OPTIMUM, ft06, la01

INSTANCES = {"ft06": (ft06, FT06_OPTIMUM), "la01": (la01, LA01_OPTIMUM)}


def bench(name: str, effort: float, workers: int, repeat: int) -> None:
    build, optimum = INSTANCES[name]
    model = build()
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        schedule = solve(model, SolveParams(effort=effort, workers=workers))
        best = min(best, time.perf_counter() - t0)
    print(
        f"{name:6s} optimum {optimum:5d}  {schedule.status!s:10s} makespan {schedule.makespan:7g}"
        f"  bound {schedule.lower_bound:7g}  time {best:7.3f} s"
        f"  deterministic {schedule.deterministic_time:7.4f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--effort", type=float, default=10.0)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    for name in INSTANCES:
        bench(name, args.effort, args.workers, args.repeat)


if __name__ == "__main__":
    main()
