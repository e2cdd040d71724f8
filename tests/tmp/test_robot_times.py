"""Measured robot times in the operations model (tmp.robot_times, build_operations).

A stubbed motion layer gives each robot operation a duration per spot (spot_2 fast,
the others slow); no pybullet. The model lets each element choose its spot, with that
spot's durations; the solver's and the greedy's schedules pass the validator, each
operation taking its spot's seconds, and each element holds the spot it chose.
"""

from __future__ import annotations

from asp.recipes import build_recipe
from cpsat import SolveParams, solve, validate
from tests.shipped import SCENE, load
from tmp import ids
from tmp.motion.results import MotionKey
from tmp.operations import build_operations
from tmp.outputs import plan_document
from tmp.ranked import Plan
from tmp.robot_times import Measured, RobotTimes, scheduled_seconds
from tmp.sequence import greedy_for, in_order, plan_order

SECONDS = {"spot_1": 20.2, "spot_2": 5.1, "spot_3": 30.0}
IMPOSSIBLE = ("move:D_1", "spot_2")  # D_1 cannot move from spot_2
SWEPT = {"spot_3": ("storage", "object", "spot_1", "spot_3")}  # spot_3's paths cross the object


def _stub(om) -> RobotTimes:
    """Every robot transfer and move of the nominal model, measured: per spot at a spot,
    else 9.3 s; retreats 2.2 s."""
    results = []
    for i in om.info:
        if i.kind not in ("transfer", "move"):
            continue
        part = i.bracket or i.component or i.element
        if i.where == "object" and i.kind == "transfer":
            key = MotionKey("transfer", part, part, "object")
            results.append((i.id, (Measured(None, 9.3, key, ("object",)),)))
            continue
        found = tuple(
            Measured(s, sec, MotionKey(i.kind, part, None, s), SWEPT.get(s, ()))
            for s, sec in SECONDS.items()
            if (i.id, s) != IMPOSSIBLE
        )
        results.append((i.id, found))
        if i.kind == "move":
            retreat = tuple(
                Measured(s, 2.2, MotionKey("retreat", part, None, s), ()) for s in SECONDS
            )
            results.append((ids.retreat_op(i.element), retreat))
    return RobotTimes("stub", tuple(results), tuple(SECONDS))


def _models():
    task, design = load("table")
    whole = build_operations(task, design, SCENE)
    order = plan_order(task, design, whole)
    recipe = build_recipe(design, dict(order.hosts))
    nominal = build_operations(task, design, SCENE, recipe, anchors=(order.anchor,))
    times = _stub(nominal)
    om = build_operations(task, design, SCENE, recipe, anchors=(order.anchor,), robot_times=times)
    return recipe, order, om, times


def _check(om, times, s) -> None:
    assert s is not None and s.makespan is not None
    assert not validate(om.model, s)
    chosen = {
        ids.spot_span_element(sp.id): sp.resource for sp in s.spans if sp.id.startswith("spot:")
    }
    for op in s.operations:
        measured = times.of(op.id)
        if not measured or op.kind not in ("transfer", "move", "retreat"):
            continue
        meaning = om.op(op.id)
        spot = chosen.get(om.unit(meaning.element)) if meaning.where == "build_spot" else None
        if op.kind != "transfer" or meaning.where == "build_spot":
            spot = chosen[om.unit(meaning.element)]
        (m,) = [m for m in measured if m.spot in (spot, None)]
        assert op.end - op.start == scheduled_seconds(m.seconds), op.id
    assert chosen.get("D_1") != "spot_2"  # where its move is impossible


