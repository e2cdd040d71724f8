"""The simulation: one pybullet client, owned by a context manager.

``with Simulation(cell) as sim:`` connects (DIRECT, offscreen, by default), loads the
arm with its gripper from the generated URDF at the scene's base pose, and builds the
cell's static boxes. Every pybullet call passes ``physicsClientId``; nothing is global,
so several simulations can live side by side. Queries (:meth:`Simulation.ik`,
:meth:`Simulation.collisions`) run inside :meth:`Simulation.saved`, which restores the
joints and the bodies' poses afterwards.

Collision checking uses ``getClosestPoints`` (no stepping): the arm's links against every
body that is not ignored, and the arm against itself for pairs of links that are neither
one rigid piece nor joined by one joint (the elbow hitting the shoulder, the wrist
hitting the base). A link pair closer than ``-tolerance`` is a collision.

Examples
--------
>>> from tmp.motion.cell import load_workcell
>>> with Simulation(load_workcell()) as sim:
...     result = sim.ik(sim.world_from_tool(sim.cell.robot.neutral))
>>> result.ok
True
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as pb  # noqa: TID251 (the engine's own package)

from tmp.motion.cell import Block, Workcell
from tmp.motion.components import ComponentSpec
from tmp.motion.errors import SimulationClosedError, UnknownBodyError
from tmp.motion.grasps import Grasp
from tmp.motion.kinematics import UR5E_LIMITS, IKResult, JointLimits, fk, ik_candidates
from tmp.motion.storage import StorageLayout
from tmp.motion.transforms import (
    Transform,
    from_position_quaternion,
    inverse,
    pose_error,
    quaternion_xyzw,
)
from tmp.motion.urdf import RG2, URDF_PATH, GripperModel, flange_from_tool

TOLERANCE = 1e-4  # m of penetration below which two shapes only touch
PART_COLORS = {
    "dowel": (0.87, 0.72, 0.50, 1.0),
    "panel": (0.93, 0.82, 0.62, 1.0),
    "bracket": (0.95, 0.95, 0.95, 1.0),
}


@dataclass(frozen=True)
class Collision:
    """Two things that overlap: ``robot:<link>`` or a body's name, and the depth (m)."""

    a: str
    b: str
    distance: float

    def __str__(self) -> str:
        return f"{self.a} hits {self.b} ({-self.distance * 1000:.1f} mm)"


@dataclass(frozen=True)
class ReachResult:
    """Whether a component at a pose can be held there: the grasp and the IK result."""

    ok: bool
    grasp: Grasp | None
    ik: IKResult | None
    reason: str
    tried: int = 0

    def __bool__(self) -> bool:
        return self.ok


