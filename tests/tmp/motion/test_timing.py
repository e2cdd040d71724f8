"""Timing of straight joint-space segments (tmp/motion/timing.py) and the batched FK."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tmp.errors import MotionError
from tmp.motion import timing as tm
from tmp.motion.cell import Workcell
from tmp.motion.kinematics import UR5E_LIMITS, JointLimits, fk, fk_frames, fk_frames_batch, solve_ik
from tmp.motion.transforms import from_xyz_rpy, inverse
from tmp.motion.urdf import flange_from_tool

configurations = st.lists(st.floats(-math.pi, math.pi), min_size=6, max_size=6)
QA = np.array([0.3, -1.2, 1.4, -0.5, 1.1, 0.2])
QB = np.array([-0.9, -0.4, 2.0, -1.5, 0.1, 1.7])


def region_box(cell: Workcell) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The collaborative region as an axis-aligned world box (it is not rotated)."""
    zone = cell.collaborative_region
    assert zone.center.rpy == (0.0, 0.0, 0.0)
    centre, half = np.asarray(zone.center.xyz), np.asarray(zone.size) / 2
    return tuple(centre - half), tuple(centre + half)


def tool_cap(cell: Workcell, speed: float, region: object = "collaborative") -> tm.SpeedCap:
    box = region_box(cell) if region == "collaborative" else region
    return tm.SpeedCap(speed, (tm.tool_point(),), box, cell.robot.base.matrix)


@pytest.fixture(scope="module")
def into_region(cell: Workcell) -> tuple[np.ndarray, np.ndarray]:
    """From the neutral configuration (tool outside the region) to the tool inside it."""
    world_from_base = cell.robot.base.matrix
    world_from_tool = from_xyz_rpy((0.7, 0.2, 0.95), (math.pi, 0.0, 0.0))
    base_from_flange = inverse(world_from_base) @ world_from_tool @ inverse(flange_from_tool())
    neutral = np.asarray(cell.robot.neutral)
    result = solve_ik(base_from_flange, cell.robot.limits, seed=neutral)
    assert result.ok
    return neutral, np.asarray(result.q)


def world_tool(cell: Workcell, q: np.ndarray) -> np.ndarray:
    return (cell.robot.base.matrix @ fk(q) @ flange_from_tool())[:3, 3]


# --- forward kinematics ------------------------------------------------------------------


def test_batched_fk_equals_fk_frames() -> None:
    qs = np.random.default_rng(7).uniform(-2 * math.pi, 2 * math.pi, (40, 6))
    frames = fk_frames_batch(qs)
    assert frames.shape == (40, 7, 4, 4)
    for q, batch in zip(qs, frames, strict=True):
        for mine, theirs in zip(batch, fk_frames(q), strict=True):
            assert np.max(np.abs(mine - theirs)) <= 1e-12
        assert np.max(np.abs(batch[6] - fk(q))) <= 1e-12
    with pytest.raises(ValueError, match="shape"):
        fk_frames_batch(np.zeros(6))


def test_point_rates_match_finite_differences() -> None:
    # dp/ds from the joint axes against a central difference of the tool point along s.
    cap = tm.SpeedCap(1.0, (tm.tool_point(), (4, (0.0, 0.0, 0.0))))
    dq = QB - QA
    s = np.linspace(0.1, 0.9, 9)
    _, rate = tm.cap_rates(cap, QA + np.outer(s, dq), dq)
    h = 1e-6
    points = []
    for frame, xyz in cap.points:

        def at(v: np.ndarray, frame: int = frame, xyz: tuple = xyz) -> np.ndarray:
            return fk_frames_batch(QA + np.outer(v, dq))[:, frame] @ np.array([*xyz, 1.0])

        points.append(np.linalg.norm((at(s + h) - at(s - h))[:, :3] / (2 * h), axis=1))
    assert np.allclose(rate, np.max(points, axis=0), rtol=1e-7)


# --- uncapped segments ---------------------------------------------------------------------


@given(configurations, configurations)
def test_toppra_matches_the_trapezoid(qa: list[float], qb: list[float]) -> None:
    timing = tm.time_segment(qa, qb, UR5E_LIMITS)
    assert timing.duration == pytest.approx(tm.trapezoid_time(qa, qb, UR5E_LIMITS), rel=0.01)


