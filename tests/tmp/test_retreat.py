"""The robot's retreat after a hold: ``retreat:E`` follows ``hold:E`` at once.

With ``fixtures_hold: false`` a move ends at the insertion pose, closed; the hold is the
joint operation; the robot then lets go and goes back to neutral, alone, in the object's
zone. Its nominal time is counted in the move's (0 s, and an operation of no time is
left out); a task's ``retreat`` template (or, later, measured motion) gives it a time.
"""

from __future__ import annotations

from dataclasses import replace

from asp.recipes import build_recipe
from asp.templates import OperationTemplate
from cpsat import SolveParams, solve, validate
from tests.shipped import SCENE, load
from tmp import ids
from tmp.bounds import human_idle_bound, with_bound
from tmp.operations import build_operations
from tmp.sequence import greedy_for, in_order, plan_order

RETREAT = OperationTemplate("retreat", (("robot", 3.0),), where="object", source="test")


def _table(retreat: bool):
    task, design = load("table")
    if retreat:
        task = replace(task, operations=(*task.operations, RETREAT))
    om = build_operations(task, design, SCENE)
    order = plan_order(task, design, om)
    recipe = build_recipe(design, dict(order.hosts))
    anchored = build_operations(task, design, SCENE, recipe, anchors=(order.anchor,))
    return in_order(anchored, order.order), order


def test_the_nominal_retreat_is_in_the_move() -> None:
    om, _order = _table(retreat=False)
    assert not [op for op in om.model.operations if op.kind == "retreat"]
    assert [op for op in om.model.operations if op.kind == "hold"]


def test_a_timed_retreat_follows_its_hold_at_once() -> None:
    om, order = _table(retreat=True)
    retreats = {op.id: op for op in om.model.operations if op.kind == "retreat"}
    moved = set(order.order[1:])
    # One per element that may move (the anchor's, guarded by another anchor, is absent).
    assert set(retreats) == {ids.retreat_op(e) for e in (*moved, order.anchor)}
    for e in moved:
        op = retreats[ids.retreat_op(e)]
        assert [o.agents for o in op.options] == [("robot",)] and op.zones == (ids.OBJECT,)
        (p,) = [p for p in om.model.precedences if p.after == op.id]
        assert p.before == ids.hold_op(e) and p.max_lag == 0.0
    # CP-SAT and the greedy both give schedules the validator accepts, each retreat
    # starting as its hold ends, and the human-side bound stays below the makespan.
    for s in (
        solve(om.model, SolveParams(effort=3), explain=False),
        greedy_for(om, order.order),
    ):
        assert s is not None and s.makespan is not None
        assert not validate(om.model, s)
        at = {op.id: op for op in s.operations}
        assert {i for i in at if i.startswith("retreat:")} == {ids.retreat_op(e) for e in moved}
        for e in moved:
            assert at[ids.retreat_op(e)].start == at[ids.hold_op(e)].end
            assert at[ids.retreat_op(e)].end - at[ids.retreat_op(e)].start == 3.0
        assert human_idle_bound(with_bound(om)) <= s.makespan
