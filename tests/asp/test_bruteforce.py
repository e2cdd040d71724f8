"""clingo against brute force on generated designs, through the task file and the loader."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from asp.design import derive_designs
from asp.recipes import build_recipe, enumerate_recipes
from asp.task import parse_task
from tests.generators import GeneratedDesign, brute_force_recipes, designs, task_document


def _derived_groups(design) -> list:
    return sorted(
        (design.type_of(b), tuple(sorted((c.component, c.attach_point) for c in design.joined(b))))
        for b, _t in design.brackets
    )


@given(designs())
def test_layout_gives_back_the_generated_design(gen: GeneratedDesign) -> None:
    task = parse_task(task_document(gen), "generated.yaml")
    result = derive_designs(task)
    assert result.status == "unique"
    assert _derived_groups(result.designs[0]) == gen.groups()


@given(designs(), st.data())
def test_recipes_equal_brute_force(gen: GeneratedDesign, data: st.DataObject) -> None:
    task = parse_task(task_document(gen), "generated.yaml")
    design = derive_designs(task).designs[0]
    joined = {
        b: tuple(sorted({c.component for c in design.joined(b)})) for b, _t in design.brackets
    }
    types = dict(design.brackets)
    result = enumerate_recipes(task, design, limit=0)
    expected = brute_force_recipes(joined, types)
    got = {frozenset(r.hosts) for r in result.recipes}
    assert got == expected
    assert result.count == len(expected)
    for r in result.recipes:
        _check_recipe_invariants(design, r)


@given(designs(), st.data())
def test_forbidden_host_rule_equals_brute_force(gen: GeneratedDesign, data: st.DataObject) -> None:
    task = parse_task(task_document(gen), "generated.yaml")
    design = derive_designs(task).designs[0]
    comp = data.draw(st.sampled_from([c for c, _ in gen.components]))
    btype = data.draw(st.sampled_from(sorted({t for t, _ in gen.brackets})))
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        rule = Path(tmp) / "rule.lp"
        rule.write_text(f':- host(X,"{comp}"), bracket(X,"{btype}").\n')
        result = enumerate_recipes(task, design, [rule], limit=0)
    joined = {
        b: tuple(sorted({c.component for c in design.joined(b)})) for b, _t in design.brackets
    }
    expected = brute_force_recipes(joined, dict(design.brackets), forbidden={(comp, btype)})
    got = {frozenset(r.hosts) for r in result.recipes}
    assert got == expected
    if expected:
        assert result.status == "ok" and result.count == len(expected)
    else:
        assert result.status == "none" and "rule" in result.reason


@given(designs(max_brackets=4), st.data())
def test_manual_parts_equal_brute_force(gen: GeneratedDesign, data: st.DataObject) -> None:
    doc = task_document(gen)
    allowed: dict[str, list[frozenset[str]]] = {}
    parts = []
    for comp, _shape in gen.components:
        aps = sorted(doc["components"][comp]["attach_points"])
        subsets = data.draw(st.lists(st.sets(st.sampled_from(aps)), min_size=1, max_size=2))
        allowed[comp] = [frozenset(s) for s in subsets]
        parts += [{"component": comp, "hosts": sorted(s)} for s in subsets]
    doc["parts"] = {"mode": "manual", "allowed": parts}
    task = parse_task(doc, "generated.yaml")
    design = derive_designs(task).designs[0]
    joined = {
        b: tuple(sorted({c.component for c in design.joined(b)})) for b, _t in design.brackets
    }
    points = {(c.bracket, c.component): c.attach_point for c in design.connections}
    expected = brute_force_recipes(joined, dict(design.brackets), allowed=allowed, points=points)
    result = enumerate_recipes(task, design, limit=0)
    assert {frozenset(r.hosts) for r in result.recipes} == expected
    assert result.status == ("ok" if expected else "none")


def _check_recipe_invariants(design, recipe) -> None:
    """Every connection is covered exactly once: inside its host's element or as an assembly."""
    hosts = dict(recipe.hosts)
    assert set(hosts) == {b for b, _t in design.brackets}
    assert len(recipe.elements) == len(design.components)
    inside = sum(1 for c in design.connections if hosts[c.bracket] == c.component)
    assert inside == len(design.brackets)  # each bracket's connection to its host
    assert inside + len(recipe.assemblies) == len(design.connections)
    for a in recipe.assemblies:
        assert a.elements[0] == hosts[a.bracket] and a.elements[0] != a.elements[1]
    assert replace(recipe, strategy="") == build_recipe(design, hosts)