def test_each_element_chooses_its_spot_with_that_spots_durations() -> None:
    recipe, order, om, times = _models()
    assert om.options(ids.spot_choice("D_1")) == tuple(SECONDS)
    assert {r.name: r.capacity for r in om.model.resources} == dict.fromkeys(SECONDS, 1)
    s = solve(om.model, SolveParams(effort=3), explain=False)
    _check(om, times, s)
    # The fast spot is used (each element holds it in turn, or the slow ones wait).
    assert "spot_2" in {sp.resource for sp in s.spans if sp.id.startswith("spot:")}
    plan = Plan(1, recipe, "", om, om, s, 1)
    doc = plan_document(plan)
    by_id = {o["id"]: o for o in doc["operations"]}
    move = by_id[ids.move_op("D_1")]
    (spot,) = [sp.resource for sp in s.spans if sp.id.startswith("spot:D_1@")]
    assert move["duration_source"] == "motion" and move["motion_key"]["spot"] == spot
    transfer = by_id[ids.transfer_op("D_1", ids.SPOT)]
    # The path's zones too: the object and the other spots it crosses.
    swept = [z for z in ("storage", *SECONDS, "object") if z in SWEPT.get(spot, ())]
    assert transfer["spot"] == spot
    assert transfer["zones"] == list(dict.fromkeys(["storage", spot, *swept]))
    assert move["measured"] in SECONDS.values()
    snaps = [o for o in doc["operations"] if o["kind"] == "snap"]
    assert snaps and all(o["duration_source"] == "template" for o in snaps)


def test_a_path_across_the_object_area_keeps_the_human_out_of_it() -> None:
    """A measured transfer to spot_3 sweeps the object's zone: taken, it occupies it,
    so no human operation in the object overlaps it."""
    recipe, order, om, times = _models()
    op = next(o for o in om.model.operations if o.id == ids.transfer_op("D_2", ids.SPOT))
    at3 = [o for o in op.options if any(g.option == "spot_3" for g in o.guard)]
    assert at3 and at3[0].zones == ("storage", "spot_1", "spot_3", "object")  # the zones it enters
    s = solve(om.model, SolveParams(effort=3), explain=False)
    _check(om, times, s)
    model_op = {o.id: o for o in om.model.operations}
    for t in s.operations:
        if t.kind != "transfer" or ids.OBJECT not in model_op[t.id].options[t.option].zones:
            continue
        for h in s.operations:
            if "operator" in h.agents and ids.OBJECT in model_op[h.id].zones:
                assert h.end <= t.start + 1e-9 or t.end <= h.start + 1e-9, (t.id, h.id)


def test_a_path_across_another_spot_keeps_the_human_off_the_work_there() -> None:
    """spot_3's paths cross spot_1: while one is taken, no human work on the element
    built at spot_1 overlaps it (the solver's schedule and the greedy's)."""
    recipe, order, om, times = _models()
    s = solve(om.model, SolveParams(effort=3), explain=False)
    _check(om, times, s)
    for schedule in (s, greedy_for(in_order(om, order.order), order.order)):
        _no_human_at_a_crossed_spot(om, schedule)


def _no_human_at_a_crossed_spot(om, s) -> None:
    model_op = {o.id: o for o in om.model.operations}
    chosen = dict(s.choices)
    for t in s.operations:
        if "operator" in t.agents:
            continue
        crossed = set(model_op[t.id].options[t.option].zones) & set(SECONDS)
        for h in s.operations:
            meaning = om.op(h.id)
            if "operator" not in h.agents or meaning.where != "build_spot":
                continue
            if chosen.get(ids.spot_choice(om.unit(meaning.element))) in crossed:
                assert h.end <= t.start + 1e-9 or t.end <= h.start + 1e-9, (t.id, h.id)


def test_the_greedy_decides_the_spots_and_the_validator_agrees() -> None:
    recipe, order, om, times = _models()
    s = greedy_for(in_order(om, order.order), order.order)
    _check(in_order(om, order.order), times, s)


def test_a_retreat_is_measured_and_follows_its_hold() -> None:
    recipe, order, om, times = _models()
    s = solve(om.model, SolveParams(effort=3), explain=False)
    at = {op.id: op for op in s.operations}
    for e in order.order[1:]:
        r, h = at[ids.retreat_op(e)], at[ids.hold_op(e)]
        assert r.start == h.end and r.end - r.start == scheduled_seconds(2.2)


