"""Collision certificates of straight joint segments (tmp.motion.certify).

- :class:`SweepBound`: on random configurations and joint steps, no point of the arm,
  the gripper (fingers at full stroke) or a payload moves farther than the bound allows;
  the points are measured independently of the bound's boxes (the DH frame origins, the
  tool point, the corners and rims of pybullet's own collision shapes, payload corners);
- :func:`certify_segment`: a box on the joint line, a box only the open fingers reach,
  a box only a held part reaches are collisions (the pair named); so is a box closer
  than ``min_clearance`` that does not touch; a free segment is certified with its
  clearance, and a certified segment keeps half the clearance between its checks;
- :class:`CheckMode` ``touching``: a held part may touch its support only while the tool
  is within ``margin`` of ``near``;
- zones: a segment that takes the tool over a build spot reports that spot's zone.
"""

from __future__ import annotations

import contextlib
import re

import numpy as np
import pybullet as pb
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tmp.motion.certify import (
    MAX_STEP,
    CheckMode,
    SweepBound,
    certify_segment,
    zone_boxes,
)
from tmp.motion.components import panel
from tmp.motion.kinematics import fk, fk_frames
from tmp.motion.transforms import from_position_quaternion, translation
from tmp.motion.urdf import RG2, flange_from_tool

MIN = 0.002  # the default cell's min_clearance, checked below
FLANGE_FROM_TOOL = flange_from_tool(RG2)
PLATE = panel("test_plate", (0.10, 0.08, 0.01))
PLATE_AT = translation(0.0, 0.0, 0.10)  # tool_from_plate: 10 cm beyond the TCP


def _box_corners(size, m) -> np.ndarray:
    half = np.asarray(size, dtype=float) / 2
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    local = np.c_[signs * half, np.ones(8)]
    return (np.asarray(m) @ local.T).T[:, :3]


PLATE_FLANGE_POINTS = _box_corners(PLATE.size, FLANGE_FROM_TOOL @ PLATE_AT)


@pytest.fixture(scope="module")
def bare():
    return SweepBound()


@pytest.fixture(scope="module")
def carrying():
    return SweepBound(PLATE_FLANGE_POINTS)


def test_the_cell_has_the_expected_min_clearance(cell):
    assert cell.motion.min_clearance == MIN


# -- the sweep bound ------------------------------------------------------------------


def _shape_points(sim) -> np.ndarray:
    """Points on the robot's own pybullet collision shapes at the current configuration
    (box corners; cylinder rims, 12 per end), world frame; the fingers as they are."""
    c = sim.client
    out = []
    for link in sim.link_names:
        if link == -1:
            pos, orn = pb.getBasePositionAndOrientation(sim.robot, physicsClientId=c)
        else:
            state = pb.getLinkState(
                sim.robot, link, computeForwardKinematics=True, physicsClientId=c
            )
            pos, orn = state[0], state[1]
        world_from_link = from_position_quaternion(pos, orn)
        for shape in pb.getCollisionShapeData(sim.robot, link, physicsClientId=c):
            kind, dims, lpos, lorn = shape[2], shape[3], shape[5], shape[6]
            m = world_from_link @ from_position_quaternion(lpos, lorn)
            if kind == pb.GEOM_BOX:
                out.extend(_box_corners(dims, m))
            elif kind == pb.GEOM_CYLINDER:
                length, radius = dims[0], dims[1]
                for a in np.linspace(0, 2 * np.pi, 12, endpoint=False):
                    for z in (-length / 2, length / 2):
                        p = m @ np.array([radius * np.cos(a), radius * np.sin(a), z, 1.0])
                        out.append(p[:3])
            else:  # pragma: no cover - the generated URDF has boxes and cylinders only
                raise AssertionError(f"unexpected shape type {kind}")
    return np.array(out)


