"""Strategies: the automorphism group, Burnside against explicit orbits, --distinct."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest
from hypothesis import given

from asp.design import derive_designs
from asp.recipes import enumerate_recipes
from asp.strategies import act, automorphisms, count_strategies, rule_names, rule_preserving
from asp.task import load_task, parse_task
from tests.asp.test_design_symmetry import symmetric_tasks
from tmp.cli import main

ROOT = Path(__file__).resolve().parents[2]


def _setup(name: str):
    task = load_task(ROOT / "tasks" / f"{name}.yaml")
    return task, derive_designs(task).designs[0]


def _all_host_maps(design) -> list[dict[str, str]]:
    names = [b for b, _t in design.brackets]
    options = [sorted({c.component for c in design.joined(b)}) for b in names]
    return [dict(zip(names, choice, strict=True)) for choice in itertools.product(*options)]


def _orbits(host_maps: list[dict[str, str]], group) -> int:
    """Orbits counted by applying every automorphism (no Burnside)."""
    seen: set[frozenset] = set()
    orbits = 0
    for h in host_maps:
        key = frozenset(h.items())
        if key in seen:
            continue
        orbits += 1
        for s in group:
            seen.add(frozenset(act(s, h).items()))
    return orbits


def _check_group(design, group) -> None:
    conns = {(c.bracket, c.component, c.slot) for c in design.connections}
    for s in group:
        cm, bm = s.comp(), s.brk()
        assert sorted(cm.values()) == sorted(cm) and sorted(bm.values()) == sorted(bm)
        assert all(design.kind_of(c) == design.kind_of(cm[c]) for c in cm)
        assert all(design.type_of(b) == design.type_of(bm[b]) for b in bm)
        assert {(bm[b], cm[c], sl) for b, c, sl in conns} == conns


@pytest.mark.parametrize(
    ("name", "order", "strategies"), [("table", 24, 5), ("shelf", 24, 126), ("chair", 2, 243)]
)
def test_burnside_equals_explicit_orbits(name: str, order: int, strategies: int) -> None:
    _task, design = _setup(name)
    group = automorphisms(design)
    _check_group(design, group)
    assert len(group) == order
    assert count_strategies(design, group) == strategies == _orbits(_all_host_maps(design), group)


def test_console_counts() -> None:
    task, design = _setup("console")
    result = enumerate_recipes(task, design, limit=1)
    assert result.automorphisms == 32
    group = automorphisms(design)
    _check_group(design, group)
    assert result.distinct == count_strategies(design, group) == 6_485_067_441


@given(symmetric_tasks())
def test_burnside_on_generated_designs(doc: dict) -> None:
    """Shared kinds without a layout: symmetric designs, checked one by one."""
    task = parse_task(doc, "generated.yaml")
    for design in derive_designs(task, limit=200).designs[:3]:
        group = automorphisms(design)
        _check_group(design, group)
        assert count_strategies(design, group) == _orbits(_all_host_maps(design), group)
        result = enumerate_recipes(task, design, limit=0, distinct=True)
        assert result.enumerated == result.distinct == count_strategies(design, group)


@pytest.mark.parametrize("name", ["table", "shelf", "chair"])
def test_distinct_returns_one_recipe_per_strategy(name: str) -> None:
    task, design = _setup(name)
    full = enumerate_recipes(task, design, limit=0)
    one_each = enumerate_recipes(task, design, limit=0, distinct=True)
    assert one_each.enumerated == full.distinct
    assert len({r.strategy for r in one_each.recipes}) == one_each.enumerated
    assert {r.strategy for r in one_each.recipes} == {r.strategy for r in full.recipes}
    # Each returned recipe is its strategy's canonical member.
    assert all(r.strategy[1:] == r.id[1:] for r in one_each.recipes)


def _rule(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "rule.lp"
    path.write_text(text)
    return path


def _bracket_at(design, component: str, attach_point: str) -> str:
    return next(
        c.bracket
        for c in design.connections
        if (c.component, c.attach_point) == (component, attach_point)
    )


RULES = [
    # The T at the top's north-east corner is not hosted on the top.
    (
        "table",
        ':- host(X,"P"), joins(X,_,"P","corner_ne").\n',
        lambda d, h: h[_bracket_at(d, "P", "corner_ne")] != "P",
    ),
    # Leg D_2 hosts its T bracket.
    (
        "table",
        ':- joins(X,"socket","D_2","top"), not host(X,"D_2").\n',
        lambda d, h: h[_bracket_at(d, "D_2", "top")] == "D_2",
    ),
    # The first upper dowel hosts no T.
    (
        "shelf",
        ':- host(X,"D_up_1"), bracket(X,"T").\n',
        lambda d, h: all(not (hb == "D_up_1" and d.type_of(b) == "T") for b, hb in h.items()),
    ),
]


@pytest.mark.parametrize(
    ("name", "text", "meaning"), RULES, ids=["table-corner", "table-leg", "shelf-dowel"]
)
def test_a_rule_naming_one_instance_loses_no_strategy(
    tmp_path: Path, name: str, text: str, meaning
) -> None:
    task, design = _setup(name)
    rule = _rule(tmp_path, text)
    full = enumerate_recipes(task, design, [rule], limit=0)
    one_each = enumerate_recipes(task, design, [rule], limit=0, distinct=True)
    group = automorphisms(design)
    kept = rule_preserving(design, group, rule_names([rule]))
    assert 1 < len(kept) < len(group)
    assert full.symmetry_note and full.symmetry_used == len(kept)
    # Brute force: every host map, filtered by what the rule means, then orbits under `kept`.
    allowed = [h for h in _all_host_maps(design) if meaning(design, h)]
    assert {frozenset(r.hosts) for r in full.recipes} == {frozenset(h.items()) for h in allowed}
    expected = _orbits(allowed, kept)
    assert full.distinct == one_each.enumerated == one_each.distinct == expected
    # No strategy lost: every orbit of an allowed recipe meets the distinct output.
    chosen = {frozenset(r.hosts) for r in one_each.recipes}
    for h in allowed:
        assert any(frozenset(act(s, h).items()) in chosen for s in kept)


def test_distinct_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        main(
            [
                "recipes",
                str(ROOT / "tasks" / "shelf.yaml"),
                "--json",
                "-q",
                "--distinct",
                "--limit",
                "0",
            ]
        )
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["distinct"] == 126 and doc["automorphisms"] == 24 and doc["count"] == 1296
    assert len(doc["recipes"]) == 126 and len({r["strategy"] for r in doc["recipes"]}) == 126
