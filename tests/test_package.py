"""The installed distribution holds the three packages and their rule files."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> zipfile.ZipFile:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(out),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
    )
    (path,) = out.glob("coassembly-*.whl")
    return zipfile.ZipFile(path)


def test_wheel_contains_packages_and_rules(wheel: zipfile.ZipFile) -> None:
    names = set(wheel.namelist())
    for pkg in ("asp", "cpsat", "tmp"):
        assert f"{pkg}/__init__.py" in names
    for lp in (ROOT / "asp" / "rules").glob("*.lp"):
        assert f"asp/rules/{lp.name}" in names
    assert "asp/rules/doc.lp" in names


def test_tmp_is_not_ignored_by_git() -> None:
    result = subprocess.run(["git", "check-ignore", "-q", "tmp/cli.py"], cwd=ROOT)
    assert result.returncode == 1, (
        "tmp/ is the task-and-motion planning package; it must be tracked"
    )


def test_console_script_runs() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "tmp.cli", "check", str(ROOT / "tasks" / "table.yaml")],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0
    assert "task table: ok" in result.stdout
