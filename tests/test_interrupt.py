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
    solve(model, SolveParams(time_limit=120))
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
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        try:
            _out, err = child.communicate(timeout=10)
        finally:
            child.kill()
        elapsed = time.monotonic() - sent
    assert child.returncode == 130, err.decode()
    assert elapsed < 2.0
