"""One robot operation planned, certified and timed (tmp.motion.plan), on the table.

- a bracket's transfer to a spot's bay is ok: its segments in order, positive
  durations that sum to the whole, edges that join, sampled ratios within the limits,
  the zones it enters, and a trajectory from neutral to neutral over [0, duration];
- the same request planned twice, or in a fresh simulation, gives the same motion;
- an impossible operation comes back with its reason: a place out of reach, a place
  blocked by a box;
- with ``hold`` an operation is two results: the move ends at the place with the gripper
  closed, and its retreat starts there with the opening and ends at neutral; split
  this way, the motion is the transfer's own;
- a grasp that fails after the payload is attached leaves nothing attached for the next.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from tmp.motion import plan as plan_module
from tmp.motion.layout import bay_index, load_geometry
from tmp.motion.placements import bracket_bay_poses
from tmp.motion.plan import Payload, Request, Rest, plan_operation, trajectory
from tmp.motion.requests import Cell
from tmp.motion.results import MotionKey, MotionResult, MotionStatus
from tmp.motion.sim import Simulation
from tmp.motion.transforms import rows, translation
from tmp.pipeline import find_recipe, load_design

TABLE = Path(__file__).resolve().parents[3] / "tasks" / "table.yaml"
BRACKET, SPOT = "T1", "spot_2"
TRANSFER = [
    "neutral-pregrasp",
    "approach",
    "close",
    "lift",
    "transit",
    "place",
    "open",
    "retreat",
    "neutral-return",
]
DOWN = (0.0, 0.0, -1.0)
# Moves of the table known to work (element, spot, turn, context), tried in order.
MOVES = [
    ("D_4", "spot_3", 180, ("P",)),
    ("D_2", "spot_3", 180, ("P",)),
    ("D_4", "spot_1", 180, ("P",)),
]


@pytest.fixture(scope="module")
def table():
    task, design = load_design(TABLE)
    return load_geometry(TABLE), find_recipe(task, design, None)


def _cell(sim, table) -> Cell:
    geometry, recipe = table
    return Cell(sim, geometry, recipe)


@pytest.fixture(scope="module")
def world(cell, table):
    """One simulation with the table's parts in storage."""
    with Simulation(cell) as sim:
        yield _cell(sim, table)


@pytest.fixture(scope="module")
def transfer(world) -> MotionResult:
    result = world.transfer_to_bay(BRACKET, SPOT)
    assert result.ok, result.reason
    return result


def _path_segments(result):
    return [s for s in result.segments if s.edges]


def _edges(result):
    return [e for s in result.segments for e in s.edges]


# -- a transfer -----------------------------------------------------------------------


def test_a_bracket_transfer_to_a_spot_bay_is_ok(transfer, world):
    assert transfer.status is MotionStatus.OK and transfer.reason == ""
    key = transfer.key
    assert (key.kind, key.part, key.slot, key.spot) == ("transfer", BRACKET, BRACKET, SPOT)
    assert key.bay == bay_index(world.units[world.unit_of[world.host[BRACKET]]], BRACKET)
    assert transfer.grasp in {g.name for g in world.storage_grasps(BRACKET)}


def test_the_transfer_segments_come_in_order(transfer):
    assert [s.label for s in transfer.segments] == TRANSFER
    gripper = {s.label: s for s in transfer.segments if s.gripper is not None}
    assert set(gripper) == {"close", "open"}
    close, open_ = gripper["close"].gripper, gripper["open"].gripper
    assert close[0] > close[1] and open_ == (close[1], close[0])  # closes on it, opens back
    for s in transfer.segments:
        assert bool(s.edges) is (s.gripper is None), s.label


def test_the_transfer_durations_are_positive_and_sum_to_the_whole(transfer, cell):
    assert transfer.duration > 0
    for s in transfer.segments:
        assert s.duration > 0, s.label
        if s.edges:
            assert s.duration == pytest.approx(sum(e.duration for e in s.edges), abs=1e-9)
            assert all(e.duration > 0 for e in s.edges)
    total = sum(s.duration for s in transfer.segments)
    assert transfer.duration == pytest.approx(total, abs=1e-9)
    neutral = sum(
        s.duration for s in transfer.segments if s.label in ("neutral-pregrasp", "neutral-return")
    )
    assert transfer.neutral_time == pytest.approx(neutral, abs=1e-9)
    close = next(s for s in transfer.segments if s.label == "close")
    width, opening = close.gripper[1], close.gripper[0]
    assert close.duration == pytest.approx((opening - width) / cell.motion.gripper_speed)
    # The same edges at the joint limits alone (no cap) are never slower.
    assert 0 < transfer.bound <= transfer.duration + 1e-9


