"""The motion-schedule loop (tmp.replay, tmp.best_schedule.schedule_replayed).

A stubbed motion layer (no pybullet): the survey's times of tests/tmp/test_robot_times.py,
and a replay in which a move takes longer the more elements stand in the object, and
one element's move from spot_1 is impossible once three do. The loop must end; in its
last schedule no operation is shorter than its replay, checked here against contexts
read off the schedule independently of tmp.replay; the validator agrees with it.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from asp.recipes import build_recipe
from cpsat import SolveParams, validate
from tests.generators import designs
from tests.shipped import SCENE, load
from tests.tmp.test_robot_times import _stub
from tmp import ids
from tmp.best_schedule import schedule_replayed
from tmp.operations import build_operations
from tmp.outputs import plan_document
from tmp.ranked import Plan
from tmp.replay import Request
from tmp.robot_times import RobotTimes, scheduled_seconds
from tmp.sequence import plan_order

PARAMS = SolveParams(effort=2)


def _recipe():
    task, design = load("table")
    order = plan_order(task, design, build_operations(task, design, SCENE))
    recipe = build_recipe(design, dict(order.hosts))
    times = _stub(build_operations(task, design, SCENE, recipe))
    # Paths that cross no other spot: the loop is under test here, not the zones.
    kept = ("storage", "object")
    results = tuple(
        (op, tuple(replace(m, zones=tuple(z for z in m.zones if z in kept)) for m in ms))
        for op, ms in times.results
    )
    return task, design, recipe, replace(times, results=results)


def _stub_replay(times: RobotTimes, per_element: float, blocked: str | None):
    """A replay: each operation's survey time plus ``per_element`` s per element standing
    beyond the anchor; ``blocked``'s move from spot_1 impossible with three standing."""
    calls: list[list[Request]] = []

    def run(requests):
        calls.append(list(requests))
        out = []
        for r in requests:
            found = []
            for op in r.ops:
                (m,) = [m for m in times.of(op) or () if m.spot == r.spot]
                extra = per_element * max(0, len(r.context) - 1)
                if op == ids.move_op(str(blocked)) and r.spot == "spot_1" and len(r.context) >= 3:
                    found.append((None, "blocked by what stands"))
                else:
                    found.append((replace(m, seconds=m.seconds + extra), ""))
            out.append(tuple(found))
        return out

    return run, calls


def _standing(s, om, op) -> int:
    """How many elements stand in the object when ``op`` starts (read off the schedule)."""
    ends = {o.id: o.end for o in s.operations}
    return 1 + sum(
        1
        for e, _n in om.neighbours
        if e != om.op(op.id).element and ends.get(ids.move_op(e), op.start + 1) <= op.start + 1e-9
    )


def _check_settled(om, s, times: RobotTimes, per_element: float, blocked: str | None) -> None:
    assert s.status.has_solution
    assert not validate(om.model, s)
    assert om.rounds >= 1 and om.replayed
    chosen = dict(s.choices)
    for op in s.operations:
        if op.kind not in ("move", "retreat") or om.source(op.id, op.option).source != "motion":
            continue
        e = om.op(op.id).element
        spot = chosen[ids.spot_choice(e)]
        (m,) = [m for m in times.of(op.id) or () if m.spot == spot]
        # The move's context, counted here from the schedule; a retreat's is its move's.
        mover = next(o for o in s.operations if o.id == ids.move_op(e))
        n = _standing(s, om, mover)
        if op.kind == "move" and e == blocked and spot == "spot_1":
            assert n < 3, "an impossible move was scheduled"
        replayed = m.seconds + per_element * max(0, n - 1)
        assert op.end - op.start >= scheduled_seconds(replayed) - 1e-9, op.id
    for r in om.replayed:
        assert r.replayed is not None and r.scheduled >= scheduled_seconds(r.replayed) - 1e-9


def _looped(per_element: float, blocked: str | None):
    """The table's first recipe through the loop on the stub survey and replay: the
    recipe, the stub times, the model and schedule, and the replay's calls."""
    task, design, recipe, times = _recipe()
    run, calls = _stub_replay(times, per_element, blocked)
    result = schedule_replayed(task, design, SCENE, recipe, PARAMS, robot_times=times, replay=run)
    assert result is not None
    return recipe, times, *result, calls


