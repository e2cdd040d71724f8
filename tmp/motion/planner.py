"""Joint-space paths between two configurations: the straight line, else RRT-Connect.

Nothing here knows pybullet: the caller passes ``edge_free(qa, qb) -> bool``, which
says whether the straight joint segment from ``qa`` to ``qb`` is collision-free (the
caller certifies it, usually by stepping the segment and checking each configuration;
:func:`dense_edge_checker` builds one from a configuration check). A configuration is
checked as ``edge_free(q, q)``. The checker is the expensive call (a
pybullet clearance walk), so the planners count its calls and never ask the same
question twice.

:func:`plan_path` (in-house, numpy only):

1. the straight line: one call, a path of two waypoints when it is free;
2. otherwise RRT-Connect (Kuffner & LaValle 2000): a tree from the start and one from
   the goal; each iteration samples a configuration in the sampling box, *extends* one
   tree a step of at most ``max_step`` (Euclidean, rad) towards it, then *connects* the
   other tree to the new node (repeated extends until it arrives or is blocked), and
   the trees swap roles. The budget is ``max_iterations`` iterations (and optionally
   ``max_edge_checks`` calls), never a wall clock;
3. shortcutting, with the same generator: the greedy pass (join each waypoint to the
   furthest later one it reaches), then at most ``shortcut_attempts`` random *partial*
   shortcuts (two random points along the path joined directly; stop after
   ``shortcut_patience`` failures in a row), then the greedy pass again. With
   ``partial_shortcuts=False`` the random attempts join waypoints only.

Every random number comes from one ``numpy.random.default_rng(seed)``, and the budget
counts iterations, so the same inputs and seed give the same path, bit for bit. **Every
edge of a returned path is a segment that ``edge_free`` returned True for, in the
direction the path travels**: tree edges are checked start-to-goal, and a partial
shortcut's leftover pieces of the edges it cuts are checked as new edges. Shortcutting
never lengthens the path (an attempt is kept only if it is shorter).

Measured on the benchmark's synthetic clutter problems (``benchmarks/bench_planner.py``,
median of 100 runs): the greedy pass alone shortens the raw RRT-Connect path by ~30 %
for ~15 checks; the random partial shortcuts take off another ~4 % for ~30 more.

:func:`plan_path_ompl` takes the same arguments and runs OMPL's RRTConnect and
PathSimplifier (``reduceVertices``, ``partialShortcutPath``) through the same checker;
OMPL is imported inside it, so this module works without OMPL.

**The sampling box.** Both planners sample in a box, not in the whole joint range: the
UR5e's limits are ±2π on every joint, and a detour around an obstacle rarely needs a
joint to leave the range between the start's and the goal's values by more than a
radian. By default the box is the smallest one holding the start and the goal, widened
by ``margin`` (``DEFAULT_MARGIN`` = 1.0 rad) on every side and clipped to the limits;
``margin=math.inf`` samples the whole range, and ``box=(low, high)`` gives it
explicitly (clipped to the limits; it must hold the start and the goal). A box too
narrow for the only detour makes the search fail (the reason says which box); the
caller can then retry with a wider margin.

Failure is a :class:`PlanResult` with ``ok=False`` and a reason (``start in
collision``, ``no path in 2000 iterations (2 trees of 812 and 640 nodes, the sampling box
[...])``), never an exception; an exception from ``edge_free`` propagates; malformed arguments (wrong lengths, a non-positive step) raise ``ValueError``.

Examples
--------
>>> free = lambda a, b: True
>>> r = plan_path((0.0,) * 6, (1.0,) * 6, free, (-6.0,) * 6, (6.0,) * 6, seed=0,
...               max_iterations=100)
>>> r.ok, len(r.path), r.edge_checks
(True, 2, 1)
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import Any

import numpy as np

Config = tuple[float, ...]
EdgeFree = Callable[[Config, Config], bool]
Box = tuple[Sequence[float], Sequence[float]]

DEFAULT_MARGIN = 1.0  # rad added on every side of the start-goal box
DEFAULT_STEP = 0.3  # rad, the longest tree edge (Euclidean in joint space)
DEFAULT_SHORTCUTS = 50  # random shortcut attempts after a search succeeds, at most
DEFAULT_PATIENCE = 10  # ... stopping after this many failed attempts in a row

_TRAPPED, _ADVANCED, _REACHED = 0, 1, 2


@dataclass(frozen=True)
class PlanResult:
    """A joint path (waypoints, start and goal included) or why there is none.

    ``iterations`` counts RRT-Connect iterations (0 when the straight line was free);
    ``edge_checks`` counts calls to the caller's ``edge_free`` (repeated questions are
    answered from memory and not counted).
    """

    ok: bool
    path: tuple[Config, ...]
    iterations: int
    edge_checks: int
    reason: str = ""

    def __bool__(self) -> bool:
        return self.ok

    @property
    def length(self) -> float:
        """The path's length in joint space (sum of Euclidean edge lengths, rad)."""
        return path_length(self.path)


