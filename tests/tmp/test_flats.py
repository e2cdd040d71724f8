"""Flats and slots open in several ways: components sharing a slot are joined at a
build spot and placed as one; a move's approach is a choice when a slot admits
several directions. Checked against independent computations on the tiny flat and the
console, in the cell whose fixture holds any element (``scenes/fixture_any.yaml``: the
default fixture holds none of theirs)."""

from __future__ import annotations

import itertools
import math

import pytest

from asp.recipes import build_recipe, enumerate_recipes
from cpsat import SolveParams, SolveStatus, solve, validate
from tests.shipped import ANY, ROOT, load
from tmp import ids
from tmp.bounds import human_idle_bound, robot_load_bound
from tmp.by_order import schedule_by_order
from tmp.mating import MATING_TOLERANCE_DEG, flat_units
from tmp.operations import build_operations
from tmp.ranking import rank
from tmp.sequence import approach_in, plan_order


def _angle(a, b) -> float:
    dot = sum(x * y for x, y in zip(a, b, strict=True))
    return math.degrees(math.acos(max(-1.0, min(1.0, dot))))


def _movable(requirements: list[tuple]) -> bool:
    """Some direction named by the requirements suits every one of them."""
    tries = [d for ds in requirements for d in ds]
    return not requirements or any(
        all(any(_angle(a, d) <= MATING_TOLERANCE_DEG for a in ds) for ds in requirements)
        for d in tries
    )


def test_flats_are_the_components_that_share_a_slot() -> None:
    _task, design = load("tiny/flat")
    assert flat_units(design) == {"A": "A", "B": "A"}
    for name in ("table", "shelf", "chair"):
        assert flat_units(load(name)[1]) == {}


def test_approach_rules_match_the_directions() -> None:
    """For every recipe of the tiny flat, every element and every set of its neighbours
    in place, the mating rules let it move exactly when one direction suits every
    assembly it makes, computed here from the assemblies' own insertion directions."""
    task, design = load("tiny/flat")
    for recipe in enumerate_recipes(task, design, limit=0).recipes:
        om = build_operations(task, design, ANY, recipe)
        reqs: dict[str, list[tuple[str, tuple]]] = {}
        for a in om.assemblies:
            h, c = om.unit(a.host), om.unit(a.other)
            if h == c or not a.directions:
                continue
            reqs.setdefault(c, []).append((h, a.directions))
            reqs.setdefault(h, []).append((c, tuple(tuple(-x for x in d) for d in a.directions)))
        for e, ns in om.neighbours:
            for k in range(len(ns) + 1):
                for placed in itertools.combinations(ns, k):
                    mine = [ds for o, ds in reqs.get(e, []) if o in placed]
                    expected = _movable(mine)
                    assert (approach_in(om, e, set(placed)) is not None) == expected, (e, placed)


def test_a_flat_is_joined_at_its_spot_then_moves_once() -> None:
    """A holds both straight brackets; B slides into them along their axis at the
    spot. The schedule keeps the validator, the flat moves once, after every assembly
    inside it and before every assembly it makes in the object."""
    task, design = load("tiny/flat")
    recipe = build_recipe(
        design, {"C1": "A", "C2": "A", "C3": "B", "C4": "B", "E1": "A", "E2": "A"}
    )
    om = build_operations(task, design, ANY, recipe)
    order = plan_order(task, design, om)
    assert order.status == "optimal" and "B" not in order.order
    anchored = build_operations(task, design, ANY, recipe, anchors=(order.anchor,))
    s = solve(anchored.model, SolveParams(effort=10))
    assert s.status.has_solution and not validate(anchored.model, s)
    at = {op.id: op for op in s.operations}
    moves = [i for i in anchored.info if i.kind == "move" and i.id in at]
    assert sum(i.element == "A" for i in moves) == 1 and all(i.element != "B" for i in moves)
    move = at["move:A"]
    inside = [i for i in anchored.info if i.assembly and i.where == "build_spot" and i.id in at]
    outside = [i for i in anchored.info if i.assembly and i.where == "object" and i.id in at]
    # B is turned half round: its east corners meet A's.
    assert {i.assembly for i in inside} == {"E1:B.corner_se", "E2:B.corner_ne"}
    assert all(at[i.id].end <= move.start + 1e-9 for i in inside)
    ends = {a.id: {anchored.unit(a.host), anchored.unit(a.other)} for a in anchored.assemblies}
    flat_outside = [i for i in outside if "A" in ends[i.assembly]]
    assert flat_outside and all(at[i.id].start >= move.end - 1e-9 for i in flat_outside)