def test_shape_points_lie_on_the_robot(sim):
    """The sampler of the collision shapes is right: each point it gives is on the
    surface of one of the robot's shapes (a 1 mm probe there touches the robot), and
    the points stay inside the links' boxes."""
    with sim.saved():
        sim.set_q((0.3, -1.3, 1.6, -1.8, -1.5, 0.4))
        pts = _shape_points(sim)
        boxes = sim.boxes()
        lo = np.min([b[0] for b in boxes.values()], axis=0)
        hi = np.max([b[1] for b in boxes.values()], axis=0)
        assert np.all(pts >= lo - 1e-3) and np.all(pts <= hi + 1e-3)
        sim.add_box("probe", (0.001, 0.001, 0.001), translation(*pts[0]))
        try:
            for p in pts[::3]:
                sim.set_pose("probe", translation(*p))
                found = pb.getClosestPoints(
                    sim.robot, sim.body("probe"), 0.01, physicsClientId=sim.client
                )
                assert min(c[8] for c in found) <= 1e-3, p
        finally:
            sim.remove("probe")


def _dh_points(q, payload: np.ndarray) -> np.ndarray:
    """The DH frame origins, the tool point, the fingertips at full stroke, the payload
    (flange frame), base frame."""
    frames = fk_frames(q)
    flange = fk(q)
    tips = [
        (x * RG2.finger_size[0] / 2, y * (RG2.stroke / 2 + RG2.finger_size[1]), RG2.length)
        for x in (-1, 1)
        for y in (-1, 1)
    ]
    local = np.array([*FLANGE_FROM_TOOL[:3, 3][None], *tips, *payload])
    on_flange = (flange[:3, :3] @ local.T).T + flange[:3, 3]
    return np.array([*(f[:3, 3] for f in frames), *on_flange])


def _all_points(sim, q, payload) -> np.ndarray:
    sim.set_q(q)
    world = _shape_points(sim)
    base = _dh_points(q, payload)
    world_from_base = sim.world_from_base
    return np.concatenate([world, (world_from_base[:3, :3] @ base.T).T + world_from_base[:3, 3]])


angles = st.floats(-np.pi, np.pi, allow_nan=False)
turns = st.floats(-0.3, 0.3, allow_nan=False)


@given(
    q=st.lists(angles, min_size=6, max_size=6),
    dq=st.lists(turns, min_size=6, max_size=6),
    allowed=st.floats(1e-4, 0.05),
    carry=st.booleans(),
)
def test_no_point_moves_more_than_the_sweep_bound(sim, bare, carrying, q, dq, allowed, carry):
    q, dq = np.asarray(q), np.asarray(dq)
    bound, payload = (carrying, PLATE_FLANGE_POINTS) if carry else (bare, np.zeros((0, 3)))
    f = bound.step(q, dq, allowed)
    assert f > 0.0
    with sim.saved():
        sim.set_opening(RG2.stroke)
        start = _all_points(sim, q, payload)
        for t in (f / 3, f / 2, f):
            moved = np.linalg.norm(_all_points(sim, q + t * dq, payload) - start, axis=1)
            assert moved.max() <= allowed + 1e-12, (t / f, moved.max(), allowed)


@pytest.mark.parametrize("joint", range(6))
def test_the_sweep_bound_is_not_vacuous(sim, bare, joint):
    """Turning one joint by the step, the farthest point moves at least a fifth of what
    is allowed (a bound of zero steps would pass the test above)."""
    q = np.array((0.3, -1.3, 1.6, -1.8, -1.5, 0.4))
    dq = np.zeros(6)
    dq[joint] = 0.2
    allowed = 0.005
    f = bare.step(q, dq, allowed)
    with sim.saved():
        sim.set_opening(RG2.stroke)
        start = _all_points(sim, q, np.zeros((0, 3)))
        moved = np.linalg.norm(_all_points(sim, q + f * dq, np.zeros((0, 3))) - start, axis=1)
    assert allowed / 5 <= moved.max() <= allowed