def test_the_transfer_edges_join_from_neutral_to_neutral(transfer, world):
    edges = _edges(transfer)
    for a, b in zip(edges, edges[1:], strict=False):
        assert a.qb == b.qa
    for e in edges:
        assert e.qa != e.qb
        assert e.s[0] == 0.0 and e.s[-1] == pytest.approx(1.0, abs=1e-9)
        assert e.sd[0] == pytest.approx(0.0, abs=1e-9)  # from rest
        assert e.sd[-1] == pytest.approx(0.0, abs=1e-9)  # to rest
        assert np.all(np.diff(e.s) > 0)
    neutral = world.sim.neutral
    assert transfer.start == pytest.approx(neutral, abs=1e-12)
    assert transfer.end == pytest.approx(neutral, abs=1e-12)


def test_the_transfer_is_within_its_limits_and_certified(transfer, cell):
    checks = transfer.checks
    assert checks.velocity <= 1.001
    assert checks.acceleration <= 1.001
    assert checks.cap <= 1.001
    assert checks.velocity > 0  # it was checked
    for s in _path_segments(transfer):
        assert s.clearance is not None and s.clearance >= cell.motion.min_clearance, s.label


def test_the_transfer_enters_storage_and_the_spot(transfer):
    assert {"storage", SPOT} <= set(transfer.zones)
    assert list(transfer.zones) == sorted(transfer.zones)


def test_the_transfer_trajectory_runs_from_neutral_to_neutral(transfer, world):
    hz = 100
    t, q = trajectory(transfer, hz)
    assert t[0] == 0.0
    assert np.all(np.diff(t) > 0)
    assert t[-1] == pytest.approx(transfer.duration, abs=1e-6)
    assert q.shape == (len(t), 6)
    neutral = np.asarray(world.sim.neutral)
    assert np.allclose(q[0], neutral, atol=1e-9)
    assert np.allclose(q[-1], neutral, atol=1e-9)
    # The joint speeds within the limits (chords of the samples).
    speed = np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None]
    assert np.all(speed <= np.asarray(world.sim.limits.velocity) * 1.01)


def test_the_trajectory_stands_still_while_the_gripper_acts(transfer):
    t, q = trajectory(transfer, 100)
    clock = 0.0
    for s in transfer.segments:
        if s.gripper is not None:
            inside = (t >= clock - 1e-9) & (t <= clock + s.duration + 1e-9)
            assert inside.sum() >= 2, s.label
            assert np.allclose(q[inside], q[inside][0], atol=1e-12), s.label
        clock += s.duration


# -- determinism ----------------------------------------------------------------------


def _motion(result: MotionResult):
    """Everything of a result but the computing times."""
    return dataclasses.replace(result, compute=type(result.compute)())


def test_the_same_request_planned_twice_is_the_same_motion(world, transfer):
    again = world.transfer_to_bay(BRACKET, SPOT)
    assert _motion(again) == _motion(transfer)
    assert [e.qa for e in _edges(again)] == [e.qa for e in _edges(transfer)]
    assert [s.duration for s in again.segments] == [s.duration for s in transfer.segments]


def test_a_fresh_simulation_plans_the_same_motion(cell, table, transfer):
    with Simulation(cell) as sim:
        fresh = _cell(sim, table).transfer_to_bay(BRACKET, SPOT)
    assert _motion(fresh) == _motion(transfer)


@pytest.mark.slow
def test_a_planned_transit_is_deterministic(world):
    """F3 to spot_3's bay has a blocked straight transit: the planner's path (seeded,
    with a fixed budget) is the same on a second run (about 7 s each)."""
    first = world.transfer_to_bay("F3", "spot_3")
    assert first.ok, first.reason
    transit = next(s for s in first.segments if s.label == "transit")
    assert len(transit.edges) > 1  # planned, not a straight line
    again = world.transfer_to_bay("F3", "spot_3")
    assert _motion(again) == _motion(first)


