"""Time-optimal timing of straight joint-space segments, rest to rest, with TOPP-RA.

A robot path here is a polyline in joint space and the robot stops at every waypoint, so
each segment is the straight line ``q(s) = qa + s (qb - qa)``, ``s`` in [0, 1], from rest
to rest. :func:`time_segment` finds the fastest timing of one segment under the joint
velocity and acceleration limits and any :class:`SpeedCap` (a Cartesian speed cap on the
fastest of some robot points, inside a world box or everywhere);
:func:`check_segment` samples the result and measures it against the limits;
:func:`timed_segment` does both and re-times until the sampled check passes, so a timing
that breaks a limit is never handed out. :func:`time_path` times a whole polyline.

Why it is built this way:

- the geometric path given to toppra is *exactly* the straight line (:class:`_StraightLine`),
  never a spline through the waypoints, which would overshoot between them;
- the output is toppra's own representation, gridpoints ``s`` and path velocities ``sd``
  with constant path acceleration between gridpoints (``ParametrizeConstAccel``). On a
  straight line this is exact: joint velocities are linear in time between gridpoints and
  joint accelerations constant, so the joint limits hold everywhere once they hold at the
  gridpoints. :func:`sample` evaluates that representation exactly;
- python toppra has no Cartesian constraint. A speed cap is a first-order bound
  ``sd^2 <= (cap / max_p |dp/ds|)^2`` on the squared path speed at the gridpoints where it
  applies (:class:`_SquaredSpeedBound`), and it applies one gridpoint beyond its region on
  each side, so both ends of every interval that reaches into the region are bounded
  (applied only at gridpoints inside, the tool would enter the region faster than the
  cap). Between gridpoints ``sd^2`` is linear in ``s`` while ``|dp/ds|`` varies, so the
  speed there can pass the cap by a little; the sampled check measures it and
  :func:`timed_segment` re-times with the cap scaled down when it matters;
- degenerate segments are kept away from toppra, which mis-times them silently: a segment
  that does not move gets duration 0, and one shorter than :data:`SHORT_SEGMENT` the
  closed-form trapezoid (exact without caps, conservative with them).

Examples
--------
>>> from tmp.motion.kinematics import UR5E_LIMITS
>>> qa, qb = (0.0,) * 6, (1.0, -0.5, 0.0, 0.0, 0.0, 0.0)
>>> round(trapezoid_time(qa, qb, UR5E_LIMITS), 4)
1.1284
>>> result = timed_segment(qa, qb, UR5E_LIMITS)
>>> abs(result.timing.duration - trapezoid_time(qa, qb, UR5E_LIMITS)) < 1e-3, result.check.ok
(True, True)
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import toppra as ta  # noqa: TID251 (the engine's own package)
import toppra.algorithm as ta_algorithm  # noqa: TID251 (the engine's own package)
from toppra.constants import JVEL_MAXSD  # noqa: TID251 (the engine's own package)
from toppra.interpolator import AbstractGeometricPath  # noqa: TID251 (the engine's own package)

from tmp.errors import MotionError
from tmp.motion.kinematics import JointLimits, fk_frames_batch
from tmp.motion.transforms import Rows, rows
from tmp.motion.urdf import RG2, GripperModel, flange_from_tool

# toppra logs every parametrization at INFO and its numerical retries at WARNING; failures
# are reported here as results or errors instead.
logging.getLogger("toppra").setLevel(logging.ERROR)

ZERO_LENGTH = 1e-12  # rad: a segment whose joints all move less than this does not move
SHORT_SEGMENT = 1e-3  # rad: below this largest joint motion, the closed form, not toppra
GRIDPOINTS = 101  # toppra gridpoints per segment (100 intervals)
SUBSAMPLES = 4  # samples of |dp/ds| per gridpoint interval for a speed cap
CHECK_TOLERANCE = 1e-3  # a sampled ratio up to 1.001 passes
MAX_RETIMES = 8
_UNBOUNDED = JVEL_MAXSD**2  # toppra's own "no bound" on the squared path speed

Vec3 = tuple[float, float, float]
_IDENTITY: Rows = rows(np.eye(4))


class TimingError(MotionError, RuntimeError):
    """A segment could not be timed so that its sampled check passes."""


def tool_point(gripper: GripperModel = RG2) -> tuple[int, Vec3]:
    """The tool centre point as a :class:`SpeedCap` point: (frame 6, position on the flange)."""
    x, y, z = (float(v) for v in flange_from_tool(gripper)[:3, 3])
    return 6, (x, y, z)


@dataclass(frozen=True)
class SpeedCap:
    """A Cartesian speed cap (m/s) on the fastest of several robot points.

    ``points`` are (DH frame index 0..6, position in that frame): frame 6 is the flange,
    so the tool point and a payload's corners are flange-frame points, and the wrist is
    e.g. the origin of frame 4 or 5. ``region`` is an axis-aligned world box (min corner,
    max corner): the cap applies wherever any of the points is inside it; ``None`` means
    everywhere on the segment (slow insertions). ``world_from_base`` places the robot's
    DH base frame in the world (rows of a 4x4 transform); speeds do not depend on it.
    """

    speed: float
    points: tuple[tuple[int, Vec3], ...]
    region: tuple[Vec3, Vec3] | None = None
    world_from_base: Rows = _IDENTITY

    def __post_init__(self) -> None:
        if not (math.isfinite(self.speed) and self.speed > 0.0):
            raise ValueError(f"speed cap: speed {self.speed} is not a positive number")
        if not self.points:
            raise ValueError("speed cap: no points")
        points = []
        for frame, xyz in self.points:
            if int(frame) != frame or not 0 <= frame <= 6:
                raise ValueError(f"speed cap: frame index {frame} is not one of 0..6")
            points.append((int(frame), _vec3(xyz, "point")))
        object.__setattr__(self, "points", tuple(points))
        if self.region is not None:
            low, high = _vec3(self.region[0], "region"), _vec3(self.region[1], "region")
            if not all(lo < hi for lo, hi in zip(low, high, strict=True)):
                raise ValueError(f"speed cap: region min {low} is not below max {high}")
            object.__setattr__(self, "region", (low, high))
        matrix = np.asarray(self.world_from_base, dtype=float)
        if matrix.shape != (4, 4):
            raise ValueError(f"speed cap: world_from_base has shape {matrix.shape}, not 4x4")
        object.__setattr__(self, "world_from_base", tuple(tuple(map(float, r)) for r in matrix))


def _vec3(values: Sequence[float], what: str) -> Vec3:
    """Three floats, or a ValueError naming ``what``."""
    if len(values) != 3:
        raise ValueError(f"speed cap: a {what} needs three coordinates, got {len(values)}")
    x, y, z = (float(v) for v in values)
    return x, y, z


@dataclass(frozen=True)
class SegmentTiming:
    """The timing of one straight segment: a time law ``s(t)``, ``s`` from 0 to 1.

    ``s`` are gridpoints (strictly increasing, from 0.0 to 1.0) and ``sd`` the path
    velocities ``ds/dt`` at them (0 at both ends); between two gridpoints the path
    acceleration is constant. ``method`` says how it was found: ``"toppra"``,
    ``"trapezoid"`` (a short segment), ``"trapezoid (<why>)"`` (toppra failed: the
    closed form, conservative under caps), or ``"zero"`` (a segment that does not move,
    ``s = sd = (0.0,)``).
    """

    duration: float
    s: tuple[float, ...]
    sd: tuple[float, ...]
    method: str = "toppra"


@dataclass(frozen=True)
class TimingCheck:
    """The worst sampled ratios of a timed segment against its limits.

    ``velocity_ratio`` is ``max |qd_i| / v_i``, ``acceleration_ratio`` ``max |qdd_i| / a_i``,
    ``cap_ratios`` per cap the fastest point's speed over the cap, where the cap applies
    (0.0 if it applies at no sample), and ``position_excess`` how far (rad) a joint goes
    past its position limits (0.0 when within). ``samples`` counts the samples.
    """

    velocity_ratio: float
    acceleration_ratio: float
    cap_ratios: tuple[float, ...]
    position_excess: float
    samples: int

    @property
    def cap_ratio(self) -> float:
        """The worst of the cap ratios (0.0 without caps)."""
        return max(self.cap_ratios, default=0.0)

    @property
    def worst_ratio(self) -> float:
        """The worst of the velocity, acceleration and cap ratios."""
        return max(self.velocity_ratio, self.acceleration_ratio, self.cap_ratio)

    @property
    def ok(self) -> bool:
        """Whether every ratio is at most ``1 + CHECK_TOLERANCE`` and the positions hold."""
        return self.worst_ratio <= 1.0 + CHECK_TOLERANCE and self.position_excess <= 0.0


@dataclass(frozen=True)
class TimedSegment:
    """A checked timing: ``retimes`` re-timings were needed; ``excess`` is by how much the
    first timing's worst ratio exceeded 1 (0.0 when it was within its limits)."""

    timing: SegmentTiming
    check: TimingCheck
    retimes: int
    excess: float