def test_measured_times_need_a_layout_and_a_workcell(capsys) -> None:
    """A task without a layout cannot be measured: one line, exit 2."""
    from tests.shipped import ROOT
    from tmp.cli import main

    task = str(ROOT / "tasks" / "tiny" / "pair.yaml")
    assert main(["schedule", task, "--robot-times", "motion", "-q"]) == 2
    assert "--robot-times motion: the task needs a layout" in capsys.readouterr().err


def test_an_anchor_whose_transfer_is_impossible_has_no_schedule() -> None:
    """The anchor's motion onto the pedestal is impossible: the model forbids it, the
    solver finds none and the greedy scheme gives none (it used to ignore the rule)."""
    recipe, order, om, times = _models()
    task, design = load("table")
    anchor_in = ids.transfer_op(order.anchor, ids.OBJECT)
    broken = RobotTimes(
        "stub", tuple((k, () if k == anchor_in else v) for k, v in times.results), times.spots
    )
    om2 = build_operations(task, design, SCENE, recipe, anchors=(order.anchor,), robot_times=broken)
    assert greedy_for(in_order(om2, order.order), order.order) is None
    assert solve(om2.model, SolveParams(effort=3), explain=False).makespan is None


def test_a_human_option_of_the_template_stays_beside_the_measured_ones() -> None:
    from dataclasses import replace as dc_replace

    from asp.templates import OperationTemplate

    task, design = load("table")
    both = OperationTemplate("transfer", (("robot", 8.0), ("human", 6.0)), source="test")
    task = dc_replace(task, operations=(*task.operations, both))
    recipe, order, _om, times = _models()
    om = build_operations(task, design, SCENE, recipe, anchors=(order.anchor,), robot_times=times)
    op = next(o for o in om.model.operations if o.id == ids.transfer_op("D_1", ids.SPOT))
    assert ("operator",) in [o.agents for o in op.options] or ("human",) in [
        o.agents for o in op.options
    ]
    assert [om.source(op.id, k).source for k in range(len(op.options))].count("motion") == 3


def test_a_task_without_the_default_templates_still_builds_with_holds() -> None:
    """With ``operations.defaults: false`` and no retreat template, no retreat."""
    from dataclasses import replace as dc_replace

    task, design = load("table")
    task = dc_replace(task, operations=tuple(t for t in task.operations if t.kind != "retreat"))
    om = build_operations(task, design, SCENE)
    assert not [o for o in om.model.operations if o.kind == "retreat"]


def test_an_element_straight_from_storage_keeps_the_templates_move_and_retreat() -> None:
    """An element that may host nothing may go straight from storage (route:E=direct):
    its move and retreat are not measured, so each has the template's option for that
    route beside the measured ones for a spot; the greedy's schedule validates."""
    from asp.recipes import enumerate_recipes

    task, design = load("shelf")

    def routed_with_order(r):
        om = build_operations(task, design, SCENE, r)
        routes = any(ids.is_route_choice(c.name) for c in om.model.choices)
        return routes and plan_order(task, design, om).order

    recipe = next(
        r for r in enumerate_recipes(task, design, limit=0).recipes if routed_with_order(r)
    )
    nominal = build_operations(task, design, SCENE, recipe)
    (route,) = [c.name for c in nominal.model.choices if ids.is_route_choice(c.name)][:1]
    e = ids.choice_kind(route)[1]
    om = build_operations(task, design, SCENE, recipe, robot_times=_stub(nominal))
    direct = ids.ROUTE_DIRECT
    for op_id in (ids.move_op(e), ids.retreat_op(e)):
        op = next(o for o in om.model.operations if o.id == op_id)
        routed = [o for o in op.options if any(g.name == route for g in o.guard)]
        assert [g.option for o in routed for g in o.guard if g.name == route].count(direct) == 1
        assert len(routed) == len(op.options)  # every option says which route it is for
    order = plan_order(task, design, om)
    anchored = build_operations(
        task, design, SCENE, recipe, anchors=(order.anchor,), robot_times=_stub(nominal)
    )
    s = greedy_for(in_order(anchored, order.order), order.order)
    assert s is not None and not validate(in_order(anchored, order.order).model, s)
