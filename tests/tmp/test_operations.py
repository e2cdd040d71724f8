"""The operations model and the planning graphs: counts, invariants, plans."""

from __future__ import annotations

import random
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from asp.design import derive_designs
from asp.recipes import enumerate_recipes
from asp.task import load_task, parse_task
from tests.generators import designs, task_document
from tests.shipped import ANY, scene_for
from tmp.graph import count_plans, counts, planning_graph, task_plans
from tmp.operations import build_operations
from tmp.scene import load_scene

ROOT = Path(__file__).resolve().parents[2]
SCENE = load_scene()


def _ops(name: str, recipe_index: int = 0):
    task = load_task(ROOT / "tasks" / f"{name}.yaml")
    design = derive_designs(task).designs[0]
    recipe = enumerate_recipes(task, design, limit=0 if name != "console" else 10).recipes[
        recipe_index
    ]
    return task, design, recipe, build_operations(task, design, scene_for(name), recipe)


def _check_graph(task, design, recipe, g, om) -> None:
    ops = [d for _n, d in g.nodes(data=True) if d["node_type"] == "operation"]
    anchor = g.graph["anchor"]
    transfers = Counter(
        d["node_info"]["bracket"] or d["object"] for d in ops if d["kind"] == "transfer"
    )
    # Every component and bracket comes from storage exactly once.
    assert set(transfers) == {n for n, _k, _c in design.components} | {
        b for b, _t in design.brackets
    }
    assert set(transfers.values()) == {1}
    # One move per non-anchor element (a flat moves as one), one hold each (fixtures
    # do not hold).
    moves = sorted(d["object"] for d in ops if d["kind"] == "move")
    assert moves == sorted({om.unit(e.id) for e in recipe.elements} - {anchor})
    assert sum(d["kind"] == "hold" for d in ops) == len(moves)
    # Every connection gets its snap, and its screws, exactly once.
    snaps = Counter(
        d["node_info"]["assembly"] or d["node_info"]["bracket"] for d in ops if d["kind"] == "snap"
    )
    assert sum(snaps.values()) == len(design.connections)
    screws = Counter(d["node_info"]["screw"] for d in ops if d["kind"] == "fasten_screw")
    positions = Counter(d["node_info"]["screw"] for d in ops if d["kind"] == "position_screw")
    expected: Counter[str] = Counter()
    for c in design.connections:
        for screw, n in task.screws_for(design.type_of(c.bracket), c.slot):
            expected[screw] += n
    assert screws == expected == positions


@pytest.mark.parametrize(
    ("name", "transfers", "moves", "snaps", "screws"),
    [("table", 13, 4, 12, 16), ("shelf", 22, 9, 24, 32)],
)
def test_golden_counts(name: str, transfers: int, moves: int, snaps: int, screws: int) -> None:
    task, design, recipe, om = _ops(name)
    g = planning_graph(om)
    c = counts(g)
    assert (c["transfer"], c["move"], c["snap"], c["position_screw"], c["fasten_screw"]) == (
        transfers,
        moves,
        snaps,
        screws,
        screws,
    )
    assert c["build_subtask"] == len(recipe.elements) and c["assembly_subtask"] == len(
        recipe.assemblies
    )
    _check_graph(task, design, recipe, g, om)


def _made_by_moves(om, order: list[str], anchor: str) -> int:
    """Sum over moves of (assemblies the move makes - 1), for one order; the assemblies
    inside a flat are made at its spot, not by a move."""
    placed = {anchor}
    total = 0
    for op in order:
        if om.op(op).kind == "move":
            e = om.op(op).element
            made = 0
            for a in om.assemblies:
                ends = {om.unit(a.host), om.unit(a.other)}
                made += len(ends) == 2 and e in ends and (ends - {e}) <= placed
            total += made - 1
            placed.add(e)
    return total


def _excess(om, recipe) -> int:
    """Assemblies between elements placed apart, less elements placed, plus one."""
    units = {om.unit(e.id) for e in recipe.elements}
    apart = sum(om.unit(a.host) != om.unit(a.other) for a in om.assemblies)
    return apart - len(units) + 1


def _random_orders(g, n: int, seed: int):
    from tmp.graph import is_ready, order_constraints

    ops, preds, anyof = order_constraints(g)
    rng = random.Random(seed)
    for _ in range(n):
        done: set[str] = set()
        order = []
        while len(done) < len(ops):
            ready = [x for x in ops if x not in done and is_ready(x, done, preds, anyof)]
            pick = rng.choice(ready)
            done.add(pick)
            order.append(pick)
        yield order