def path_length(path: Sequence[Sequence[float]]) -> float:
    """The sum of the Euclidean lengths of a path's edges (rad)."""
    if len(path) < 2:
        return 0.0
    a = np.asarray(path, dtype=float)
    return float(np.sum(np.linalg.norm(np.diff(a, axis=0), axis=1)))


def sampling_box(
    start: Sequence[float],
    goal: Sequence[float],
    lower: Sequence[float],
    upper: Sequence[float],
    margin: float = DEFAULT_MARGIN,
) -> tuple[np.ndarray, np.ndarray]:
    """The box around ``start`` and ``goal`` widened by ``margin``, clipped to the limits."""
    s, g = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    lo = np.maximum(np.minimum(s, g) - margin, np.asarray(lower, dtype=float))
    hi = np.minimum(np.maximum(s, g) + margin, np.asarray(upper, dtype=float))
    return lo, hi


def dense_edge_checker(config_free: Callable[[Config], bool], resolution: float = 0.01) -> EdgeFree:
    """``edge_free`` from a configuration check: the segment stepped at ``resolution``.

    The segment is cut into ``n = ceil(max joint change / resolution)`` equal steps and
    its ``n + 1`` configurations are checked in bisection order (the two ends, the
    middle, the quarters, ...), so a blocked segment is usually found blocked after a few
    checks. ``config_free(q)`` gets a tuple of floats.
    """
    if resolution <= 0:
        raise ValueError(f"the resolution must be positive, not {resolution}")

    def edge_free(qa: Config, qb: Config) -> bool:
        a, b = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
        n = max(1, math.ceil(float(np.max(np.abs(b - a))) / resolution))
        for k in bisection_order(n):
            t = k / n  # a * (1 - t) + b * t is exactly a at 0 and exactly b at 1
            if not config_free(tuple(float(v) for v in a * (1.0 - t) + b * t)):
                return False
        return True

    return edge_free


def bisection_order(n: int) -> Iterator[int]:
    """0..n, the ends first, then the midpoints of ever finer halvings."""
    yield 0
    if n == 0:
        return
    yield n
    seen = {0, n}
    step = n
    while step > 1:
        half = step / 2
        k = half
        while k < n:
            i = round(k)
            if i not in seen:
                seen.add(i)
                yield i
            k += step
        step = half
    for i in range(n + 1):  # anything rounding skipped
        if i not in seen:
            yield i


# -- the shared parts -----------------------------------------------------------------


class _BudgetExhausted(Exception):
    """Internal: the edge-check budget ran out."""


class _Checker:
    """The caller's ``edge_free`` with a memory and a call counter (and budget)."""

    def __init__(self, edge_free: EdgeFree, max_calls: int | None) -> None:
        self.edge_free = edge_free
        self.max_calls = max_calls
        self.calls = 0
        self.memo: dict[tuple[Config, Config], bool] = {}

    def __call__(self, a: Config, b: Config) -> bool:
        key = (a, b)
        known = self.memo.get(key)
        if known is not None:
            return known
        if self.max_calls is not None and self.calls >= self.max_calls:
            raise _BudgetExhausted
        self.calls += 1
        free = bool(self.edge_free(a, b))
        self.memo[key] = free
        return free