@dataclass(frozen=True)
class PathTiming:
    """A timed polyline: the waypoints kept (consecutive duplicates dropped), one
    :class:`TimedSegment` per kept segment, the index in the given waypoint list of each
    segment's start (``source``), and the total duration."""

    waypoints: tuple[tuple[float, ...], ...]
    segments: tuple[TimedSegment, ...]
    source: tuple[int, ...]
    duration: float


class _StraightLine(AbstractGeometricPath):
    """The exact straight line ``qa + s dq`` on ``s`` in [0, 1], as a toppra path."""

    def __init__(self, qa: np.ndarray, dq: np.ndarray) -> None:
        self._qa = qa
        self._dq = dq

    def __call__(self, path_positions: float | np.ndarray, order: int = 0) -> np.ndarray:
        s = np.asarray(path_positions, dtype=float)
        if order == 0:
            return self._qa + np.multiply.outer(s, self._dq)
        if order == 1:
            return np.broadcast_to(self._dq, (*s.shape, self._dq.size)).copy()
        if order == 2:
            return np.zeros((*s.shape, self._dq.size))
        raise ValueError(f"path derivative of order {order} is not defined")

    @property
    def dof(self) -> int:
        return int(self._dq.size)

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, 1.0])


class _SquaredSpeedBound(ta.constraint.LinearConstraint):
    """A first-order bound ``sd_i^2 <= xmax[i]`` at each gridpoint (a speed cap).

    toppra's canonical linear form carries it in ``xbound`` alone, as its own joint
    velocity constraint does; the second-order terms are absent.
    """

    def __init__(self, xmax: np.ndarray, dof: int) -> None:
        super().__init__()
        self.dof = dof
        self._xmax = np.asarray(xmax, dtype=float)
        self._format_string = f"    Squared speed bound at {self._xmax.size} gridpoints\n"

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        if len(gridpoints) != self._xmax.size:
            raise ValueError("speed bound: computed for other gridpoints")
        xbound = np.column_stack((np.zeros_like(self._xmax), self._xmax))
        return None, None, None, None, None, None, xbound