@pytest.mark.parametrize(
    ("name", "excess"), [("table", 0), ("shelf", 3), ("chair", 2), ("console", 17)]
)
def test_moves_make_every_assembly(name: str, excess: int) -> None:
    _task, _design, recipe, om = _ops(name)
    g = planning_graph(om)
    assert len(recipe.assemblies) - len(recipe.elements) + 1 == excess
    for order in _random_orders(g, 5, seed=1):
        assert _made_by_moves(om, order, g.graph["anchor"]) == _excess(om, recipe)


def _respects(g, plan: list[str]) -> bool:
    where = {n: i for i, n in enumerate(plan)}
    groups: dict = {}
    for a, b, d in g.edges(data=True):
        if d["edge_type"] == "precedence" and where[a] > where[b]:
            return False
        if d["edge_type"] == "precedence_any":
            groups.setdefault((b, d["group"]), []).append(a)
        if (
            d["edge_type"] == "hierarchy"
            and g.nodes[b]["node_type"] == "operation"
            and where[a] > where[b]
        ):
            return False  # a sub-task node comes before its operations
    return all(any(where[a] < where[b] for a in cands) for (b, _g), cands in groups.items())


def test_enumerated_plans_respect_every_precedence() -> None:
    _task, _design, _recipe, om = _ops("table")
    g = planning_graph(om)
    from itertools import islice

    plans = list(islice(task_plans(g), 20))
    assert len(plans) == 20 and len({tuple(p) for p in plans}) == 20
    assert all(_respects(g, p) for p in plans)
    assert all(len(p) == g.number_of_nodes() for p in plans)


def test_plan_count_exact_on_a_small_graph() -> None:
    task = load_task(ROOT / "tasks" / "tiny" / "pair.yaml")
    design = derive_designs(task).designs[0]
    recipe = enumerate_recipes(task, design).recipes[0]
    g = planning_graph(build_operations(task, design, SCENE, recipe))
    count = count_plans(g)
    assert count.exact
    # transfer rod, transfer F1, snap, position, fasten: the two transfers in either order.
    assert count.value == 2 == sum(1 for _ in task_plans(g))


@given(designs(max_brackets=4), st.data())
def test_generated_recipes(gen, data) -> None:
    task = parse_task(task_document(gen), "generated.yaml")
    design = derive_designs(task).designs[0]
    recipes = enumerate_recipes(task, design, limit=50).recipes
    recipe = data.draw(st.sampled_from(recipes))
    # The generated layout puts every part at the origin: the default fixture holds none.
    om = build_operations(task, design, ANY, recipe)
    anchors = next(c.options for c in om.model.choices if c.name == "anchor")
    anchor = data.draw(st.sampled_from(anchors))
    g = planning_graph(om, anchor)
    _check_graph(task, design, recipe, g, om)
    for order in _random_orders(g, 3, seed=0):
        if _connected(om):
            assert _made_by_moves(om, order, anchor) == _excess(om, recipe)


def _connected(om) -> bool:
    import networkx as nx

    h = nx.Graph()
    h.add_nodes_from(e.id for e in om.recipe.elements)
    h.add_edges_from((a.host, a.other) for a in om.assemblies)
    return nx.is_connected(h)


def test_mating_forbids_sliding_a_panel_into_several_corners() -> None:
    _task, _design, _recipe, om = _ops("table")
    # The recipe with every T on the legs: the panel would slide into four corner slots.
    task = load_task(ROOT / "tasks" / "table.yaml")
    design = derive_designs(task).designs[0]
    legs = next(
        r
        for r in enumerate_recipes(task, design, limit=0).recipes
        if all(h != "P" for b, h in r.hosts)
    )
    om = build_operations(task, design, SCENE, legs)
    reasons = [m.reason for m in om.mating if m.element == "P"]
    assert len(reasons) == 6  # every pair of the four legs
    assert all("cannot mate" in r for r in reasons)
    # The recipe with every T on the panel: it comes down onto the four legs at once.
    top = next(
        r
        for r in enumerate_recipes(task, design, limit=0).recipes
        if all(h == "P" for b, h in r.hosts if b.startswith("T"))
    )
    assert not [m for m in build_operations(task, design, SCENE, top).mating if m.element == "P"]
