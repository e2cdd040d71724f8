"""Symmetry breaking per recipe and anchor: the kept swaps are real model symmetries,
the start orders follow the stabiliser chain, and the optimum does not change."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from asp.design import derive_designs
from asp.recipes import enumerate_recipes
from asp.strategies import automorphisms
from asp.task import load_task
from cpsat import SolveParams, SolveStatus, is_symmetry, solve, validate
from tmp.bounds import with_bound
from tmp.operations import build_operations
from tmp.scene import load_scene
from tmp.symmetry import canonical, renaming, start_orders, symmetry_group

ROOT = Path(__file__).resolve().parents[2]
SCENE = load_scene()
TABLE = load_task(ROOT / "tasks" / "table.yaml")
DESIGN = derive_designs(TABLE).designs[0]
RECIPES = {r.id: r for r in enumerate_recipes(TABLE, DESIGN, limit=0).recipes}


def _recipe(**hosts: str):
    """The table recipe with these T hosts (every F on its dowel)."""
    return next(r for r in RECIPES.values() if all(dict(r.hosts)[b] == h for b, h in hosts.items()))


def test_renaming_moves_components_brackets_and_attach_points() -> None:
    swap = next(
        s for s in automorphisms(DESIGN) if s.comp()["D_1"] == "D_2" and s.comp()["D_2"] == "D_1"
    )
    name = renaming(DESIGN, swap)
    assert name("move:D_1") == "move:D_2"
    t1 = swap.brk()["T1"]
    image = name("snap:T1:D_1.top")
    assert image == f"snap:{t1}:D_2.top"
    # A panel corner goes where its connection goes, not to the same corner name.
    corner = next(
        c.attach_point for c in DESIGN.connections if c.bracket == "T1" and c.component == "P"
    )
    moved = next(
        c.attach_point for c in DESIGN.connections if c.bracket == t1 and c.component == "P"
    )
    assert name(f"snap:T1:P.{corner}") == f"snap:{t1}:P.{moved}"
    assert name("storage") == "storage"


def test_legs_on_a_bare_top_are_interchangeable() -> None:
    """Every T on its leg, the top as anchor: the 24 swaps of legs keep the model, so the
    chain orders the moves of all four legs."""
    recipe = _recipe(T1="D_1", T2="D_2", T3="D_3", T4="D_4")
    om = build_operations(TABLE, DESIGN, SCENE, recipe, anchors=("P",))
    group = symmetry_group(DESIGN, recipe, om, "P")
    assert len(group) == 24
    orders = start_orders(DESIGN, om, group)
    pairs = {(o.first, o.then) for o in orders}
    legs = ["D_1", "D_2", "D_3", "D_4"]
    assert pairs == {(f"move:{a}", f"move:{b}") for i, a in enumerate(legs) for b in legs[i + 1 :]}


def test_only_real_symmetries_are_kept() -> None:
    """A swap that changes the recipe or the anchor is never used; every kept one is a
    model symmetry (checked again here through cpsat.is_symmetry)."""
    for recipe in RECIPES.values():
        for anchor in ("P", "D_1"):
            om = build_operations(TABLE, DESIGN, SCENE, recipe, anchors=(anchor,))
            orders = start_orders(DESIGN, om, symmetry_group(DESIGN, recipe, om, anchor))
            moved = {o.then for o in orders} | {o.first for o in orders}
            assert f"move:{anchor}" not in moved
            hosts = dict(recipe.hosts)
            for sigma in automorphisms(DESIGN):
                keeps = all(hosts[sigma.brk()[b]] == sigma.comp()[h] for b, h in hosts.items())
                if not keeps or sigma.comp()[anchor] != anchor:
                    continue
                assert is_symmetry(om.model, renaming(DESIGN, sigma))


def test_breaking_symmetries_keeps_the_optimum() -> None:
    """The top hosting T1 and T3 (a diagonal pair), anchor D_3: the model with its
    symmetries broken proves the same optimum, and the canonical image of the plain
    schedule is a schedule of the broken model with the same makespan."""
    recipe = _recipe(T1="P", T3="P", T2="D_2", T4="D_4")
    om = with_bound(build_operations(TABLE, DESIGN, SCENE, recipe, anchors=("D_3",)))
    group = symmetry_group(DESIGN, recipe, om, "D_3")
    assert len(group) > 1
    broken = replace(om.model, start_orders=start_orders(DESIGN, om, group))
    a = solve(om.model, SolveParams(effort=10), explain=False)
    b = solve(broken, SolveParams(effort=10), explain=False)
    assert a.status is b.status is SolveStatus.OPTIMAL
    assert a.makespan == b.makespan
    assert validate(broken, b) == []
    image = canonical(a, DESIGN, om, group)
    assert validate(broken, image) == []
    assert image.makespan == a.makespan
