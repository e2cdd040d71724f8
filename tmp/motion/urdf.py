"""Generate the UR5e + two-finger gripper URDF from the DH table, with primitive collision shapes.

The URDF is written into the repository (``scenes/ur5e/ur5e_gripper.urdf``); nothing is
downloaded at run time. Regenerate it with::

    python -m tmp.motion.urdf            # writes scenes/ur5e/ur5e_gripper.urdf
    python -m tmp.motion.urdf --check    # exit 1 if the committed file is stale

Frames. The URDF's ``base_link`` *is* the DH base frame (no rotation, unlike ROS's
``base_link``, which is turned by pi about z from UR's "base"). Link ``i`` (shoulder,
upper arm, ..., wrist 3) is DH frame ``i-1`` turned by joint ``i`` about its z axis; the
fixed part ``Tz(d) Tx(a) Rx(alpha)`` of each DH row is the origin of the next joint, so
the URDF's forward kinematics equals the DH product exactly. ``flange`` is DH frame 6;
``tool`` is the gripper's tool centre point.

Collision shapes are cylinders and boxes sized like the real links (housings of the
size-3 joints about 0.12 m across, upper-arm tube 0.09 m, forearm tube 0.076 m, wrist
housings 0.09 m; the links are offset along the joint axes as on the real arm, so the
forearm folds beside the upper arm and the wrist hits the shoulder past about +-180 deg of
the elbow). They are written down in the base frame at the zero configuration
(:data:`ARM_SHAPES`), where the arm lies along -x, and moved into each link's frame.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tmp.motion.kinematics import JOINT_NAMES, UR5E_DH, UR5E_LIMITS, DHTable, JointLimits, fk_frames
from tmp.motion.transforms import Transform, frame_from_axes, inverse, rpy_of, translation

REPO = Path(__file__).resolve().parents[2]
URDF_PATH = REPO / "scenes" / "ur5e" / "ur5e_gripper.urdf"

LINK_NAMES = (
    "base_link",
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
)
# Link masses from UR's DH article (kg); the base is not listed there.
LINK_MASSES = (4.0, 3.761, 8.058, 2.846, 1.37, 1.3, 0.365)


@dataclass(frozen=True)
class GripperModel:
    """A parallel two-finger gripper, sized like an OnRobot RG2 (the seed's gripper).

    The body is a box on the flange; two box fingers slide along the tool y axis, each
    ``0..stroke/2`` from the centre. The tool frame (TCP) is on the flange axis,
    ``tcp_depth`` from the flange, between the finger pads; z points out of the flange and
    y is the closing direction. All lengths in metres.
    """

    stroke: float = 0.110  # RG2: 0-110 mm between the fingers
    body_size: tuple[float, float, float] = (0.040, 0.075, 0.150)  # x, y (closing), z (length)
    finger_size: tuple[float, float, float] = (0.020, 0.012, 0.050)  # x, y (thickness), z
    tcp_depth: float = 0.185  # flange to TCP: 15 mm above the fingertips
    mass: float = 0.78  # RG2 with its quick changer

    @property
    def length(self) -> float:
        """Flange to fingertips."""
        return self.body_size[2] + self.finger_size[2]

    @property
    def fingertip_beyond_tcp(self) -> float:
        """How far the fingertips reach past the TCP along tool z."""
        return self.length - self.tcp_depth


RG2 = GripperModel()


@dataclass(frozen=True)
class Shape:
    """One collision primitive of a link, in the base frame at the zero configuration."""

    link: int  # index into LINK_NAMES
    kind: str  # "cylinder" or "box"
    size: tuple[float, ...]  # cylinder: (radius, length); box: (x, y, z)
    base_from_shape: Transform  # cylinder axis along the shape's z


def _cylinder(link: int, radius: float, start: Sequence[float], end: Sequence[float]) -> Shape:
    a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    axis = b - a
    helper = (1.0, 0.0, 0.0) if abs(axis[0]) < 0.9 * np.linalg.norm(axis) else (0.0, 0.0, 1.0)
    pose = frame_from_axes((a + b) / 2.0, helper, axis)
    return Shape(link, "cylinder", (radius, float(np.linalg.norm(axis))), pose)


def arm_shapes(dh: DHTable = UR5E_DH) -> tuple[Shape, ...]:
    """The arm's collision primitives, placed from the DH lengths.

    At q = 0 the arm lies along -x; joint axes 2-4 and 6 point along -y, so "s" below is
    the offset along -y (the side the flange is on), as on the real arm: the upper-arm
    tube runs at s = 0.138, the forearm tube at s = 0.007, the wrist housings at
    s = d4 = 0.1333 and beyond.
    """
    d1, a2, a3 = dh.d[0], dh.a[1], dh.a[2]
    d4, d5, d6 = dh.d[3], dh.d[4], dh.d[5]
    x_elbow, x_wrist = a2, a2 + a3
    z_wrist3 = d1 - d5

    def at(x: float, s: float, z: float) -> tuple[float, float, float]:
        return (x, -s, z)

    big, tube_ua, tube_fa, wrist = 0.060, 0.045, 0.038, 0.045
    return (
        # base: the mounting flange (UR5e footprint 149 mm) and the fixed housing
        _cylinder(0, 0.075, (0, 0, 0.0), (0, 0, 0.090)),
        # shoulder: the vertical housing of joint 1 up to the top of joint 2's housing
        _cylinder(1, big, (0, 0, 0.090), (0, 0, d1 + big)),
        # upper arm: the housing of joint 2 (along its axis), the tube, the elbow cap
        _cylinder(2, big, at(0, 0.040, d1), at(0, 0.175, d1)),
        _cylinder(2, tube_ua, at(-0.055, 0.138, d1), at(x_elbow + 0.055, 0.138, d1)),
        # forearm: the elbow housing (along joint 3's axis) and the tube to wrist 1
        _cylinder(3, 0.055, at(x_elbow, 0.025, d1), at(x_elbow, 0.165, d1)),
        _cylinder(3, tube_fa, at(x_elbow - 0.050, 0.007, d1), at(x_wrist + 0.045, 0.007, d1)),
        # wrist 1: its housing along joint 4's axis, up to the wrist-2 housing
        _cylinder(4, wrist, at(x_wrist, -0.035, d1), at(x_wrist, d4 - wrist, d1)),
        # wrist 2: its housing along joint 5's axis (down at q = 0) and joint 6's housing
        _cylinder(5, wrist, at(x_wrist, d4, d1 + wrist), at(x_wrist, d4, z_wrist3)),
        _cylinder(
            5, wrist, at(x_wrist, d4 - wrist, z_wrist3), at(x_wrist, d4 + d6 - 0.020, z_wrist3)
        ),
        # wrist 3: the tool flange (63 mm)
        _cylinder(
            6, 0.0315, at(x_wrist, d4 + d6 - 0.020, z_wrist3), at(x_wrist, d4 + d6, z_wrist3)
        ),
    )


ARM_SHAPES = arm_shapes()


def _fmt(values: Sequence[float]) -> str:
    return " ".join(f"{0.0 if abs(v) < 5e-13 else v:.12g}" for v in values)


def _origin(pose: Transform) -> str:
    return f'<origin xyz="{_fmt(pose[:3, 3])}" rpy="{_fmt(rpy_of(pose))}"/>'


def _geometry(kind: str, size: Sequence[float]) -> str:
    if kind == "cylinder":
        return f'<cylinder radius="{size[0]:.12g}" length="{size[1]:.12g}"/>'
    return f'<box size="{_fmt(size)}"/>'


def _link(
    name: str, mass: float, shapes: Sequence[tuple[str, Sequence[float], Transform]], color: str
) -> str:
    lines = [f'  <link name="{name}">']
    inertia = max(mass, 1e-3) * 1e-3
    lines.append(
        f'    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{max(mass, 1e-3):.6g}"/>'
        f'<inertia ixx="{inertia:.6g}" ixy="0" ixz="0" iyy="{inertia:.6g}" iyz="0" izz="{inertia:.6g}"/>'
        "</inertial>"
    )
    for kind, size, pose in shapes:
        geo = _geometry(kind, size)
        lines.append(
            f'    <visual>{_origin(pose)}<geometry>{geo}</geometry><material name="{color}"/></visual>'
        )
        lines.append(f"    <collision>{_origin(pose)}<geometry>{geo}</geometry></collision>")
    lines.append("  </link>")
    return "\n".join(lines)


def _joint(
    name: str,
    kind: str,
    parent: str,
    child: str,
    origin: Transform,
    axis: str = "0 0 1",
    limit: str = "",
) -> str:
    body = [
        f'  <joint name="{name}" type="{kind}">',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        f"    {_origin(origin)}",
    ]
    if kind != "fixed":
        body.append(f'    <axis xyz="{axis}"/>')
        body.append(f"    {limit}")
    body.append("  </joint>")
    return "\n".join(body)


def generate_urdf(
    dh: DHTable = UR5E_DH,
    limits: JointLimits = UR5E_LIMITS,
    gripper: GripperModel = RG2,
    shapes: Sequence[Shape] = ARM_SHAPES,
) -> str:
    """The URDF text of the arm and gripper (deterministic: same inputs, same bytes)."""
    zero = fk_frames(np.zeros(6), dh)
    # Link i's frame is DH frame i-1 at q = 0 (base_link is frame 0).
    base_from_link = [zero[0]] + [zero[i - 1] for i in range(1, 7)]
    efforts = (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)
    out = [
        '<?xml version="1.0"?>',
        "<!-- Generated by tmp/motion/urdf.py from the UR5e DH table; do not edit by hand.",
        "     Regenerate: python -m tmp.motion.urdf -->",
        '<robot name="ur5e_gripper">',
        '  <material name="ur_grey"><color rgba="0.75 0.77 0.80 1"/></material>',
        '  <material name="ur_blue"><color rgba="0.35 0.55 0.75 1"/></material>',
        '  <material name="gripper"><color rgba="0.20 0.20 0.22 1"/></material>',
    ]
    for i, name in enumerate(LINK_NAMES):
        link_from_base = inverse(base_from_link[i])
        mine = [(s.kind, s.size, link_from_base @ s.base_from_shape) for s in shapes if s.link == i]
        out.append(_link(name, LINK_MASSES[i], mine, "ur_blue" if i % 2 else "ur_grey"))
    for i, jname in enumerate(JOINT_NAMES):
        origin = np.eye(4) if i == 0 else dh.link_offset(i - 1)
        limit = (
            f'<limit lower="{limits.lower[i]:.12g}" upper="{limits.upper[i]:.12g}" '
            f'effort="{efforts[i]:g}" velocity="{limits.velocity[i]:.12g}"/>'
        )
        out.append(_joint(jname, "revolute", LINK_NAMES[i], LINK_NAMES[i + 1], origin, limit=limit))
    out.append(_link("flange", 0.0, [], "ur_grey"))
    out.append(_joint("flange_joint", "fixed", "wrist_3_link", "flange", dh.link_offset(5)))
    bx, by, bz = gripper.body_size
    fx, fy, fz = gripper.finger_size
    out.append(
        _link(
            "gripper_body",
            gripper.mass,
            [("box", (bx, by, bz), translation(0, 0, bz / 2))],
            "gripper",
        )
    )
    out.append(_joint("gripper_mount", "fixed", "flange", "gripper_body", np.eye(4)))
    half = gripper.stroke / 2.0
    limit = f'<limit lower="0" upper="{half:.12g}" effort="40" velocity="0.2"/>'
    for side, sign in (("left", 1.0), ("right", -1.0)):
        finger = [("box", (fx, fy, fz), translation(0, sign * fy / 2, fz / 2))]
        out.append(_link(f"finger_{side}", 0.02, finger, "gripper"))
        out.append(
            _joint(
                f"finger_{side}_joint",
                "prismatic",
                "gripper_body",
                f"finger_{side}",
                translation(0, 0, bz),
                axis=f"0 {sign:g} 0",
                limit=limit,
            )
        )
    out.append(_link("tool", 0.0, [], "gripper"))
    out.append(
        _joint("tool_joint", "fixed", "flange", "tool", translation(0, 0, gripper.tcp_depth))
    )
    out.append("</robot>")
    return "\n".join(out) + "\n"


def write_urdf(path: str | Path = URDF_PATH, **kwargs: object) -> Path:
    """Write the generated URDF to ``path`` and return it."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(generate_urdf(**kwargs), encoding="utf-8")  # type: ignore[arg-type]
    return target


def flange_from_tool(gripper: GripperModel = RG2) -> Transform:
    """The tool centre point in the flange frame."""
    return translation(0.0, 0.0, gripper.tcp_depth)


def main(argv: Sequence[str] | None = None) -> int:
    """Write (or ``--check``) the committed URDF."""
    parser = argparse.ArgumentParser(
        prog="python -m tmp.motion.urdf", description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        "--out", default=str(URDF_PATH), help="where to write (default: %(default)s)"
    )
    parser.add_argument(
        "--check", action="store_true", help="exit 1 if the file differs from the generator"
    )
    args = parser.parse_args(argv)
    if args.check:
        current = Path(args.out).read_text(encoding="utf-8") if Path(args.out).exists() else ""
        if current != generate_urdf():
            print(f"{args.out} is stale: run python -m tmp.motion.urdf", file=sys.stderr)
            return 1
        return 0
    print(write_urdf(args.out))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
