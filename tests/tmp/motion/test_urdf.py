"""The generated URDF: committed copy, pybullet's kinematics, collision shapes, gripper."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tmp.motion.kinematics import fk
from tmp.motion.sim import Simulation
from tmp.motion.transforms import translation
from tmp.motion.urdf import RG2, URDF_PATH, generate_urdf, main


def test_committed_urdf_is_up_to_date():
    assert URDF_PATH.read_text(encoding="utf-8") == generate_urdf()


def test_check_flag_reports_a_stale_file(tmp_path, capsys):
    stale = tmp_path / "robot.urdf"
    stale.write_text("<robot/>", encoding="utf-8")
    assert main(["--check", "--out", str(stale)]) == 1
    assert "stale" in capsys.readouterr().err
    assert main(["--out", str(stale)]) == 0
    assert main(["--check", "--out", str(stale)]) == 0


def test_generation_is_deterministic():
    assert generate_urdf() == generate_urdf()


@pytest.fixture(scope="module")
def bare():
    with Simulation() as s:  # base at the world origin: world = DH base frame
        yield s


def test_flange_at_zero_configuration_in_pybullet(bare):
    bare.set_q((0.0,) * 6)
    assert bare.link_pose("flange")[:3, 3] == pytest.approx((-0.8172, -0.2329, 0.0628), abs=1e-6)


@pytest.mark.parametrize("k", range(8))
def test_pybullet_forward_kinematics_equals_the_dh_model(bare, k):
    q = np.random.default_rng(300 + k).uniform(-math.pi, math.pi, 6)
    bare.set_q(q)
    assert np.allclose(bare.link_pose("flange"), fk(q), atol=1e-6)
    assert np.allclose(bare.link_pose("tool"), fk(q) @ translation(0, 0, RG2.tcp_depth), atol=1e-6)


def test_arm_has_six_revolute_joints_and_two_fingers(bare):
    assert len(bare.arm_joints) == 6
    assert len(bare.finger_joints) == 2


def test_fingers_open_to_the_stroke(bare):
    with bare.saved():
        bare.set_opening(1.0)
        assert bare.opening() == pytest.approx(RG2.stroke)
        bare.set_opening(0.02)
        assert bare.opening() == pytest.approx(0.02)
        left, right = bare.link_pose("finger_left"), bare.link_pose("finger_right")
        # The fingers close along the tool's y axis, symmetric about the TCP.
        tool = bare.link_pose("tool")
        gap = np.linalg.inv(tool) @ np.array([*left[:3, 3], 1.0]) - np.linalg.inv(tool) @ np.array(
            [*right[:3, 3], 1.0]
        )
        assert gap[:3] == pytest.approx((0.0, 0.02, 0.0), abs=1e-6)


def test_zero_configuration_is_free_of_self_collision(bare):
    bare.set_q((0.0,) * 6)
    assert bare.self_collisions() == []


def test_adjacent_links_are_not_checked(bare):
    names = {(bare.link_names[a], bare.link_names[b]) for a, b in bare.self_pairs}
    assert ("upper_arm_link", "forearm_link") not in names
    assert ("wrist_3_link", "gripper_body") not in names
    assert ("finger_left", "finger_right") not in names
    assert ("shoulder_link", "wrist_1_link") in names


@pytest.mark.parametrize("elbow", [175.0, -175.0, 180.0, -180.0])
def test_folded_elbow_hits_the_shoulder(bare, elbow):
    bare.set_q((0.0, -math.pi / 2, math.radians(elbow), 0.0, math.pi / 2, 0.0))
    hits = {(c.a, c.b) for c in bare.self_collisions()}
    assert ("robot:shoulder_link", "robot:wrist_1_link") in hits


@pytest.mark.parametrize("elbow", [150.0, -150.0, 90.0])
def test_bent_elbow_is_free(bare, elbow):
    bare.set_q((0.0, -math.pi / 2, math.radians(elbow), 0.0, math.pi / 2, 0.0))
    assert bare.self_collisions() == []


def test_no_link_pair_always_collides(bare):
    # A pair in contact in most random configurations would be a modelling error.
    rng = np.random.default_rng(7)
    counts: dict[tuple[str, str], int] = {}
    n = 300
    with bare.saved():
        for _ in range(n):
            bare.set_q(rng.uniform(-math.pi, math.pi, 6))
            for c in bare.self_collisions():
                counts[(c.a, c.b)] = counts.get((c.a, c.b), 0) + 1
    assert max(counts.values(), default=0) < 0.3 * n