def test_a_zero_step_is_the_whole_segment(bare):
    assert bare.step(np.zeros(6), np.zeros(6), 0.001) == 1.0


# -- certify_segment ------------------------------------------------------------------


@contextlib.contextmanager
def boxes(sim, *items):
    """Boxes (name, size, world_from_box) added for one test and removed after it."""
    with sim.scratch():
        for name, size, m in items:
            sim.add_box(name, size, m)
        yield


@contextlib.contextmanager
def holding(sim, name, spec, tool_from_part, q):
    """A part added at the tool at ``q`` and held there; let go and removed after."""
    sim.add_part(name, spec, sim.world_from_tool(q) @ tool_from_part)
    try:
        with sim.saved():
            sim.hold({name: tool_from_part})
            yield
    finally:
        sim.release()
        sim.remove(name)


def _tool_down(sim, xyz) -> np.ndarray:
    """World_from_tool with the neutral tool orientation (tool z down) at ``xyz``."""
    m = np.array(sim.world_from_tool(sim.neutral))
    m[:3, 3] = xyz
    return m


def _q(sim, xyz, seed=None) -> np.ndarray:
    r = sim.ik(_tool_down(sim, xyz), seed)
    assert r.ok, r.reason
    return np.asarray(r.q)


def _world_from(sim, q, local) -> np.ndarray:
    """``world_from_tool(q) @ local``."""
    return sim.world_from_tool(q) @ local


# Free space behind the robot, away from storage, the spots and the object; the tool
# moves along world x, which is about its own -x (not the closing direction y).
A, B = (-0.6, 0.1, 0.95), (-0.4, 0.1, 0.95)


@pytest.fixture(scope="module")
def line(sim):
    """Two free configurations, the tool down at A and at B (20 cm apart along x)."""
    qa = _q(sim, A)
    qb = _q(sim, B, qa)
    assert np.max(np.abs(qb - qa)) < 1.0
    return qa, qb


def _certify(sim, qa, qb, bound, mode=None, zones=()):
    mode = CheckMode() if mode is None else mode
    with sim.saved():
        return certify_segment(sim, qa, qb, mode, bound, MIN, zones)


def test_a_free_segment_is_certified_with_its_clearance(sim, bare, line):
    qa, qb = line
    before = sim.q()
    cert = _certify(sim, qa, qb, bare)
    assert cert.ok, cert.reason
    assert cert.reason == ""
    assert MIN <= cert.clearance <= MAX_STEP + MIN / 2 + 1e-12
    assert cert.checks > 10  # walked, not only its ends
    assert sim.q() == pytest.approx(before)  # the arm is left where it was


def test_a_box_on_the_joint_line_is_a_collision_named_by_its_pair(sim, bare, line):
    qa, qb = line
    mid = (qa + qb) / 2
    body = _world_from(sim, mid, translation(0, 0, -0.11))  # inside the gripper's body
    with boxes(sim, ("obstacle", (0.03, 0.03, 0.03), body)):
        assert _certify(sim, qa, qa, bare).ok  # the ends are free
        assert _certify(sim, qb, qb, bare).ok
        cert = _certify(sim, qa, qb, bare)
    assert not cert.ok
    assert re.search(r"robot:\w+ \| obstacle", cert.reason), cert.reason
    s = float(re.search(r"at s = ([0-9.]+)", cert.reason).group(1))
    assert 0.0 < s < 1.0
    assert cert.clearance < MIN


def _finger_box(sim, q):
    """A thin box where the left finger is at full stroke at ``q``, 6 cm off the tool axis."""
    y = RG2.stroke / 2 + RG2.finger_size[1] / 2
    return ("thin", (0.01, 0.004, 0.01), _world_from(sim, q, translation(0.0, y, 0.0)))


