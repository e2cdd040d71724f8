"""What holding the swept zones costs: one recipe on measured times, with and without.

    .venv/bin/python benchmarks/bench_zone_time.py [--task tasks/table.yaml]
        [--recipe ID] [--scene scenes/default.yaml] [--effort default] [--markdown]

A measured robot operation holds every zone its path enters (storage, the object area,
the build spots) for its whole duration (``docs/operations.md``, Zones from paths),
though the arm passes through each in a part of it. This schedules one recipe
(:func:`tmp.best_schedule.schedule_replayed`, the motion-schedule loop included) twice:
as coassembly does, and with each option holding only its operation's own zones (where
it picks and where it puts down), the swept ones dropped from the survey and the
replays. The second is not safe: the difference estimates what holding zones per
segment could win (neither makespan need be optimal). The motion comes from the motion cache (``$COASSEMBLY_CACHE``)
when it has it. See BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from cpsat import SolveParams
from tmp.best_schedule import schedule_replayed
from tmp.effort import effort_from_text
from tmp.pipeline import find_recipe, load_design
from tmp.replay import motion_replay
from tmp.robot_times import RobotTimes, measured
from tmp.scene import load_scene

REPO = Path(__file__).resolve().parents[1]


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default=str(REPO / "tasks" / "table.yaml"))
    ap.add_argument("--recipe", default="r69202cbd99")
    ap.add_argument("--scene", default=str(REPO / "scenes" / "default.yaml"))
    ap.add_argument("--effort", default="default")
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args(argv)
    task, design = load_design(Path(args.task))
    scene = replace(load_scene(Path(args.scene)), robot_times="motion")
    recipe = find_recipe(task, design, args.recipe)
    params = SolveParams(effort=effort_from_text(args.effort).solve_seconds)
    say = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731
    times = measured(task, design, scene, recipe, say)
    assert times is not None
    replay = motion_replay(task, design, scene, recipe)

    def own_only(requests):
        return [
            tuple((None if m is None else replace(m, zones=()), why) for m, why in r)
            for r in replay(requests)
        ]

    rows = []
    for name, t, run in (
        ("swept zones held", times, replay),
        ("own zones only", _own(times), own_only),
    ):
        started = time.perf_counter()
        result = schedule_replayed(task, design, scene, recipe, params, robot_times=t, replay=run)
        wall = time.perf_counter() - started
        assert result is not None
        om, s = result
        human = next(a.name for a in s.agents if a.kind == "human")
        busy = sum(op.end - op.start for op in s.operations if human in op.agents)
        rows.append(
            (
                name,
                f"{s.makespan:.1f} s ({s.status})" if s.makespan is not None else str(s.status),
                f"{s.makespan - busy:.1f} s" if s.makespan is not None else "",
                str(om.rounds),
                f"{wall:.1f} s",
            )
        )
        print(" | ".join(rows[-1]), file=sys.stderr, flush=True)
    head = "| zones | makespan | operator idle | loop rounds | wall |"
    print(head if args.markdown else head.replace("|", " "))
    if args.markdown:
        print("|" + "---|" * 5)
    for r in rows:
        print("| " + " | ".join(r) + " |")
    return 0


def _own(times: RobotTimes) -> RobotTimes:
    """The times with each option holding only its operation's own zones."""
    return replace(
        times,
        results=tuple((op, tuple(replace(m, zones=()) for m in ms)) for op, ms in times.results),
    )


if __name__ == "__main__":
    raise SystemExit(main())
