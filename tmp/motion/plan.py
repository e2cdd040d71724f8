"""The motion of one robot operation: poses, paths, certificates, timing.

A transfer takes a part from where it rests (a storage slot) to where it goes (a build
spot's cradle, a bracket bay, the object); a move takes an element (its body and the
brackets it hosts) from its spot into the object. Both run

    neutral → pre-grasp → grasp (straight along the tool axis) → close → lift (straight)
    → transit → pre-place → place or insert (straight) → release → retreat (straight)
    → neutral

With ``hold`` (the scene's ``fixtures_hold: false``) a move ends at the insertion pose
with the gripper closed, and a separate robot-only retreat (release, retreat, back to
neutral) starts there, after the human's snap.

- **One grasp for the whole operation**: the grasp that picks also places; grasps are
  tried in order, and the first whose every pose and path works is kept.
- **One IK branch along a straight tool path**: each pose is solved from the previous
  configuration (the place from the grasp, as a probe found), a straight tool line is a
  joint line subdivided until the tool strays less than :data:`LINE_TOLERANCE` from
  it, and a joint jump on a short line is refused.
- **Paths**: a straight joint line where it is certified free, otherwise the planner
  of :mod:`tmp.motion.planner` with a deterministic budget.
- **Certified, then timed**: every edge is certified by :mod:`tmp.motion.certify`, then
  timed from rest to rest by :mod:`tmp.motion.timing` and re-checked on the sampled
  trajectory; the timed trajectory is exactly the certified joint lines.
- **Caps**: the collaborative speed on the fastest of the tool point, the held parts'
  corners and the wrist inside the collaborative region; ``insertion_speed`` on the
  whole final approach of an insertion.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from itertools import pairwise

import numpy as np

from tmp.motion.certify import (
    MAX_STEP,
    CheckMode,
    SweepBound,
    box_corners,
    certify_segment,
    world_box,
    zone_boxes,
)
from tmp.motion.components import ComponentSpec
from tmp.motion.grasps import Grasp, approach
from tmp.motion.planner import plan_path
from tmp.motion.results import (
    Checks,
    Compute,
    Edge,
    MotionKey,
    MotionResult,
    MotionStatus,
    Segment,
)
from tmp.motion.sim import Simulation
from tmp.motion.timing import SegmentTiming, SpeedCap, sample, timed_segment, trapezoid_time
from tmp.motion.transforms import Transform, inverse, rows, translation

LINE_TOLERANCE = 0.001  # m: how far the tool may stray from a straight tool line
LINE_DEPTH = 5  # bisections of a straight tool line at most
JUMP = 0.5  # rad: a joint turning more than this on a short straight line is a jump
PLANNER_ITERATIONS = 400
PLANNER_SEED = 0
SEARCH_STEP = 0.02  # m: the longest step of the planner's edge checks (MAX_STEP on the path)
HOVERS = (0.0, 0.005, 0.01, 0.02, 0.04)  # m: rises tried above a pre-insertion that touches
WRIST_POINTS = ((4, (0.0, 0.0, 0.0)), (5, (0.0, 0.0, 0.0)))  # the two wrist centres


@dataclass(frozen=True)
class Payload:
    """What the gripper carries: the part it closes on, and parts rigidly joined to it."""

    grip: str
    spec: ComponentSpec
    parts: tuple[tuple[str, ComponentSpec, tuple[tuple[float, ...], ...]], ...]  # grip_from_part

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(n for n, _s, _m in self.parts)


@dataclass(frozen=True)
class Rest:
    """Where the grip part rests at one end, and how it comes to or leaves that pose.

    ``direction``: the world direction the part moves on its last straight stretch into
    the pose (down onto a support, or the mating direction); it leaves along the
    opposite. ``distance``: the length of that stretch. ``speed``: a tool speed cap on
    it (insertions), or None. ``support``: what the payload may touch near the pose.
    """

    world_from_grip: tuple[tuple[float, ...], ...]
    direction: tuple[float, float, float]
    distance: float
    support: tuple[str, ...]
    speed: float | None = None
    label: str = "place"

    @property
    def matrix(self) -> Transform:
        return np.array(self.world_from_grip)


@dataclass(frozen=True)
class Request:
    """One robot operation to plan."""

    key: MotionKey
    payload: Payload
    pick: Rest
    place: Rest
    grasps: tuple[Grasp, ...]
    hold: bool = False  # end at the place with the gripper closed (a retreat follows)


class _Failed(Exception):
    """One grasp does not work; the reason names the pose or segment."""


class OperationPlanner:
    """Plans one request in one simulation; collects compute times."""

    def __init__(self, sim: Simulation, request: Request) -> None:
        cell = sim.cell
        assert cell is not None
        self.sim, self.req, self.cell = sim, request, cell
        self.settings = cell.motion
        self.limits = sim.limits
        self.zones = zone_boxes(cell, self.settings.zone_margin)
        self.compute = {"planning": 0.0, "timing": 0.0, "certification": 0.0}
        lo, hi = world_box(cell.collaborative_region)
        self.region = (tuple(lo.tolist()), tuple(hi.tolist()))
        self.flange_from_tool = sim.flange_from_tool

    # -- poses ------------------------------------------------------------------------

    def ik(self, world_from_tool: Transform, seed, what: str, ignore=(), check=True):
        t = time.perf_counter()
        r = self.sim.ik(world_from_tool, seed, ignore, opening=self.opening, check_collisions=check)
        self.compute["planning"] += time.perf_counter() - t
        if not r.ok:
            raise _Failed(f"{what}: {r.reason}")
        return np.asarray(r.q, dtype=float)

    def line(self, q0: np.ndarray, t0: Transform, t1: Transform, what: str) -> list[np.ndarray]:
        """Joint waypoints for a straight tool line, one IK branch, from ``q0`` at ``t0``."""
        q1 = self.ik(t1, q0, what, check=False)
        return [q0, *self._bisect(q0, t0, q1, t1, what, LINE_DEPTH)]

    def _bisect(self, qa, ta, qb, tb, what, depth) -> list[np.ndarray]:
        if np.max(np.abs(qb - qa)) > JUMP:
            raise _Failed(f"{what}: the IK branch jumps ({np.max(np.abs(qb - qa)):.2f} rad)")
        mid_q = (qa + qb) / 2
        mid_t = self.sim.world_from_tool(mid_q)[:3, 3]
        stray = float(np.linalg.norm(mid_t - (ta[:3, 3] + tb[:3, 3]) / 2))
        if stray <= LINE_TOLERANCE:
            return [qb]
        if depth == 0:
            raise _Failed(f"{what}: the tool strays {stray * 1000:.1f} mm from its straight line")
        tm = np.array(ta, dtype=float)
        tm[:3, 3] = (ta[:3, 3] + tb[:3, 3]) / 2
        qm = self.ik(tm, qa, what, check=False)
        return [
            *self._bisect(qa, ta, qm, tm, what, depth - 1),
            *self._bisect(qm, tm, qb, tb, what, depth - 1),
        ]

    # -- paths ------------------------------------------------------------------------

    def certify(
        self,
        qa,
        qb,
        mode: CheckMode,
        stage: str | None = "certification",
        max_step: float = MAX_STEP,
    ):
        t = time.perf_counter()
        zones = self.zones if max_step == MAX_STEP else ()
        cert = certify_segment(
            self.sim, qa, qb, mode, self.bound, self.settings.min_clearance, zones, max_step
        )
        if stage is not None:
            self.compute[stage] += time.perf_counter() - t
        return cert

    def edges(self, waypoints: Sequence[np.ndarray], mode: CheckMode, what: str):
        """Certify each edge of a polyline; the first collision fails the grasp."""
        certs = []
        for qa, qb in pairwise(waypoints):
            cert = self.certify(qa, qb, mode)
            if not cert.ok:
                raise _Failed(f"{what}: {cert.reason}")
            certs.append(cert)
        return certs

    def transit(self, qa: np.ndarray, qb: np.ndarray, mode: CheckMode, what: str):
        """A straight joint line if it is free, else a planned path; certified edges."""
        cert = self.certify(qa, qb, mode)
        if cert.ok:
            return [qa, qb], [cert]

        for step in (SEARCH_STEP, MAX_STEP):  # long steps first; certified steps if need be

            def free(u, v, step=step) -> bool:
                return self.certify(np.asarray(u), np.asarray(v), mode, None, step).ok

            t = time.perf_counter()
            lo, hi = self.limits.lower, self.limits.upper
            result = plan_path(
                tuple(qa),
                tuple(qb),
                free,
                lo,
                hi,
                seed=PLANNER_SEED,
                max_iterations=PLANNER_ITERATIONS,
            )
            self.compute["planning"] += time.perf_counter() - t
            if not result.ok:
                raise _Failed(
                    f"{what}: the straight line is blocked ({cert.reason}); {result.reason}"
                )
            path = [np.asarray(q, dtype=float) for q in result.path]
            try:
                return path, self.edges(path, mode, what)
            except _Failed:
                if step == MAX_STEP:
                    raise
        raise AssertionError("unreachable")

    # -- timing -----------------------------------------------------------------------

    def caps(self, carrying: bool, speed: float | None) -> tuple[SpeedCap, ...]:
        points = [(6, tuple(self.flange_from_tool[:3, 3].tolist())), *WRIST_POINTS]
        if carrying:
            points += self._payload_points()
        base = rows(self.sim.world_from_base)
        out = [SpeedCap(self.cell.collaborative_tcp_speed, tuple(points), self.region, base)]
        if speed is not None:
            tool_and_payload = tuple(p for p in points if p not in WRIST_POINTS)
            out.append(SpeedCap(speed, tool_and_payload, None, base))
        return tuple(out)

    def _payload_points(self) -> list[tuple[int, tuple[float, float, float]]]:
        """The carried parts' box corners, as flange-frame points."""
        out = []
        flange_from_grip = self.flange_from_tool @ inverse(self.grasp.matrix)
        for _n, spec, grip_from_part in self.req.payload.parts:
            m = flange_from_grip @ np.asarray(grip_from_part)
            for corner in box_corners(np.asarray(spec.size) / 2):
                p = m[:3, :3] @ corner + m[:3, 3]
                out.append((6, tuple(float(v) for v in p)))
        return out

    def timed(self, label, waypoints, certs, caps) -> tuple[Segment, Checks, float]:
        """Time each edge from rest to rest; the sampled check must pass."""
        t = time.perf_counter()
        edges, worst, bound = [], Checks(), 0.0
        for qa, qb in pairwise(waypoints):
            timed = timed_segment(qa, qb, self.limits, caps)
            timing, check = timed.timing, timed.check
            bound += trapezoid_time(qa, qb, self.limits)
            edges.append(
                Edge(
                    tuple(map(float, qa)),
                    tuple(map(float, qb)),
                    timing.duration,
                    timing.s,
                    timing.sd,
                )
            )
            worst |= Checks(
                check.velocity_ratio,
                check.acceleration_ratio,
                check.cap_ratio,
                1 if timed.retimes else 0,
                timed.excess,
            )
        self.compute["timing"] += time.perf_counter() - t
        clearance = min((c.clearance for c in certs), default=None)
        seg = Segment(label, sum(e.duration for e in edges), tuple(edges), None, clearance)
        return seg, worst, bound

    # -- the operation ----------------------------------------------------------------

    def run(self) -> tuple[MotionResult, ...]:
        reasons = []
        for grasp in self.req.grasps:
            self.sim.release()  # a grasp that failed while holding must not leak its payload
            self.grasp, self.opening = grasp, grasp.opening
            self.bound = SweepBound(np.array([p for _f, p in self._payload_points()]))
            try:
                return self._with_grasp(grasp)
            except _Failed as e:
                reasons.append(f"{grasp.name}: {e}")
        shown = "; ".join(reasons[:3]) + ("; ..." if len(reasons) > 3 else "")
        why = f"{self.req.key.part}: no grasp of {len(reasons)} works ({shown})"
        return impossible(self.req.key, self.req.hold, why, Compute(**self.compute))

    def _with_grasp(self, grasp: Grasp) -> tuple[MotionResult, ...]:
        sim, req, st = self.sim, self.req, self.settings
        names = req.payload.names
        pick, place = req.pick, req.place
        pick_tool = pick.matrix @ grasp.matrix
        place_tool = place.matrix @ grasp.matrix
        lift_tool = translation(*(-np.asarray(pick.direction) * pick.distance)) @ pick_tool
        pre_place_tool = translation(*(-np.asarray(place.direction) * place.distance)) @ place_tool
        pre_grasp_tool = approach(pick_tool, st.approach)
        retreat_tool = approach(place_tool, st.approach)
        q_grasp = self.ik(pick_tool, None, "grasp", ignore=(*names, *pick.support))
        q_pre = self.ik(pre_grasp_tool, q_grasp, "pre-grasp", ignore=names)
        q_place = self.ik(place_tool, q_grasp, req.place.label, ignore=(*names, *place.support))
        neutral = np.asarray(sim.neutral, dtype=float)
        width, opening = grasp.width, grasp.opening
        closing = (opening - width) / st.gripper_speed
        segs: list[tuple[str, list, list, tuple[SpeedCap, ...]] | Segment] = []
        free_of_payload = CheckMode(ignore=names)
        with sim.saved():
            sim.set_opening(opening)
            path, certs = self.transit(neutral, q_pre, free_of_payload, "neutral → pre-grasp")
            segs.append(("neutral-pregrasp", path, certs, self.caps(False, None)))
            line = self.line(q_pre, pre_grasp_tool, pick_tool, "approach")
            segs.append(
                (
                    "approach",
                    line,
                    self.edges(line, free_of_payload, "approach"),
                    self.caps(False, None),
                )
            )
            segs.append(Segment("close", closing, gripper=(opening, width)))
            sim.set_opening(width)
            self._hold(grasp)
            lift_mode = CheckMode((), pick.support, tuple(pick_tool[:3, 3]), st.support_margin)
            line = self.line(q_grasp, pick_tool, lift_tool, "lift")
            segs.append(("lift", line, self.edges(line, lift_mode, "lift"), self.caps(True, None)))
            q_lift = line[-1]
            q_pre_place = self.ik(pre_place_tool, q_place, f"pre-{place.label}", check=False)
            hover_tool, q_hover, rise = self._hover(pre_place_tool, q_pre_place, place)
            path, certs = self.transit(q_lift, q_hover, CheckMode(), "transit")
            segs.append(("transit", path, certs, self.caps(True, None)))
            if place.speed:
                margin = max(st.support_margin, float(np.hypot(place.distance, rise)) + 0.01)
            else:
                margin = st.support_margin
            land = CheckMode((), place.support, tuple(place_tool[:3, 3]), margin)
            line = self.line(q_pre_place, pre_place_tool, place_tool, place.label)
            if rise > 0:  # down onto the mate first, then along the mating direction
                line = [*self.line(q_hover, hover_tool, pre_place_tool, place.label)[:-1], *line]
            line[-1] = q_place if np.allclose(line[-1], q_place, atol=1e-6) else line[-1]
            segs.append(
                (
                    place.label,
                    line,
                    self.edges(line, land, place.label),
                    self.caps(True, place.speed),
                )
            )
            q_end = line[-1]
            sim.set_q(q_end)
            sim.release()
            after = self._release(q_end, place_tool, retreat_tool, opening, width, names)
        if not req.hold:
            return (self._result(req.key, grasp, [*segs, *after]),)
        first = self._result(req.key, grasp, segs)
        retreat = self._result(replace(req.key, kind="retreat"), grasp, after)
        return (first, replace(retreat, compute=Compute()))

    def _hover(self, pre_tool: Transform, q_pre: np.ndarray, place: Rest):
        """Where the transit ends: the pre-insertion pose, or, when the element there is
        within twice ``min_clearance`` of something (a bracket sliding along the face it
        mates with), the lowest of :data:`HOVERS` above it that is clear."""
        if place.speed is None:
            return pre_tool, q_pre, 0.0
        gap = 2 * self.settings.min_clearance
        t = time.perf_counter()
        try:
            for rise in HOVERS:
                tool = translation(0.0, 0.0, rise) @ pre_tool
                q = q_pre if rise == 0 else self.ik(tool, q_pre, f"pre-{place.label}", check=False)
                self.sim.set_q(q)
                d, what = self.sim.clearance(gap)
                if d >= gap:
                    return tool, q, rise
        finally:
            self.compute["certification"] += time.perf_counter() - t
        near = f"overlap by {-d * 1000:.1f} mm" if d < 0 else f"within {d * 1000:.1f} mm"
        raise _Failed(
            f"pre-{place.label}: {what} {near} at every rise up to {HOVERS[-1] * 100:.0f} cm"
        )

    def _hold(self, grasp: Grasp) -> None:
        """Attach the payload to the tool as the grasp holds it."""
        tool_from_grip = inverse(grasp.matrix)
        held = {n: tool_from_grip @ np.asarray(m) for n, _s, m in self.req.payload.parts}
        self.sim.hold(held)

    def _release(self, q_end, place_tool, retreat_tool, opening, width, names):
        """Open, back off along the tool axis, return to neutral (the payload stays)."""
        st = self.settings
        segs: list = [
            Segment("open", (opening - width) / st.gripper_speed, gripper=(width, opening))
        ]
        self.sim.set_opening(opening)
        line = self.line(q_end, place_tool, retreat_tool, "retreat")
        free_of_payload = CheckMode(ignore=names)
        segs.append(
            ("retreat", line, self.edges(line, free_of_payload, "retreat"), self.caps(False, None))
        )
        neutral = np.asarray(self.sim.neutral, dtype=float)
        path, certs = self.transit(line[-1], neutral, CheckMode(), "retreat → neutral")
        segs.append(("neutral-return", path, certs, self.caps(False, None)))
        return segs

    def _result(self, key: MotionKey, grasp: Grasp, parts: list) -> MotionResult:
        segments, checks, bound, zones = [], Checks(), 0.0, set()
        for p in parts:
            if isinstance(p, Segment):
                segments.append(p)
                bound += p.duration
                continue
            label, waypoints, certs, caps = p
            seg, worst, b = self.timed(label, waypoints, certs, caps)
            segments.append(seg)
            bound += b
            for c in certs:
                zones |= c.zones
            checks |= worst
        neutral = sum(
            s.duration for s in segments if s.label in ("neutral-pregrasp", "neutral-return")
        )
        return MotionResult(
            key,
            MotionStatus.OK,
            "",
            sum(s.duration for s in segments),
            tuple(segments),
            tuple(sorted(zones)),
            neutral,
            grasp.name,
            checks,
            Compute(**self.compute),
            bound,
        )