def test_trapezoid_time_closed_form() -> None:
    # Triangle: 1 rad at pi rad/s^2 takes 2 sqrt(1 / pi); trapezoid: 6 rad takes 6/pi + 1.
    triangle = tm.trapezoid_time(np.zeros(6), [1.0, 0, 0, 0, 0, 0], UR5E_LIMITS)
    assert triangle == pytest.approx(2 * math.sqrt(1 / math.pi))
    trapezoid = tm.trapezoid_time(np.zeros(6), [6.0, 0.5, 0, 0, 0, 0], UR5E_LIMITS)
    assert trapezoid == pytest.approx(6 / math.pi + 1.0)
    result = tm.timed_segment(np.zeros(6), [6.0, 0.5, 0, 0, 0, 0], UR5E_LIMITS)
    assert result.timing.method == "toppra"
    assert result.timing.duration == pytest.approx(trapezoid, rel=1e-3)
    assert result.retimes == 0 and result.check.ok


def test_sampled_trajectory_rest_to_rest() -> None:
    timing = tm.time_segment(QA, QB, UR5E_LIMITS)
    t, q, qd, qdd = tm.sample(QA, QB, timing, 1e-3)
    assert t[0] == 0.0 and t[-1] == timing.duration and np.all(np.diff(t) > 0.0)
    assert np.max(np.diff(t)) <= 1e-3 + 1e-15
    assert np.array_equal(q[0], QA) and np.array_equal(q[-1], QB)
    assert np.max(np.abs(qd[0])) <= 1e-12 and np.max(np.abs(qd[-1])) <= 1e-12
    # The samples are one trajectory: positions integrate velocities, velocities accelerations.
    dt = np.diff(t)[:, None]
    assert np.max(np.abs(np.diff(q, axis=0) - 0.5 * (qd[1:] + qd[:-1]) * dt)) < 1e-6
    # (the acceleration is constant between gridpoints and may switch once within a step).
    jump = np.abs(qdd[1:] - qdd[:-1]) * dt
    assert np.all(np.abs(np.diff(qd, axis=0) - qdd[:-1] * dt) <= jump + 1e-12)
    # On the line, between the two ends, and within the limits.
    share = (q - QA) @ (QB - QA) / float((QB - QA) @ (QB - QA))
    assert np.max(np.abs(q - QA - np.outer(share, QB - QA))) < 1e-12
    assert np.all(np.diff(share) >= -1e-15)
    check = tm.check_segment(QA, QB, timing, UR5E_LIMITS)
    assert check.ok and check.cap_ratios == () and check.position_excess == 0.0
    assert check.velocity_ratio > 0.99 or check.acceleration_ratio > 0.99  # time-optimal


# --- degenerate segments -------------------------------------------------------------------


def test_zero_length_segment() -> None:
    timing = tm.time_segment(QA, QA, UR5E_LIMITS)
    assert (timing.duration, timing.s, timing.sd, timing.method) == (0.0, (0.0,), (0.0,), "zero")
    t, q, qd, qdd = tm.sample(QA, QA, timing, 1e-3)
    assert t.tolist() == [0.0] and np.array_equal(q[0], QA)
    assert not qd.any() and not qdd.any()
    assert tm.check_segment(QA, QA, timing, UR5E_LIMITS).ok
    result = tm.timed_segment(QA, QA, UR5E_LIMITS)
    assert result.timing.duration == 0.0 and result.check.ok


@pytest.mark.parametrize("length", [1e-9, 1e-6, 5e-4])
def test_short_segment_uses_the_closed_form(length: float) -> None:
    qb = QA + length * np.array([1.0, -0.5, 0.2, 0.0, 0.3, -1.0])
    result = tm.timed_segment(QA, qb, UR5E_LIMITS)
    assert result.timing.method == "trapezoid"
    assert result.timing.duration == pytest.approx(tm.trapezoid_time(QA, qb, UR5E_LIMITS))
    assert result.check.ok and result.retimes == 0
    t, q, qd, _ = tm.sample(QA, qb, result.timing, 1e-3)
    assert np.all(np.diff(t) > 0.0) and np.array_equal(q[-1], qb) and not qd[-1].any()