def _config(q: Sequence[float] | np.ndarray) -> Config:
    return tuple(float(v) for v in q)


@dataclass(frozen=True)
class _Problem:
    start: Config
    goal: Config
    low: np.ndarray
    high: np.ndarray


def _prepare(
    start: Sequence[float],
    goal: Sequence[float],
    lower: Sequence[float],
    upper: Sequence[float],
    box: Box | None,
    margin: float,
    max_step: float,
    max_iterations: int,
    seed: int,
) -> tuple[_Problem | None, str]:
    """Validate the arguments; the problem, or the reason it cannot be planned."""
    s, g = _config(start), _config(goal)
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    n = len(s)
    if n == 0 or len(g) != n or lo.shape != (n,) or hi.shape != (n,):
        raise ValueError(
            f"start, goal, lower and upper must have the same length: "
            f"{len(s)}, {len(g)}, {lo.size}, {hi.size}"
        )
    if not (max_step > 0 and math.isfinite(max_step)):
        raise ValueError(f"max_step must be positive and finite, not {max_step}")
    if max_iterations < 0:
        raise ValueError(f"max_iterations must be >= 0, not {max_iterations}")
    if seed < 0:
        raise ValueError(f"the seed must be >= 0, not {seed}")
    if not all(math.isfinite(v) for v in (*s, *g)):
        raise ValueError("start and goal must be finite")
    if np.any(lo > hi):
        raise ValueError("lower must not exceed upper")
    for label, q in (("start", s), ("goal", g)):
        for j, v in enumerate(q):
            if not lo[j] <= v <= hi[j]:
                return None, (
                    f"{label} outside the joint limits (joint {j + 1}: {v:.4f} not in "
                    f"[{lo[j]:.4f}, {hi[j]:.4f}])"
                )
    if box is None:
        b_lo, b_hi = sampling_box(s, g, lo, hi, margin)
    else:
        b_lo = np.maximum(np.asarray(box[0], dtype=float), lo)
        b_hi = np.minimum(np.asarray(box[1], dtype=float), hi)
        if b_lo.shape != (n,) or b_hi.shape != (n,):
            raise ValueError(f"the box must have {n} values on each side")
        sg = np.array([s, g])
        if np.any(sg < b_lo) or np.any(sg > b_hi):
            raise ValueError("the sampling box must hold the start and the goal")
    return _Problem(s, g, b_lo, b_hi), ""


def _straight_or_ends(p: _Problem, check: _Checker) -> PlanResult | None:
    """The straight line when free; a failure when the start or the goal collides."""
    if check(p.start, p.goal):
        return PlanResult(True, (p.start, p.goal), 0, check.calls)
    if not check(p.start, p.start):
        return PlanResult(False, (), 0, check.calls, "start in collision")
    if not check(p.goal, p.goal):
        return PlanResult(False, (), 0, check.calls, "goal in collision")
    return None


def _box_text(p: _Problem) -> str:
    full = "the sampling box [" + ", ".join(
        f"{a:.2f}..{b:.2f}" for a, b in zip(p.low, p.high, strict=True)
    )
    return full + "]"


def _shortcut(
    path: list[Config],
    check: _Checker,
    rng: np.random.Generator,
    attempts: int,
    patience: int | None,
    partial: bool,
    greedy: bool,
) -> list[Config]:
    """Shorten a certified path; every new edge goes through ``check``.

    With ``partial``: the greedy pass, then random *partial* attempts, then the greedy
    pass again. Without: random *vertex* attempts, then the greedy pass. The random
    attempts stop after ``attempts`` or after ``patience`` failures in a row.

    - The greedy pass joins each waypoint to the furthest later one it reaches.
    - A vertex attempt picks two non-adjacent waypoints and joins them.
    - A partial attempt picks two points at random distances along the path, each
      snapped to a waypoint within ``_SNAP`` rad, and joins them; what is left of the
      edges they lie on are new edges too, and are checked (the joining edge first), so
      a certified path stays certified. It is kept only if it shortens the path.
    """
    path = list(path)
    if partial and greedy:
        path = _greedy(path, check)
    failures = 0
    for _ in range(attempts):
        if len(path) < 3 or (patience is not None and failures >= patience):
            break
        candidate = _partial_candidate(path, rng) if partial else _vertex_candidate(path, rng)
        failures += 1
        if candidate is None:
            continue
        new, edges = candidate
        try:
            if path_length(new) < path_length(path) and all(check(a, b) for a, b in edges):
                path = new
                failures = 0
        except _BudgetExhausted:  # out of checks: the path so far is certified
            return path
    return _greedy(path, check) if greedy else path


