"""The shipped task files and the default scene, loaded once per test run."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from asp.design import Design, derive_designs
from asp.task import Task, load_task
from tmp.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent
SCENE = load_scene()


@cache
def load(name: str) -> tuple[Task, Design]:
    """``tasks/NAME.yaml`` and its first design (both frozen, so shared safely)."""
    task = load_task(ROOT / "tasks" / f"{name}.yaml")
    return task, derive_designs(task).designs[0]