class Simulation:
    """One pybullet world: the arm, its gripper, the cell, and parts placed in it.

    Parameters
    ----------
    cell
        The workcell; ``None`` gives the bare arm with its base at the world origin.
    gui
        Open the pybullet GUI instead of DIRECT (for ``--viewer``-style inspection).
    urdf
        The URDF to load (default: the generated ``scenes/ur5e/ur5e_gripper.urdf``).
    """

    def __init__(
        self,
        cell: Workcell | None = None,
        *,
        gui: bool = False,
        urdf: str | Path | None = None,
        gripper: GripperModel = RG2,
        limits: JointLimits | None = None,
    ) -> None:
        self.cell = cell
        self.gui = gui
        self.urdf = Path(urdf) if urdf else (cell.robot.urdf if cell else URDF_PATH)
        self.gripper = gripper
        self.limits = limits or (cell.robot.limits if cell else UR5E_LIMITS)
        self.world_from_base = cell.robot.base.matrix if cell else np.eye(4)
        self.base_from_world = inverse(self.world_from_base)
        self.flange_from_tool = flange_from_tool(gripper)
        self.tool_from_flange = inverse(self.flange_from_tool)
        self.neutral: tuple[float, ...] = cell.robot.neutral if cell else (0.0,) * 6
        self._client: int | None = None
        self._last_client: int | None = None
        self.robot = -1
        self.bodies: dict[str, int] = {}
        self.names: dict[int, str] = {}
        self.link_names: dict[int, str] = {}
        self.arm_joints: tuple[int, ...] = ()
        self.finger_joints: tuple[int, ...] = ()
        self.tool_link = self.flange_link = -1
        self.self_pairs: tuple[tuple[int, int], ...] = ()
        self.mount: str | None = None
        self.held: dict[str, np.ndarray] = {}  # part name -> tool_from_part
        self._fingers: frozenset[int] = frozenset()

    # -- lifetime ---------------------------------------------------------------------

    def __enter__(self) -> Simulation:
        client = pb.connect(pb.GUI if self.gui else pb.DIRECT)
        if client < 0:
            raise SimulationClosedError("pybullet could not connect")
        self._client = self._last_client = client
        try:
            self._load_robot()
            if self.cell is not None:
                for b in self.cell.fixtures():
                    self.add_block(b)
                self.mount = self._mount_table()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if self._client is not None:
            with contextlib.suppress(pb.error):
                pb.disconnect(physicsClientId=self._client)
            self._client = None

    @property
    def connected(self) -> bool:
        """Whether this simulation's pybullet client (the last one it opened) is connected."""
        return self._last_client is not None and bool(
            pb.isConnected(physicsClientId=self._last_client)
        )

    @property
    def client(self) -> int:
        """The pybullet client id; only inside the ``with`` block."""
        if self._client is None:
            raise SimulationClosedError(
                "the simulation is not open: use it inside `with Simulation(...)`"
            )
        return self._client

    def _load_robot(self) -> None:
        c = self.client
        pos = self.world_from_base[:3, 3]
        flags = (
            pb.URDF_USE_IMPLICIT_CYLINDER
            | pb.URDF_USE_SELF_COLLISION
            | pb.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
        )
        self.robot = pb.loadURDF(
            str(self.urdf),
            basePosition=pos.tolist(),
            baseOrientation=quaternion_xyzw(self.world_from_base),
            useFixedBase=True,
            flags=flags,
            physicsClientId=c,
        )
        self.names[self.robot] = "robot"
        self.link_names = {-1: "base_link"}
        arm, fingers = [], []
        parent: dict[int, int] = {}
        fixed: dict[int, bool] = {}
        for j in range(pb.getNumJoints(self.robot, physicsClientId=c)):
            info = pb.getJointInfo(self.robot, j, physicsClientId=c)
            kind, link = info[2], info[12].decode()
            self.link_names[j] = link
            parent[j] = info[16]
            fixed[j] = kind == pb.JOINT_FIXED
            if kind == pb.JOINT_REVOLUTE:
                arm.append(j)
            elif kind == pb.JOINT_PRISMATIC:
                fingers.append(j)
            if link == "tool":
                self.tool_link = j
            if link == "flange":
                self.flange_link = j
        self.arm_joints, self.finger_joints = tuple(arm), tuple(fingers)
        self.self_pairs = self._self_collision_pairs(parent, fixed)
        self._fingers = frozenset(self.link_of(n) for n in ("finger_left", "finger_right"))
        self.set_q(self.neutral)
        self.set_opening(self.gripper.stroke)

    def _self_collision_pairs(
        self, parent: Mapping[int, int], fixed: Mapping[int, bool]
    ) -> tuple[tuple[int, int], ...]:
        """Link pairs to check: not one rigid piece, not joined by one joint, not the fingers."""
        c = self.client

        def group(link: int) -> int:  # the link's rigid piece: walk up through fixed joints
            while link >= 0 and fixed[link]:
                link = parent[link]
            return link

        def has_shape(link: int) -> bool:
            return bool(pb.getCollisionShapeData(self.robot, link, physicsClientId=c))

        links = [k for k in self.link_names if has_shape(k)]
        groups = {k: group(k) for k in links}

        def group_parent(g: int) -> int:
            return group(parent[g]) if g >= 0 else -2

        fingers = {self.link_of(n) for n in ("finger_left", "finger_right")}
        pairs = []
        for i, a in enumerate(links):
            for b in links[i + 1 :]:
                ga, gb = groups[a], groups[b]
                if ga == gb or group_parent(ga) == gb or group_parent(gb) == ga:
                    continue
                if {a, b} == fingers:  # they touch when closed, by construction
                    continue
                pairs.append((a, b))
        return tuple(pairs)

    def _mount_table(self) -> str | None:
        """The table under the robot's base (its touching the base is not a collision)."""
        assert self.cell is not None
        x, y, z = self.world_from_base[:3, 3]
        for t in self.cell.tables:
            if (
                abs(x - t.center[0]) <= t.size[0] / 2
                and abs(y - t.center[1]) <= t.size[1] / 2
                and abs(z - t.height) < 1e-3
            ):
                return t.name
        return None

    def link_of(self, name: str) -> int:
        """The pybullet link index of the robot's link called ``name``."""
        for k, v in self.link_names.items():
            if v == name:
                return k
        raise UnknownBodyError(f"the robot has no link {name!r}")

    # -- bodies -----------------------------------------------------------------------

    def _add(self, name: str, collision: int, visual: int, world_from_body: Transform) -> int:
        if name in self.bodies:
            raise UnknownBodyError(f"a body called {name!r} is already in the simulation")
        c = self.client
        m = np.asarray(world_from_body, dtype=float)
        body = pb.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=collision,
            baseVisualShapeIndex=visual,
            basePosition=m[:3, 3].tolist(),
            baseOrientation=quaternion_xyzw(m),
            physicsClientId=c,
        )
        self.bodies[name] = body
        self.names[body] = name
        return body

    def add_box(
        self,
        name: str,
        size: Sequence[float],
        world_from_box: Transform,
        color: Sequence[float] = (0.6, 0.6, 0.6, 1.0),
    ) -> int:
        """A static box (centre pose) called ``name``; returns the body id."""
        c = self.client
        half = [float(v) / 2 for v in size]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = pb.createVisualShape(
            pb.GEOM_BOX, halfExtents=half, rgbaColor=list(color), physicsClientId=c
        )
        return self._add(name, col, vis, world_from_box)

    def add_cylinder(
        self,
        name: str,
        radius: float,
        length: float,
        world_from_cylinder: Transform,
        color: Sequence[float] = (0.6, 0.6, 0.6, 1.0),
    ) -> int:
        """A static cylinder along its z axis, centred; returns the body id."""
        c = self.client
        col = pb.createCollisionShape(
            pb.GEOM_CYLINDER, radius=radius, height=length, physicsClientId=c
        )
        vis = pb.createVisualShape(
            pb.GEOM_CYLINDER, radius=radius, length=length, rgbaColor=list(color), physicsClientId=c
        )
        return self._add(name, col, vis, world_from_cylinder)

    def add_marker(
        self,
        name: str,
        shape: str,
        size: Sequence[float],
        world_from_marker: Transform,
        color: Sequence[float],
    ) -> int:
        """A visual-only body (no collision shape): a ``box`` (size x, y, z), a ``sphere``
        (radius) or a ``cylinder`` (radius, length); for pictures, never for checks."""
        c = self.client
        if shape == "box":
            vis = pb.createVisualShape(
                pb.GEOM_BOX,
                halfExtents=[float(v) / 2 for v in size],
                rgbaColor=list(color),
                physicsClientId=c,
            )
        elif shape == "sphere":
            vis = pb.createVisualShape(
                pb.GEOM_SPHERE, radius=float(size[0]), rgbaColor=list(color), physicsClientId=c
            )
        elif shape == "cylinder":
            vis = pb.createVisualShape(
                pb.GEOM_CYLINDER,
                radius=float(size[0]),
                length=float(size[1]),
                rgbaColor=list(color),
                physicsClientId=c,
            )
        else:
            raise UnknownBodyError(f"unknown marker shape {shape!r} (box, sphere, cylinder)")
        return self._add(name, -1, vis, world_from_marker)

    def add_block(self, b: Block) -> int:
        """A :class:`tmp.motion.cell.Block`."""
        return self.add_box(b.name, b.size, b.matrix, b.color)

    def add_part(
        self,
        name: str,
        spec: ComponentSpec,
        world_from_component: Transform,
        color: Sequence[float] | None = None,
    ) -> int:
        """A component as its primitive: a cylinder for a dowel, a box for the others."""
        rgba = color or PART_COLORS[spec.shape]
        if spec.shape == "dowel":
            return self.add_cylinder(name, spec.radius, spec.length, world_from_component, rgba)
        return self.add_box(name, spec.size, world_from_component, rgba)

    def add_storage(self, layout: StorageLayout) -> None:
        """The racks and trays of a storage layout, and every part in its slot."""
        for b in layout.supports:
            self.add_block(b)
        for slot in layout.slots:
            self.add_part(slot.part.name, slot.part.spec, slot.matrix)

    def body(self, name: str) -> int:
        """The body id of ``name``."""
        try:
            return self.bodies[name]
        except KeyError:
            raise UnknownBodyError(f"no body called {name!r} in the simulation") from None

    def set_pose(self, name: str, world_from_body: Transform) -> None:
        """Move a body."""
        m = np.asarray(world_from_body, dtype=float)
        pb.resetBasePositionAndOrientation(
            self.body(name), m[:3, 3].tolist(), quaternion_xyzw(m), physicsClientId=self.client
        )

    def pose(self, name: str) -> Transform:
        """``world_from_body`` of a body."""
        pos, orn = pb.getBasePositionAndOrientation(self.body(name), physicsClientId=self.client)
        return from_position_quaternion(pos, orn)

    def remove(self, name: str) -> None:
        """Take a body out of the simulation."""
        body = self.body(name)
        pb.removeBody(body, physicsClientId=self.client)
        del self.bodies[name]
        del self.names[body]

    @contextlib.contextmanager
    def scratch(self) -> Iterator[Simulation]:
        """Bodies added inside the block are taken out again on the way out."""
        before = set(self.bodies)
        try:
            yield self
        finally:
            for name in [n for n in self.bodies if n not in before]:
                self.remove(name)

    # -- robot state ------------------------------------------------------------------

    def set_q(self, q: Sequence[float]) -> None:
        """Put the arm at ``q`` (6 joint angles, rad); held parts follow the tool."""
        c = self.client
        for j, v in zip(self.arm_joints, q, strict=True):
            pb.resetJointState(self.robot, j, float(v), physicsClientId=c)
        if self.held:
            world_from_tool = self.world_from_tool(q)
            for name, tool_from_part in self.held.items():
                self.set_pose(name, world_from_tool @ tool_from_part)

    def hold(self, tool_from_part: Mapping[str, Transform]) -> None:
        """Attach parts (already in the simulation) to the tool at these relative poses."""
        for name in tool_from_part:
            self.body(name)
        self.held = {n: np.asarray(m, dtype=float) for n, m in tool_from_part.items()}
        self.set_q(self.q())

    def release(self) -> None:
        """Let go of every held part; they stay where they are."""
        self.held = {}

    def q(self) -> tuple[float, ...]:
        """The arm's configuration."""
        c = self.client
        return tuple(
            float(pb.getJointState(self.robot, j, physicsClientId=c)[0]) for j in self.arm_joints
        )

    def set_opening(self, width: float) -> None:
        """Open the fingers to ``width`` (m) between them, clipped to the stroke."""
        half = max(0.0, min(self.gripper.stroke, width)) / 2
        for j in self.finger_joints:
            pb.resetJointState(self.robot, j, half, physicsClientId=self.client)

    def opening(self) -> float:
        """The distance between the fingers."""
        c = self.client
        return sum(
            float(pb.getJointState(self.robot, j, physicsClientId=c)[0]) for j in self.finger_joints
        )

    @contextlib.contextmanager
    def saved(self) -> Iterator[Simulation]:
        """Restore the joints and every body's pose on the way out."""
        c = self.client
        joints = [
            (j, pb.getJointState(self.robot, j, physicsClientId=c)[0])
            for j in (*self.arm_joints, *self.finger_joints)
        ]
        poses = {
            n: pb.getBasePositionAndOrientation(b, physicsClientId=c)
            for n, b in self.bodies.items()
        }
        try:
            yield self
        finally:
            for j, v in joints:
                pb.resetJointState(self.robot, j, v, physicsClientId=c)
            for n, (pos, orn) in poses.items():
                if n in self.bodies:
                    pb.resetBasePositionAndOrientation(self.bodies[n], pos, orn, physicsClientId=c)

    # -- kinematics -------------------------------------------------------------------

    def world_from_tool(self, q: Sequence[float] | None = None) -> Transform:
        """The tool pose at ``q`` (default: the current configuration), by the DH model."""
        q = self.q() if q is None else q
        return self.world_from_base @ fk(q) @ self.flange_from_tool

    def link_pose(self, link: str) -> Transform:
        """``world_from_link`` as pybullet computes it (a cross-check of the DH model)."""
        state = pb.getLinkState(
            self.robot,
            self.link_of(link),
            computeForwardKinematics=True,
            physicsClientId=self.client,
        )
        return from_position_quaternion(state[4], state[5])

    def base_from_flange(self, world_from_tool: Transform) -> Transform:
        """The flange pose, in the DH base frame, that puts the tool at ``world_from_tool``."""
        return self.base_from_world @ np.asarray(world_from_tool) @ self.tool_from_flange

    # -- collisions -------------------------------------------------------------------

    def _label(self, body: int, link: int) -> str:
        if body == self.robot:
            return f"robot:{self.link_names.get(link, link)}"
        return self.names.get(body, str(body))

    def self_collisions(self, tolerance: float = TOLERANCE, first: bool = False) -> list[Collision]:
        """Pairs of the arm's own links that overlap, at the current configuration."""
        c = self.client
        out: list[Collision] = []
        for a, b in self.self_pairs:
            pts = pb.getClosestPoints(
                self.robot, self.robot, 0.0, linkIndexA=a, linkIndexB=b, physicsClientId=c
            )
            depth = min((p[8] for p in pts), default=math.inf)
            if depth < -tolerance:
                out.append(Collision(self._label(self.robot, a), self._label(self.robot, b), depth))
                if first:
                    break
        return out

    def environment_collisions(
        self,
        ignore: Iterable[str] = (),
        tolerance: float = TOLERANCE,
        clearance: float = 0.0,
        first: bool = False,
    ) -> list[Collision]:
        """The arm's links against every body not in ``ignore``; the mount table spares the base."""
        c = self.client
        skip = set(ignore)
        out: list[Collision] = []
        for name, body in self.bodies.items():
            if name in skip:
                continue
            pts = pb.getClosestPoints(self.robot, body, clearance, physicsClientId=c)
            worst: dict[int, float] = {}
            for p in pts:
                if name == self.mount and p[3] == -1:
                    continue  # the base stands on its table
                worst[p[3]] = min(worst.get(p[3], math.inf), p[8])
            for link, depth in sorted(worst.items()):
                if depth < clearance - tolerance:
                    out.append(Collision(self._label(self.robot, link), name, depth))
                    if first:
                        return out
        return out

    def collisions(
        self,
        ignore: Iterable[str] = (),
        tolerance: float = TOLERANCE,
        clearance: float = 0.0,
        first: bool = False,
    ) -> list[Collision]:
        """Self-collisions, then collisions with the world, at the current configuration."""
        found = self.self_collisions(tolerance, first)
        if found and first:
            return found
        return found + self.environment_collisions(ignore, tolerance, clearance, first)

    def in_collision(
        self, q: Sequence[float], ignore: Iterable[str] = (), opening: float | None = None
    ) -> bool:
        """Whether the arm at ``q`` (fingers at ``opening``) hits itself or the world."""
        with self.saved():
            self.set_q(q)
            if opening is not None:
                self.set_opening(opening)
            return bool(self.collisions(ignore, first=True))

    def _near_bodies(
        self, horizon: float, boxes: Mapping[str, tuple[np.ndarray, np.ndarray]]
    ) -> list[str]:
        """Bodies whose boxes come within ``horizon`` of one of ``boxes``."""
        c = self.client
        lo = np.min([b[0] for b in boxes.values()], axis=0)
        hi = np.max([b[1] for b in boxes.values()], axis=0)
        found = pb.getOverlappingObjects(
            (lo - horizon).tolist(), (hi + horizon).tolist(), physicsClientId=c
        )
        ids = {b for b, _link in found or ()}
        return [n for n, b in self.bodies.items() if b in ids]

    def box(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """A body's axis-aligned world box (m): its lower and upper corners."""
        lo, hi = pb.getAABB(self.body(name), -1, physicsClientId=self.client)
        return np.asarray(lo), np.asarray(hi)

    def boxes(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Axis-aligned world boxes of the arm's links (``robot:<link>``) and held parts."""
        c = self.client
        out = {}
        for link, name in self.link_names.items():
            lo, hi = pb.getAABB(self.robot, link, physicsClientId=c)
            if hi[0] >= lo[0]:
                out[f"robot:{name}"] = (np.asarray(lo), np.asarray(hi))
        for name in self.held:
            lo, hi = pb.getAABB(self.body(name), -1, physicsClientId=c)
            out[name] = (np.asarray(lo), np.asarray(hi))
        return out

    def clearance(
        self,
        horizon: float,
        ignore: Iterable[str] = (),
        touching: Iterable[str] = (),
        boxes: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
    ) -> tuple[float, str]:
        """The least distance between things that may not touch, up to ``horizon`` (m).

        The pairs: the arm's own link pairs (``self_pairs``); the arm against every body
        not ignored (the base against its mount table excepted); each held part against
        every body that is neither held, ignored nor in ``touching`` (what it may touch
        now: its support near rest, its own socket on insertion), and against the arm's
        links but the fingers (they close on it). Returns the distance (``horizon`` when
        nothing is closer) and the pair, as ``a | b``. ``boxes``: :meth:`boxes` at this
        configuration, when the caller has them already.
        """
        c = self.client
        best, what = horizon, ""
        for a, b in self.self_pairs:
            for p in pb.getClosestPoints(
                self.robot, self.robot, horizon, linkIndexA=a, linkIndexB=b, physicsClientId=c
            ):
                if p[8] < best:
                    best, what = (
                        p[8],
                        f"{self._label(self.robot, a)} | {self._label(self.robot, b)}",
                    )
        skip, allowed = set(ignore), set(touching)
        boxes = self.boxes() if boxes is None else boxes
        near = [
            n for n in self._near_bodies(horizon, boxes) if n not in skip and n not in self.held
        ]
        for name in near:
            for p in pb.getClosestPoints(self.robot, self.bodies[name], horizon, physicsClientId=c):
                if name == self.mount and p[3] == -1:
                    continue  # the base stands on its table
                if p[8] < best:
                    best, what = p[8], f"{self._label(self.robot, p[3])} | {name}"
        for held in self.held:
            body = self.bodies[held]
            for p in pb.getClosestPoints(body, self.robot, horizon, physicsClientId=c):
                if p[4] not in self._fingers and p[8] < best:
                    best, what = p[8], f"{held} | {self._label(self.robot, p[4])}"
            for name in near:
                if name in allowed:
                    continue
                for p in pb.getClosestPoints(body, self.bodies[name], horizon, physicsClientId=c):
                    if p[8] < best:
                        best, what = p[8], f"{held} | {name}"
        return best, what

    def touching(self, names: Iterable[str], gap: float) -> tuple[str, ...]:
        """Bodies, other than ``names``, within ``gap`` of one of them (sorted)."""
        c, skip = self.client, set(names)
        out = set()
        for n in skip:
            body = self.body(n)
            for other, b in self.bodies.items():
                if other not in skip and pb.getClosestPoints(body, b, gap, physicsClientId=c):
                    out.add(other)
        return tuple(sorted(out))

    # -- inverse kinematics -----------------------------------------------------------

    def ik(
        self,
        world_from_tool: Transform,
        seed: Sequence[float] | None = None,
        ignore: Iterable[str] = (),
        opening: float | None = None,
        check_collisions: bool = True,
    ) -> IKResult:
        """A collision-free configuration that puts the tool at ``world_from_tool``.

        Tries every analytic solution (up to eight, each joint taken nearest ``seed``,
        default the neutral configuration), checks its residual, and returns the first,
        nearest ``seed``, that is collision-free with the fingers at ``opening``. A pose
        out of reach, or with every solution in collision, is ``ok = False`` with the
        reason; this never raises for an unreachable pose.
        """
        ref = self.neutral if seed is None else seed
        target = np.asarray(world_from_tool, dtype=float)
        candidates, rejected, reason = ik_candidates(
            self.base_from_flange(target), self.limits, ref
        )
        notes = list(rejected)
        if not candidates:
            why = reason or f"no solution inside the joint limits ({len(rejected)} rejected)"
            return IKResult(False, None, why, tried=len(rejected), rejected=tuple(notes))
        skip = tuple(ignore)
        with self.saved():
            if opening is not None:
                self.set_opening(opening)
            for q in candidates:
                self.set_q(q)
                hits = self.collisions(skip, first=True) if check_collisions else []
                if not hits:
                    residual = pose_error(self.world_from_tool(q), target)
                    return IKResult(
                        True, q, "", residual, len(candidates) + len(rejected), tuple(notes)
                    )
                notes.append(f"solution {np.round(q, 3).tolist()}: {hits[0]}")
        collided = [n for n in notes if " hits " in n]
        first_hit = collided[0].split(": ", 1)[1]
        return IKResult(
            False,
            None,
            f"all {len(candidates)} solutions collide (first: {first_hit})",
            tried=len(candidates) + len(rejected),
            rejected=tuple(notes),
        )

    def ik_numeric(
        self,
        world_from_tool: Transform,
        seed: Sequence[float] | None = None,
        rng: np.random.Generator | None = None,
        restarts: int = 8,
        ignore: Iterable[str] = (),
        opening: float | None = None,
    ) -> IKResult:
        """pybullet's damped-least-squares IK, restarted from random configurations.

        A cross-check of :meth:`ik`: the first start is ``seed`` (default the neutral
        configuration), the others are drawn from ``rng`` (pass one, seeded, for
        reproducible runs). Same result type and the same residual and collision checks.
        """
        c = self.client
        rng = rng if rng is not None else np.random.default_rng(0)
        target = np.asarray(world_from_tool, dtype=float)
        ref = np.asarray(self.neutral if seed is None else seed, dtype=float)
        lo, hi = np.asarray(self.limits.lower), np.asarray(self.limits.upper)
        lower = [*lo.tolist(), *([0.0] * len(self.finger_joints))]
        upper = [*hi.tolist(), *([self.gripper.stroke / 2] * len(self.finger_joints))]
        notes: list[str] = []
        skip = tuple(ignore)
        with self.saved():
            if opening is not None:
                self.set_opening(opening)
            fingers = [
                pb.getJointState(self.robot, j, physicsClientId=c)[0] for j in self.finger_joints
            ]
            for attempt in range(restarts):
                start = ref if attempt == 0 else rng.uniform(-np.pi, np.pi, 6)
                self.set_q(start)
                q = np.asarray(start, dtype=float)
                for _ in range(4):  # pybullet iterates from the current state: iterate a few rounds
                    sol = pb.calculateInverseKinematics(
                        self.robot,
                        self.tool_link,
                        target[:3, 3].tolist(),
                        quaternion_xyzw(target),
                        lowerLimits=lower,
                        upperLimits=upper,
                        jointRanges=[u - v for u, v in zip(upper, lower, strict=True)],
                        restPoses=[*q.tolist(), *fingers],
                        maxNumIterations=200,
                        residualThreshold=1e-7,
                        physicsClientId=c,
                    )
                    q = np.asarray(sol[: len(self.arm_joints)], dtype=float)
                    self.set_q(q)
                dp, da = pose_error(self.world_from_tool(q), target)
                if dp > 1e-4 or da > 1e-3:
                    notes.append(
                        f"start {attempt}: residual {dp * 1000:.2f} mm, {math.degrees(da):.2f} deg"
                    )
                    continue
                hits = self.collisions(skip, first=True)
                if hits:
                    notes.append(f"start {attempt}: {hits[0]}")
                    continue
                return IKResult(
                    True, tuple(float(v) for v in q), "", (dp, da), attempt + 1, tuple(notes)
                )
        return IKResult(
            False,
            None,
            f"no converged collision-free solution in {restarts} starts",
            tried=restarts,
            rejected=tuple(notes),
        )

    def reach(
        self,
        world_from_component: Transform,
        grasps: Sequence[Grasp],
        seed: Sequence[float] | None = None,
        ignore: Iterable[str] = (),
    ) -> ReachResult:
        """The first grasp (in the given order) whose tool pose has a collision-free IK solution.

        ``ignore`` lists bodies not to check, such as the held part itself and what it
        rests on or is inserted into (at the goal the part touches them by design).
        """
        skip = tuple(ignore)
        reasons: list[str] = []
        for g in grasps:
            result = self.ik(
                np.asarray(world_from_component) @ g.matrix, seed, skip, opening=g.opening
            )
            if result.ok:
                return ReachResult(True, g, result, "", len(reasons) + 1)
            reasons.append(f"{g.name}: {result.reason}")
        summary = "; ".join(reasons[:3]) + ("; ..." if len(reasons) > 3 else "")
        return ReachResult(
            False, None, None, f"no grasp of {len(grasps)} works ({summary})", len(reasons)
        )
