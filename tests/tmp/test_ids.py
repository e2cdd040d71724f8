"""tmp.ids: every id of the operations model is spelt and read back in one module."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from tmp import ids

ROOT = Path(__file__).resolve().parents[2]
KINDS = (
    "host route parent approach spot build assembly transfer snap position fasten move hold retreat"
)
ID_TEXT = re.compile(rf"\b({'|'.join(KINDS.split())}):(?!\s)")  # "move: " is prose


def test_names_read_back_what_they_were_built_from():
    assert ids.host_of_choice(ids.host_choice("T1")) == "T1"
    assert ids.choice_kind(ids.parent_choice("D_2")) == ("parent", "D_2")
    assert ids.choice_kind(ids.ANCHOR) == ("anchor", "")
    assert ids.is_route_choice(ids.route_choice("P"))
    assert not ids.is_route_choice(ids.host_choice("P"))
    assert ids.spot_span_element(ids.spot_span("D_1")) == "D_1"
    assert ids.spot_span_element("zone:D_1") is None
    assert ids.is_build_zone(ids.build_zone("P")) and not ids.is_build_zone(ids.OBJECT)
    choices = [(ids.host_choice("T1"), "P"), (ids.ANCHOR, "P"), (ids.route_choice("D_1"), "spot")]
    assert ids.hosts_chosen(choices) == {"T1": "P"}
    with pytest.raises(ValueError):
        ids.host_of_choice(ids.ANCHOR)


def test_a_renaming_changes_whole_words_and_attach_points_only():
    rename = ids.renamed({"D_1": "D_2", "D_2": "D_1", "D_1.top": "D_2.bottom", "T1": "T2"})
    assert rename(ids.move_op("D_1")) == "move:D_2"
    assert rename(ids.transfer_op("T1", ids.at_host("D_1", ids.SPOT))) == "transfer:T2@D_2/spot"
    assert rename(ids.assembly_id("T1", "D_1", "top")) == "T2:D_2.bottom"
    assert rename("move:D_10") == "move:D_10"  # a longer name is not a match
    assert ids.renamed({"P": "P"})("move:P") == "move:P"


def _strings(tree: ast.AST):
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            yield node.lineno, node.value


@pytest.mark.parametrize(
    "path",
    sorted(
        p
        for p in (*(ROOT / "tmp").glob("*.py"), *(ROOT / "benchmarks").glob("*.py"))
        if p.name != "ids.py"
    ),
    ids=lambda p: str(p.relative_to(ROOT)),
)
def test_no_other_module_spells_or_slices_an_id(path: Path):
    # Docstrings may show ids as examples; code may not build or take them apart.
    tree = ast.parse(path.read_text())
    docs = {
        id(n.body[0].value)
        for n in ast.walk(tree)
        if isinstance(n, ast.Module | ast.FunctionDef | ast.ClassDef | ast.AsyncFunctionDef)
        and n.body
        and isinstance(n.body[0], ast.Expr)
        and isinstance(n.body[0].value, ast.Constant)
    }
    found = [
        (node.lineno, node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and id(node) not in docs
        and ID_TEXT.search(node.value)
    ]
    assert not found, f"{path.name} spells ids itself: {found}"
