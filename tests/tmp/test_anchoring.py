"""Only the elements the object area's fixture holds are anchors (tmp.anchoring): in the
operations model, the scheduler's sweeps, and the commands that schedule, which exit 1
naming the fixture when it holds none."""

from __future__ import annotations

import doctest
import json
from dataclasses import replace
from pathlib import Path

import jsonschema
import pytest

import tmp.anchoring
from asp.recipes import enumerate_recipes
from tests.shipped import ANY, ROOT, SCENE, UNHELD, load
from tmp import ids
from tmp.anchoring import fixture_anchors, fixture_report
from tmp.best_schedule import anchors
from tmp.cli import main
from tmp.mating import flat_units
from tmp.operations import OperationsError, build_operations
from tmp.ranking import rank
from tmp.scene import load_scene

SHIPPED = ("table", "shelf", "chair", "console", "tiny/flat", "tiny/two_designs")
SCHEMA = json.loads((ROOT / "docs" / "plans.schema.json").read_text())
CHAIR = str(ROOT / "tasks" / "chair.yaml")


def _task(name: str) -> str:
    return str(ROOT / "tasks" / f"{name}.yaml")


def _non_flat(design) -> tuple[str, ...]:
    """Every component not in a flat, in the design's order."""
    flats = flat_units(design)
    return tuple(n for n, _k, _c in design.components if n not in flats)


def test_doctests() -> None:
    assert doctest.testmod(tmp.anchoring).failed == 0


@pytest.mark.parametrize("name", SHIPPED)
def test_the_default_fixture_holds_none_of_exactly_the_unheld(name: str) -> None:
    """tests.shipped.UNHELD is the list of shipped tasks with no anchor in the default
    cell; with ``fixture: any`` every task has every non-flat element."""
    task, design = load(name)
    held = fixture_anchors(task, design, SCENE)
    assert held is not None and (held == ()) == (name in UNHELD)
    assert set(fixture_anchors(task, design, ANY) or ()) == set(_non_flat(design))


def test_the_builder_offers_only_the_fixtures_anchors() -> None:
    """The table's anchor choice is its top P in the default cell, every element with
    ``fixture: any``; the same for one recipe and for the scheduler's sweep over a
    recipe's anchors; the shelf has only its top panel."""
    task, design = load("table")
    recipe = enumerate_recipes(task, design, limit=1).recipes[0]
    assert build_operations(task, design, SCENE).options(ids.ANCHOR) == ("P",)
    assert build_operations(task, design, SCENE, recipe).options(ids.ANCHOR) == ("P",)
    assert anchors(task, design, SCENE, recipe) == ["P"]
    every = ("P", "D_1", "D_2", "D_3", "D_4")
    assert build_operations(task, design, ANY).options(ids.ANCHOR) == every
    assert build_operations(task, design, ANY, recipe).options(ids.ANCHOR) == every
    assert anchors(task, design, ANY, recipe) == [e.id for e in recipe.elements]
    # An explicit choice of anchors is the caller's (one anchor's model, a study).
    only = build_operations(task, design, SCENE, recipe, anchors=("D_3",))
    assert only.options(ids.ANCHOR) == ("D_3",)
    shelf, sdesign = load("shelf")
    assert build_operations(shelf, sdesign, SCENE).options(ids.ANCHOR) == ("P_top",)


def test_with_fixture_any_a_flat_is_still_never_the_anchor() -> None:
    task, design = load("tiny/flat")
    options = build_operations(task, design, ANY).options(ids.ANCHOR)
    assert options == _non_flat(design) and set(flat_units(design)).isdisjoint(options)


def test_the_report_is_computed_once_per_task_design_and_scene() -> None:
    task, design = load("table")
    first = fixture_report(task, design, SCENE)
    assert first is not None and fixture_report(task, design, SCENE) is first
    assert fixture_report(task, design, ANY) is not first


def test_a_task_without_a_layout_is_unrestricted() -> None:
    """Without a layout (or a scene without a workcell section) the fixture cannot be
    judged: every non-flat element may be the anchor, as before."""
    task, design = load("table")
    bare = replace(task, layout=None)
    assert fixture_report(bare, design, SCENE) is None
    assert build_operations(bare, design, SCENE).options(ids.ANCHOR) == _non_flat(design)
    pair, rods = load("tiny/pair")
    assert fixture_anchors(pair, rods, SCENE) is None
    assert build_operations(pair, rods, SCENE).options(ids.ANCHOR) == ("rod_1",)


