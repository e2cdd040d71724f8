"""Run the coassembly command line with Python's ``time.perf_counter`` frozen.

    .venv/bin/python benchmarks/frozen_clock.py solve tasks/console.yaml --time-limit 10 --top 1 --out DIR

The choose method still ends some stages on the wall clock (a cap behind each stage's
count or deterministic budget). With the clock frozen no such cap is ever reached, so
only the counts and the deterministic budgets decide the result: two builds of the code
can be compared byte for byte on a busy machine. (CP-SAT's own wall-clock backstop is
not Python's clock and stays.) A test hook, not a way to run the planner.
"""

from __future__ import annotations

import sys
import time

time.perf_counter = lambda: 0.0  # before anything reads it

from tmp.cli import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