def test_the_loop_raises_what_grew_and_ends_with_no_duration_below_its_replay() -> None:
    recipe, times, om, s, calls = _looped(6.0, None)
    _check_settled(om, s, times, 6.0, None)
    assert om.rounds == len(calls) >= 2  # the first schedule was optimistic
    doc = plan_document(Plan(1, recipe, "", om, om, s, 1))
    assert doc["motion_rounds"] == om.rounds
    moves = [o for o in doc["operations"] if o["kind"] == "move"]
    assert moves and all(o["replayed"] is not None for o in moves)
    assert all(o["end"] - o["start"] >= o["replayed"] for o in moves)


def test_a_move_impossible_in_its_context_is_forbidden_and_the_loop_goes_on() -> None:
    blocked = "D_3"
    _, times, om, s, _ = _looped(1.0, blocked)
    _check_settled(om, s, times, 1.0, blocked)


def test_nothing_grows_and_one_round_settles() -> None:
    _, _, om, s, calls = _looped(0.0, None)
    assert om.rounds == 1 and len(calls) == 1
    assert all(r.replayed is not None for r in om.replayed)


@pytest.mark.slow  # a loop of a few CP-SAT solves per example
@settings(deadline=None)
@given(per_element=st.sampled_from([0.5, 2.0, 7.5, 15.0]), blocked=st.sampled_from([None, "D_2"]))
def test_the_loop_ends_settled_whatever_the_growth(per_element: float, blocked) -> None:
    task, design, recipe, times = _recipe()
    run, _calls = _stub_replay(times, per_element, blocked)
    result = schedule_replayed(task, design, SCENE, recipe, PARAMS, robot_times=times, replay=run)
    assert result is not None
    om, s = result
    _check_settled(om, s, times, per_element, blocked)


def test_a_blocked_move_from_every_spot_leaves_the_move_from_storage() -> None:
    """A move blocked at every spot forbids building the element at a spot, not its move
    straight from storage (nominal, never replayed)."""
    from cpsat import Forbidden, Guard, solve
    from tmp.robot_times import Blocked

    task, design = load("table")
    hosts = {f"T{k}": f"D_{k}" for k in range(1, 5)} | {f"F{k}": f"D_{k}" for k in range(1, 5)}
    recipe = build_recipe(design, hosts)
    a = "D_1"
    times = _stub(build_operations(task, design, SCENE, recipe, anchors=(a,)))
    spots = [s.name for s in SCENE.build_spots]
    blocked = tuple(Blocked(ids.move_op("P"), sp, a, (), "stub") for sp in spots)
    om = build_operations(
        task, design, SCENE, recipe, anchors=(a,), robot_times=replace(times, blocked=blocked)
    )
    direct = Forbidden((Guard.pick(ids.route_choice("P"), ids.ROUTE_SPOT),), "direct")
    params = SolveParams(effort=10)
    s = solve(replace(om.model, forbidden=(*om.model.forbidden, direct)), params, explain=False)
    assert s.status.has_solution
    assert dict(s.choices)[ids.route_choice("P")] == ids.ROUTE_DIRECT
    spot = replace(direct, guards=(Guard.pick(ids.route_choice("P"), ids.ROUTE_DIRECT),))
    t = solve(replace(om.model, forbidden=(*om.model.forbidden, spot)), params, explain=False)
    assert t.status.value == "infeasible"


def test_each_anchors_model_has_that_anchor_alone() -> None:
    """schedule_one's branch and bound builds one model per anchor the fixture holds."""
    from tests.shipped import ANY
    from tmp.best_schedule import schedule_one

    task, design, recipe, _times = _recipe()
    result = schedule_one(task, design, ANY, recipe, SolveParams(effort=1))
    assert result is not None
    om, s = result
    assert om.options(ids.ANCHOR) == (dict(s.choices)[ids.ANCHOR],)


