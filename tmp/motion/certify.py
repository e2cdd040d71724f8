"""Collision certificates for straight joint segments, and the zones a segment enters.

A segment from ``qa`` to ``qb`` is walked in steps. At each step the simulation gives
the clearance ``d``: the least distance between things that may not touch
(:meth:`tmp.motion.sim.Simulation.clearance`). A ``d`` below ``min_clearance`` is a
collision. Otherwise the next step is as long as no point of the arm, the gripper or a
held part can move more than ``d - min_clearance / 2``, and never more than
:data:`MAX_STEP`. So between two checked configurations nothing can close the gap left:
the segment is certified, not sampled.

How far a point can move is bounded by :class:`SweepBound`: every body of the arm,
the gripper (its fingers at full stroke) and the held parts is enclosed in boxes fixed
to the DH frames, and distance from a line is convex, so the farthest point beyond
joint i from joint i's axis is a box corner. With those radii r_i at the step's start,
a step of joint turns dq moves no point more than sum(r_i |dq_i|) / (1 - sum |dq_i|)
(the radii can grow by what the points moved). The bound holds in every configuration.

The same walk records the zones the swept volume enters: the axis-aligned boxes of the
arm's links and the held parts against each zone's box inflated by ``zone_margin``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tmp.motion.cell import Workcell, Zone
from tmp.motion.kinematics import UR5E_DH, DHTable, fk_frames
from tmp.motion.sim import Simulation
from tmp.motion.transforms import inverse
from tmp.motion.urdf import ARM_SHAPES, RG2, GripperModel

MAX_STEP = 0.005  # m: no point moves more than this between two checks


@dataclass(frozen=True)
class CheckMode:
    """What may touch during a segment.

    ``ignore``: bodies left out of every check (the part the open fingers close around).
    ``touching``: bodies a held part may touch, but only while the tool is within
    ``margin`` of ``near`` (its rest or seated pose): the support it leaves or lands on,
    the socket it enters.
    """

    ignore: tuple[str, ...] = ()
    touching: tuple[str, ...] = ()
    near: tuple[float, float, float] | None = None
    margin: float = 0.0


@dataclass(frozen=True)
class Certificate:
    """The outcome of walking one segment: free or not, and what was found."""

    ok: bool
    clearance: float  # m: the least clearance met (up to the query horizon)
    checks: int
    reason: str = ""  # for a collision: the pair, where and how close
    zones: frozenset[str] = frozenset()


class SweepBound:
    """How far any point of the arm, the gripper and a payload can move in one step."""

    def __init__(
        self,
        flange_points: np.ndarray | None = None,
        dh: DHTable = UR5E_DH,
        gripper: GripperModel = RG2,
    ) -> None:
        self.dh = dh
        rest = fk_frames([0.0] * 6, dh)
        by_frame: list[list[np.ndarray]] = [[] for _ in range(7)]
        for shape in ARM_SHAPES:
            corners = _shape_corners(shape)
            frame_from_base = inverse(rest[shape.link])
            by_frame[shape.link].extend(
                (frame_from_base[:3, :3] @ corners.T).T + frame_from_base[:3, 3]
            )
        by_frame[6].extend(_gripper_corners(gripper))
        if flange_points is not None and len(flange_points):
            by_frame[6].extend(np.asarray(flange_points, dtype=float))
        self.points = [np.array(p).reshape(-1, 3) for p in by_frame]
        # All points at once: each in its frame's coordinates, with its frame's index.
        self._local = np.concatenate(self.points)
        self._frame = np.concatenate([np.full(len(p), i) for i, p in enumerate(self.points)])
        self._beyond = self._frame[None, :] > np.arange(6)[:, None]  # point beyond joint i

    def radii(self, q: np.ndarray) -> np.ndarray:
        """For each joint, the farthest point beyond it from its axis, at ``q`` (m)."""
        frames = np.stack(fk_frames(q, self.dh))
        rot, origin = frames[:, :3, :3], frames[:, :3, 3]
        world = np.einsum("nij,nj->ni", rot[self._frame], self._local) + origin[self._frame]
        rel = world[None, :, :] - origin[:6, None, :]
        along = np.einsum("knj,kj->kn", rel, rot[:6, :, 2])
        perp2 = np.einsum("knj,knj->kn", rel, rel) - along * along
        return np.sqrt(np.where(self._beyond, perp2, 0.0).max(axis=1).clip(0))

    def step(self, q: np.ndarray, dq: np.ndarray, allowed: float) -> float:
        """The largest fraction of ``dq`` from ``q`` that moves no point more than ``allowed``."""
        a = float(np.abs(dq) @ self.radii(q))
        b = float(np.sum(np.abs(dq)))
        return allowed / (a + allowed * b) if a + allowed * b > 0 else 1.0


def _shape_corners(shape) -> np.ndarray:
    """The corners of a box that holds a URDF shape, in the base frame at q = 0."""
    if shape.kind == "cylinder":
        r, length = shape.size
        half = np.array([r, r, length / 2])
    else:
        half = np.asarray(shape.size) / 2
    local = box_corners(half)
    m = np.asarray(shape.base_from_shape)
    return (m[:3, :3] @ local.T).T + m[:3, 3]


def box_corners(half: np.ndarray) -> np.ndarray:
    """The 8 corners (8 x 3) of a box centred at the origin with these half sizes."""
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    return signs * np.asarray(half, dtype=float)


def _gripper_corners(gripper: GripperModel) -> list[np.ndarray]:
    """A box around the gripper's body and its fingers at full stroke, flange frame."""
    half_x = max(gripper.body_size[0], gripper.finger_size[0]) / 2
    half_y = max(gripper.body_size[1], gripper.stroke + 2 * gripper.finger_size[1]) / 2
    return [
        np.array([x * half_x, y * half_y, z])
        for x in (-1, 1)
        for y in (-1, 1)
        for z in (0.0, gripper.length)
    ]


