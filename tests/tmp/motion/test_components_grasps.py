"""Component models, grasps and pre-insertion poses (no pybullet)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tmp.motion.components import (
    DOWEL_6IN,
    HRC_BRACKETS,
    PANEL_6X8,
    ComponentSpec,
    component_from_plain,
    parts_from_bill,
)
from tmp.motion.errors import ComponentError
from tmp.motion.grasps import approach, grasp_named, grasps, pre_insertion, pre_insertion_poses
from tmp.motion.transforms import rot_x, translation
from tmp.motion.urdf import RG2

KINDS = {"dowel": DOWEL_6IN, "panel": PANEL_6X8, **{k: HRC_BRACKETS[k] for k in ("T", "F", "S90")}}


def test_model_set_dimensions():
    assert DOWEL_6IN.length == pytest.approx(0.1524)
    assert DOWEL_6IN.radius == pytest.approx(0.00635)
    assert PANEL_6X8.size == pytest.approx((0.2032, 0.1524, 0.003175))
    # Bounding boxes as the task files give them: z is the socket axis.
    assert HRC_BRACKETS["T"].size == pytest.approx((0.041169, 0.041169, 0.035052))
    assert HRC_BRACKETS["S90"].size == pytest.approx((0.041152, 0.041152, 0.060477))
    assert HRC_BRACKETS["F"].size == pytest.approx((0.042924, 0.042903, 0.028575))


def test_attach_points_of_a_dowel():
    bottom, top = DOWEL_6IN.attach_points
    assert (bottom.name, bottom.insertion) == ("bottom", (0, 0, -1))
    assert (top.name, top.insertion) == ("top", (0, 0, 1))
    assert bottom.position == pytest.approx((0, 0, -0.0762))
    assert top.position == pytest.approx((0, 0, 0.0762))


@pytest.mark.parametrize(
    ("name", "sx", "sy"),
    [("corner_ne", 1, 1), ("corner_nw", -1, 1), ("corner_sw", -1, -1), ("corner_se", 1, -1)],
)
def test_attach_points_of_a_panel(name, sx, sy):
    p = PANEL_6X8.attach_point(name)
    assert p.position == pytest.approx((sx * 0.1016, sy * 0.0762, 0.0))
    assert p.insertion == pytest.approx((sx / math.sqrt(2), sy / math.sqrt(2), 0.0))


def test_component_from_plain_matches_the_constructors():
    size = list(DOWEL_6IN.size)
    assert (
        component_from_plain("dowel_6in", "dowel", {"length": size[2], "diameter": size[0]})
        == DOWEL_6IN
    )
    assert component_from_plain("panel_6x8", "panel", {"size": list(PANEL_6X8.size)}) == PANEL_6X8
    t = component_from_plain("T", "bracket", {"size": list(HRC_BRACKETS["T"].size)})
    assert t == HRC_BRACKETS["T"]


def test_component_from_plain_takes_attach_points():
    spec = component_from_plain(
        "rail",
        "dowel",
        {
            "length": 0.17,
            "diameter": 0.0127,
            "attach_points": {"left": {"position": [0, 0, -0.085], "insertion": [0, 0, -2]}},
        },
    )
    assert spec.attach_point("left").insertion == (0.0, 0.0, -1.0)
    assert [p.name for p in spec.attach_points] == ["bottom", "top", "left"]


@pytest.mark.parametrize(
    ("shape", "dims", "message"),
    [
        ("dowel", {"length": 0.15}, "diameter"),
        ("dowel", {"length": -1, "diameter": 0.01}, "length must be a positive"),
        ("panel", {"size": [0.1, 0.2, 0.003]}, "x must be the long side"),
        ("panel", {"size": [0.2, 0.1]}, "three positive"),
        ("sphere", {}, "unknown shape"),
    ],
)
def test_bad_plain_components_raise(shape, dims, message):
    with pytest.raises(ComponentError, match=message):
        component_from_plain("x", shape, dims)


def test_unknown_attach_point_names_the_known_ones():
    with pytest.raises(
        ComponentError, match="has no attach point 'middle' \\(it has bottom, top\\)"
    ):
        DOWEL_6IN.attach_point("middle")


def test_parts_from_bill_names_each_piece():
    names = [p.name for p in parts_from_bill([(DOWEL_6IN, 2), (HRC_BRACKETS["T"], 1)])]
    assert names == ["dowel_6in_1", "dowel_6in_2", "T_1"]


def test_a_part_wider_than_the_stroke_cannot_be_grasped():
    huge = ComponentSpec("drum", "dowel", (0.2, 0.2, 0.3), DOWEL_6IN.attach_points)
    with pytest.raises(ComponentError, match="more than the gripper's 110 mm stroke"):
        grasps(huge)


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_grasp_frames_are_rigid_and_open_wide_enough(kind):
    spec = KINDS[kind]
    found = grasps(spec)
    assert found
    for g in found:
        r = g.matrix[:3, :3]
        assert np.allclose(r.T @ r, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0)
        assert g.width < g.opening <= RG2.stroke
        # The TCP is inside the part's box: the fingers close on the part.
        assert np.all(np.abs(g.matrix[:3, 3]) <= np.asarray(spec.size) / 2 + 1e-12)
    assert len({g.name for g in found}) == len(found)


def test_dowel_side_grasp_closes_across_the_axis():
    g = grasp_named(DOWEL_6IN, "side_90_0")
    assert g.matrix[:3, 2] == pytest.approx((0.0, -1.0, 0.0), abs=1e-12)  # comes from +y
    assert abs(g.matrix[:3, 1] @ (0, 0, 1)) == pytest.approx(0.0, abs=1e-12)  # closes across


def test_panel_edge_grasp_closes_along_the_normal():
    g = grasp_named(PANEL_6X8, "edge_+y_0")
    assert abs(g.matrix[2, 1]) == pytest.approx(1.0)  # tool y is the panel's z
    assert g.matrix[:3, 3] == pytest.approx((0.0, 0.0762 - 0.012, 0.0))


def test_bracket_grasp_is_on_the_socket_axis_below_the_mouth():
    t = HRC_BRACKETS["T"]
    g = grasp_named(t, "socket_0")
    # The T rests on its plate, mouth up (-z): the tool points along +z, into the socket.
    assert g.matrix[:3, 2] == pytest.approx((0.0, 0.0, 1.0), abs=1e-12)
    assert g.matrix[2, 3] == pytest.approx(-t.size[2] / 2 + 0.008)


def test_approach_backs_off_along_the_tool_axis():
    pose = translation(0.5, 0.0, 0.2) @ rot_x(math.pi)  # tool pointing down
    assert approach(pose, 0.1)[:3, 3] == pytest.approx((0.5, 0.0, 0.3))


def test_pre_insertion_backs_off_against_the_insertion_direction():
    upside_down = translation(0.6, 0.0, 0.9) @ rot_x(math.pi)
    # Upside down, the dowel's top end points down: it is inserted downwards, so it waits above.
    pre = pre_insertion(upside_down, DOWEL_6IN, "top", 0.05)
    assert pre[:3, 3] == pytest.approx((0.6, 0.0, 0.95))
    poses = pre_insertion_poses(translation(0.0, 0.0, 0.0), PANEL_6X8, 0.03)
    d = 0.03 / math.sqrt(2)
    assert poses["corner_ne"][:3, 3] == pytest.approx((-d, -d, 0.0))