def _greedy(path: list[Config], check: _Checker) -> list[Config]:
    """Each waypoint joined to the furthest later waypoint it reaches (from the start).

    Out of edge checks, the path comes back as it was.
    """
    if len(path) < 3:
        return path
    out = [path[0]]
    i, last = 0, len(path) - 1
    try:
        while i < last:
            j = last
            while j > i + 1 and not check(path[i], path[j]):
                j -= 1
            out.append(path[j])
            i = j
    except _BudgetExhausted:
        return path
    return out


_SNAP = 0.01  # rad: a partial shortcut's end this close to a waypoint is the waypoint


def _vertex_candidate(
    path: list[Config], rng: np.random.Generator
) -> tuple[list[Config], list[tuple[Config, Config]]]:
    n = len(path)
    i = int(rng.integers(0, n - 2))
    j = int(rng.integers(i + 2, n))
    return path[: i + 1] + path[j:], [(path[i], path[j])]


def _partial_candidate(
    path: list[Config], rng: np.random.Generator
) -> tuple[list[Config], list[tuple[Config, Config]]] | None:
    a = np.asarray(path, dtype=float)
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(a, axis=0), axis=1))])
    u = np.sort(rng.uniform(0.0, cum[-1], 2))

    def point(d: float) -> tuple[int, int, Config]:
        """(last waypoint at or before, first waypoint at or after, the point)."""
        k = int(np.clip(np.searchsorted(cum, d, side="right") - 1, 0, len(path) - 2))
        if d - cum[k] <= _SNAP:
            return k, k, path[k]
        if cum[k + 1] - d <= _SNAP:
            return k + 1, k + 1, path[k + 1]
        t = (d - cum[k]) / (cum[k + 1] - cum[k])
        return k, k + 1, _config(a[k] + (a[k + 1] - a[k]) * t)

    before0, _, p0 = point(float(u[0]))
    _, after1, p1 = point(float(u[1]))
    if after1 - before0 < 2:  # no waypoint strictly between them: nothing to cut
        return None
    new = [*path[: before0 + 1], p0, p1, *path[after1:]]
    new = [q for k, q in enumerate(new) if k == 0 or q != new[k - 1]]
    edges = [(p0, p1)]
    if p0 != path[before0]:
        edges.append((path[before0], p0))
    if p1 != path[after1]:
        edges.append((p1, path[after1]))
    return new, edges


# -- the in-house RRT-Connect ----------------------------------------------------------


class _Tree:
    """Nodes in a growing array, each with its parent's index (the root's is -1)."""

    def __init__(self, root: Config, forward: bool) -> None:
        self.nodes = np.empty((64, len(root)))
        self.nodes[0] = root
        self.parent = [-1]
        self.size = 1
        self.forward = forward  # the start tree: edges are checked parent -> child

    def nearest(self, q: np.ndarray) -> int:
        d = np.einsum("ij,ij->i", self.nodes[: self.size] - q, self.nodes[: self.size] - q)
        return int(np.argmin(d))

    def add(self, q: np.ndarray, parent: int) -> int:
        if self.size == len(self.nodes):
            self.nodes = np.concatenate([self.nodes, np.empty_like(self.nodes)])
        self.nodes[self.size] = q
        self.parent.append(parent)
        self.size += 1
        return self.size - 1

    def branch(self, i: int) -> list[Config]:
        """The configurations from node ``i`` up to the root."""
        out = []
        while i >= 0:
            out.append(_config(self.nodes[i]))
            i = self.parent[i]
        return out