def zone_boxes(cell: Workcell, margin: float) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Each zone as a world axis-aligned box, inflated by ``margin``."""
    return [(z.name, *world_box(z, margin)) for z in cell.zones]


def world_box(zone: Zone, margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The world axis-aligned box (min, max) that holds a zone, inflated by ``margin``."""
    m = zone.center.matrix
    half = np.abs(m[:3, :3]) @ (np.asarray(zone.size) / 2)
    return m[:3, 3] - half - margin, m[:3, 3] + half + margin


def zones_entered(
    parts: Sequence[tuple[np.ndarray, np.ndarray]],
    boxes: Sequence[tuple[str, np.ndarray, np.ndarray]],
) -> set[str]:
    """The zones whose (inflated) box overlaps one of ``parts``, the boxes of the arm's
    links and held parts (:meth:`Simulation.boxes`)."""
    plo = np.array([p[0] for p in parts])[:, None, :]
    phi = np.array([p[1] for p in parts])[:, None, :]
    zlo = np.array([b[1] for b in boxes])[None]
    zhi = np.array([b[2] for b in boxes])[None]
    hit = np.all((plo <= zhi) & (phi >= zlo), axis=2).any(axis=0)
    return {b[0] for b, h in zip(boxes, hit, strict=True) if h}


def certify_segment(
    sim: Simulation,
    qa: Sequence[float],
    qb: Sequence[float],
    mode: CheckMode,
    bound: SweepBound,
    min_clearance: float,
    zones: Sequence[tuple[str, np.ndarray, np.ndarray]] = (),
    max_step: float = MAX_STEP,
) -> Certificate:
    """Walk the straight joint segment ``qa`` → ``qb`` and certify it collision-free.

    The held parts (:meth:`Simulation.hold`) are set before the call; the arm is left
    where it was. ``max_step``: the longest step (m). A path's certificate uses
    :data:`MAX_STEP`; a planner's search may take longer steps (each still no longer
    than the clearance allows, so nothing is passed through), and the path it returns
    is then certified with :data:`MAX_STEP`.
    """
    a, b = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
    dq = b - a
    moves = bool(np.any(dq != 0.0))
    horizon = max_step + min_clearance / 2
    near = None if mode.near is None else np.asarray(mode.near)
    s, checks, least = 0.0, 0, horizon
    entered: set[str] = set()
    with sim.saved():
        while True:
            q = a + s * dq
            sim.set_q(q)
            touching: tuple[str, ...] = ()
            if near is not None and mode.touching:
                tool = sim.world_from_tool(q)[:3, 3]
                if np.linalg.norm(tool - near) <= mode.margin:
                    touching = mode.touching
            boxes = sim.boxes()
            d, what = sim.clearance(horizon, mode.ignore, touching, boxes)
            checks += 1
            least = min(least, d)
            if zones:
                entered |= zones_entered(list(boxes.values()), zones)
            if d < min_clearance:
                reason = (
                    f"{what} at s = {s:.3f} ({max(d, 0.0) * 1000:.1f} mm < "
                    f"{min_clearance * 1000:.1f} mm)"
                    if d >= 0
                    else f"{what} at s = {s:.3f} (overlap {-d * 1000:.1f} mm)"
                )
                return Certificate(False, d, checks, reason, frozenset(entered))
            if s >= 1.0 or not moves:
                return Certificate(True, least, checks, "", frozenset(entered))
            s = min(1.0, s + bound.step(q, dq, min(d - min_clearance / 2, max_step)))
