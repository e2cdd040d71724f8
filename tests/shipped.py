"""The shipped task files and the default scene, loaded once per test run."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from asp.design import Design, derive_designs
from asp.task import Task, load_task
from tmp.scene import Scene, load_scene

ROOT = Path(__file__).resolve().parent.parent
SCENE = load_scene()
ANY = load_scene(ROOT / "scenes" / "fixture_any.yaml")
"""The default cell with a fixture that holds any element as the anchor."""

UNHELD = frozenset({"chair", "console", "tiny/flat"})
"""The shipped tasks of which the default cell's fixture holds no element: no anchor,
so nothing to schedule there (tests/tmp/test_anchoring.py checks the list)."""


def scene_for(name: str) -> Scene:
    """A scene that can build ``tasks/NAME.yaml``: the default one, or ANY for a task
    the default fixture holds none of (for tests of what does not depend on the fixture)."""
    return ANY if name in UNHELD else SCENE


@cache
def load(name: str) -> tuple[Task, Design]:
    """``tasks/NAME.yaml`` and its first design (both frozen, so shared safely)."""
    task = load_task(ROOT / "tasks" / f"{name}.yaml")
    return task, derive_designs(task).designs[0]
