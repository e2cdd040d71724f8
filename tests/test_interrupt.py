"""Ctrl-C stops a long CP-SAT or clingo search at once (exit 130), in a child process.

CP-SAT's own SIGINT catching is off and its search runs in a thread the main thread
can stop; clingo's solve is waited for in short steps, so the interrupt cancels it.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# A child started from a background job inherits SIGINT ignored, and Python then keeps
# ignoring it; a terminal's Ctrl-C reaches a process with the default handler.
DEFAULT_HANDLER = "import signal; signal.signal(signal.SIGINT, signal.default_int_handler)\n"

CPSAT = """
import random, sys
from cpsat import SolveParams, solve
from cpsat.jobshop import jobshop
rng = random.Random(1)
jobs = [[(m, rng.randint(1, 99)) for m in rng.sample(range(15), 15)] for _ in range(20)]
model = jobshop(jobs)
print("searching", flush=True)
try:
    solve(model, SolveParams(effort=120))
except KeyboardInterrupt:
    sys.exit(130)
sys.exit(0)
"""

# Pigeonhole: 13 pigeons in 12 holes has no model, and clingo takes far longer than
# the test to prove it.
CLINGO = """
import sys
from asp.solver import Program
rules = [
    "pigeon(1..13). hole(1..12).",
    "1 { in(P, H) : hole(H) } 1 :- pigeon(P).",
    ":- in(P, H), in(Q, H), P < Q.",
]
program = Program([], rules)
program.ground()
print("searching", flush=True)
try:
    program.solve()
except KeyboardInterrupt:
    sys.exit(130)
sys.exit(0)
"""


@pytest.mark.parametrize("code", [CPSAT, CLINGO], ids=["cp-sat", "clingo"])
def test_ctrl_c_stops_the_search_within_two_seconds(code: str) -> None:
    with subprocess.Popen(
        [sys.executable, "-c", DEFAULT_HANDLER + code],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    ) as child:
        assert child.stdout is not None
        assert child.stdout.readline().strip() == b"searching"
        time.sleep(1.0)  # into the search
        assert child.poll() is None, "the search ended by itself: the test proves nothing"
        err, elapsed = _ctrl_c(child)
    assert child.returncode == 130, err.decode()
    assert elapsed < 2.0


def _ctrl_c(child: subprocess.Popen) -> tuple[bytes, float]:
    """Send the child SIGINT (what a terminal's Ctrl-C sends); its stderr and the
    seconds until it ended (killed after 10 s)."""
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    try:
        _out, err = child.communicate(timeout=10)
    finally:
        child.kill()
    return err, time.monotonic() - sent


# A user rule that clingo cannot finish with: pigeonhole, 13 pigeons in 12 holes,
# beside the recipe rules, so that the recipe enumeration of `solve` is a long clingo
# stage.
PIGEONHOLE = """% pigeonhole: no model, and a long proof
pigeon(1..13). hole(1..12).
1 { in(P, H) : hole(H) } 1 :- pigeon(P).
:- in(P, H), in(Q, H), P < Q.
"""


def _earlier_set(out: Path) -> dict[str, bytes]:
    """An earlier run's set of files in ``out``, as write_set leaves it."""
    from tmp.io import write_set

    files = {
        "plan_1.png": b"earlier chart",
        "plans.json": b'{"files": ["plan_1.png", "plans.json"]}',
    }
    write_set(out, files, "plans.json")
    return {p.name: p.read_bytes() for p in out.iterdir()}


def _interrupt_cli(args: list[str], ready: bytes, settle: float) -> tuple[int, float, str]:
    """Run ``coassembly ARGS`` in a child, Ctrl-C it ``settle`` seconds after a
    progress line containing ``ready``; its exit status, the seconds it took to stop
    and its stderr."""
    code = DEFAULT_HANDLER + f"import sys\nfrom tmp.cli import main\nsys.exit(main({args!r}))\n"
    with subprocess.Popen(
        [sys.executable, "-c", code], cwd=ROOT, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL
    ) as child:
        assert child.stderr is not None
        seen = b""
        while ready not in seen:
            line = child.stderr.readline()
            assert line, f"the run ended before {ready!r}: {seen.decode()}"
            seen += line
        time.sleep(settle)
        assert child.poll() is None, "the stage ended by itself: the test proves nothing"
        err, elapsed = _ctrl_c(child)
        return child.returncode, elapsed, (seen + err).decode()


@pytest.mark.parametrize(
    ("stage", "extra", "ready"),
    [
        ("cp-sat", [], b"scheduling recipe"),
        ("clingo", ["--rules", "PIGEONHOLE"], b"enumerating the recipes under the rules"),
    ],
)
def test_ctrl_c_into_solve_exits_130_and_keeps_the_earlier_set(
    tmp_path: Path, stage: str, extra: list[str], ready: bytes
) -> None:
    """Ctrl-C into `coassembly solve --out DIR` during a CP-SAT stage (the table's first
    recipe, default effort) and during a clingo stage (the recipe enumeration, with a
    user rule clingo cannot finish): exit 130 within two seconds, a line on stderr,
    and DIR exactly as the earlier run left it."""
    out = tmp_path / "out"
    before = _earlier_set(out)
    rule = tmp_path / "pigeonhole.lp"
    rule.write_text(PIGEONHOLE)
    extra = [str(rule) if a == "PIGEONHOLE" else a for a in extra]
    task = str(ROOT / "tasks" / "table.yaml")
    code, elapsed, err = _interrupt_cli(["solve", task, "--out", str(out), *extra], ready, 1.5)
    assert code == 130, err
    assert elapsed < 2.0 and "interrupted" in err.splitlines()[-1]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
