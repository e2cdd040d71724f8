"""Joint-space planning: the straight line, RRT-Connect, shortcutting, and the OMPL backend.

The worlds are obstacles in joint space (balls, boxes, a hollow shell). The planners
get a sampled checker against the obstacles grown by ``GROW``; the tests check every
returned edge exactly (no sampling) against the true obstacles.
"""

from __future__ import annotations

import doctest
import math
import subprocess
import sys
from dataclasses import dataclass, field
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import tmp.motion.planner
from tmp.motion.planner import (
    PlanResult,
    bisection_order,
    dense_edge_checker,
    ompl_available,
    path_length,
    plan_path,
    plan_path_ompl,
    sampling_box,
)

ROOT = Path(__file__).resolve().parents[3]
DIM = 6
LOWER = (-2 * math.pi,) * DIM
UPPER = (2 * math.pi,) * DIM
START = (-2.0, 0.3, 0.0, 0.0, 0.0, 0.0)
GOAL = (2.0, 0.0, 0.0, 0.0, 0.0, 0.0)
RESOLUTION = 0.01  # the sampled checker's max joint step
GROW = 0.01  # how much the sampled checker grows the obstacles

needs_ompl = pytest.mark.skipif(not ompl_available(), reason="OMPL is not importable")
PLANNERS = [
    pytest.param(plan_path, id="in-house"),
    pytest.param(plan_path_ompl, id="ompl", marks=needs_ompl),
]


@dataclass(frozen=True)
class World:
    """Balls (centre, radius), boxes (low, high), shells (centre, inner, outer radius)."""

    balls: tuple[tuple[tuple[float, ...], float], ...] = ()
    boxes: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = ()
    shells: tuple[tuple[tuple[float, ...], float, float], ...] = field(default=())

    def _point_free(self, p: np.ndarray, grow: float) -> np.ndarray:
        free = np.ones(len(p), dtype=bool)
        for c, r in self.balls:
            free &= np.linalg.norm(p - np.asarray(c), axis=1) > r + grow
        for lo, hi in self.boxes:
            inside = (p >= np.asarray(lo) - grow) & (p <= np.asarray(hi) + grow)
            free &= ~inside.all(axis=1)
        for c, r1, r2 in self.shells:
            d = np.linalg.norm(p - np.asarray(c), axis=1)
            free &= (d < r1 - grow) | (d > r2 + grow)
        return free

    def sampled(self, qa: tuple[float, ...], qb: tuple[float, ...]) -> bool:
        """The planners' checker: the segment sampled, against grown obstacles."""
        a, b = np.asarray(qa), np.asarray(qb)
        n = max(1, math.ceil(float(np.max(np.abs(b - a))) / RESOLUTION))
        pts = a + (b - a) * np.linspace(0.0, 1.0, n + 1)[:, None]
        return bool(self._point_free(pts, GROW).all())

    def exact(self, qa: tuple[float, ...], qb: tuple[float, ...]) -> bool:
        """The independent check: exact segment tests against the true obstacles."""
        a, b = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
        d = b - a

        def nearest(c: np.ndarray) -> float:
            dd = float(d @ d)
            t = 0.0 if dd == 0 else min(1.0, max(0.0, float((c - a) @ d) / dd))
            return float(np.linalg.norm(a + t * d - c))

        for c, r in self.balls:
            if nearest(np.asarray(c)) <= r:
                return False
        for c, r1, r2 in self.shells:
            cc = np.asarray(c)
            far = max(np.linalg.norm(a - cc), np.linalg.norm(b - cc))
            if nearest(cc) <= r2 and far >= r1:
                return False
        for lo, hi in self.boxes:
            t0, t1 = 0.0, 1.0
            for k in range(len(a)):
                if d[k] == 0.0:
                    if not lo[k] <= a[k] <= hi[k]:
                        t0, t1 = 1.0, 0.0
                        break
                    continue
                u, v = (lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]
                t0, t1 = max(t0, min(u, v)), min(t1, max(u, v))
                if t0 > t1:
                    break
            if t0 <= t1:
                return False
        return True


BALL = World(balls=(((0.0,) * DIM, 1.0),))
CLUTTER = World(
    balls=(((0.0,) * DIM, 0.9), ((0.9, 0.8, 0.0, 0.3, 0.0, 0.0), 0.5)),
    boxes=(((-1.2, -1.5, -0.4, -0.4, -0.4, -0.4), (-0.8, -0.2, 0.4, 0.4, 0.4, 0.4)),),
)


def assert_valid(result: PlanResult, world: World, start=START, goal=GOAL) -> None:
    assert result.ok, result.reason
    assert result.path[0] == tuple(start) and result.path[-1] == tuple(goal)
    for a, b in pairwise(result.path):
        assert world.exact(a, b), (a, b)


# -- the straight line, detours, failures -------------------------------------------------