def _as_config(q: Sequence[float] | np.ndarray) -> np.ndarray:
    """A configuration as a float array of shape (6,)."""
    out = np.asarray(q, dtype=float).reshape(-1)
    if out.shape != (6,) or not np.all(np.isfinite(out)):
        raise ValueError(f"a configuration needs six finite joint values, got {q!r}")
    return out


def _path_bounds(dq: np.ndarray, limits: JointLimits) -> tuple[float, float]:
    """The largest path velocity and acceleration the joint limits allow on the line.

    ``1 / max_i(|dq_i| / v_i)`` rather than ``min_i(v_i / |dq_i|)``: a joint that barely
    moves (a subnormal ``dq_i``) must not overflow the quotient."""
    m = np.abs(dq)
    sd_max = 1.0 / float(np.max(m / np.asarray(limits.velocity)))
    sdd_max = 1.0 / float(np.max(m / np.asarray(limits.acceleration)))
    return sd_max, sdd_max


def _trapezoid_profile(
    sd_max: float, sdd_max: float
) -> tuple[float, tuple[float, ...], tuple[float, ...]]:
    """The rest-to-rest time law on [0, 1] under path velocity and acceleration bounds.

    Returns the duration, gridpoints and path velocities: a triangle (0, 0.5, 1) when the
    velocity bound is never reached, else a trapezoid with a cruise between ``s1`` and
    ``1 - s1``.
    """
    if sd_max * sd_max / sdd_max >= 1.0:
        peak = math.sqrt(sdd_max)  # reached at s = 0.5: peak^2 = 2 sdd_max 0.5
        return 2.0 * peak / sdd_max, (0.0, 0.5, 1.0), (0.0, peak, 0.0)
    s1 = sd_max * sd_max / (2.0 * sdd_max)
    return 1.0 / sd_max + sd_max / sdd_max, (0.0, s1, 1.0 - s1, 1.0), (0.0, sd_max, sd_max, 0.0)


