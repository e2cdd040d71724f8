"""The task file: shipped tasks load, round-trip, and bad input exits 2 with a clear line."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from asp.errors import TaskFileError
from asp.task import load_task, parse_task, to_document
from tmp.cli import main

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / "tasks").glob("*.yaml")) + sorted((ROOT / "tasks" / "tiny").glob("*.yaml"))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_task_loads_and_round_trips(path: Path) -> None:
    task = load_task(path)
    again = parse_task(
        yaml.safe_load(yaml.safe_dump(to_document(task), sort_keys=False)), task.path
    )
    assert again == task


@pytest.mark.parametrize(
    ("name", "needs"),
    [
        ("table", {"dowel_6in": 4, "panel_6x8": 1, "T": 4, "F": 4, "screw_1_2": 8, "screw_1_4": 8}),
        (
            "shelf",
            {
                "dowel_6in": 8,
                "panel_6x8": 2,
                "T": 4,
                "S90": 4,
                "F": 4,
                "screw_1_2": 16,
                "screw_1_4": 16,
            },
        ),
        (
            "chair",
            {
                "dowel_6in": 6,
                "dowel_6_75in": 1,
                "panel_6x8": 1,
                "panel_6_75x2_5": 1,
                "T": 2,
                "F": 4,
                "CL": 1,
                "CR": 1,
                "CB": 2,
                "screw_1_2": 14,
                "screw_1_4": 12,
            },
        ),
        (
            "console",
            {
                "dowel_6in": 24,
                "panel_6x8": 6,
                "panel_6x16": 2,
                "T": 4,
                "T180": 4,
                "F": 8,
                "S90": 12,
                "S180": 4,
                "screw_1_2": 44,
                "screw_1_4": 48,
            },
        ),
    ],
)
def test_needs_reconcile_with_the_model_set(name: str, needs: dict[str, int]) -> None:
    """hrc_model_set.md §2.1: the site's counts, except T180's missing dowel screw."""
    task = load_task(ROOT / "tasks" / f"{name}.yaml")
    assert task.needs() == needs


def test_console_spare_screws_are_a_warning() -> None:
    task = load_task(ROOT / "tasks" / "console.yaml")
    assert any("screw_1_2: 4 surplus" in w for w in task.warnings)


def test_frames_and_attach_points() -> None:
    task = load_task(ROOT / "tasks" / "table.yaml")
    dowel = task.component("dowel_6in")
    top = dowel.attach_point("top")
    bottom = dowel.attach_point("bottom")
    assert top is not None and bottom is not None
    assert top.position == pytest.approx((0, 0, 0.0762)) and top.insertion == (0, 0, 1)
    assert bottom.position == pytest.approx((0, 0, -0.0762)) and bottom.insertion == (0, 0, -1)
    panel = task.component("panel_6x8")
    ne = panel.attach_point("corner_ne")
    assert ne is not None
    assert ne.position == pytest.approx((0.1016, 0.0762, 0))
    assert math.hypot(*ne.insertion) == pytest.approx(1)
    assert ne.insertion[0] > 0 and ne.insertion[1] > 0
    assert {a.name for a in panel.attach_points} == {
        "corner_ne",
        "corner_nw",
        "corner_sw",
        "corner_se",
    }


def test_a_slot_may_admit_several_insertions() -> None:
    """A straight edge slot takes a panel across its mouth or along its axis: the
    console lists both, normalised, the first the main one."""
    task = load_task(ROOT / "tasks" / "console.yaml")
    span = next(c for c in task.configurations if c.name == "span_bottom")
    nw = next(a for a in span.attach if a.attach_point == "corner_nw")
    assert nw.insertions == ((0.0, 1.0, 0.0), (-1.0, 0.0, 0.0)) and nw.insertion == (0, 1, 0)
    table = load_task(ROOT / "tasks" / "table.yaml")
    assert all(len(a.insertions) == 1 for c in table.configurations for a in c.attach)


def _table_doc() -> dict:
    return yaml.safe_load((ROOT / "tasks" / "table.yaml").read_text())


def _mutate(path: str, value: object) -> dict:
    doc = _table_doc()
    node = doc
    keys = path.split(".")
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if value is _DELETE:
        del node[last]
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return doc


_DELETE = object()

BAD = [
    (
        "wrong-type-count",
        _mutate("bill_of_materials.T", "four"),
        "bill_of_materials.T",
        "whole number",
    ),
    ("negative-count", _mutate("bill_of_materials.F", -1), "bill_of_materials.F", "negative"),
    ("shortage", _mutate("bill_of_materials.T", 3), "bill_of_materials.T", "shortage"),
    ("missing-field", _mutate("components", _DELETE), "components", "missing required field"),
    (
        "unknown-bracket",
        _mutate("configurations.0.attach.corner_ne.bracket", "T90"),
        "configurations[0].attach.corner_ne.bracket",
        "unknown bracket",
    ),
    (
        "unknown-kind",
        _mutate("configurations.1.component", "dowel_7in"),
        "configurations[1].component",
        "unknown component",
    ),
    (
        "unknown-slot",
        _mutate("configurations.0.attach.corner_ne.slot", "edge"),
        "configurations[0].attach.corner_ne.slot",
        "no slot",
    ),
    (
        "unknown-attach-point",
        _mutate("configurations.1.attach.middle", {"bracket": "T", "slot": "socket"}),
        "configurations[1].attach.middle",
        "no attach point",
    ),
    (
        "layout-unknown-kind",
        _mutate("layout.P.component", "panel_9x9"),
        "layout.P.component",
        "unknown component",
    ),
    (
        "wrong-slot-kind",
        _mutate("configurations.1.attach.top.slot", "corner"),
        "configurations[1].attach.top.slot",
        "takes a panel",
    ),
    (
        "bad-slot-name",
        _mutate("brackets.T.slots", {"plug": {"takes": "dowel"}}),
        "brackets.T.slots.plug",
        "unknown slot name",
    ),
    (
        "bad-shape",
        _mutate("components.dowel_6in.shape", "sphere"),
        "components.dowel_6in.shape",
        "unknown shape",
    ),
    ("unknown-field", _mutate("tolerence", 0.01), "tolerence", "unknown field"),
    ("vector-length", _mutate("layout.P.xyz", [0, 0]), "layout.P.xyz", "expected 3 numbers"),
    (
        "insertion-list-length",
        _mutate("configurations.0.attach.corner_ne.insertion", [[0, 1, 0], [1, 0]]),
        "configurations[0].attach.corner_ne.insertion[1]",
        "expected 3 numbers",
    ),
    (
        "insertion-zero",
        _mutate("configurations.0.attach.corner_ne.insertion", [[0, 0, 0]]),
        "configurations[0].attach.corner_ne.insertion[0]",
        "zero vector",
    ),
    (
        "screw-rule-unknown-screw",
        _mutate("screw_rules.0.screw", "nail"),
        "screw_rules[0].screw",
        "unknown screw",
    ),
    ("layout-count", _mutate("layout.D_4", _DELETE), "layout", "places 3 dowel_6in"),
    (
        "bad-operation-kind",
        _mutate("operations", {"templates": [{"kind": "weld", "agents": {"robot": 1}}]}),
        "operations.templates[0].kind",
        "unknown operation kind",
    ),
]


@pytest.mark.parametrize(("case", "doc", "field", "words"), BAD, ids=[b[0] for b in BAD])
def test_bad_task_exits_2_naming_the_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str, doc: dict, field: str, words: str
) -> None:
    path = tmp_path / f"{case}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    with pytest.raises(TaskFileError, match=words):
        load_task(path)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert str(path) in err[0] and field in err[0] and words in err[0]


@pytest.mark.parametrize(
    ("case", "text", "words"),
    [
        ("not-yaml", "task: [unclosed\n", "not valid YAML"),
        ("a-list", "- task\n- table\n", "expected a mapping"),
        ("empty", "", "empty"),
    ],
)
def test_unreadable_task_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str, text: str, words: str
) -> None:
    path = tmp_path / f"{case}.yaml"
    path.write_text(text)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and words in err and "Traceback" not in err


def test_missing_file_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "no/such/task.yaml"]) == 2
    assert "no/such/task.yaml: no such file" in capsys.readouterr().err


def test_bad_flag_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["recipes", str(ROOT / "tasks" / "table.yaml"), "--limit", "-3"]) == 2
    assert "--limit" in capsys.readouterr().err


def test_check_summarises(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(ROOT / "tasks" / "shelf.yaml")]) == 0
    out = capsys.readouterr().out
    assert "8 dowel_6in, 2 panel_6x8" in out
    assert "4 T, 4 S90, 4 F" in out
    assert "24 taking a bracket" in out