def test_only_the_open_fingers_touch_a_box_beside_the_tool(sim, bare, line):
    qa, qb = line
    mid = (qa + qb) / 2
    with boxes(sim, _finger_box(sim, mid)), sim.saved():
        sim.set_opening(0.0)
        closed = _certify(sim, qa, qb, bare)
        sim.set_opening(RG2.stroke)
        opened = _certify(sim, qa, qb, bare)
    assert closed.ok, closed.reason
    assert not opened.ok
    assert re.search(r"robot:finger_left \| thin", opened.reason), opened.reason


def test_only_a_held_part_hits_a_box_beyond_the_fingertips(sim, bare, carrying, line):
    qa, qb = line
    mid = (qa + qb) / 2
    below = ("low", (0.03, 0.03, 0.03), _world_from(sim, mid, PLATE_AT))
    with boxes(sim, below):
        bare_cert = _certify(sim, qa, qb, bare)
        with holding(sim, "plate", PLATE, PLATE_AT, qa):
            held_cert = _certify(sim, qa, qb, carrying)
    assert bare_cert.ok, bare_cert.reason
    assert not held_cert.ok
    assert "plate | low" in held_cert.reason, held_cert.reason


def test_a_held_part_in_free_space_is_certified(sim, carrying, line):
    qa, qb = line
    with holding(sim, "plate", PLATE, PLATE_AT, qa):
        cert = _certify(sim, qa, qb, carrying)
    assert cert.ok, cert.reason


@pytest.mark.parametrize(("gap", "ok"), [(0.001, False), (0.0019, False), (0.003, True)])
def test_a_box_closer_than_min_clearance_is_a_collision(sim, bare, line, gap, ok):
    """A cube under the closed fingertips, its top ``gap`` below them: not touching, but
    closer than 2 mm is a collision; 3 mm is free, and the clearance is the gap."""
    qa, _qb = line
    tip = RG2.fingertip_beyond_tcp
    cube = ("cube", (0.02, 0.02, 0.02), _world_from(sim, qa, translation(0, 0, tip + gap + 0.01)))
    with boxes(sim, cube), sim.saved():
        sim.set_opening(0.0)
        cert = _certify(sim, qa, qa, bare)
    assert cert.ok is ok, cert.reason
    assert cert.clearance == pytest.approx(gap, abs=1e-4)
    if not ok:
        assert "| cube" in cert.reason
        assert "overlap" not in cert.reason  # they do not touch


def _clearances(sim, qa, qb, n=150, horizon=0.05):
    out = []
    with sim.saved():
        for s in np.linspace(0.0, 1.0, n):
            sim.set_q(qa + s * (qb - qa))
            out.append(sim.clearance(horizon)[0])
    return np.array(out)


@pytest.mark.parametrize("gap", [0.0015, 0.003, 0.006, 0.012])
def test_a_certified_segment_keeps_half_the_clearance_between_checks(sim, bare, line, gap):
    """A cube near the middle of the line, just below the path of the closed fingertips:
    when the segment is certified, dense samples never come closer than min_clearance / 2;
    when it is not, some sample is closer than min_clearance."""
    qa, qb = line
    mid = (qa + qb) / 2
    tip = RG2.fingertip_beyond_tcp
    cube = ("cube", (0.02, 0.02, 0.02), _world_from(sim, mid, translation(0, 0, tip + gap + 0.01)))
    with boxes(sim, cube), sim.saved():
        sim.set_opening(0.0)
        cert = _certify(sim, qa, qb, bare)
        dense = _clearances(sim, qa, qb)
    if cert.ok:
        assert dense.min() >= MIN / 2 - 1e-9
    else:
        assert dense.min() < MIN + 1e-4
    assert cert.ok is (gap >= MIN + 1e-4)


# -- touching -------------------------------------------------------------------------

CUBE = panel("test_cube", (0.04, 0.04, 0.04))
CUBE_AT = translation(0.0, 0.0, 0.06)  # tool_from_cube: 25 mm clear of the fingertips
REST = (-0.5, 0.1, 0.95)  # the tool when the cube rests on the support