def test_a_recipe_the_cell_cannot_carry_out_is_not_scheduled(monkeypatch) -> None:
    """On measured times a recipe whose survey says the cell cannot carry it out is
    reported with the survey's reason, by `schedule` and by the ranking, unscheduled."""
    import tmp.robot_times as robot_times
    from tmp.pipeline import schedule_recipe
    from tmp.ranking import rank

    def survey(task, design, scene, recipe, progress):
        return RobotTimes(recipe.id, (), ("spot_1",), reason="D_9 is out of reach (stub)")

    monkeypatch.setattr(robot_times, "_survey", survey)
    task, design, recipe, _times = _recipe()
    scene = replace(SCENE, robot_times="motion")
    done = schedule_recipe(task, design, recipe, scene, PARAMS)
    assert not done.schedule.status.has_solution
    assert done.reason == "cannot be carried out in this cell: D_9 is out of reach (stub)"
    ranking = rank(task, design, scene, PARAMS, top=1, limit=3)
    assert not ranking.plans and ranking.pruned == 0
    assert ranking.reason.startswith("none of the 3 recipes tried can be carried out")
    assert "(D_9 is out of reach (stub))" in ranking.reason


@settings(deadline=None)
@given(
    designs(max_brackets=3),
    st.data(),
    st.floats(0.0, 6.0),
)
def test_on_generated_tasks_the_loop_settles_and_the_validator_agrees(gen, data, grow) -> None:
    """Generated tasks in a cell whose fixture holds anything, a stub survey with a time
    per spot, and a replay whose moves grow ``grow`` s per element in place: the loop
    ends with a schedule the validator accepts (or none), never below a replay."""
    from asp.design import derive_designs
    from asp.recipes import enumerate_recipes
    from asp.task import parse_task
    from tests.generators import task_document
    from tests.shipped import ANY

    task = parse_task(task_document(gen), "generated.yaml")
    design = derive_designs(task).designs[0]
    recipe = data.draw(st.sampled_from(enumerate_recipes(task, design, limit=20).recipes))
    times = _stub(build_operations(task, design, ANY, recipe))
    run, _calls = _stub_replay(times, grow, None)
    result = schedule_replayed(
        task, design, ANY, recipe, SolveParams(effort=1), robot_times=times, replay=run
    )
    assert result is not None
    om, s = result
    if not s.status.has_solution:
        return
    assert not validate(om.model, s)
    for r in om.replayed:
        assert r.replayed is not None and r.scheduled >= scheduled_seconds(r.replayed) - 1e-9


@pytest.mark.slow
def test_the_table_on_measured_times_settles_in_the_simulated_cell(capsys) -> None:
    """`coassembly schedule tasks/table.yaml --robot-times motion --json`: the loop ran
    in the simulated cell, every replayed operation within its scheduled seconds, and
    the validator (in the command) agreed."""
    import json

    from tests.shipped import ROOT
    from tmp.cli import main

    table = str(ROOT / "tasks" / "table.yaml")
    code = main(["schedule", table, "--robot-times", "motion", "--effort", "quick", "--json", "-q"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["status"] in ("optimal", "feasible")
    assert doc["motion_rounds"] >= 1 and doc["replayed"]
    for r in doc["replayed"]:
        assert r["replayed"] is not None
        assert r["scheduled"] >= scheduled_seconds(r["replayed"]) - 1e-9


def test_the_ranking_plans_no_motion_for_a_recipe_with_no_placement_order(monkeypatch) -> None:
    """On measured times a recipe that clingo proves has no placement order is found
    infeasible before its motion is planned (the chair's first recipes)."""
    import tmp.robot_times as robot_times
    from asp.recipes import enumerate_recipes
    from tests.shipped import ANY
    from tmp.ranking import rank

    surveyed: list[str] = []

    def survey(task, design, scene, recipe, progress):
        surveyed.append(recipe.id)
        return RobotTimes(recipe.id, (), ("spot_1",), reason="stub")

    monkeypatch.setattr(robot_times, "_survey", survey)
    task, design = load("chair")
    ranking = rank(task, design, replace(ANY, robot_times="motion"), PARAMS, top=1, limit=3)
    assert not ranking.plans
    assert len(surveyed) == 3 and ranking.scheduled > 3  # and some proven infeasible at once
    from tmp.enumerate import _no_order

    recipes = {r.id: r for r in enumerate_recipes(task, design, limit=0).recipes}
    for rid in surveyed:  # each has a placement order
        assert not _no_order(
            task, design, build_operations(task, design, ANY, recipes[rid]), PARAMS
        )