# -- impossible operations ------------------------------------------------------------


def _storage_request(world: Cell, place: Rest, hold: bool = False, key=None, grasps=None):
    """The bracket from its storage slot to ``place``, by hand."""
    slot = world.storage.slot(BRACKET)
    spec = slot.part.spec
    payload = Payload(BRACKET, spec, ((BRACKET, spec, rows(np.eye(4))),))
    pick = Rest(rows(slot.matrix), DOWN, world.cell.motion.lift, world.touching((BRACKET,)))
    key = key or MotionKey("transfer", BRACKET, BRACKET, SPOT)
    grasps = world.storage_grasps(BRACKET) if grasps is None else grasps
    return Request(key, payload, pick, place, tuple(grasps), hold)


def test_a_place_out_of_reach_is_impossible_with_its_reason(world):
    far = translation(2.0, 0.0, 1.0)
    request = _storage_request(world, Rest(rows(far), DOWN, 0.05, ()))
    (result,) = plan_operation(world.sim, request)
    assert result.status is MotionStatus.IMPOSSIBLE and not result.ok
    assert result.reason.startswith(f"{BRACKET}: no grasp of {len(request.grasps)} works")
    assert "place: out of reach" in result.reason
    assert result.segments == () and result.duration == 0.0
    assert result.key == request.key
    # With hold, both the move and its retreat are impossible, for the same reason.
    held = dataclasses.replace(request, hold=True)
    move, retreat = plan_operation(world.sim, held)
    assert move.status is retreat.status is MotionStatus.IMPOSSIBLE
    assert retreat.key == dataclasses.replace(request.key, kind="retreat")
    assert move.reason == retreat.reason == result.reason
    assert world.sim.held == {}


def _bay_place(world: Cell):
    unit = world.units[world.unit_of[world.host[BRACKET]]]
    places = bracket_bay_poses(
        world.cell.spot(SPOT).pose.matrix,
        world.cell.spot_fixture.bracket_bay,
        world.geo.spec(BRACKET),
    )
    return places[bay_index(unit, BRACKET)]


def test_a_blocked_place_is_impossible_with_its_reason(world):
    place = _bay_place(world)
    above = translation(*place[:3, 3]) @ translation(0.0, 0.0, 0.07)
    world.sim.add_box("blocker", (0.12, 0.12, 0.01), above)
    try:
        result = world.transfer_to_bay(BRACKET, SPOT)
    finally:
        world.sim.remove("blocker")
    assert result.status is MotionStatus.IMPOSSIBLE
    assert result.reason.startswith(f"{BRACKET}: no grasp of")
    assert "place" in result.reason and "blocker" in result.reason, result.reason


# -- hold -----------------------------------------------------------------------------


def _check_hold(move: MotionResult, retreat: MotionResult, neutral, last: str) -> None:
    assert move.ok, move.reason
    assert retreat.ok, retreat.reason
    assert move.key.kind != "retreat" and retreat.key.kind == "retreat"
    assert dataclasses.replace(retreat.key, kind=move.key.kind) == move.key
    labels = [s.label for s in move.segments]
    assert labels == ["neutral-pregrasp", "approach", "close", "lift", "transit", last]
    assert "open" not in labels
    grippers = [s.gripper for s in move.segments if s.gripper is not None]
    assert len(grippers) == 1 and grippers[0][1] < grippers[0][0]  # it ends closed
    assert [s.label for s in retreat.segments] == ["open", "retreat", "neutral-return"]
    opening = retreat.segments[0].gripper
    assert opening == (grippers[0][1], grippers[0][0])
    assert retreat.start == move.end  # the retreat starts where the move stopped
    assert _edges(retreat)[0].qa == _edges(move)[-1].qb
    assert move.start == pytest.approx(neutral, abs=1e-12)
    assert retreat.end == pytest.approx(neutral, abs=1e-12)
    for r in (move, retreat):
        assert r.duration == pytest.approx(sum(s.duration for s in r.segments), abs=1e-9)
        assert all(s.duration > 0 for s in r.segments)
        assert max(r.checks.velocity, r.checks.acceleration, r.checks.cap) <= 1.001