def _extend(tree: _Tree, target: np.ndarray, step: float, check: _Checker) -> tuple[int, int]:
    """One step of at most ``step`` from the nearest node towards ``target``."""
    i = tree.nearest(target)
    near = tree.nodes[i]
    delta = target - near
    d = float(np.sqrt(delta @ delta))
    if d == 0.0:
        return _REACHED, i
    if d <= step:
        new, status = target, _REACHED
    else:
        new, status = near + delta * (step / d), _ADVANCED
    a, b = _config(near), _config(new)
    if not (check(a, b) if tree.forward else check(b, a)):
        return _TRAPPED, -1
    return status, tree.add(new, i)


def plan_path(
    start: Sequence[float],
    goal: Sequence[float],
    edge_free: EdgeFree,
    lower: Sequence[float],
    upper: Sequence[float],
    seed: int,
    max_iterations: int,
    *,
    max_step: float = DEFAULT_STEP,
    box: Box | None = None,
    margin: float = DEFAULT_MARGIN,
    shortcut_attempts: int = DEFAULT_SHORTCUTS,
    shortcut_patience: int | None = DEFAULT_PATIENCE,
    partial_shortcuts: bool = True,
    greedy: bool = True,
    max_edge_checks: int | None = None,
) -> PlanResult:
    """A collision-free joint path from ``start`` to ``goal`` (see the module docstring).

    Parameters
    ----------
    start, goal
        Configurations (rad), inside ``[lower, upper]``.
    edge_free
        ``edge_free(qa, qb)``: whether the straight segment is free (tuples of floats).
    lower, upper
        Joint limits (rad).
    seed
        Seeds the ``numpy`` generator for sampling and shortcutting.
    max_iterations
        RRT-Connect iterations before giving up.
    max_step
        The longest tree edge (Euclidean, rad).
    box, margin
        The sampling box (default: start-goal box widened by ``margin``).
    shortcut_attempts, shortcut_patience, partial_shortcuts, greedy
        At most ``shortcut_attempts`` random shortcut attempts, stopping after
        ``shortcut_patience`` failures in a row (``None``: never); whether they may
        join points inside edges (else only waypoints); whether to run the greedy pass.
    max_edge_checks
        Optionally, at most this many ``edge_free`` calls: the search fails when they
        run out; shortcutting stops and returns the (certified) path it has.
    """
    problem, why = _prepare(start, goal, lower, upper, box, margin, max_step, max_iterations, seed)
    if problem is None:
        return PlanResult(False, (), 0, 0, why)
    check = _Checker(edge_free, max_edge_checks)
    rng = np.random.default_rng(seed)
    trees = (_Tree(problem.start, forward=True), _Tree(problem.goal, forward=False))
    iterations = 0
    try:
        done = _straight_or_ends(problem, check)
        if done is not None:
            return done
        a, b = trees
        found: tuple[int, int] | None = None
        while iterations < max_iterations:
            iterations += 1
            q = rng.uniform(problem.low, problem.high)
            status, i = _extend(a, q, max_step, check)
            if status != _TRAPPED:
                q_new = a.nodes[i].copy()
                status = _ADVANCED
                j = -1
                while status == _ADVANCED:
                    status, j = _extend(b, q_new, max_step, check)
                if status == _REACHED:
                    found = (i, j) if a.forward else (j, i)
                    break
            a, b = b, a
        if found is None:
            return PlanResult(
                False,
                (),
                iterations,
                check.calls,
                f"no path in {iterations} iterations (2 trees of {trees[0].size} and "
                f"{trees[1].size} nodes, {_box_text(problem)})",
            )
        head = trees[0].branch(found[0])[::-1]  # start ... meeting node
        tail = trees[1].branch(found[1])  # meeting node ... goal
        raw = head + tail[1:] if head[-1] == tail[0] else head + tail
        path = _shortcut(
            raw, check, rng, shortcut_attempts, shortcut_patience, partial_shortcuts, greedy
        )
    except _BudgetExhausted:
        return PlanResult(
            False,
            (),
            iterations,
            check.calls,
            f"edge-check budget of {max_edge_checks} exhausted after {iterations} iterations "
            f"(2 trees of {trees[0].size} and {trees[1].size} nodes)",
        )
    return PlanResult(True, tuple(path), iterations, check.calls)