def impossible(
    key: MotionKey, hold: bool, reason: str, compute: Compute | None = None
) -> tuple[MotionResult, ...]:
    """The results of an operation that cannot be done: one, or the move and its retreat
    with ``hold``; the compute time is the first result's, as for a motion that works."""
    first = MotionResult(key, MotionStatus.IMPOSSIBLE, reason, compute=compute or Compute())
    if not hold:
        return (first,)
    return (first, MotionResult(replace(key, kind="retreat"), MotionStatus.IMPOSSIBLE, reason))


def plan_operation(sim: Simulation, request: Request) -> tuple[MotionResult, ...]:
    """Plan, certify and time one robot operation in ``sim`` as it stands.

    The payload's parts must be in the simulation at the pick; everything else in it is
    the operation's context. Returns one result, or two (the move, then its retreat)
    with ``request.hold``. An operation that cannot be done is a result with status
    ``impossible`` and a reason naming the part, the grasps tried, and the pose or
    segment that failed.
    """
    with sim.saved():
        try:
            return OperationPlanner(sim, request).run()
        finally:
            sim.release()


def trajectory(result: MotionResult, hz: float) -> tuple[np.ndarray, np.ndarray]:
    """The timed joint trajectory of a result, sampled at ``hz`` (and at every edge's
    end): times strictly increasing from 0, configurations (rad); the robot stands still
    while the gripper acts."""
    times: list[np.ndarray] = []
    configs: list[np.ndarray] = []
    clock = 0.0
    last = np.asarray(result.start if result.start is not None else (), dtype=float)
    for seg in result.segments:
        if not seg.edges:
            if seg.duration > 0:
                if not times:
                    times.append(np.array([0.0]))
                    configs.append(last[None, :])
                times.append(np.array([clock + seg.duration]))
                configs.append(last[None, :])
            clock += seg.duration
            continue
        for e in seg.edges:
            timing = SegmentTiming(e.duration, e.s, e.sd, "")
            t, q, _qd, _qdd = sample(e.qa, e.qb, timing, 1.0 / hz)
            start = 1 if times else 0
            times.append(clock + t[start:])
            configs.append(q[start:])
            clock += e.duration
            last = q[-1]
    if not times:
        return np.zeros(0), np.zeros((0, 6))
    t_all, q_all = np.concatenate(times), np.concatenate(configs)
    keep = np.concatenate([[True], np.diff(t_all) > 0])
    return t_all[keep], q_all[keep]
