"""Plan, certify and time every robot operation of a task's default recipe.

    .venv/bin/python benchmarks/bench_motion.py [--task table] [--json] [--samples HZ]

What ``coassembly motion TASK`` runs (:mod:`tmp.motion.survey`), timed: the default
recipe is the first in ``coassembly recipes`` order whose operations model CP-SAT
schedules, and every robot operation of it is planned over every candidate spot. It
prints the table (or with ``--json`` the document, with the wall time) and exits 0 once
it is written, impossible entries included. See BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from asp.errors import AspError
from tmp.errors import MotionError, SceneFileError
from tmp.motion.survey import survey, survey_document, survey_table
from tmp.pipeline import NoDesign, default_recipe, load_design
from tmp.scene import DEFAULT_SCENE, load_scene

REPO = Path(__file__).resolve().parents[1]


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="table", help="a shipped task name or a task file")
    ap.add_argument("--json", action="store_true", help="print one JSON document")
    ap.add_argument("--samples", type=float, default=None, metavar="HZ")
    ap.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = ap.parse_args(argv)
    if args.samples is not None and not args.samples > 0:
        ap.error("--samples must be positive")
    path = args.task if args.task.endswith(".yaml") else str(REPO / "tasks" / f"{args.task}.yaml")
    started = time.perf_counter()

    def progress(msg: str) -> None:
        if not args.quiet:
            print(f"[{time.perf_counter() - started:6.1f} s] {msg}", file=sys.stderr, flush=True)

    try:
        scene = load_scene(DEFAULT_SCENE)
        task, design = load_design(path)
        s = survey(task, design, scene, default_recipe(task, design, scene), progress)
    except (AspError, SceneFileError) as e:  # the input is wrong
        print(f"bench_motion.py: {e}", file=sys.stderr)
        return 2
    except (NoDesign, MotionError) as e:  # well formed, but nothing to plan in this cell
        print(f"bench_motion.py: {e}", file=sys.stderr)
        return 1
    doc = survey_document(s, args.samples)
    doc["wall_seconds"] = round(time.perf_counter() - started, 1)
    if args.json:
        json.dump(doc, sys.stdout, indent=1)
        print()
    else:
        print(survey_table(doc))
        print(f"wall {doc['wall_seconds']} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