@pytest.mark.parametrize("planner", PLANNERS)
def test_the_straight_line_is_returned_when_free(planner):
    r = planner(START, GOAL, World().sampled, LOWER, UPPER, 0, 100)
    assert r == PlanResult(True, (START, GOAL), 0, 1, "")
    assert r.length == pytest.approx(math.dist(START, GOAL))


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("world", [BALL, CLUTTER], ids=["ball", "clutter"])
def test_an_obstacle_forces_a_detour_whose_every_edge_is_free(planner, world):
    assert not world.exact(START, GOAL)
    r = planner(START, GOAL, world.sampled, LOWER, UPPER, 3, 2000)
    assert_valid(r, world)
    assert len(r.path) > 2
    assert r.iterations > 0 and r.edge_checks > 3
    assert r.length > math.dist(START, GOAL)


@pytest.mark.parametrize("planner", PLANNERS)
def test_every_returned_edge_is_one_the_checker_passed_in_that_direction(planner):
    passed: set[tuple[tuple[float, ...], tuple[float, ...]]] = set()

    def recording(a, b):
        free = CLUTTER.sampled(a, b)
        if free:
            passed.add((a, b))
        return free

    r = planner(START, GOAL, recording, LOWER, UPPER, 5, 2000)
    assert r.ok
    assert all(edge in passed for edge in pairwise(r.path))


@pytest.mark.parametrize("planner", PLANNERS)
def test_the_same_seed_gives_the_same_path(planner):
    a = planner(START, GOAL, CLUTTER.sampled, LOWER, UPPER, 7, 2000)
    b = planner(START, GOAL, CLUTTER.sampled, LOWER, UPPER, 7, 2000)
    assert a.ok and a == b
    others = {planner(START, GOAL, CLUTTER.sampled, LOWER, UPPER, s, 2000).path for s in range(3)}
    assert len(others) > 1  # the seed is used


@pytest.mark.parametrize("planner", PLANNERS)
def test_an_enclosed_goal_fails_within_the_budget_with_a_reason(planner):
    world = World(shells=((GOAL, 0.3, 0.6),))
    r = planner(START, GOAL, world.sampled, LOWER, UPPER, 0, 300)
    assert not r.ok and r.path == ()
    assert r.iterations == 300
    assert r.reason.startswith("no path in 300 iterations")
    assert "nodes" in r.reason and "sampling box" in r.reason


@pytest.mark.parametrize("planner", PLANNERS)
def test_the_edge_check_budget_is_kept(planner):
    r = planner(START, GOAL, BALL.sampled, LOWER, UPPER, 0, 2000, max_edge_checks=20)
    assert not r.ok
    assert r.edge_checks <= 20
    assert "edge-check budget of 20 exhausted" in r.reason


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_budget_running_out_while_shortcutting_keeps_the_path(planner):
    raw = planner(
        START, GOAL, CLUTTER.sampled, LOWER, UPPER, 2, 2000, shortcut_attempts=0, greedy=False
    )
    budget = raw.edge_checks + 2
    r = planner(START, GOAL, CLUTTER.sampled, LOWER, UPPER, 2, 2000, max_edge_checks=budget)
    assert_valid(r, CLUTTER)
    assert r.edge_checks <= budget and r.length <= raw.length + 1e-12


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize(
    ("start", "goal", "why"),
    [
        ((0.0,) * DIM, GOAL, "start in collision"),
        (START, (0.0,) * DIM, "goal in collision"),
        ((7.0, *START[1:]), GOAL, "start outside the joint limits (joint 1: 7.0000"),
    ],
)
def test_bad_ends_are_reasons(planner, start, goal, why):
    r = planner(start, goal, BALL.sampled, LOWER, UPPER, 0, 100)
    assert not r.ok and r.reason.startswith(why)
    assert r.edge_checks <= 3


def test_malformed_arguments_raise():
    with pytest.raises(ValueError, match="same length"):
        plan_path(START[:5], GOAL, BALL.sampled, LOWER, UPPER, 0, 10)
    with pytest.raises(ValueError, match="max_step"):
        plan_path(START, GOAL, BALL.sampled, LOWER, UPPER, 0, 10, max_step=0.0)
    with pytest.raises(ValueError, match="seed"):
        plan_path(START, GOAL, BALL.sampled, LOWER, UPPER, -1, 10)
    with pytest.raises(ValueError, match="hold the start"):
        plan_path(START, GOAL, BALL.sampled, LOWER, UPPER, 0, 10, box=((0.0,) * 6, (1.0,) * 6))


def test_a_box_too_narrow_for_the_detour_fails():
    # the ball fills the box's cross-section: no way round inside it
    box = ((-2.5, -0.2, -0.2, -0.2, -0.2, -0.2), (2.5, 0.35, 0.2, 0.2, 0.2, 0.2))
    r = plan_path(START, GOAL, BALL.sampled, LOWER, UPPER, 0, 200, box=box)
    assert not r.ok and "sampling box [-2.50..2.50, -0.20..0.35" in r.reason


# -- shortcutting -------------------------------------------------------------------------