def test_a_flat_that_cannot_be_joined_is_cut() -> None:
    """With the straight brackets on posts nothing joins A to B: the recipe is cut, and
    no order is found; with the hosts free, the cuts are CP-SAT constraints too."""
    task, design = load("tiny/flat")
    recipe = build_recipe(
        design, {"C1": "A", "C2": "A", "C3": "B", "C4": "B", "E1": "D_n", "E2": "D_s"}
    )
    om = build_operations(task, design, ANY, recipe)
    assert [c.reason for c in om.cuts] == [
        "the flat A with B cannot be joined at its spot with E1 on D_n, E2 on D_s: "
        "they do not join all its members"
    ]
    assert plan_order(task, design, om).status == "none"
    free = build_operations(task, design, ANY)
    # Of the 9 host pairs of E1 and E2, the one with both on posts: one on a panel joins
    # the two, and an edge slot along its axis and across its mouth admits the rest.
    assert [c.hosts for c in free.cuts] == [(("E1", "D_n"), ("E2", "D_s"))]
    assert sum(f.reason.startswith("the flat") for f in free.model.forbidden) == 1


@pytest.mark.parametrize("index", [0, 5, 11])
def test_the_human_side_bound_is_sound_with_flats(index: int) -> None:
    """The bound never exceeds the optimum CP-SAT proves, one anchor fixed."""
    task, design = load("tiny/flat")
    recipes = [
        r
        for r in enumerate_recipes(task, design, limit=0).recipes
        if plan_order(task, design, build_operations(task, design, ANY, r)).status == "optimal"
    ]
    recipe = recipes[index]
    order = plan_order(task, design, build_operations(task, design, ANY, recipe))
    om = build_operations(task, design, ANY, recipe, anchors=(order.anchor,))
    s = solve(om.model, SolveParams(effort=20))
    assert s.status == SolveStatus.OPTIMAL
    assert 0 < human_idle_bound(om) <= s.makespan + 1e-9
    # the tiny flat is robot-bound: the robots' load is the sharper bound, and sound
    assert human_idle_bound(om) < robot_load_bound(om) <= s.makespan + 1e-9


def test_the_console_has_a_plan() -> None:
    """The console's recipe is chosen inside CP-SAT in seconds; its plan keeps the
    validator and places each flat with one move."""
    task, design = load("console")
    ranking = rank(task, design, ANY, SolveParams(effort=10), top=1)
    assert ranking.method == "choose" and len(ranking.plans) == 1, ranking.reason
    plan = ranking.plans[0]
    s = plan.schedule
    assert not validate(plan.scheduled_in.model, s)
    assert 0 < s.lower_bound <= s.makespan
    moved = [op.id for op in s.operations if op.kind == "move"]
    assert ids.move_op("P_top_mid") in moved and ids.move_op("P_top_left") not in moved
    assert len(moved) == 27  # 28 elements (24 posts, 2 middle panels, 2 flats), one anchor


def test_schedule_by_order() -> None:
    """One recipe scheduled from clingo's order: a valid schedule with a sound bound;
    a recipe without an order gives None."""
    task, design = load("tiny/flat")
    hosts = {"C1": "A", "C2": "A", "C3": "B", "C4": "B", "E1": "A", "E2": "A"}
    om, s = schedule_by_order(task, design, ANY, build_recipe(design, hosts), SolveParams(effort=4))
    assert s.status.has_solution and not validate(om.model, s)
    assert 0 < s.lower_bound <= s.makespan
    hosts.update(E1="D_n", E2="D_s")
    assert (
        schedule_by_order(task, design, ANY, build_recipe(design, hosts), SolveParams(effort=4))
        is None
    )


def test_schedule_a_console_recipe_from_the_cli(capsys: pytest.CaptureFixture[str]) -> None:
    """A console recipe is scheduled from clingo's order (too large for one solve per
    anchor); its id cannot be searched among 1.8e11 recipes, so it is named by hosts,
    and an id says so at once (exit 2)."""
    from tmp.cli import main

    task, design = load("console")
    base = build_operations(task, design, ANY)
    order = plan_order(task, design, base, conflicts=15_000)
    hosts = ",".join(f"{b}={h}" for b, h in order.hosts)
    path = str(ROOT / "tasks" / "console.yaml")
    scene = ["--scene", str(ROOT / "scenes" / "fixture_any.yaml")]
    assert main(["schedule", path, *scene, "--recipe", hosts, "--effort", "6", "-q"]) == 0
    assert "feasible" in capsys.readouterr().out
    assert main(["schedule", path, *scene, "--recipe", "r0f01c9b598", "-q"]) == 2
    assert "too many to find" in capsys.readouterr().err