def test_short_capped_segment_is_conservative() -> None:
    # A slow insertion: 0.5 mrad of every joint with the tool capped at 1 mm/s everywhere.
    cap = tm.SpeedCap(0.001, (tm.tool_point(),))
    qb = QA + 5e-4
    result = tm.timed_segment(QA, qb, UR5E_LIMITS, (cap,))
    assert result.timing.method == "trapezoid" and result.check.ok
    assert result.timing.duration > tm.trapezoid_time(QA, qb, UR5E_LIMITS)
    assert 0.9 <= result.check.cap_ratio <= 1.0


def test_duplicate_waypoints_are_dropped() -> None:
    waypoints = [QA, QA, QB, QB + 1e-13, QA + 0.5]
    path = tm.time_path(waypoints, UR5E_LIMITS)
    assert path.source == (1, 3) and len(path.segments) == 2
    assert np.array_equal(path.waypoints, [QA, QB, QA + 0.5])
    assert path.duration == pytest.approx(sum(s.timing.duration for s in path.segments))
    assert path.duration == pytest.approx(
        tm.trapezoid_time(QA, QB, UR5E_LIMITS) + tm.trapezoid_time(QB, QA + 0.5, UR5E_LIMITS),
        rel=1e-3,
    )
    single = tm.time_path([QA, QA + 1e-14], UR5E_LIMITS)
    assert single.segments == () and single.duration == 0.0
    with pytest.raises(ValueError, match="caps_per_segment"):
        tm.time_path(waypoints, UR5E_LIMITS, [()])


# --- speed caps ----------------------------------------------------------------------------


def test_capped_segment_binds_and_passes(cell: Workcell, into_region) -> None:
    qa, qb = into_region
    box = region_box(cell)
    start, end = world_tool(cell, qa), world_tool(cell, qb)
    assert not np.all((start > box[0]) & (start < box[1]))
    assert np.all((end > box[0]) & (end < box[1]))
    cap = tool_cap(cell, 0.25)
    capped = tm.timed_segment(qa, qb, cell.robot.limits, (cap,))
    free = tm.timed_segment(qa, qb, cell.robot.limits)
    assert capped.check.ok and capped.check.worst_ratio <= 1.001
    assert capped.check.cap_ratio >= 0.9  # the cap binds
    assert capped.timing.duration > free.timing.duration
    # Everywhere is stricter than the region alone.
    everywhere = tm.SpeedCap(0.25, (tm.tool_point(),), None, cell.robot.base.matrix)
    slowest = tm.timed_segment(qa, qb, cell.robot.limits, (everywhere,))
    assert slowest.check.ok and slowest.timing.duration > capped.timing.duration
    # The tool's speed from the samples agrees with the check.
    t, q, _, _ = tm.sample(qa, qb, capped.timing, 1e-3)
    tool = np.array([world_tool(cell, v) for v in q[::5]])
    inside = np.all((tool > box[0]) & (tool < box[1]), axis=1)
    speed = np.linalg.norm(np.diff(tool, axis=0), axis=1) / np.diff(t[::5])
    assert np.max(speed[inside[1:] & inside[:-1]]) <= 0.25 * 1.002


def test_region_off_the_path_changes_nothing(cell: Workcell, into_region) -> None:
    qa, qb = into_region
    far = tool_cap(cell, 0.25, ((5.0, 5.0, 5.0), (6.0, 6.0, 6.0)))
    timing = tm.time_segment(qa, qb, cell.robot.limits, (far,))
    assert timing.duration == tm.time_segment(qa, qb, cell.robot.limits).duration
    assert timing.duration == pytest.approx(tm.trapezoid_time(qa, qb, cell.robot.limits), rel=1e-3)
    assert tm.check_segment(qa, qb, timing, cell.robot.limits, (far,)).cap_ratios == (0.0,)


def test_failing_check_is_retimed(cell: Workcell, into_region) -> None:
    # On five gridpoints the speed between gridpoints passes the cap: one re-timing.
    qa, qb = into_region
    cap = tool_cap(cell, 0.25)
    first = tm.time_segment(qa, qb, cell.robot.limits, (cap,), gridpoints=5)
    assert not tm.check_segment(qa, qb, first, cell.robot.limits, (cap,)).ok
    result = tm.timed_segment(qa, qb, cell.robot.limits, (cap,), gridpoints=5)
    assert result.retimes >= 1 and result.excess > 0.001
    assert result.check.ok and result.timing.duration > first.duration