def test_a_hand_made_hold_request_splits_the_transfer(world, transfer):
    """The bracket from storage onto its bay, held there: the move and the retreat are
    the transfer's own segments, cut before the opening."""
    unit = world.units[world.unit_of[world.host[BRACKET]]]
    context = {n: m for n, m in world.unit_at_spot(unit, SPOT, 0).items() if n not in unit.brackets}
    places = bracket_bay_poses(
        world.cell.spot(SPOT).pose.matrix,
        world.cell.spot_fixture.bracket_bay,
        world.geo.spec(BRACKET),
    )
    for other in unit.brackets:
        if other != BRACKET:
            context[other] = places[bay_index(unit, other)]
    place = places[bay_index(unit, BRACKET)]
    with world.placed(context):
        with world.placed({BRACKET: place}):
            support = world.touching((BRACKET,))
        rest = Rest(rows(place), DOWN, world.cell.motion.lift, support)
        key = dataclasses.replace(transfer.key, kind="move")
        results = plan_operation(world.sim, _storage_request(world, rest, True, key))
    assert len(results) == 2
    move, retreat = results
    _check_hold(move, retreat, world.sim.neutral, "place")
    assert move.grasp == retreat.grasp == transfer.grasp
    assert [*move.segments, *retreat.segments] == list(transfer.segments)
    assert move.duration + retreat.duration == pytest.approx(transfer.duration, abs=1e-9)
    assert set(move.zones) | set(retreat.zones) == set(transfer.zones)


@pytest.fixture(scope="module")
def held_move(world):
    tried = []
    for body, spot, turn, context in MOVES:
        results = world.move(body, spot, turn, context, hold=True)
        if results[0].ok:
            return results
        tried.append(f"{body}@{spot}/turn{turn}: {results[0].reason[:200]}")
    pytest.skip("no move of the table is ok: " + " | ".join(tried))


def test_a_held_move_ends_inserted_and_closed_and_its_retreat_follows(world, held_move):
    assert len(held_move) == 2
    move, retreat = held_move
    assert move.key.kind == "move"
    _check_hold(move, retreat, world.sim.neutral, "insert")


def test_the_insertion_keeps_to_the_insertion_speed(world, held_move):
    move, _retreat = held_move
    insert = move.segments[-1]
    sim = world.sim
    tool = []
    for e in insert.edges:
        one = dataclasses.replace(move, segments=(dataclasses.replace(insert, edges=(e,)),))
        t, q = trajectory(one, 200)
        p = np.array([sim.world_from_tool(c)[:3, 3] for c in q])
        tool.append(np.linalg.norm(np.diff(p, axis=0), axis=1) / np.diff(t))
    assert np.max(np.concatenate(tool)) <= world.cell.motion.insertion_speed * 1.01


def test_the_retreat_trajectory_starts_at_zero_where_the_move_stopped(held_move):
    move, retreat = held_move
    t, q = trajectory(retreat, 100)
    assert t[0] == 0.0
    assert np.allclose(q[0], move.end, atol=1e-12)
    assert t[-1] == pytest.approx(retreat.duration, abs=1e-6)


# -- state between grasps -------------------------------------------------------------


def test_planning_leaves_the_simulation_as_it_was(world, transfer):
    sim = world.sim
    q, opening = sim.q(), sim.opening()
    poses = {n: sim.pose(n) for n in sim.bodies}
    world.transfer_to_bay(BRACKET, SPOT)
    assert sim.q() == pytest.approx(q, abs=1e-12)
    assert sim.opening() == pytest.approx(opening, abs=1e-12)
    assert sim.held == {}
    for n, m in poses.items():
        assert np.allclose(sim.pose(n), m, atol=1e-9), n


