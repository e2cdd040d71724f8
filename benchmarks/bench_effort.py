"""Effort, time limit and Ctrl-C figures for BENCHMARKS.md (the time-limits issue).

Usage: .venv/bin/python benchmarks/bench_effort.py [--parts efforts,cap,interrupt,hog]
       [--efforts quick,default,thorough] [--scene FILE]

Each part runs ``coassembly solve`` as a user would, in a child process, and prints
one line per run:

- ``efforts``: the table at each named effort: the wall time, the best plans' makespans
  and statuses, and whether the ranking is proven.
- ``cap``: the shelf with ``--time-limit`` 2 and 10 (its default effort takes many
  minutes): the wall time of the process (Python's start and imports included), when
  the inputs were read (the first progress line after the design) and the last line
  (the files written), on the command's own clock, whether it was cut and the plans.
- ``interrupt``: Ctrl-C into a console solve at three moments (the placement order,
  the greedy and local searches, CP-SAT): the seconds until it exited, the exit
  status, and whether ``--out`` still holds the earlier set, byte for byte, and no
  other file.
- ``hog``: the table with the choose method, quick, on a quiet machine and beside one
  spinning process per core: whether ``plans.json`` is the same, byte for byte.

Every run is given ``--scene``, ``scenes/fixture_any.yaml`` by default: every non-flat
element a possible anchor, as BENCHMARKS.md's figures were measured
(``scenes/default.yaml``: the default cell's fixture, which holds no anchor of the
console, so in ``interrupt`` its solve exits 1 at once, its no-plan plans.json in ``--out``).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from scene_option import add_scene_option, scene_path

ROOT = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-m", "tmp.cli"]
DEFAULT_HANDLER = "import signal; signal.signal(signal.SIGINT, signal.default_int_handler)\n"


def _solve(args: list[str], scene: Path) -> tuple[float, int, str, bytes]:
    """Run ``coassembly solve ARGS --scene SCENE --out DIR`` into a fresh folder: wall
    seconds, exit status, stderr and the bytes of plans.json."""
    with tempfile.TemporaryDirectory() as out:
        start = time.monotonic()
        done = subprocess.run(
            [*CLI, "solve", *args, "--scene", str(scene), "--out", out],
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
        wall = time.monotonic() - start
        return wall, done.returncode, done.stderr, (Path(out) / "plans.json").read_bytes()


def _plans(doc: dict) -> str:
    return ", ".join(f"{p['makespan']} {p['status']}" for p in doc["plans"]) or "none"


def efforts(names: list[str], scene: Path) -> None:
    for name in names:
        wall, code, _err, plans = _solve(["tasks/table.yaml", "--effort", name, "-q"], scene)
        doc = json.loads(plans)
        print(
            f"table --effort {name}: {wall:.1f} s, exit {code}, plans {_plans(doc)}, "
            f"proven {doc['proven']}",
            flush=True,
        )


def cap(limits: list[float], scene: Path) -> None:
    for limit in limits:
        wall, code, err, plans = _solve(["tasks/shelf.yaml", "--time-limit", f"{limit:g}"], scene)
        doc = json.loads(plans)
        stamps = [float(x[1:].split("s]")[0]) for x in err.splitlines() if x.startswith("[")]
        read, last = (stamps[0], stamps[-1]) if stamps else (0.0, 0.0)
        print(
            f"shelf --time-limit {limit:g}: {wall:.1f} s in all, the inputs read by {read:.1f} s "
            f"and the last line at {last:.1f} s after the command began, "
            f"exit {code}, cut {doc['cut']}, plans {_plans(doc)}; {doc['reason'] or 'ok'}",
            flush=True,
        )


def interrupt(moments: list[float], scene: Path) -> None:
    for moment in moments:
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "out"
            earlier = [*CLI, "solve", "tasks/table.yaml", "--effort", "1", "--top", "1"]
            earlier += ["--scene", str(scene)]  # the same scene as the console's solve
            subprocess.run(
                [*earlier, "--out", str(out), "-q"], cwd=ROOT, check=True, capture_output=True
            )
            before = {p.name: p.read_bytes() for p in out.iterdir()}
            code = DEFAULT_HANDLER + (
                "import sys\nfrom tmp.cli import main\n"
                f"sys.exit(main(['solve', 'tasks/console.yaml', '--top', '1', '--scene', {str(scene)!r}, "
                f"'--out', {str(out)!r}]))\n"
            )
            with subprocess.Popen(
                [sys.executable, "-c", code], cwd=ROOT, stderr=subprocess.PIPE, text=True
            ) as child:
                time.sleep(moment)
                sent = time.monotonic()
                child.send_signal(signal.SIGINT)
                err = child.communicate(timeout=30)[1]
                stopped = time.monotonic() - sent
            stage = [line for line in err.splitlines() if line.startswith("[")]
            after = {p.name: p.read_bytes() for p in out.iterdir()}
        print(
            f"console, Ctrl-C at {moment:g} s ({stage[-1][11:80] if stage else 'start'}...): "
            f"exit {child.returncode} after {stopped:.2f} s, last line "
            f"{err.splitlines()[-1]!r}, earlier set intact {after == before}",
            flush=True,
        )


def hog(scene: Path) -> None:
    args = ["tasks/table.yaml", "--effort", "quick", "--method", "choose", "--top", "2", "-q"]
    outs = []
    for busy in (False, True):
        spinners = []
        if busy:
            spin = [sys.executable, "-c", "while True: pass"]
            spinners = [subprocess.Popen(spin) for _ in range(os.cpu_count() or 2)]
        try:
            wall, _code, _err, plans = _solve(args, scene)
            outs.append((wall, plans))
        finally:
            for s in spinners:
                s.kill()
                s.wait()
    (quiet, a), (busy, b) = outs
    print(
        f"table choose quick: quiet {quiet:.1f} s, beside a CPU hog {busy:.1f} s; "
        f"plans.json the same bytes: {a == b}",
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--parts", default="efforts,cap,interrupt,hog")
    ap.add_argument("--efforts", default="quick,default,thorough")
    add_scene_option(ap)
    args = ap.parse_args()
    parts = args.parts.split(",")
    scene = scene_path(args)
    if "efforts" in parts:
        efforts(args.efforts.split(","), scene)
    if "cap" in parts:
        cap([2.0, 10.0], scene)
    if "interrupt" in parts:
        interrupt([2.0, 12.0, 25.0], scene)
    if "hog" in parts:
        hog(scene)


if __name__ == "__main__":
    main()