@pytest.fixture
def on_support(sim):
    """The cube held at REST, its bottom on a slab's top (they touch)."""
    q0 = _q(sim, REST)
    bottom = REST[2] - 0.06 - 0.02
    slab = ("support", (0.3, 0.3, 0.02), translation(REST[0], REST[1], bottom - 0.01))
    with boxes(sim, slab), holding(sim, "cube", CUBE, CUBE_AT, q0):
        yield q0


def test_a_held_part_may_touch_its_support_near_its_rest(sim, carrying, on_support):
    q0 = on_support
    up = _q(sim, (REST[0], REST[1], REST[2] + 0.05), q0)
    near = tuple(sim.world_from_tool(q0)[:3, 3])
    lift = CheckMode(touching=("support",), near=near, margin=0.02)
    cert = _certify(sim, q0, up, carrying, lift)
    assert cert.ok, cert.reason
    # The same lift without the exemption, or with it far from the tool, is a collision.
    for mode in (
        CheckMode(),
        CheckMode(touching=("support",), near=(near[0], near[1], near[2] + 1.0), margin=0.02),
        CheckMode(touching=("other",), near=near, margin=0.02),
    ):
        cert = _certify(sim, q0, up, carrying, mode)
        assert not cert.ok, mode
        assert "cube | support at s = 0.000" in cert.reason
    # With no margin it may touch at the rest pose only: refused within the first 2 mm.
    exact = CheckMode(touching=("support",), near=near, margin=0.0)
    cert = _certify(sim, q0, up, carrying, exact)
    assert not cert.ok
    assert "cube | support" in cert.reason
    s = float(re.search(r"at s = ([0-9.]+)", cert.reason).group(1))
    assert 0.0 < s * 0.05 < MIN


def test_sliding_on_the_support_is_refused_once_beyond_the_margin(sim, carrying, on_support):
    q0 = on_support
    away = _q(sim, (REST[0] + 0.05, REST[1], REST[2]), q0)
    near = np.array(sim.world_from_tool(q0)[:3, 3])
    margin = 0.02
    mode = CheckMode(touching=("support",), near=tuple(near), margin=margin)
    cert = _certify(sim, q0, away, carrying, mode)
    assert not cert.ok
    assert "cube | support" in cert.reason
    s = float(re.search(r"at s = ([0-9.]+)", cert.reason).group(1))
    tool = sim.world_from_tool(q0 + s * (away - q0))[:3, 3]
    # Refused at the first check beyond the margin (at most one step, MAX_STEP, later).
    assert margin < np.linalg.norm(tool - near) <= margin + MAX_STEP + 1e-3


# -- zones ----------------------------------------------------------------------------


def test_a_segment_over_a_build_spot_reports_its_zone(sim, cell, bare):
    zones = zone_boxes(cell, cell.motion.zone_margin)
    spot = cell.spot("spot_2").pose.matrix[:3, 3]
    qa = _q(sim, A)
    qb = _q(sim, (spot[0], spot[1], spot[2] + 0.30), qa)
    start = _certify(sim, qa, qa, bare, zones=zones)
    assert start.ok and "spot_2" not in start.zones
    cert = _certify(sim, qa, qb, bare, zones=zones)
    assert cert.ok, cert.reason
    assert "spot_2" in cert.zones
    assert {"spot_1", "spot_3"}.isdisjoint(cert.zones)
    assert cert.zones <= {z.name for z in cell.zones}


def test_zone_boxes_are_the_zones_inflated(cell):
    margin = 0.02
    found = {name: (lo, hi) for name, lo, hi in zone_boxes(cell, margin)}
    assert set(found) == {z.name for z in cell.zones}
    for z in cell.zones:
        lo, hi = found[z.name]
        assert np.allclose(hi - lo, np.asarray(z.size) + 2 * margin)  # axis-aligned zones
        assert np.allclose((lo + hi) / 2, z.center.matrix[:3, 3])