def trapezoid_time(
    qa: Sequence[float] | np.ndarray, qb: Sequence[float] | np.ndarray, limits: JointLimits
) -> float:
    """The time-optimal rest-to-rest time along the straight line, joints synchronised.

    The path velocity bound is ``min_i v_i / |dq_i|`` and the acceleration bound
    ``min_i a_i / |dq_i|``; the profile is a triangle or a trapezoid.
    """
    a, b = _as_config(qa), _as_config(qb)
    dq = b - a
    if float(np.max(np.abs(dq))) <= ZERO_LENGTH:
        return 0.0
    return _trapezoid_profile(*_path_bounds(dq, limits))[0]


def cap_rates(
    cap: SpeedCap, q: np.ndarray, dq: np.ndarray, step: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Where a cap applies and how fast its fastest point moves per unit ``s``.

    ``q`` has shape (M, 6) and ``dq`` (M, 6) or (6,), the path derivative ``dq/ds``.
    Returns ``inside`` (M,), whether any point is strictly inside the region (all True
    without a region), and ``rate`` (M,), ``max_p |dp/ds|`` from the joint axes (the
    analytic Jacobian: joint ``j`` turns frames ``j+1..6`` about frame ``j``'s z axis).
    With ``step`` (the spacing in ``s`` of the samples) the region grows by how far the
    fastest point moves in one step, so a point that enters it between two samples is
    inside at the sample before.
    """
    frames = fk_frames_batch(q)
    dqs = np.broadcast_to(dq, q.shape)
    world = np.asarray(cap.world_from_base)
    rates, positions = [], []
    for frame, xyz in cap.points:
        p = frames[:, frame, :3, :3] @ np.asarray(xyz) + frames[:, frame, :3, 3]
        axes, origins = frames[:, :frame, :3, 2], frames[:, :frame, :3, 3]
        dp = np.einsum("mjk,mj->mk", np.cross(axes, p[:, None, :] - origins), dqs[:, :frame])
        rates.append(np.linalg.norm(dp, axis=1))
        positions.append(p @ world[:3, :3].T + world[:3, 3])
    rate = np.max(rates, axis=0)
    if cap.region is None:
        return np.ones(q.shape[0], dtype=bool), rate
    margin = step * float(rate.max())
    low, high = np.asarray(cap.region[0]) - margin, np.asarray(cap.region[1]) + margin
    inside = np.zeros(q.shape[0], dtype=bool)
    for pw in positions:
        inside |= np.all((pw > low) & (pw < high), axis=1)
    return inside, rate


def _cap_bound(
    cap: SpeedCap, qa: np.ndarray, dq: np.ndarray, s: np.ndarray, subsamples: int = SUBSAMPLES
) -> tuple[np.ndarray, float]:
    """The bound on ``sd^2`` a cap puts at each gridpoint, and its worst ``|dp/ds|``.

    At gridpoint ``i`` the bound is ``(speed / |dp/ds|(s_i))^2`` wherever the cap applies
    in one of the two intervals next to it, so it also binds one gridpoint beyond its
    region on each side and both ends of every interval that reaches into the region are
    bounded. The region test is sampled ``subsamples`` times per interval, with the region
    grown by one sample's motion, so a point that enters between two gridpoints is seen.
    Between gridpoints ``sd^2`` is linear in ``s`` while ``|dp/ds|`` varies, so the speed
    there may pass the cap by a little: the sampled check measures it. The worst rate is
    over the intervals where the cap applies (0.0 if none): the conservative bound for the
    whole segment.
    """
    n = s.size - 1
    frac = np.arange(subsamples) / subsamples
    fine = np.append((s[:-1, None] + np.diff(s)[:, None] * frac).ravel(), s[-1])
    step = float(np.max(np.diff(fine)))
    inside, rate = cap_rates(cap, qa + np.multiply.outer(fine, dq), dq, step)
    ends = slice(subsamples, None, subsamples)  # each interval's last sample: the next start
    interval_in = inside[:-1].reshape(n, subsamples).any(axis=1) | inside[ends]
    interval_rate = np.maximum(rate[:-1].reshape(n, subsamples).max(axis=1), rate[ends])
    padded = np.concatenate(([False], interval_in, [False]))
    applies = padded[:-1] | padded[1:]  # gridpoint i: intervals i-1 and i
    at_grid = rate[::subsamples]
    with np.errstate(divide="ignore"):
        xmax = np.where(applies & (at_grid > 0.0), (cap.speed / at_grid) ** 2, _UNBOUNDED)
    worst = float(np.max(interval_rate[interval_in], initial=0.0))
    return np.minimum(xmax, _UNBOUNDED), worst


def run_toppra(
    qa: np.ndarray, dq: np.ndarray, limits: JointLimits, xmaxes: list[np.ndarray], s: np.ndarray
) -> tuple[np.ndarray | None, str]:
    """toppra's path velocities at the gridpoints ``s``, or None and why it failed."""
    path = _StraightLine(qa, dq)
    constraints = [
        ta.constraint.JointVelocityConstraint(np.asarray(limits.velocity, dtype=float)),
        ta.constraint.JointAccelerationConstraint(np.asarray(limits.acceleration, dtype=float)),
        *(_SquaredSpeedBound(x, path.dof) for x in xmaxes),
    ]
    instance = ta_algorithm.TOPPRA(
        constraints,
        path,
        gridpoints=s,
        solver_wrapper="seidel",
        parametrizer="ParametrizeConstAccel",
    )
    try:
        instance.compute_parameterization(0.0, 0.0)
    except (ValueError, ArithmeticError) as exc:
        return None, f"toppra raised {type(exc).__name__}: {exc}"
    data = instance.problem_data
    if data.return_code != ta_algorithm.ParameterizationReturnCode.Ok or data.sd_vec is None:
        return None, f"toppra failed: {data.return_code.value}"
    sd = np.asarray(data.sd_vec, dtype=float)
    if not np.all(np.isfinite(sd)) or np.any(sd[1:-1] <= 0.0):
        return None, "toppra returned path velocities that are not positive and finite"
    sd[0] = sd[-1] = 0.0
    return sd, ""


def time_segment(
    qa: Sequence[float] | np.ndarray,
    qb: Sequence[float] | np.ndarray,
    limits: JointLimits,
    caps: Sequence[SpeedCap] = (),
    gridpoints: int = GRIDPOINTS,
) -> SegmentTiming:
    """The time-optimal rest-to-rest timing of the straight segment from ``qa`` to ``qb``.

    toppra with the joint velocity and acceleration limits and one squared-speed bound
    per cap, on ``gridpoints`` uniform gridpoints. A segment that does not move takes 0 s;
    one shorter than :data:`SHORT_SEGMENT`, or one toppra cannot time, gets the closed-form
    trapezoid with the path velocity also bounded by each cap that applies anywhere on it,
    over its worst ``|dp/ds|`` (exact without caps, conservative with them).

    Raises
    ------
    TimingError
        toppra's duration falls outside what the closed forms allow (faster than the
        uncapped trapezoid, or slower than the conservative capped one).
    """
    a, b = _as_config(qa), _as_config(qb)
    dq = b - a
    length = float(np.max(np.abs(dq)))
    if length <= ZERO_LENGTH:
        return SegmentTiming(0.0, (0.0,), (0.0,), "zero")
    if gridpoints < 2:
        raise ValueError(f"time_segment needs at least 2 gridpoints, got {gridpoints}")
    s = np.linspace(0.0, 1.0, gridpoints)
    sd_max, sdd_max = _path_bounds(dq, limits)
    lower = _trapezoid_profile(sd_max, sdd_max)[0]
    xmaxes = []
    for cap in caps:
        xmax, worst = _cap_bound(cap, a, dq, s)
        xmaxes.append(xmax)
        if worst > 0.0:
            sd_max = min(sd_max, cap.speed / worst)
    _, s_trap, sd_trap = _trapezoid_profile(sd_max, sdd_max)
    fallback = _timing(np.asarray(s_trap), np.asarray(sd_trap), "trapezoid")
    if length < SHORT_SEGMENT:
        return fallback
    sd, why = run_toppra(a, dq, limits, xmaxes, s)
    if sd is None:
        return replace(fallback, method=f"trapezoid ({why})")
    timing = _timing(s, sd, "toppra")
    # The trapezoid sampled at the gridpoints is feasible for toppra's discrete problem.
    x = np.minimum(sd_max**2, 2.0 * sdd_max * np.minimum(s, 1.0 - s))
    upper = float(_gridpoint_times(s, np.sqrt(x))[-1])
    if not lower * (1.0 - 1e-6) <= timing.duration <= upper * 1.01:
        raise TimingError(
            f"toppra timed a segment of {length:.3g} rad in {timing.duration:.6g} s, outside the "
            f"closed-form bounds [{lower:.6g}, {upper:.6g}] s"
        )
    return timing


def _gridpoint_times(s: np.ndarray, sd: np.ndarray) -> np.ndarray:
    """When the time law reaches each gridpoint (constant path acceleration between)."""
    if s.size == 1:
        return np.zeros(1)
    pace = sd[:-1] + sd[1:]
    if np.any(pace <= 0.0):
        raise TimingError("a timing has an interval where the path velocity is 0 at both ends")
    return np.concatenate(([0.0], np.cumsum(2.0 * np.diff(s) / pace)))


def _timing(s: np.ndarray, sd: np.ndarray, method: str) -> SegmentTiming:
    """A :class:`SegmentTiming` whose duration is the time law's own (as in ``sample``)."""
    duration = float(_gridpoint_times(s, sd)[-1])
    return SegmentTiming(duration, tuple(map(float, s)), tuple(map(float, sd)), method)


def _evaluate(
    qa: np.ndarray, qb: np.ndarray, timing: SegmentTiming, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Path position, path velocity and q, qd, qdd at times ``t`` (exact for the timing)."""
    s, sd = np.asarray(timing.s), np.asarray(timing.sd)
    dq = qb - qa
    if s.size == 1:
        zeros = np.zeros((t.size, 6))
        return np.zeros(t.size), np.zeros(t.size), np.tile(qa, (t.size, 1)), zeros, zeros
    ts = _gridpoint_times(s, sd)
    u = (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * np.diff(s))
    i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, s.size - 2)
    tau = t - ts[i]
    sp = s[i] + sd[i] * tau + 0.5 * u[i] * tau * tau
    sdot = sd[i] + u[i] * tau
    end = t >= ts[-1]
    sp[end], sdot[end] = s[-1], sd[-1]
    sp, sdot = np.clip(sp, 0.0, 1.0), np.maximum(sdot, 0.0)
    q = qa + np.multiply.outer(sp, dq)
    q[sp >= 1.0] = qb
    return sp, sdot, q, np.multiply.outer(sdot, dq), np.multiply.outer(u[i], dq)


def _sample_times(duration: float, dt: float) -> np.ndarray:
    """Times from 0 to ``duration`` at most ``dt`` apart, strictly increasing."""
    if not dt > 0.0:
        raise ValueError(f"the sampling step must be positive, got {dt}")
    if duration <= 0.0:
        return np.zeros(1)
    return np.linspace(0.0, duration, math.ceil(duration / dt - 1e-9) + 1)


def sample(
    qa: Sequence[float] | np.ndarray,
    qb: Sequence[float] | np.ndarray,
    timing: SegmentTiming,
    dt: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The trajectory at times at most ``dt`` apart: ``t`` (M,), ``q``, ``qd``, ``qdd`` (M, 6).

    ``t`` is strictly increasing from 0 to ``timing.duration`` (one sample for a segment
    that does not move); the values are exact for the timing's representation.
    """
    a, b = _as_config(qa), _as_config(qb)
    t = _sample_times(timing.duration, dt)
    _, _, q, qd, qdd = _evaluate(a, b, timing, t)
    return t, q, qd, qdd


def check_segment(
    qa: Sequence[float] | np.ndarray,
    qb: Sequence[float] | np.ndarray,
    timing: SegmentTiming,
    limits: JointLimits,
    caps: Sequence[SpeedCap] = (),
    dt: float = 1e-3,
) -> TimingCheck:
    """Sample a timed segment (every ``dt`` and at every gridpoint) and measure it.

    A cap counts at the samples where one of its points is strictly inside its region
    (everywhere without a region), without the one-gridpoint widening used for timing.
    """
    a, b = _as_config(qa), _as_config(qb)
    s = np.asarray(timing.s)
    grid_times = _gridpoint_times(s, np.asarray(timing.sd))
    t = np.unique(np.concatenate((_sample_times(timing.duration, dt), grid_times)))
    t = t[t <= timing.duration]
    _, sdot, q, qd, qdd = _evaluate(a, b, timing, t)
    velocity = float(np.max(np.abs(qd) / np.asarray(limits.velocity)))
    acceleration = float(np.max(np.abs(qdd) / np.asarray(limits.acceleration)))
    cap_ratios = []
    for cap in caps:
        inside, rate = cap_rates(cap, q, b - a)
        speeds = rate[inside] * sdot[inside]
        cap_ratios.append(float(speeds.max()) / cap.speed if speeds.size else 0.0)
    below = np.max(np.asarray(limits.lower) - q)
    above = np.max(q - np.asarray(limits.upper))
    excess = max(0.0, float(below), float(above))
    return TimingCheck(velocity, acceleration, tuple(cap_ratios), excess, int(t.size))


def scaled_limits(limits: JointLimits, velocity: float, acceleration: float) -> JointLimits:
    """The limits with velocities and accelerations scaled by the given factors."""
    return replace(
        limits,
        velocity=tuple(v * velocity for v in limits.velocity),
        acceleration=tuple(v * acceleration for v in limits.acceleration),
    )


def timed_segment(
    qa: Sequence[float] | np.ndarray,
    qb: Sequence[float] | np.ndarray,
    limits: JointLimits,
    caps: Sequence[SpeedCap] = (),
    gridpoints: int = GRIDPOINTS,
    dt: float = 1e-3,
    max_retimes: int = MAX_RETIMES,
) -> TimedSegment:
    """Time a segment, check it, and re-time until the sampled check passes.

    Each re-timing scales the offending limit (the joint velocities, the accelerations,
    or one cap's speed) down by its sampled ratio, against the original limits.

    Raises
    ------
    TimingError
        The segment leaves the joint position limits (no timing can fix that), or it
        still fails its check after ``max_retimes`` re-timings.
    """
    a, b = _as_config(qa), _as_config(qb)
    caps = tuple(caps)
    velocity = acceleration = 1.0
    cap_scale = [1.0] * len(caps)
    first: TimingCheck | None = None
    for retimes in range(max_retimes + 1):
        scaled_caps = tuple(
            replace(c, speed=c.speed * k) for c, k in zip(caps, cap_scale, strict=True)
        )
        timing = time_segment(
            a, b, scaled_limits(limits, velocity, acceleration), scaled_caps, gridpoints
        )
        check = check_segment(a, b, timing, limits, caps, dt)
        first = first or check
        if check.position_excess > 0.0:
            raise TimingError(
                f"the segment leaves the joint position limits by {check.position_excess:.3g} rad"
            )
        if check.ok:
            return TimedSegment(timing, check, retimes, max(0.0, first.worst_ratio - 1.0))
        if check.velocity_ratio > 1.0 + CHECK_TOLERANCE:
            velocity /= check.velocity_ratio
        if check.acceleration_ratio > 1.0 + CHECK_TOLERANCE:
            acceleration /= check.acceleration_ratio
        for k, ratio in enumerate(check.cap_ratios):
            if ratio > 1.0 + CHECK_TOLERANCE:
                cap_scale[k] /= ratio
    raise TimingError(
        f"the segment still exceeds its limits after {max_retimes} re-timings "
        f"(worst ratio {check.worst_ratio:.4f})"
    )


def time_path(
    waypoints: Sequence[Sequence[float]] | np.ndarray,
    limits: JointLimits,
    caps_per_segment: Sequence[Sequence[SpeedCap]] | None = None,
    gridpoints: int = GRIDPOINTS,
    dt: float = 1e-3,
) -> PathTiming:
    """Time a joint-space polyline, stopping at every waypoint.

    Consecutive waypoints within :data:`ZERO_LENGTH` of each other are merged first (the
    first is kept). ``caps_per_segment`` has one entry per segment of the given list
    (``len(waypoints) - 1``); a merged segment's caps go with it.
    """
    points = [_as_config(w) for w in waypoints]
    if not points:
        raise ValueError("time_path needs at least one waypoint")
    n = len(points) - 1
    caps_list = [()] * n if caps_per_segment is None else [tuple(c) for c in caps_per_segment]
    if len(caps_list) != n:
        raise ValueError(f"caps_per_segment has {len(caps_list)} entries for {n} segments")
    kept, segments, source = [points[0]], [], []
    for i in range(n):
        if float(np.max(np.abs(points[i + 1] - kept[-1]))) <= ZERO_LENGTH:
            continue
        segments.append(
            timed_segment(kept[-1], points[i + 1], limits, caps_list[i], gridpoints, dt)
        )
        source.append(i)
        kept.append(points[i + 1])
    return PathTiming(
        tuple(tuple(float(v) for v in p) for p in kept),
        tuple(segments),
        tuple(source),
        float(sum(seg.timing.duration for seg in segments)),
    )
