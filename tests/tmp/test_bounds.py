"""The bounds of tmp.bounds: the human's work per host, and the model layer that only builds."""

from __future__ import annotations

import ast
import math

import pytest

from asp.recipes import enumerate_recipes
from cpsat import Operation
from tests.shipped import ROOT, SCENE, load, scene_for
from tmp.bounds import host_work, human_idle_bound, recipe_bound, robot_load_bound, with_bound
from tmp.operations import build_operations
from tmp.sequence import COST_UNITS_PER_SECOND, host_costs


def _human(op: Operation, kinds: dict[str, str]) -> float:
    """The least human time of an operation, counted per human, over its options."""
    return min(o.seconds * sum(kinds.get(a, a) == "human" for a in o.agents) for o in op.options)


@pytest.mark.parametrize("name", ["table", "shelf", "chair"])
def test_host_work_counts_every_bracket_operation_once(name: str) -> None:
    """With the hosts fixed, each operation of a bracket is its build (at a spot or in the
    object) or one of its assemblies, so the host work adds up to all of their human time."""
    task, design = load(name)
    recipe = enumerate_recipes(task, design, limit=1).recipes[0]
    om = build_operations(task, design, scene_for(name), recipe)
    kinds = {a.name: a.kind for a in om.model.agents}
    total = math.fsum(
        _human(op, kinds) for op in om.model.operations if om.op(op.id).bracket is not None
    )
    work = host_work(om)
    assert [(w.bracket, w.host) for w in work] == sorted(recipe.hosts)
    assert math.isclose(
        math.fsum(w.at_spot + w.in_object + w.hosted + w.assemblies for w in work), total
    )


def test_host_costs_are_the_host_work_in_hundredths() -> None:
    """clingo's costs are host_work's: the build where the host is built, and the joins."""
    task, design = load("table")
    om = build_operations(task, design, SCENE)
    costs = host_costs(om)
    work = host_work(om)
    assert [(c.bracket, c.host) for c in costs] == [(w.bracket, w.host) for w in work]
    assert {(b, h) for b, hs in om.candidates for h in hs} == {(c.bracket, c.host) for c in costs}
    for c, w in zip(costs, work, strict=True):
        assert c.at_spot == round(COST_UNITS_PER_SECOND * (w.at_spot + w.hosted + w.assemblies))
        assert c.as_anchor == round(COST_UNITS_PER_SECOND * (w.in_object + w.hosted + w.assemblies))


def test_with_bound_sets_the_recipe_bound() -> None:
    """with_bound gives the model its recipe's bound, the better of the two sides."""
    task, design = load("table")
    recipe = enumerate_recipes(task, design, limit=1).recipes[0]
    om = build_operations(task, design, SCENE, recipe)
    bound = recipe_bound(om)
    assert bound == max(human_idle_bound(om), robot_load_bound(om)) > 0
    assert with_bound(om).model.known_lower_bound == bound
    assert with_bound(om).info == om.info


def test_the_operations_model_runs_no_solver() -> None:
    """tmp.operations builds the model and never solves it: no solver is imported there."""
    tree = ast.parse((ROOT / "tmp" / "operations.py").read_text())
    imported = {
        (node.module, a.name)
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom)
        for a in node.names
    }
    assert not {name for module, name in imported if module and module.startswith("cpsat")} & {
        "solve",
        "improve_windows",
        "greedy_schedule",
    }
    assert not any(
        module and module.split(".")[:2] in (["cpsat", "solve"], ["cpsat", "greedy"])
        for module, _ in imported
    )