def test_retiming_scales_joint_limits(monkeypatch: pytest.MonkeyPatch) -> None:
    # A timing made with 30 % more speed and acceleration than allowed is re-timed.
    original = tm.time_segment
    calls = []

    def too_fast(qa, qb, limits, caps=(), gridpoints=tm.GRIDPOINTS):
        calls.append(limits)
        scale = 1.3 if len(calls) == 1 else 1.0
        return original(qa, qb, tm.scaled_limits(limits, scale, scale), caps, gridpoints)

    monkeypatch.setattr(tm, "time_segment", too_fast)
    result = tm.timed_segment(QA, QB, UR5E_LIMITS)
    assert result.retimes == 1 and result.excess == pytest.approx(0.3, abs=0.01)
    assert result.check.ok and len(calls) == 2

    def always_too_fast(qa, qb, limits, caps=(), gridpoints=tm.GRIDPOINTS):
        return original(qa, qb, tm.scaled_limits(UR5E_LIMITS, 2.0, 2.0), caps, gridpoints)

    monkeypatch.setattr(tm, "time_segment", always_too_fast)
    with pytest.raises(tm.TimingError, match="re-timings"):
        tm.timed_segment(QA, QB, UR5E_LIMITS, max_retimes=3)


def test_positions_outside_the_limits_are_an_error() -> None:
    narrow = JointLimits((-1.0,) * 6, (1.0,) * 6, (1.0,) * 6, (1.0,) * 6)
    with pytest.raises(tm.TimingError, match="position limits") as info:
        tm.timed_segment(np.zeros(6), [1.5, 0, 0, 0, 0, 0], narrow)
    assert isinstance(info.value, MotionError)


def test_toppra_failure_falls_back_and_bogus_results_raise(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(tm, "run_toppra", lambda *args: (None, "toppra failed: test"))
    timing = tm.time_segment(QA, QB, UR5E_LIMITS)
    assert timing.method == "trapezoid (toppra failed: test)"
    assert timing.duration == pytest.approx(tm.trapezoid_time(QA, QB, UR5E_LIMITS))
    fast = np.concatenate(([0.0], np.full(99, 100.0), [0.0]))
    monkeypatch.setattr(tm, "run_toppra", lambda *args: (fast, ""))
    with pytest.raises(tm.TimingError, match="closed-form bounds"):
        tm.time_segment(QA, QB, UR5E_LIMITS)


def test_speed_cap_validation() -> None:
    cap = tm.SpeedCap(0.25, [(6, np.array([0.0, 0.0, 0.185]))], ([0, 0, 0], [1, 1, 1]))
    assert cap.points == ((6, (0.0, 0.0, 0.185)),) and cap.region == ((0, 0, 0), (1, 1, 1))
    assert hash(cap) == hash(tm.SpeedCap(0.25, ((6, (0.0, 0.0, 0.185)),), ((0,) * 3, (1,) * 3)))
    with pytest.raises(ValueError, match="frame index"):
        tm.SpeedCap(0.25, ((7, (0.0, 0.0, 0.0)),))
    with pytest.raises(ValueError, match="not below"):
        tm.SpeedCap(0.25, (tm.tool_point(),), ((0, 0, 0), (1, 0, 1)))
    with pytest.raises(ValueError, match="positive"):
        tm.SpeedCap(0.0, (tm.tool_point(),))


def test_a_joint_that_barely_moves_does_not_overflow_the_bounds() -> None:
    # Found by hypothesis: a subnormal joint difference beside a real one.
    qa = np.zeros(6)
    qb = np.array([1.0, 1e-308, 0.0, 0.0, 0.0, 0.0])
    expected = tm.trapezoid_time(qa, [1.0, 0, 0, 0, 0, 0], UR5E_LIMITS)
    assert tm.trapezoid_time(qa, qb, UR5E_LIMITS) == pytest.approx(expected, rel=1e-12)
    assert tm.time_segment(qa, qb, UR5E_LIMITS).duration == pytest.approx(expected, rel=0.01)