def test_a_scene_without_a_workcell_is_unrestricted(tmp_path: Path) -> None:
    text = (ROOT / "scenes" / "default.yaml").read_text().split("\nworkcell:")[0]
    path = tmp_path / "bare.yaml"
    path.write_text(text + "\n")
    scene = load_scene(path)
    assert "workcell" not in scene.raw
    task, design = load("chair")
    assert fixture_report(task, design, scene) is None
    assert build_operations(task, design, scene).options(ids.ANCHOR) == _non_flat(design)


def test_the_builder_says_when_the_fixture_holds_nothing() -> None:
    task, design = load("chair")
    with pytest.raises(OperationsError, match=r"fixture \(resting_panel\) holds none"):
        build_operations(task, design, SCENE)


def test_the_ranking_has_no_plan_and_names_the_fixture() -> None:
    task, design = load("console")
    ranking = rank(task, design, SCENE, top=1)
    assert not ranking.plans and ranking.scheduled == 0 and ranking.method == "choose"
    assert "cannot be built in this cell" in ranking.reason
    assert "the object area's fixture (resting_panel) holds none" in ranking.reason


def test_solve_exits_1_naming_the_fixture(capsys: pytest.CaptureFixture[str]) -> None:
    """`coassembly solve` of the chair in the default cell: exit 1, one line naming the
    fixture and why; with --json, plans.json's shape with no plan and that reason."""
    assert main(["solve", CHAIR, "-q"]) == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("chair: no plan: cannot be built")
    assert "fixture (resting_panel) holds none of its elements" in lines[0]
    assert "B: its face is not in the resting plane" in lines[0]
    assert main(["solve", CHAIR, "--json", "-q"]) == 1
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMA)
    assert doc["plans"] == [] and doc["cut"] is False and doc["scheduled"] == 0
    assert "fixture (resting_panel) holds none" in doc["reason"]


def test_solve_with_a_fixture_that_holds_any_element_plans(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The tiny flat has no anchor in the default cell; with fixture_any it has plans,
    each anchored on an element the fixture holds (never a member of a flat)."""
    flat = _task("tiny/flat")
    assert main(["solve", flat, "--effort", "quick", "--top", "1", "-q"]) == 1
    assert "resting_panel" in capsys.readouterr().out
    any_scene = str(ROOT / "scenes" / "fixture_any.yaml")
    args = ["solve", flat, "--scene", any_scene, "--effort", "quick", "--top", "1"]
    assert main([*args, "--json", "-q"]) == 0
    doc = json.loads(capsys.readouterr().out)
    task, design = load("tiny/flat")
    assert doc["plans"] and all(p["anchor"] in _non_flat(design) for p in doc["plans"])


@pytest.mark.parametrize("command", ["schedule", "plans", "graph"])
def test_other_commands_exit_1_naming_the_fixture(
    capsys: pytest.CaptureFixture[str], command: str
) -> None:
    extra = ["--format", "dot"] if command == "graph" else []
    assert main([command, CHAIR, *extra, "-q"]) == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("chair: cannot be built in this cell")
    assert "fixture (resting_panel) holds none" in lines[0]


def test_schedule_json_keeps_its_shape(capsys: pytest.CaptureFixture[str]) -> None:
    """`schedule --json` in a cell that cannot build the task: its usual document,
    infeasible, with the reason naming the fixture; the same keys as a solved one."""
    assert main(["schedule", CHAIR, "--json", "-q"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "infeasible" and doc["makespan"] is None
    assert doc["operations"] == [] and "fixture (resting_panel) holds none" in doc["reason"]
    assert main(["schedule", _task("tiny/two_designs"), "--json", "-q"]) == 0
    assert set(json.loads(capsys.readouterr().out)) == set(doc)


def test_an_anchor_the_fixture_does_not_hold_is_bad_input(
    capsys: pytest.CaptureFixture[str],
) -> None:
    table = _task("table")
    assert main(["plans", table, "--anchor", "D_1", "--limit", "1", "-q"]) == 2
    err = capsys.readouterr().err
    assert "--anchor: D_1 cannot be the anchor in this cell: not a panel" in err
    assert "resting_panel, holds P" in err
    assert main(["plans", table, "--anchor", "P", "--limit", "1", "-q"]) == 0
    assert "anchor P:" in capsys.readouterr().out