# -- OMPL -------------------------------------------------------------------------------


def ompl_available() -> bool:
    """Whether OMPL's Python bindings import."""
    try:
        import ompl.base  # noqa: F401
        import ompl.geometric  # noqa: F401
        import ompl.util  # noqa: F401
    except ImportError:
        return False
    return True


@contextlib.contextmanager
def _ompl_log_level(ou: Any, level: Any) -> Iterator[None]:
    """OMPL's global log level set to ``level`` inside, restored afterwards."""
    before = ou.getLogLevel()
    ou.setLogLevel(level)
    try:
        yield
    finally:
        ou.setLogLevel(before)


def plan_path_ompl(
    start: Sequence[float],
    goal: Sequence[float],
    edge_free: EdgeFree,
    lower: Sequence[float],
    upper: Sequence[float],
    seed: int,
    max_iterations: int,
    *,
    max_step: float = DEFAULT_STEP,
    box: Box | None = None,
    margin: float = DEFAULT_MARGIN,
    shortcut_attempts: int = DEFAULT_SHORTCUTS,
    shortcut_patience: int | None = DEFAULT_PATIENCE,
    partial_shortcuts: bool = True,
    greedy: bool = True,
    max_edge_checks: int | None = None,
) -> PlanResult:
    """:func:`plan_path` with OMPL's RRTConnect and PathSimplifier.

    The same arguments and the same first steps (the straight line; the start and goal
    checks). Then OMPL: a ``RealVectorStateSpace`` bounded by the sampling box, the
    checker as the state validity checker (``edge_free(q, q)``) and as a
    ``MotionValidator`` (``edge_free(qa, qb)``), ``RRTConnect`` with range ``max_step``,
    stopped by a ``PlannerTerminationCondition`` that counts its own evaluations (one per
    RRTConnect iteration) up to ``max_iterations`` or the edge-check budget, never a
    clock. The solution is simplified by ``PathSimplifier.reduceVertices`` and, with
    ``partial_shortcuts``, ``partialShortcutPath`` (each at most ``shortcut_attempts``
    steps, stopping after ``shortcut_patience`` empty ones); the latter puts new
    waypoints inside certified edges, so every edge of its result is checked once more
    (in the path's direction), and if one is not free the path from before it is kept.
    Then the same greedy pass as :func:`plan_path`. ``iterations`` counts the
    termination condition's evaluations (RRTConnect evaluates it once per iteration).

    Reproducible: ``ompl.util.RNG.setSeed`` (a function of ``seed``) is called before
    any OMPL object is made, and every object that draws random numbers (the state
    sampler, the nearest-neighbour structure, the simplifier) is made afresh in this
    call and takes its seed from that sequence. OMPL's seed is process-global: do not
    plan with OMPL from two threads at once. OMPL's log level is raised to warnings
    during the call and restored afterwards. Every OMPL object lives inside the call,
    so none is alive at exit (nanobind reports objects still alive at exit as leaks).
    """
    from ompl import util as ou

    problem, why = _prepare(start, goal, lower, upper, box, margin, max_step, max_iterations, seed)
    if problem is None:
        return PlanResult(False, (), 0, 0, why)
    check = _Checker(edge_free, max_edge_checks)
    try:
        done = _straight_or_ends(problem, check)
    except _BudgetExhausted:
        return PlanResult(
            False, (), 0, check.calls, f"edge-check budget of {max_edge_checks} exhausted"
        )
    if done is not None:
        return done
    # OMPL logs an error when the seed is set again in one process; it still applies
    # to every generator made afterwards, which is all of ours.
    with _ompl_log_level(ou, ou.LOG_NONE):
        ou.RNG.setSeed(int(seed) % 0xFFFFFFFE + 1)  # OMPL refuses 0
    with _ompl_log_level(ou, ou.LOG_WARN):
        return _solve_ompl(
            problem,
            check,
            max_iterations,
            max_step,
            shortcut_attempts=shortcut_attempts,
            shortcut_patience=shortcut_patience,
            greedy=greedy,
            partial=partial_shortcuts,
            max_edge_checks=max_edge_checks,
        )