def test_a_grasp_failing_after_the_lift_leaves_nothing_held_for_the_next(world, monkeypatch):
    """The same grasp twice, failing at the pre-place (out of reach, 1.5 m above a place
    in reach): both tries must fail for the same reason, and nothing is held at a
    grasp's start."""
    slot = world.storage.slot(BRACKET)
    place = Rest(rows(translation(0, 0, 0.02) @ slot.matrix), DOWN, 1.5, ())
    g = world.storage_grasps(BRACKET)[0]
    request = _storage_request(world, place, grasps=(g, g))
    held_at_start = []
    original = plan_module.OperationPlanner.transit

    def spy(self, qa, qb, mode, what):
        if what == "neutral → pre-grasp":  # the first path of each grasp
            held_at_start.append(sorted(self.sim.held))
        return original(self, qa, qb, mode, what)

    monkeypatch.setattr(plan_module.OperationPlanner, "transit", spy)
    (result,) = plan_operation(world.sim, request)
    assert not result.ok
    assert held_at_start == [[], []]
    first, second = result.reason.split(f"{g.name}: ")[1:]
    assert "pre-place: out of reach" in first
    assert first.rstrip("; ") == second.rstrip(")")


def test_a_dowel_turned_on_its_cradle_is_picked_turned_from_storage(world):
    # Turned 180 degrees about its own axis, a dowel is the same solid: the storage pose
    # takes the turn, so a grasp from above in storage is from above on the cradle too.
    import math

    from tmp.motion.placements import world_from_spot_component
    from tmp.motion.transforms import rot_z

    part, spot = "D_2", "spot_2"
    result = world.transfer_to_spot(part, spot, 180)
    assert result.ok, result.reason
    grasp = next(g for g in world.storage_grasps(part, 180) if g.name == result.grasp)
    spec = world.geo.spec(part)
    on_cradle = world_from_spot_component(world.cell, spot, spec) @ rot_z(math.radians(180))
    assert (world.storage_pose(part, 180) @ grasp.matrix)[2, 2] < -0.9
    assert (on_cradle @ grasp.matrix)[2, 2] < -0.9
    # The same grasp, unturned in storage, would come from below on the turned cradle.
    assert (world.storage_pose(part) @ grasp.matrix)[2, 2] > 0.9


# -- the fullest context of a transfer ------------------------------------------------


def test_the_fullest_context_stands_in_for_every_plan_and_goes_away(world, transfer):
    """While a part is transferred to a spot, every other spot holds the bulkiest
    element at both turns and a full bay of the bulkiest bracket, the destination's bay
    the part's own brackets, and the object area the complete object, as stand-in
    bodies taken out afterwards; the transfer's key names that context."""
    before = set(world.sim.bodies)
    with world.fullest(SPOT) as context:
        ghosts = {n for n in world.sim.bodies if n.startswith("ghost:")}
        others = sorted({s.name for s in world.cell.build_spots} - {SPOT})
        assert context == (
            *(f"{s}:{world.bulkiest}" for s in others),
            *(f"{s}:bay:{world.bulkiest_bracket}" for s in others),
            "object:complete",
        )
        every_part = {n for u in world.units.values() for n in (*u.components, *u.brackets)}
        assert {f"ghost:object:{n}" for n in every_part} <= ghosts
        bulk = world.units[world.bulkiest]
        for s in others:
            for turn in (0, 180):
                names = (*bulk.components, *bulk.brackets)
                assert {f"ghost:{s}:{turn}:{n}" for n in names} <= ghosts
            count = world.cell.spot_fixture.bracket_bay.count
            assert {f"ghost:{s}:bay{i}" for i in range(count)} <= ghosts
        # The stand-ins are where they say: the object's at their places in it.
        name = next(iter(world.units))
        placed = world.unit_in_object(world.units[name])[name]
        assert np.allclose(world.sim.pose(f"ghost:object:{name}"), placed)
        turned = world.unit_at_spot(bulk, others[0], 180)[world.bulkiest]
        assert np.allclose(world.sim.pose(f"ghost:{others[0]}:180:{world.bulkiest}"), turned)
    assert set(world.sim.bodies) == before
    assert transfer.key.context == context
    # A body's transfer onto the cradle: its own brackets may wait in the bay already.
    host = next(b for b, u in world.units.items() if u.brackets)
    own = world.units[host].brackets
    with world.fullest(SPOT, host) as context:
        assert f"{SPOT}:bay:{','.join(own)}" in context
        assert {f"ghost:{SPOT}:{x}" for x in own} <= set(world.sim.bodies)
    assert set(world.sim.bodies) == before
