"""The Simulation context manager: client ownership, bodies, collisions, IK."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tmp.errors import MotionError
from tmp.motion.errors import SimulationClosedError, UnknownBodyError
from tmp.motion.sim import Simulation
from tmp.motion.transforms import frame_from_axes, translation


def test_the_client_is_closed_on_exit(cell):
    with Simulation(cell) as s:
        assert s.connected
    assert not s.connected
    with pytest.raises(SimulationClosedError, match="inside `with Simulation"):
        s.q()


def test_the_client_is_closed_when_the_block_raises(cell):
    with pytest.raises(RuntimeError), Simulation(cell) as s:
        raise RuntimeError("boom")
    assert not s.connected


def test_two_simulations_are_independent(cell):
    with Simulation(cell) as a, Simulation(cell) as b:
        assert a.client != b.client
        a.set_q((0.1, -1.0, 1.0, 0.0, 0.5, 0.0))
        assert b.q() == pytest.approx(cell.robot.neutral)


def test_the_robot_starts_at_neutral_without_collisions(sim, cell):
    assert sim.q() == pytest.approx(cell.robot.neutral)
    assert sim.collisions() == []


def test_neutral_is_outside_every_zone_with_the_tool_down(sim, cell):
    tool = sim.world_from_tool(cell.robot.neutral)
    assert cell.zones_at(tool[:3, 3]) == ()
    assert cell.tcp_speed_cap(tool[:3, 3]) is None
    assert tool[:3, 2] == pytest.approx((0.0, 0.0, -1.0), abs=1e-9)


def test_world_from_tool_matches_pybullet(sim):
    q = (0.3, -1.3, 1.6, -1.8, -1.5, 0.4)
    with sim.saved():
        sim.set_q(q)
        assert np.allclose(sim.world_from_tool(), sim.link_pose("tool"), atol=1e-6)


def test_saved_restores_joints_and_bodies(sim):
    sim.add_box("crate", (0.1, 0.1, 0.1), translation(0.5, 0.0, 1.0))
    before_q, before_pose = sim.q(), sim.pose("crate")
    with sim.saved():
        sim.set_q((0.0,) * 6)
        sim.set_pose("crate", translation(0.0, 0.0, 3.0))
    assert sim.q() == pytest.approx(before_q)
    assert np.allclose(sim.pose("crate"), before_pose)
    sim.remove("crate")


def test_unknown_bodies_are_typed_errors(sim):
    with pytest.raises(UnknownBodyError, match="no body called 'ghost'"):
        sim.pose("ghost")
    assert issubclass(UnknownBodyError, MotionError)


def test_a_box_in_the_way_is_reported_by_name(sim):
    # Between the open fingers there is room; 8 cm up the tool axis is the gripper's body.
    sim.add_box("between", (0.05, 0.05, 0.05), sim.world_from_tool())
    assert sim.collisions() == []
    sim.remove("between")
    sim.add_box("intruder", (0.05, 0.05, 0.05), sim.world_from_tool() @ translation(0, 0, -0.08))
    try:
        hits = sim.collisions()
        assert hits and hits[0].b == "intruder"
        assert "hits intruder" in str(hits[0])
        assert sim.collisions(ignore=["intruder"]) == []
    finally:
        sim.remove("intruder")


def test_ik_out_of_reach_is_a_result_with_a_reason(sim):
    far = frame_from_axes((2.0, 0.0, 1.0), (1, 0, 0), (0, 0, -1))
    result = sim.ik(far)
    assert not result.ok and result.q is None
    assert result.reason.startswith("out of reach")


def test_ik_into_the_table_reports_the_collision(sim):
    into = frame_from_axes(
        (0.5, 0.3, 0.70), (1, 0, 0), (0, 0, -1)
    )  # 5 cm under the workstation's top
    result = sim.ik(into)
    assert not result.ok
    assert "solutions collide" in result.reason and "workstation" in result.reason
    assert len(result.rejected) == result.tried


@pytest.mark.parametrize("k", range(12))
def test_ik_round_trip_on_reachable_poses(sim, k):
    rng = np.random.default_rng(500 + k)
    while True:  # a random collision-free configuration gives a reachable pose
        q = rng.uniform(-math.pi, math.pi, 6)
        if not sim.in_collision(q):
            break
    target = sim.world_from_tool(q)
    result = sim.ik(target)
    assert result.ok, result.reason
    assert result.residual[0] < 1e-9 and result.residual[1] < 1e-9
    assert np.allclose(sim.world_from_tool(result.q), target, atol=1e-9)
    assert not sim.in_collision(result.q)
    # The seed decides among the solutions: seeded with q, it returns q itself.
    seeded = sim.ik(target, seed=q)
    assert np.allclose(seeded.q, q, atol=1e-7)


def test_ik_leaves_the_state_alone(sim):
    before = sim.q()
    sim.ik(sim.world_from_tool((0.2, -1.2, 1.5, -1.9, -1.6, 0.0)))
    assert sim.q() == pytest.approx(before)


def test_numeric_ik_agrees_with_the_analytic_one(sim):
    q = (-0.6, -1.4, 1.7, -1.9, -1.57, 0.3)
    target = sim.world_from_tool(q)
    numeric = sim.ik_numeric(target, seed=q, rng=np.random.default_rng(1))
    assert numeric.ok, numeric.reason
    assert np.allclose(sim.world_from_tool(numeric.q), target, atol=1e-4)


def test_markers_change_no_query(sim):
    sim.add_marker("ghost_box", "box", (2.0, 2.0, 2.0), translation(0.0, 0.0, 1.0), (1, 0, 0, 1))
    try:
        assert sim.collisions() == []
    finally:
        sim.remove("ghost_box")


def test_scratch_takes_out_what_was_added_inside_and_keeps_the_rest(sim):
    kept = set(sim.bodies)
    with pytest.raises(UnknownBodyError), sim.scratch():
        sim.add_box("scratch_a", (0.01, 0.01, 0.01), translation(2.0, 2.0, 0.1))
        assert "scratch_a" in sim.bodies
        sim.add_box("scratch_a", (0.01, 0.01, 0.01), translation(2.0, 2.0, 0.1))  # a duplicate
    assert set(sim.bodies) == kept