def _solve_ompl(
    problem: _Problem,
    check: _Checker,
    max_iterations: int,
    max_step: float,
    *,
    shortcut_attempts: int,
    shortcut_patience: int | None,
    greedy: bool,
    partial: bool,
    max_edge_checks: int | None,
) -> PlanResult:
    """Build the OMPL objects, plan, simplify; every object is local to this call."""
    from ompl import base as ob
    from ompl import geometric as og

    dim = len(problem.start)
    budget_hit = [False]

    def guarded(a: Config, b: Config) -> bool:
        if budget_hit[0]:
            return False
        try:
            return check(a, b)
        except _BudgetExhausted:
            budget_hit[0] = True  # "blocked" from now on; the termination condition stops
            return False

    si, pdef, planner = _ompl_planner(problem, guarded, max_step)
    evaluations = [0]

    def stop() -> bool:
        if budget_hit[0] or evaluations[0] >= max_iterations:
            return True
        evaluations[0] += 1
        return False

    status = planner.solve(ob.PlannerTerminationCondition(stop))
    iterations = evaluations[0]
    if status.getStatus() != ob.PlannerStatus.EXACT_SOLUTION or budget_hit[0]:
        data = ob.PlannerData(si)
        planner.getPlannerData(data)
        nodes = data.numVertices()
        if budget_hit[0]:
            why = (
                f"edge-check budget of {max_edge_checks} exhausted after {iterations} "
                f"iterations ({nodes} nodes in the 2 trees)"
            )
        else:
            why = (
                f"no path in {iterations} iterations ({nodes} nodes in the 2 trees, "
                f"{_box_text(problem)}; OMPL: {status.asString()})"
            )
        return PlanResult(False, (), iterations, check.calls, why)

    path = pdef.getSolutionPath()

    def waypoints() -> list[Config]:
        return [tuple(path.getState(k)[:dim]) for k in range(path.getStateCount())]

    simplifier = og.PathSimplifier(si)
    result = waypoints()  # every edge certified by RRTConnect's checks
    if shortcut_attempts > 0:
        # OMPL reads 0 empty steps as "the number of waypoints"
        empty = shortcut_attempts if shortcut_patience is None else max(1, shortcut_patience)
        simplifier.reduceVertices(path, shortcut_attempts, empty)
        result = waypoints()
        if partial:
            simplifier.partialShortcutPath(path, shortcut_attempts, empty)
            shortened = waypoints()
            if all(guarded(a, b) for a, b in pairwise(shortened)):
                result = shortened
    final = _greedy(result, check) if greedy else result
    return PlanResult(True, tuple(final), iterations, check.calls)


def _ompl_planner(problem: _Problem, guarded: Callable[[Config, Config], bool], max_step: float):
    """OMPL's space, problem and RRT-Connect for ``problem``, every check through
    ``guarded``: (space information, problem definition, planner)."""
    from ompl import base as ob
    from ompl import geometric as og

    dim = len(problem.start)
    space = ob.RealVectorStateSpace(dim)
    bounds = ob.RealVectorBounds(dim)
    for k in range(dim):
        bounds.setLow(k, float(problem.low[k]))
        bounds.setHigh(k, float(problem.high[k]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)

    def state_valid(s: Any) -> bool:
        q = tuple(s[:dim])
        return guarded(q, q)

    class _Motion(ob.MotionValidator):  # type: ignore[misc]
        def checkMotion(self, s1: Any, s2: Any, *rest: Any) -> bool:  # noqa: N802
            return guarded(tuple(s1[:dim]), tuple(s2[:dim]))

    si.setStateValidityChecker(state_valid)
    si.setMotionValidator(_Motion(si))
    si.setup()
    start, goal = si.allocState(), si.allocState()
    for k in range(dim):
        start[k] = problem.start[k]
        goal[k] = problem.goal[k]
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start, goal)
    planner = og.RRTConnect(si)
    planner.setRange(max_step)
    planner.setProblemDefinition(pdef)
    planner.setup()
    return si, pdef, planner
