"""Plan, certify and time every robot operation of a task's default recipe.

    .venv/bin/python benchmarks/bench_motion.py [--task table] [--json | --markdown]
        [--samples HZ] [--scene FILE] [--no-cache] [--jobs N] [--count]

What ``coassembly motion TASK`` runs (:mod:`tmp.motion.survey`), timed: the default
recipe (:func:`tmp.pipeline.default_recipe`), every robot operation of it a plan can ask
for, over every candidate spot, with the motion cache unless ``--no-cache``. It prints
the table (``--json``: the document with the wall time; ``--markdown``: BENCHMARKS.md's
table of durations per kind, part and spot beside the nominal constants, and every
impossible instance with its reason) and exits 0 once it is written, impossible entries
included. ``--count`` plans nothing: it prints how many operation instances the default
recipe has, and every recipe together (for a task too large to plan, or one the cell
cannot hold). See BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from asp.errors import AspError
from asp.recipes import enumerate_recipes
from tmp.errors import MotionError, SceneFileError
from tmp.motion.anchors import possible_anchors
from tmp.motion.cache import MotionCache
from tmp.motion.cell import load_workcell
from tmp.motion.survey import (
    instance_count,
    nominal,
    survey,
    survey_document,
    survey_summary,
    survey_table,
    why_not_carried_out,
)
from tmp.pipeline import NoDesign, default_recipe, load_design
from tmp.scene import DEFAULT_SCENE, load_scene

REPO = Path(__file__).resolve().parents[1]


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="table", help="a shipped task name or a task file")
    ap.add_argument("--json", action="store_true", help="print one JSON document")
    ap.add_argument("--markdown", action="store_true", help="BENCHMARKS.md's tables")
    ap.add_argument("--samples", type=float, default=None, metavar="HZ")
    ap.add_argument("--scene", default=str(DEFAULT_SCENE))
    ap.add_argument("--no-cache", action="store_true", help="plan every operation again")
    ap.add_argument("--quiet", action="store_true", help="no progress on stderr")
    ap.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    ap.add_argument("--count", action="store_true", help="count the instances, plan nothing")
    args = ap.parse_args(argv)
    if args.samples is not None and not args.samples > 0:
        ap.error("--samples must be positive")
    path = args.task if args.task.endswith(".yaml") else str(REPO / "tasks" / f"{args.task}.yaml")
    started = time.perf_counter()

    def progress(msg: str) -> None:
        if not args.quiet:
            print(f"[{time.perf_counter() - started:6.1f} s] {msg}", file=sys.stderr, flush=True)

    try:
        scene = load_scene(args.scene)
        task, design = load_design(path)
        anchors = possible_anchors(task, design, load_workcell(scene))
        cache = None if args.no_cache else MotionCache()
        recipe = default_recipe(task, design, scene)
        if args.count:
            return count(task, design, scene, recipe, anchors)
        jobs = args.jobs or os.cpu_count() or 1
        s = survey(task, design, scene, recipe, progress, cache=cache, anchors=anchors, jobs=jobs)
    except (AspError, SceneFileError) as e:  # the input is wrong
        print(f"bench_motion.py: {e}", file=sys.stderr)
        return 2
    except (NoDesign, MotionError) as e:  # well formed, but nothing to plan in this cell
        print(f"bench_motion.py: {e}", file=sys.stderr)
        return 1
    doc = survey_document(s, args.samples)
    doc["wall_seconds"] = round(time.perf_counter() - started, 1)
    doc["anchors"] = list(anchors)
    doc["reason"] = why_not_carried_out(s, anchors)
    if args.markdown:
        print(markdown(doc))
    elif args.json:
        json.dump(doc, sys.stdout, indent=1)
        print()
    else:
        print(survey_table(doc))
        print(f"wall {doc['wall_seconds']} s")
    return 0


def count(task, design, scene, recipe, anchors) -> int:
    """Print the instance counts of the default recipe and of every recipe."""
    every = enumerate_recipes(task, design, limit=0).recipes
    each = [instance_count(task, design, scene, r, anchors) for r in every]
    one = instance_count(task, design, scene, recipe, anchors)
    print(
        f"{task.name}: anchors {', '.join(anchors) or 'none'}; recipe {recipe.id}: {one} "
        f"instances; {len(every)} recipes: {sum(each)} instances in all "
        f"({min(each)}-{max(each)} each)"
    )
    return 0


def markdown(doc: dict) -> str:
    """Durations per (kind, part) and spot beside the nominal constant, then every
    impossible instance with its reason, then the summary."""
    spots = sorted({e["spot"] for e in doc["operations"]})
    rows: dict[tuple[str, str], dict[str, str]] = {}
    for e in doc["operations"]:
        cell = f"{e['duration']:.2f}" if e["status"] == "ok" else "impossible"
        rows.setdefault((e["kind"], e["part"]), {})[e["spot"]] = cell
    head = "| kind | part | nominal | " + " | ".join(spots) + " |"
    lines = [
        f"{doc['task']}, recipe {doc['recipe']}; anchors the fixture holds: "
        f"{', '.join(doc['anchors']) or 'none'}; "
        + (f"not carried out: {doc['reason']}" if doc["reason"] else "carried out"),
        "",
        head,
        "|" + "---|" * (3 + len(spots)),
    ]
    for (kind, part), by in rows.items():
        base = nominal(kind)
        cells = " | ".join(by.get(s, "") for s in spots)
        lines.append(f"| {kind} | {part} | {'' if base is None else f'{base:.1f}'} | {cells} |")
    lines += ["", "Impossible instances:", ""]
    for e in doc["operations"]:
        if e["status"] != "ok":
            lines.append(f"- `{e['id']}` at {e['spot']} (turn {e['turn']}): {e['reason'][:220]}")
    lines += ["", *(f"- {line}" for line in survey_summary(doc))]
    lines.append(f"- wall {doc['wall_seconds']} s")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
