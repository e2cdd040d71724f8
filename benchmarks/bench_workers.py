"""What the worker count does to one hard model (docs/scheduler.md, BENCHMARKS.md).

Usage: .venv/bin/python benchmarks/bench_workers.py [--effort S] [--workers 1,2,4,8]
       [--scene FILE]

The shelf recipe with every T on the top panel and every S90 on the lower panel,
anchored on an upper dowel (its lowest bound), solved by CP-SAT once per worker count,
deterministic (interleaved search), seed 0: status, makespan, bound, the deterministic
units spent against the budget, and the wall time. ``--scene`` is
``scenes/fixture_any.yaml`` by default, as for every scheduling study (BENCHMARKS.md);
the anchor D_up_1 is named here, so the scene's fixture does not choose it.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from scene_option import add_scene_option, scene_path

from asp.recipes import build_recipe
from cpsat import SolveParams, solve, validate
from cpsat.solve import DETERMINISTIC_UNITS_PER_SECOND
from tmp.bounds import with_bound
from tmp.operations import build_operations
from tmp.pipeline import load_design
from tmp.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--effort", type=float, default=150.0)
    ap.add_argument("--workers", default="1,2,4,8")
    add_scene_option(ap)
    args = ap.parse_args()
    task, design = load_design(ROOT / "tasks" / "shelf.yaml")
    hosts = {}
    for b, t in design.brackets:
        joined = sorted({c.component for c in design.joined(b)})
        hosts[b] = "P_top" if t == "T" else "P_low" if t == "S90" else joined[0]
    recipe = build_recipe(design, hosts)
    om = with_bound(
        build_operations(task, design, load_scene(scene_path(args)), recipe, anchors=("D_up_1",))
    )
    budget = DETERMINISTIC_UNITS_PER_SECOND * args.effort
    for w in (int(x) for x in args.workers.split(",")):
        t0 = time.perf_counter()
        s = solve(om.model, SolveParams(effort=args.effort, workers=w, seed=0), explain=False)
        wall = time.perf_counter() - t0
        assert not s.status.has_solution or not validate(om.model, s)
        print(
            f"shelf {recipe.id}, anchor D_up_1, effort {args.effort:g}: workers {w}: "
            f"{s.status} makespan {s.makespan} bound {s.lower_bound} deterministic "
            f"{s.deterministic_time:.2f} of {budget:.2f} units; wall {wall:.1f} s",
            flush=True,
        )


if __name__ == "__main__":
    main()