@pytest.mark.parametrize("partial", [True, False], ids=["partial", "vertex"])
@pytest.mark.parametrize("seed", range(4))
def test_shortcutting_never_lengthens_the_path_and_keeps_it_free(seed, partial):
    # shortcutting draws its numbers after the search, so both runs search alike
    raw = plan_path(
        START, GOAL, CLUTTER.sampled, LOWER, UPPER, seed, 2000, shortcut_attempts=0, greedy=False
    )
    short = plan_path(
        START, GOAL, CLUTTER.sampled, LOWER, UPPER, seed, 2000, partial_shortcuts=partial
    )
    assert_valid(raw, CLUTTER)
    assert_valid(short, CLUTTER)
    assert short.iterations == raw.iterations
    assert short.length <= raw.length + 1e-12
    assert len(short.path) <= len(raw.path)
    assert short.length < raw.length  # an RRT path always has slack


def test_path_length():
    assert path_length([(0.0, 0.0), (3.0, 4.0), (3.0, 5.0)]) == pytest.approx(6.0)
    assert path_length([(1.0, 1.0)]) == 0.0


# -- the property -------------------------------------------------------------------------


def _near_the_line(t: float, offset: tuple[float, ...]) -> tuple[float, ...]:
    return tuple(s + (g - s) * t + o for s, g, o in zip(START, GOAL, offset, strict=True))


# obstacles centred near the straight line, so that most worlds need a detour
centre = st.builds(_near_the_line, st.floats(0.2, 0.8), st.tuples(*[st.floats(-0.5, 0.5)] * DIM))
ball = st.tuples(centre, st.floats(0.2, 0.9))
box = st.tuples(centre, st.tuples(*[st.floats(0.1, 0.6)] * DIM)).map(
    lambda cb: (
        tuple(c - h for c, h in zip(*cb, strict=True)),
        tuple(c + h for c, h in zip(*cb, strict=True)),
    )
)


@pytest.mark.parametrize("planner", PLANNERS)
@given(balls=st.lists(ball, max_size=4), boxes=st.lists(box, max_size=3), seed=st.integers(0, 99))
def test_any_path_found_is_free_by_the_exact_check(planner, balls, boxes, seed):
    world = World(tuple(balls), tuple(boxes))
    r = planner(START, GOAL, world.sampled, LOWER, UPPER, seed, 300)
    if r.ok:
        assert_valid(r, world)
    else:
        assert r.reason


# -- helpers: the box, the checker ---------------------------------------------------------


def test_the_sampling_box_is_clipped_to_the_limits():
    lo, hi = sampling_box((0.0, 6.0), (1.0, -6.0), (-6.28, -6.28), (6.28, 6.28), margin=1.0)
    assert lo.tolist() == [-1.0, -6.28] and hi.tolist() == [2.0, 6.28]
    lo, hi = sampling_box((0.0, 0.0), (1.0, 1.0), (-3.0, -3.0), (3.0, 3.0), margin=math.inf)
    assert lo.tolist() == [-3.0, -3.0] and hi.tolist() == [3.0, 3.0]


@pytest.mark.parametrize("n", [*range(0, 20), 31, 64, 100])
def test_the_bisection_order_visits_every_step_once_ends_first(n):
    order = list(bisection_order(n))
    assert sorted(order) == list(range(n + 1))
    assert order[: min(2, n + 1)] == ([0, n] if n else [0])
    if n >= 2:
        assert order[2] == round(n / 2)


def test_the_dense_checker_finds_a_thin_wall_and_passes_free_segments():
    seen: list[tuple[float, ...]] = []

    def config_free(q):
        seen.append(q)
        return not (0.499 <= q[0] <= 0.501)

    edge_free = dense_edge_checker(config_free, resolution=0.001)
    assert not edge_free((0.0, 0.0), (1.0, 0.2))
    assert len(seen) < 20  # bisection reaches the middle early
    assert edge_free((0.6, 0.0), (1.0, 0.0))
    assert edge_free((0.2, 0.0), (0.2, 0.0))
    with pytest.raises(ValueError):
        dense_edge_checker(config_free, 0.0)


# -- OMPL -----------------------------------------------------------------------------------


def ompl_case() -> str:
    """One OMPL plan, for the cross-process comparison."""
    return repr(plan_path_ompl(START, GOAL, CLUTTER.sampled, LOWER, UPPER, 11, 2000))


@needs_ompl
def test_ompl_is_reproducible_in_one_process_and_across_processes():
    first = ompl_case()
    plan_path_ompl(START, GOAL, CLUTTER.sampled, LOWER, UPPER, 4, 2000)  # something between
    assert ompl_case() == first
    child = subprocess.run(
        [
            sys.executable,
            "-c",
            "from tests.tmp.motion.test_planner import ompl_case\nprint(ompl_case())",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    assert child.stdout.strip() == first
    assert child.stderr == ""  # no OMPL log lines, no nanobind leak report at exit


def test_the_module_imports_neither_ompl_nor_pybullet():
    code = "import sys, tmp.motion.planner\nprint(sorted({'ompl', 'pybullet'} & set(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]"


def test_the_docstring_examples_run():
    assert doctest.testmod(tmp.motion.planner).failed == 0
