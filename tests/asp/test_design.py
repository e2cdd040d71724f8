"""Designs derived from the shipped rules and layouts equal the model set's joint lists."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
import yaml

from asp.design import derive_designs
from asp.task import load_task, parse_task
from tests.oracles import ORACLES
from tmp.cli import main

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", sorted(ORACLES))
def test_derived_design_equals_the_oracle(name: str) -> None:
    result = derive_designs(load_task(ROOT / "tasks" / f"{name}.yaml"))
    assert result.status == "unique" and result.complete
    (design,) = result.designs
    got = Counter(
        (
            design.type_of(b),
            frozenset((c.component, c.attach_point, c.slot) for c in design.joined(b)),
        )
        for b, _t in design.brackets
    )
    assert got == Counter(ORACLES[name]())


def test_two_designs_without_the_layout(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    doc = yaml.safe_load((ROOT / "tasks" / "tiny" / "two_designs.yaml").read_text())
    assert derive_designs(parse_task(doc, "with-layout")).status == "unique"
    del doc["layout"]
    result = derive_designs(parse_task(doc, "no-layout"))
    assert result.status == "ambiguous" and result.complete and len(result.designs) == 2
    assert "footed" in result.differences()[0] and "plain" in result.differences()[0]
    path = tmp_path / "two.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["recipes", str(path), "-q"]) == 1
    out = capsys.readouterr().out
    assert "2 non-isomorphic designs" in out
    assert main(["recipes", str(path), "-q", "--design", "2"]) == 0
    assert main(["recipes", str(path), "-q", "--design", "3"]) == 1


def test_shelf_without_layout_is_ambiguous() -> None:
    doc = yaml.safe_load((ROOT / "tasks" / "shelf.yaml").read_text())
    del doc["layout"]
    result = derive_designs(parse_task(doc, "shelf-no-layout"))
    # Which corner of the top panel sits above which corner of the lower one: 4! ways.
    assert result.status == "ambiguous" and result.complete and len(result.designs) == 24


def test_slot_mismatch_is_no_design(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    doc = yaml.safe_load((ROOT / "tasks" / "table.yaml").read_text())
    del doc["layout"]
    doc["configurations"][1]["recurrence"] = 3  # three legs for four corners
    path = tmp_path / "three_legs.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["recipes", str(path), "-q"]) == 1
    out = capsys.readouterr().out
    assert "no design" in out and "bracket T" in out


def test_layout_too_far_is_no_design(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    doc = yaml.safe_load((ROOT / "tasks" / "table.yaml").read_text())
    doc["layout"]["D_1"]["xyz"][2] -= 0.05  # the leg drops 5 cm below its bracket
    path = tmp_path / "dropped.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["recipes", str(path), "-q"]) == 1
    assert "tolerance" in capsys.readouterr().out
