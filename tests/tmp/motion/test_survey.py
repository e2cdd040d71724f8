"""``coassembly motion``: every robot operation of a recipe, and whether the recipe can
be carried out in the cell (tmp.motion.survey)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tmp.cli import main
from tmp.motion.cell import load_workcell
from tmp.motion.kinematics import fk
from tmp.motion.results import MotionKey, MotionResult, MotionStatus
from tmp.motion.survey import (
    Survey,
    instance_count,
    move_context,
    survey,
    survey_document,
    why_not_carried_out,
)
from tmp.motion.urdf import RG2, flange_from_tool
from tmp.pipeline import default_recipe, load_design, load_scene_or_default

ROOT = Path(__file__).resolve().parents[3]
SPOTS = ("spot_1", "spot_2")


def _result(kind: str, part: str, spot: str, ok: bool) -> MotionResult:
    status = MotionStatus.OK if ok else MotionStatus.IMPOSSIBLE
    return MotionResult(MotionKey(kind, part, None, spot), status, "" if ok else "out of reach")


def _survey(broken: set[tuple[str, str, str]]) -> Survey:
    """A table-like survey of two elements: the top P hosting T1, the leg D_1 hosting
    F1, each operation ok unless ``broken`` names it (kind, part, spot)."""
    hosted = (("P", ("T1",)), ("D_1", ("F1",)))
    entries = []
    for body, brackets in hosted:
        for spot in (*SPOTS, "object"):
            kinds = ("transfer",) if spot == "object" else ("transfer", "move", "retreat")
            for kind in kinds:
                entries.append((kind, _result(kind, body, spot, (kind, body, spot) not in broken)))
            for b in brackets:
                entries.append(
                    ("transfer", _result("transfer", b, spot, ("transfer", b, spot) not in broken))
                )
    base = tuple(tuple(row) for row in np.eye(4))
    return Survey("t", "r", tuple(entries), load_workcell(), base, hosted, SPOTS, True)


def test_a_recipe_with_every_operation_possible_is_carried_out() -> None:
    assert why_not_carried_out(_survey(set())) == ""
    assert why_not_carried_out(_survey(set()), ("P",)) == ""


def test_one_spot_that_works_is_enough() -> None:
    broken = {("move", "D_1", "spot_1"), ("transfer", "F1", "spot_1")}
    assert why_not_carried_out(_survey(broken), ("P",)) == ""


def test_the_pieces_must_work_at_one_spot() -> None:
    broken = {("move", "D_1", "spot_1"), ("transfer", "F1", "spot_2")}
    assert "D_1: no spot" in why_not_carried_out(_survey(broken), ("P",))


def test_an_element_with_no_spot_that_works_blocks_the_recipe() -> None:
    broken = {("move", "D_1", "spot_1"), ("retreat", "D_1", "spot_2")}
    why = why_not_carried_out(_survey(broken), ("P",))
    assert why.startswith("anchor P: D_1: no spot") and "retreat" in why
    # With D_1 as the anchor it is never moved, and P moves from either spot.
    assert why_not_carried_out(_survey(broken)) == ""


def test_the_anchor_must_reach_the_pedestal_and_the_fixture_must_hold_one() -> None:
    why = why_not_carried_out(_survey({("transfer", "P", "object")}), ("P",))
    assert why == "anchor P: its transfer onto the pedestal is impossible"
    why = why_not_carried_out(_survey({("transfer", "T1", "object")}), ("P",))
    assert "bracket's transfer to the object's bay" in why
    assert why_not_carried_out(_survey(set()), ()) == "no element may be the anchor in this cell"


def test_check_lists_the_anchors_the_fixture_holds(capsys: pytest.CaptureFixture[str]) -> None:
    tasks = [str(ROOT / "tasks" / f"{n}.yaml") for n in ("table", "console")]
    assert main(["check", *tasks, "-q"]) == 0
    out = capsys.readouterr().out
    assert "anchors      P (the object area's fixture holds: resting_panel)" in out
    assert "anchors      none (the object area's fixture holds: resting_panel)" in out


@pytest.mark.slow
def test_motion_of_the_table_within_its_limits(capsys: pytest.CaptureFixture[str]) -> None:
    """`coassembly motion tasks/table.yaml --json --samples 100`: every ok trajectory,
    re-sampled here, stays within the joint velocity and acceleration limits (finite
    differences of the samples: averages, so never above the true peak) and, inside the
    collaborative region, the tool point within the TCP speed cap (forward kinematics of
    the samples, independent of the timing's own check)."""
    code = main(["motion", str(ROOT / "tasks" / "table.yaml"), "--json", "--samples", "100", "-q"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["carried_out"] is True  # BENCHMARKS.md: the table is built
    vmax = np.asarray(doc["limits"]["velocity"])
    amax = np.asarray(doc["limits"]["acceleration"])
    ok = [e for e in doc["operations"] if e["status"] == "ok"]
    assert ok and doc["anchors"]["anchors"] == ["P"]
    base, tool = np.asarray(doc["world_from_base"]), flange_from_tool(RG2)
    lo = np.asarray(doc["collaborative_region"]["min"])
    hi = np.asarray(doc["collaborative_region"]["max"])
    cap, capped = doc["collaborative_tcp_speed"], 0
    for e in ok:
        t = np.asarray(e["trajectory"]["t"])
        q = np.asarray(e["trajectory"]["q"])
        assert np.all(np.diff(t) > 0)
        v = np.diff(q, axis=0) / np.diff(t)[:, None]
        assert np.all(np.abs(v) <= vmax * (1 + 1e-4)), e["id"]
        mid = (t[1:] + t[:-1]) / 2
        a = np.diff(v, axis=0) / np.diff(mid)[:, None]
        assert np.all(np.abs(a) <= amax * (1 + 1e-3)), e["id"]
        # The tool point's speed between two samples both inside the collaborative
        # region (a chord: never faster than the true speed) keeps to the cap.
        tcp = np.array([(base @ fk(row) @ tool)[:3, 3] for row in q])
        inside = np.all((tcp >= lo) & (tcp <= hi), axis=1)
        both = inside[1:] & inside[:-1]
        speed = np.linalg.norm(np.diff(tcp, axis=0), axis=1) / np.diff(t)
        assert np.all(speed[both] <= cap * (1 + 1e-3)), e["id"]
        capped += int(both.sum())
    assert capped > 0  # some samples are in the collaborative region


@pytest.mark.parametrize(("name", "why"), [("console", "P_top_mid"), ("chair", "B: ")])
def test_motion_of_a_task_no_fixture_holds_says_so_at_once(
    capsys: pytest.CaptureFixture[str], name: str, why: str
) -> None:
    """The chair rests upside down on its back rail and the console's top is a flat: the
    default cell's fixture holds neither, so nothing is planned: exit 1, the reason."""
    assert main(["motion", str(ROOT / "tasks" / f"{name}.yaml"), "--json", "-q"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["carried_out"] is False and doc["anchors"]["anchors"] == []
    assert "cannot be built in this cell" in doc["reason"]
    rejected = {r["component"]: r["reason"] for r in doc["anchors"]["rejected"]}
    assert why.rstrip(": ") in rejected


def test_the_fixture_any_scene_holds_every_element(capsys: pytest.CaptureFixture[str]) -> None:
    scene = str(ROOT / "scenes" / "fixture_any.yaml")
    assert main(["check", str(ROOT / "tasks" / "chair.yaml"), "--scene", scene, "-q"]) == 0
    assert "anchors      B, L_BL, L_BR, L_FL, L_FR, R, S, U_L, U_R" in capsys.readouterr().out


def test_a_cell_whose_storage_cannot_hold_the_parts_says_so(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """With a fixture that holds any element, the console still cannot be built here:
    its 64 parts do not fit the storage area (exit 1, the field to change)."""
    scene = str(ROOT / "scenes" / "fixture_any.yaml")
    task = str(ROOT / "tasks" / "console.yaml")
    assert main(["motion", task, "--scene", scene, "-q"]) == 1
    out = capsys.readouterr().out
    assert "cannot be built in this cell: workcell.storage.area.size" in out


def test_a_bad_fixture_is_one_line_before_any_summary(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (ROOT / "scenes" / "default.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("fixture: resting_panel", "fixture: floating", 1))
    assert main(["check", str(ROOT / "tasks" / "table.yaml"), "--scene", str(bad), "-q"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.strip().splitlines() == [
        f"error: {bad}: workcell.object_area.fixture: expected resting_panel or any, "
        "found 'floating'"
    ]


def test_samples_are_per_second(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["motion", str(ROOT / "tasks" / "table.yaml"), "--samples", "0", "-q"]) == 2
    assert "--samples: expected a positive number of samples per second" in capsys.readouterr().err


# -- what the survey plans, and in which context ----------------------------------------


def test_a_move_joins_the_fewest_elements_and_the_anchor_is_always_there() -> None:
    """With one possible anchor, a move's context is the chain from the anchor to a
    neighbour of the element (the shelf's lower dowel joins the upper one on the top);
    with any anchor possible, the element's first neighbour."""
    n = {
        "P_top": ["D_up"],
        "D_up": ["P_low", "P_top", "D_low"],
        "P_low": ["D_up", "D_low"],
        "D_low": ["P_low", "D_up"],
    }
    assert move_context(n, "D_up", ("P_top",)) == ("P_top",)
    assert move_context(n, "D_low", ("P_top",)) == ("P_top", "D_up")
    assert move_context(n, "P_low", ("P_top",)) == ("P_top", "D_up")
    assert move_context(n, "D_up", None) == ("P_low",)
    assert move_context(n, "D_up", ("P_top", "P_low")) == ("P_low",)


def test_the_instances_of_the_tables_default_recipe_are_counted_without_planning() -> None:
    """The table's default recipe, P the only anchor (never moved): P onto the pedestal
    and T1 into the object's bay (2); each of the 4 legs, at 3 spots, transferred,
    moved and retreated (36); its brackets, 3 T and 4 F, into a bay at 3 spots (21)."""
    task, design = load_design(ROOT / "tasks" / "table.yaml")
    scene = load_scene_or_default(None)
    recipe = default_recipe(task, design, scene)
    assert instance_count(task, design, scene, recipe, ("P",)) == 2 + 36 + 21
    # Any anchor: every element also onto the pedestal, every bracket into its bay there,
    # and P at the spots too (its transfer, move and retreat, T1 at 3 spots).
    assert instance_count(task, design, scene, recipe, None) == 59 + 4 + 7 + 9 + 3


def test_the_jobs_option_is_a_positive_count(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["motion", str(ROOT / "tasks" / "table.yaml"), "--jobs", "0", "-q"]) == 2
    assert "--jobs: expected a whole number >= 1" in capsys.readouterr().err


@pytest.mark.slow
def test_worker_processes_plan_the_same_operations(tmp_path: Path) -> None:
    """The table's survey in a cell of one spot, in this process and in two workers:
    the same operations, statuses, durations and paths (compute times aside)."""
    text = (ROOT / "scenes" / "default.yaml").read_text()
    lines = [
        ln for ln in text.splitlines() if "name: spot_1" not in ln and "name: spot_3" not in ln
    ]
    path = tmp_path / "one_spot.yaml"
    path.write_text("\n".join(lines) + "\n")
    scene = load_scene_or_default(path)
    task, design = load_design(ROOT / "tasks" / "table.yaml")
    recipe = default_recipe(task, design, scene)
    docs = []
    for jobs in (1, 2):
        doc = survey_document(survey(task, design, scene, recipe, anchors=("P",), jobs=jobs), 50)
        for e in doc["operations"]:
            e.pop("compute")
        docs.append(doc)
    assert len(docs[0]["operations"]) == instance_count(task, design, scene, recipe, ("P",))
    assert docs[0] == docs[1]


def test_a_replayed_object_bay_transfer_has_the_other_elements_standing() -> None:
    """The loop's replay of a bracket's transfer into the object's bay
    (Cell.bay_scene with ``standing``): the other elements stand assembled; the host
    and its other brackets stay as the survey has them, the bracket carried not placed."""
    from tmp.motion.layout import object_geometry
    from tmp.motion.requests import Cell
    from tmp.motion.sim import Simulation

    scene = load_scene_or_default(None)
    task, design = load_design(ROOT / "tasks" / "table.yaml")
    from asp.recipes import build_recipe

    hosts = {f"T{k}": "P" for k in range(1, 5)} | {f"F{k}": f"D_{k}" for k in range(1, 5)}
    recipe = build_recipe(design, hosts)  # the top hosts every T
    with Simulation(load_workcell(scene)) as sim:
        world = Cell(sim, object_geometry(task, design), recipe)
        unit = world.units["P"]
        bracket, other = unit.brackets[0], unit.brackets[1]
        alone, place = world.bay_scene(bracket, "object")
        leg = next(b for b in world.units if b != "P")
        replayed, place2 = world.bay_scene(bracket, "object", 0, ("P", leg))
        assert bracket not in alone and bracket not in replayed
        assert np.allclose(place, place2)
        assert np.allclose(replayed[other], alone[other])  # still in its bay place
        assert set(alone) < set(replayed)
        assert set(world.units[leg].components) <= set(replayed) - set(alone)
