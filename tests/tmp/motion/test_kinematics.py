"""The DH model and the analytic IK (no pybullet)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tmp.motion.kinematics import (
    UR5E_DH,
    UR5E_LIMITS,
    JointLimits,
    analytic_ik,
    fk,
    fk_frames,
    ik_candidates,
    nearest_equivalent,
    solve_ik,
)
from tmp.motion.transforms import frame_from_axes, pose_error, translation


def test_flange_at_zero_configuration_in_dh_base_frame():
    # UR's published check: (a2 + a3, -(d4 + d6), d1 - d5).
    assert fk(np.zeros(6))[:3, 3] == pytest.approx((-0.8172, -0.2329, 0.0628), abs=1e-12)


def test_flange_axis_at_zero_configuration_points_along_minus_y():
    assert fk(np.zeros(6))[:3, 2] == pytest.approx((0.0, -1.0, 0.0), abs=1e-12)


def test_dh_table_is_the_official_one():
    assert UR5E_DH.d == (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996)
    assert UR5E_DH.a == (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0)


def test_limits_are_the_manuals():
    assert UR5E_LIMITS.upper == (2 * math.pi,) * 6
    assert UR5E_LIMITS.lower == (-2 * math.pi,) * 6
    assert UR5E_LIMITS.velocity == (math.pi,) * 6  # 180 deg/s
    assert UR5E_LIMITS.acceleration == (math.pi,) * 6  # our assumption: 180 deg/s^2


def test_fk_frames_end_at_the_flange():
    q = (0.1, -0.7, 1.2, 0.3, -0.4, 2.0)
    assert np.allclose(fk_frames(q)[-1], fk(q))


@pytest.mark.parametrize("k", range(40))
def test_analytic_ik_round_trip(k):
    rng = np.random.default_rng(1000 + k)
    q = rng.uniform(-math.pi, math.pi, 6)
    target = fk(q)
    solutions, reason = analytic_ik(target)
    assert reason == ""
    assert 1 <= len(solutions) <= 8
    for s in solutions:
        dp, da = pose_error(fk(s), target)
        assert dp < 1e-9 and da < 1e-9
    # The configuration we started from is one of them (joints in (-pi, pi]).
    assert min(np.abs(solutions - q).max(axis=1)) < 1e-7


@pytest.mark.parametrize("k", range(10))
def test_solve_ik_returns_the_solution_nearest_the_seed(k):
    rng = np.random.default_rng(2000 + k)
    q = rng.uniform(-1.5 * math.pi, 1.5 * math.pi, 6)  # inside +-360 deg, beyond +-180
    result = solve_ik(fk(q), UR5E_LIMITS, seed=q)
    assert result.ok
    assert np.allclose(result.q, q, atol=1e-7)
    assert result.residual[0] < 1e-9


def test_too_far_is_reported_with_a_reason():
    result = solve_ik(translation(1.3, 0.2, 0.4))
    assert not result.ok
    assert result.q is None
    assert "out of reach" in result.reason and "wrist-1 axis" in result.reason


def test_inside_the_base_cylinder_is_reported_with_a_reason():
    pose = frame_from_axes((0.0, 0.02, 0.5), (1, 0, 0), (0, 0, 1))
    result = solve_ik(pose)
    assert not result.ok
    assert "closer than the wrist offset d4" in result.reason


def test_narrower_limits_reject_solutions_with_a_reason():
    tight = JointLimits((-0.1,) * 6, (0.1,) * 6, UR5E_LIMITS.velocity, UR5E_LIMITS.acceleration)
    result = solve_ik(fk((1.0, -1.0, 1.0, 0.5, 0.5, 0.5)), tight)
    assert not result.ok
    assert "joint limits" in result.reason


def test_nearest_equivalent_picks_the_turn_nearest_the_seed():
    q = nearest_equivalent((-3.0, 3.0, 0.5, 0, 0, 0), (3.5, -3.5, 0.4, 0, 0, 0), UR5E_LIMITS)
    assert q == pytest.approx((-3.0 + 2 * math.pi, 3.0 - 2 * math.pi, 0.5, 0, 0, 0))


def test_nearest_equivalent_stays_within_limits():
    # Nearest the seed 9.0 would be 1 + 2 pi = 7.28, past +360 deg: 1.0 is the turn inside.
    q = nearest_equivalent((1.0, 0, 0, 0, 0, 0), (9.0, 0, 0, 0, 0, 0), UR5E_LIMITS)
    assert q[0] == pytest.approx(1.0)
    assert UR5E_LIMITS.within(q)


def test_candidates_are_distinct_and_sorted_by_distance_to_seed():
    q = (0.4, -1.1, 1.3, -0.6, 1.2, 0.1)
    candidates, rejected, reason = ik_candidates(fk(q), seed=q)
    assert reason == "" and not rejected
    distances = [sum(abs(a - b) for a, b in zip(c, q, strict=True)) for c in candidates]
    assert distances == sorted(distances)
    assert len({tuple(np.round(c, 9)) for c in candidates}) == len(candidates)


def test_joint_limits_name_the_bad_joint():
    with pytest.raises(ValueError, match="elbow_joint: velocity"):
        JointLimits((-1.0,) * 6, (1.0,) * 6, (1.0, 1.0, -1.0, 1.0, 1.0, 1.0), (1.0,) * 6)
