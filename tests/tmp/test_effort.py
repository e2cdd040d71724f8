"""An effort decides every result; the wall-clock --time-limit only cuts, and says so.

Same input, seed and effort: the same plans.json bytes beside a CPU hog as on a quiet
machine, in another --out folder, and with a time limit that does not cut.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tmp.cli import main
from tmp.effort import EFFORTS, effort_from_text
from tmp.errors import EffortError

ROOT = Path(__file__).resolve().parents[2]
TABLE = str(ROOT / "tasks" / "table.yaml")

RUNS = {
    "enumerate": [TABLE, "--effort", "1", "--top", "1", "--max-recipes", "2"],
    "choose": [TABLE, "--effort", "2", "--top", "1", "--method", "choose"],
}
"""Small solves, one per method, each a few seconds."""


def _plans(tmp_path: Path, name: str, args: list[str]) -> bytes:
    out = tmp_path / name
    assert main(["solve", *args, "--out", str(out), "-q"]) == 0
    return (out / "plans.json").read_bytes()


class _Hog:
    """A process per core that spins, for as long as the block runs."""

    def __enter__(self) -> _Hog:
        spin = "while True: pass"
        self.children = [
            subprocess.Popen([sys.executable, "-c", spin]) for _ in range(os.cpu_count() or 2)
        ]
        return self

    def __exit__(self, *_exc: object) -> None:
        for child in self.children:
            child.kill()
            child.wait()


@pytest.mark.parametrize("method", sorted(RUNS))
def test_a_busy_machine_gives_the_same_bytes(tmp_path: Path, method: str) -> None:
    quiet = _plans(tmp_path, "quiet", RUNS[method])
    with _Hog():
        busy = _plans(tmp_path, "busy", RUNS[method])
    assert busy == quiet
    assert json.loads(quiet)["cut"] is False


@pytest.mark.parametrize("method", sorted(RUNS))
def test_a_time_limit_that_does_not_cut_changes_nothing(tmp_path: Path, method: str) -> None:
    plain = _plans(tmp_path, "plain", RUNS[method])
    capped = _plans(tmp_path, "capped", [*RUNS[method], "--time-limit", "600"])
    assert capped == plain


def test_the_time_limit_cuts_the_shelf_and_says_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The shelf with the default effort takes many minutes; --time-limit 2 ends it
    within 12 s (reading the inputs included), with the cut status in the summary and
    in plans.json."""
    out = tmp_path / "out"
    start = time.monotonic()
    code = main(
        ["solve", str(ROOT / "tasks" / "shelf.yaml"), "--time-limit", "2", "--out", str(out)]
    )
    elapsed = time.monotonic() - start
    captured = capsys.readouterr()
    assert elapsed < 12.0, elapsed
    doc = json.loads((out / "plans.json").read_bytes())
    assert doc["cut"] is True and code == (0 if doc["plans"] else 1)
    assert "cut by --time-limit" in captured.out and "--time-limit 2 s cut" in captured.err


def test_the_settings_record_the_effort_not_the_time_limit(tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert main(["solve", *RUNS["enumerate"], "--time-limit", "600", "--out", str(out), "-q"]) == 0
    settings = json.loads((out / "plans.json").read_bytes())["settings"]
    assert settings["effort"] == "1" and settings["solve_seconds"] == 1.0
    assert "time_limit" not in settings


def test_efforts_by_name_and_by_number() -> None:
    assert effort_from_text("quick") is EFFORTS["quick"]
    assert effort_from_text("2.5").solve_seconds == 2.5
    assert EFFORTS["quick"].solve_seconds < EFFORTS["default"].solve_seconds
    assert EFFORTS["default"].solve_seconds < EFFORTS["thorough"].solve_seconds
    for bad in ("fast", "0", "-1", "nan", "inf"):
        with pytest.raises(EffortError, match="quick, default, thorough"):
            effort_from_text(bad)


def test_a_bad_effort_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["solve", TABLE, "--effort", "fast"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--effort" in err and "fast" in err


def test_the_time_limit_cuts_a_clingo_stage_too(tmp_path: Path) -> None:
    """A user rule clingo cannot finish with (pigeonhole) makes the recipe enumeration
    a long clingo stage: --time-limit 2 stops it, and the run says it was cut."""
    from tests.test_interrupt import PIGEONHOLE

    rule = tmp_path / "pigeonhole.lp"
    rule.write_text(PIGEONHOLE)
    out = tmp_path / "out"
    start = time.monotonic()
    code = main(
        ["solve", TABLE, "--rules", str(rule), "--time-limit", "2", "--out", str(out), "-q"]
    )
    assert time.monotonic() - start < 12.0
    doc = json.loads((out / "plans.json").read_bytes())
    assert code == 1 and doc["cut"] is True and "time limit" in doc["reason"]


def test_progress_repeats_the_last_line_while_a_stage_is_silent() -> None:
    import io

    from tmp.progress import Progress

    stream = io.StringIO()
    with Progress(stream=stream, heartbeat=0.1) as progress:
        progress.say("table: scheduling recipe r1")
        time.sleep(0.45)
    lines = stream.getvalue().splitlines()
    assert lines[0].endswith("table: scheduling recipe r1")
    assert len(lines) >= 3 and all("... still: table: scheduling recipe r1" in x for x in lines[1:])
    with Progress(stream=stream, quiet=True, heartbeat=0.1) as quiet:
        quiet.say("nothing")
        time.sleep(0.25)
    assert stream.getvalue().splitlines() == lines
