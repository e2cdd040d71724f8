"""Joint-space planning: the in-house RRT-Connect against OMPL's, synthetic and real.

Usage: .venv/bin/python benchmarks/bench_planner.py [--problems N] [--narrow N]
       [--seeds K] [--real-seeds K] [--variants] [--skip-synthetic] [--skip-real]
       [--no-subprocess] [--json PATH]

Both planners (``tmp.motion.planner.plan_path`` and ``plan_path_ompl``) get the same
problems, the same checker, the same sampling box (start-goal box + 1 rad), a step of
0.3 rad, 2000 iterations and the default shortcutting (at most 50 attempts, 10 failures
in a row, the greedy pass).

**Synthetic**, 6-D joint space with limits ±2π; start and goal drawn in [-2, 2]^6, 2.5
to 5 rad apart; only problems whose straight line is blocked and whose ends are free:

- *clutter* (``--problems``): a blocker (a ball or an axis-aligned box) on the midpoint
  of the straight line and 3 to 8 smaller balls and boxes near it;
- *narrow passage* (``--narrow``): a wall 0.3 rad thick across the joint that changes
  most, through the whole range, with one square hole of half-width 0.2-0.4 rad near
  the midpoint (some are not solved in 2000 iterations by either planner).

Each problem runs with ``--seeds`` seeds. The planner's checker samples each segment at
0.01 rad (max joint step) against the obstacles grown by 0.01 rad; the *independent*
check (the ``free`` column) tests every returned edge exactly (segment-ball distance,
segment-box slabs) against the true obstacles. The checker costs ~0.1 ms, so the time
is mostly the planner's own; with a real checker the time is about the edge checks
times the cost of one.

**Real** (``--real-seeds`` seeds): the default cell in pybullet, tool pointing down;
two configurations by ``Simulation.ik``, a box put between them so that the straight
joint line is blocked, and ``dense_edge_checker(not sim.in_collision(q), 0.01)``.

For every run: success, wall time, RRT-Connect iterations, ``edge_free`` calls, path
length (Euclidean, rad; the ratio is to the straight-line distance, a lower bound),
waypoints. *Repro* says whether a second run with the same seed in the same process
gave the same result bit for bit; the synthetic suite is also run in a child process
(unless ``--no-subprocess``) and its results compared bit for bit (*procs*).
``--variants`` adds both planners with waypoint-only shortcuts (no partial shortcuts).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np

from tmp.io import atomic_write_json
from tmp.motion.planner import (
    PlanResult,
    dense_edge_checker,
    ompl_available,
    plan_path,
    plan_path_ompl,
)

ROOT = Path(__file__).resolve().parent.parent

DIM = 6
LIMIT = 2 * math.pi
RESOLUTION = 0.01  # rad, the checker's max joint step
CLEARANCE = 0.01  # rad, how much the checker grows the synthetic obstacles
MAX_ITERATIONS = 2000
HOLE = (0.2, 0.4)  # rad, the half-width of the narrow problems' hole
VARIANTS: dict[str, tuple[Callable[..., PlanResult], dict[str, Any]]] = {
    "in-house": (plan_path, {}),
    "ompl": (plan_path_ompl, {}),
}
EXTRA_VARIANTS: dict[str, tuple[Callable[..., PlanResult], dict[str, Any]]] = {
    "in-house vertex": (plan_path, {"partial_shortcuts": False}),
    "ompl vertex": (plan_path_ompl, {"partial_shortcuts": False}),
}


# -- synthetic problems ----------------------------------------------------------------


@dataclass(frozen=True)
class Obstacles:
    """Balls (centre, radius) and axis-aligned boxes (low, high) in joint space."""

    centres: np.ndarray  # (m, DIM)
    radii: np.ndarray  # (m,)
    lows: np.ndarray  # (k, DIM)
    highs: np.ndarray  # (k, DIM)

    def grown(self, d: float) -> Obstacles:
        return Obstacles(self.centres, self.radii + d, self.lows - d, self.highs + d)

    def points_free(self, p: np.ndarray) -> bool:
        """Whether no point of ``p`` (n, DIM) is inside an obstacle."""
        if len(self.radii):
            d2 = ((p[:, None, :] - self.centres[None]) ** 2).sum(axis=2)
            if np.any(d2 <= self.radii**2):
                return False
        if len(self.lows):
            inside = (p[:, None, :] >= self.lows[None]) & (p[:, None, :] <= self.highs[None])
            if np.any(inside.all(axis=2)):
                return False
        return True

    def sampled_edge_free(self, qa: Sequence[float], qb: Sequence[float]) -> bool:
        """The planner's checker: the segment sampled at ``RESOLUTION``."""
        a, b = np.asarray(qa), np.asarray(qb)
        n = max(1, math.ceil(float(np.max(np.abs(b - a))) / RESOLUTION))
        return self.points_free(a + (b - a) * np.linspace(0.0, 1.0, n + 1)[:, None])

    def exact_edge_free(self, qa: Sequence[float], qb: Sequence[float]) -> bool:
        """The independent check: exact segment tests, no sampling."""
        a, b = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
        d = b - a
        dd = float(d @ d)
        for c, r in zip(self.centres, self.radii, strict=True):
            t = 0.0 if dd == 0 else min(1.0, max(0.0, float((c - a) @ d) / dd))
            if np.linalg.norm(a + t * d - c) <= r:
                return False
        for lo, hi in zip(self.lows, self.highs, strict=True):
            t0, t1 = 0.0, 1.0
            for k in range(DIM):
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


@dataclass(frozen=True)
class Problem:
    name: str
    start: tuple[float, ...]
    goal: tuple[float, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    edge_free: Callable[[tuple[float, ...], tuple[float, ...]], bool]
    verify: Callable[[tuple[float, ...], tuple[float, ...]], bool] | None = None


def _far_ends(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A start and a goal in [-2, 2]^DIM, 2.5 to 5 apart (drawn until they are)."""
    while True:
        start, goal = rng.uniform(-2.0, 2.0, DIM), rng.uniform(-2.0, 2.0, DIM)
        if 2.5 <= np.linalg.norm(goal - start) <= 5.0:
            return start, goal


def synthetic_problems(count: int) -> list[Problem]:
    """``count`` blocked, solvable-looking problems, the same ones on every run."""
    out: list[Problem] = []
    rng = np.random.default_rng(20240611)
    while len(out) < count:
        start, goal = _far_ends(rng)
        mid = (start + goal) / 2
        centres, radii, lows, highs = [], [], [], []
        if rng.random() < 0.5:
            centres.append(mid)
            radii.append(rng.uniform(0.4, 0.9))
        else:
            half = rng.uniform(0.3, 0.8, DIM)
            lows.append(mid - half)
            highs.append(mid + half)
        for _ in range(int(rng.integers(3, 9))):
            c = start + (goal - start) * rng.uniform(0.2, 0.8) + rng.normal(0.0, 0.6, DIM)
            if rng.random() < 0.5:
                centres.append(c)
                radii.append(rng.uniform(0.2, 0.5))
            else:
                half = rng.uniform(0.15, 0.45, DIM)
                lows.append(c - half)
                highs.append(c + half)
        obstacles = Obstacles(
            np.array(centres).reshape(-1, DIM),
            np.array(radii),
            np.array(lows).reshape(-1, DIM),
            np.array(highs).reshape(-1, DIM),
        )
        problem = _problem(f"synthetic {len(out)}", start, goal, obstacles)
        if problem is not None:
            out.append(problem)
    return out


def _problem(name: str, start, goal, obstacles: Obstacles) -> Problem | None:
    """A problem whose ends are clear of the obstacles and whose straight line is not;
    None otherwise."""
    checker = obstacles.grown(CLEARANCE)
    ends = np.array([start, goal])
    if not obstacles.grown(0.1).points_free(ends) or checker.sampled_edge_free(start, goal):
        return None
    return Problem(
        name,
        tuple(float(v) for v in start),
        tuple(float(v) for v in goal),
        (-LIMIT,) * DIM,
        (LIMIT,) * DIM,
        checker.sampled_edge_free,
        obstacles.exact_edge_free,
    )


def narrow_problems(count: int) -> list[Problem]:
    """``count`` problems whose only way through is a small hole in a wall."""
    out: list[Problem] = []
    rng = np.random.default_rng(20240612)
    while len(out) < count:
        start, goal = _far_ends(rng)
        mid = (start + goal) / 2
        axis = int(np.argmax(np.abs(goal - start)))
        half = rng.uniform(*HOLE)
        hole = mid + rng.uniform(-0.5, 0.5, DIM)
        lows, highs = [], []
        for k in range(DIM):  # the wall across ``axis`` minus the hole: 2 boxes per other joint
            if k == axis:
                continue
            for side in (-1, 1):
                lo, hi = np.full(DIM, -2 * LIMIT), np.full(DIM, 2 * LIMIT)
                lo[axis], hi[axis] = mid[axis] - 0.15, mid[axis] + 0.15
                if side < 0:
                    hi[k] = hole[k] - half
                else:
                    lo[k] = hole[k] + half
                lows.append(lo)
                highs.append(hi)
        obstacles = Obstacles(np.zeros((0, DIM)), np.zeros(0), np.array(lows), np.array(highs))
        problem = _problem(f"narrow {len(out)}", start, goal, obstacles)
        if problem is not None:
            out.append(problem)
    return out


# -- running ---------------------------------------------------------------------------


def run_once(variant: str, problem: Problem, seed: int) -> tuple[PlanResult, float]:
    planner, kwargs = {**VARIANTS, **EXTRA_VARIANTS}[variant]
    t = time.perf_counter()
    result = planner(
        problem.start,
        problem.goal,
        problem.edge_free,
        problem.lower,
        problem.upper,
        seed,
        MAX_ITERATIONS,
        **kwargs,
    )
    return result, time.perf_counter() - t


def digest(result: PlanResult) -> str:
    return hashlib.sha256(repr(result).encode()).hexdigest()


def run(variant: str, problem: Problem, seed: int, repeat: bool) -> dict[str, Any]:
    result, seconds = run_once(variant, problem, seed)
    row: dict[str, Any] = {
        "variant": variant,
        "problem": problem.name,
        "seed": seed,
        "ok": result.ok,
        "seconds": seconds,
        "iterations": result.iterations,
        "edge_checks": result.edge_checks,
        "length": result.length if result.ok else None,
        "straight": float(np.linalg.norm(np.subtract(problem.goal, problem.start))),
        "waypoints": len(result.path),
        "reason": result.reason,
        "digest": digest(result),
    }
    if result.ok and problem.verify is not None:
        row["free"] = all(problem.verify(a, b) for a, b in pairwise(result.path))
        row["ends"] = result.path[0] == problem.start and result.path[-1] == problem.goal
    if repeat:
        again, _ = run_once(variant, problem, seed)
        row["repro"] = again == result
    return row


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in rows if r["ok"]]
    ms = sorted(1000 * r["seconds"] for r in rows)
    checks = sorted(r["edge_checks"] for r in rows)
    lengths = [r["length"] for r in ok]
    ratios = [r["length"] / r["straight"] for r in ok]
    return {
        "runs": len(rows),
        "ok": len(ok),
        "success": len(ok) / len(rows) if rows else 0.0,
        "median_ms": statistics.median(ms) if ms else 0.0,
        "worst_ms": ms[-1] if ms else 0.0,
        "median_checks": statistics.median(checks) if checks else 0,
        "worst_checks": checks[-1] if checks else 0,
        "median_iterations": statistics.median(r["iterations"] for r in rows) if rows else 0,
        "median_length": statistics.median(lengths) if lengths else None,
        "median_ratio": statistics.median(ratios) if ratios else None,
        "median_waypoints": statistics.median(r["waypoints"] for r in ok) if ok else None,
        "free": all(r.get("free", True) and r.get("ends", True) for r in ok),
        "repro": all(r.get("repro", True) for r in rows),
    }


def suite_digest(rows: list[dict[str, Any]]) -> dict[str, str]:
    by: dict[str, list[str]] = {}
    for r in rows:
        by.setdefault(r["variant"], []).append(r["digest"])
    return {v: hashlib.sha256("".join(d).encode()).hexdigest() for v, d in by.items()}


def run_synthetic(
    variants: Sequence[str], problems: Sequence[Problem], seeds: int, repeat: bool
) -> list[dict[str, Any]]:
    rows = []
    for p in problems:
        for seed in range(seeds):
            for v in variants:
                rows.append(run(v, p, seed, repeat))
    return rows


# -- the real cell -----------------------------------------------------------------------

# (name, start tool position or None for neutral, goal tool position, box size, box centre)
REAL = (
    ("spot 1 -> spot 2, wall", (0.45, 0.32, 0.90), (0.45, -0.32, 0.90), (0.30, 0.04, 0.40), (0.45, 0.0, 0.95)),
    ("storage -> spot 2, post", (-0.07, -0.50, 0.95), (0.45, -0.32, 0.95), (0.06, 0.30, 0.45), (0.20, -0.42, 0.98)),
    ("neutral -> object, plate", None, (0.62, 0.0, 0.95), (0.05, 0.30, 0.35), (0.38, -0.15, 1.00)),
    ("spot 3 -> storage, post", (0.73, 0.32, 0.92), (0.05, -0.55, 0.95), (0.10, 0.10, 0.40), (0.50, -0.42, 0.95)),
)  # fmt: skip


def run_real(variants: Sequence[str], seeds: int, repeat: bool) -> list[dict[str, Any]]:
    from tmp.motion.cell import load_workcell
    from tmp.motion.sim import Simulation
    from tmp.motion.transforms import from_xyz_rpy

    rows: list[dict[str, Any]] = []
    down = (math.pi, 0.0, 0.0)
    with Simulation(load_workcell()) as sim:
        for k, (name, a, b, size, centre) in enumerate(REAL):
            qa = sim.neutral if a is None else sim.ik(from_xyz_rpy(a, down)).q
            if qa is None:
                print(f"  {name}: no IK for the start, skipped")
                continue
            ik_b = sim.ik(from_xyz_rpy(b, down), seed=qa)
            if not ik_b.ok:
                print(f"  {name}: no IK for the goal ({ik_b.reason}), skipped")
                continue
            box = f"obstacle_{k}"
            sim.add_box(box, size, from_xyz_rpy(centre, (0.0, 0.0, 0.0)))
            edge_free = dense_edge_checker(lambda q: not sim.in_collision(q), RESOLUTION)
            start, goal = tuple(qa), tuple(ik_b.q)
            if edge_free(start, goal) or not edge_free(start, start) or not edge_free(goal, goal):
                print(f"  {name}: the straight line is free or an end collides, skipped")
                sim.remove(box)
                continue
            problem = Problem(
                name, start, goal, sim.limits.lower, sim.limits.upper, edge_free, edge_free
            )
            for seed in range(seeds):
                for v in variants:
                    rows.append(run(v, problem, seed, repeat))
            sim.remove(box)
    return rows


# -- output ------------------------------------------------------------------------------


def print_table(title: str, summaries: dict[str, dict[str, Any]], procs: dict[str, str]) -> None:
    print(title)
    print(
        f"  {'planner':16s} {'runs':>4s} {'ok':>6s} {'med ms':>8s} {'worst ms':>9s} "
        f"{'med iter':>8s} {'med chk':>7s} {'worst chk':>9s} {'med len':>7s} {'ratio':>6s} "
        f"{'wp':>3s} {'free':>4s} {'repro':>5s} {'procs':>5s}"
    )
    for v, s in summaries.items():
        length = f"{s['median_length']:7.2f}" if s["median_length"] is not None else "      -"
        ratio = f"{s['median_ratio']:6.2f}" if s["median_ratio"] is not None else "     -"
        wp = f"{s['median_waypoints']:3.0f}" if s["median_waypoints"] is not None else "  -"
        print(
            f"  {v:16s} {s['runs']:4d} {100 * s['success']:5.1f}% {s['median_ms']:8.1f} "
            f"{s['worst_ms']:9.1f} {s['median_iterations']:8.0f} {s['median_checks']:7.0f} "
            f"{s['worst_checks']:9d} {length} {ratio} {wp} "
            f"{'yes' if s['free'] else 'NO':>4s} {'yes' if s['repro'] else 'NO':>5s} "
            f"{procs.get(v, '-'):>5s}"
        )


def per_problem(rows: list[dict[str, Any]]) -> None:
    by: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        by.setdefault((r["problem"], r["variant"]), []).append(r)
    for (problem, v), rs in by.items():
        s = summarize(rs)
        length = f"{s['median_length']:.2f}" if s["median_length"] is not None else "-"
        print(
            f"    {problem:26s} {v:16s} ok {s['ok']}/{s['runs']}  med {s['median_ms']:7.1f} ms  "
            f"worst {s['worst_ms']:7.1f} ms  med checks {s['median_checks']:5.0f}  "
            f"med length {length}"
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=25, help="clutter problems (default 25)")
    ap.add_argument("--narrow", type=int, default=10, help="narrow-passage problems (10)")
    ap.add_argument("--seeds", type=int, default=4, help="seeds per synthetic problem")
    ap.add_argument("--real-seeds", type=int, default=5, help="seeds per real problem")
    ap.add_argument("--variants", action="store_true", help="also waypoint-only shortcuts")
    ap.add_argument("--skip-synthetic", action="store_true")
    ap.add_argument("--skip-real", action="store_true")
    ap.add_argument(
        "--no-subprocess", action="store_true", help="skip the cross-process reproducibility run"
    )
    ap.add_argument("--digest-only", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--json", type=Path, help="write the runs and summaries to this file")
    args = ap.parse_args(argv)

    variants = [v for v in VARIANTS if v != "ompl" or ompl_available()]
    if args.variants:
        variants += [v for v in EXTRA_VARIANTS if not v.startswith("ompl") or ompl_available()]
    if "ompl" not in variants:
        print("OMPL is not importable: only the in-house planner runs")

    suites = {
        "clutter": lambda: synthetic_problems(args.problems),
        "narrow": lambda: narrow_problems(args.narrow),
    }
    if args.digest_only:  # the child of the cross-process check
        digests = {
            name: suite_digest(run_synthetic(variants, make(), args.seeds, repeat=False))
            for name, make in suites.items()
        }
        print(json.dumps(digests))
        return 0

    report: dict[str, Any] = {"settings": vars(args) | {"json": str(args.json)}}
    if not args.skip_synthetic:
        results = {
            name: run_synthetic(variants, make(), args.seeds, repeat=True)
            for name, make in suites.items()
        }
        theirs: dict[str, dict[str, str]] = {}
        if not args.no_subprocess:
            child = subprocess.run(
                [
                    sys.executable,
                    __file__,
                    "--digest-only",
                    f"--problems={args.problems}",
                    f"--narrow={args.narrow}",
                    f"--seeds={args.seeds}",
                    *(["--variants"] if args.variants else []),
                ],
                capture_output=True,
                text=True,
                check=True,
            )
            theirs = json.loads(child.stdout.strip().splitlines()[-1])
            if child.stderr.strip():
                print(f"  (the child wrote to stderr: {child.stderr.strip()[:200]})")
        titles = {
            "clutter": f"synthetic clutter: {args.problems} problems x {args.seeds} seeds "
            "(a ball or box on the line, 3-8 more near it)",
            "narrow": f"synthetic narrow passage: {args.narrow} problems x {args.seeds} seeds "
            f"(a wall with a hole of half-width {HOLE[0]}-{HOLE[1]} rad)",
        }
        report["synthetic"] = {}
        for name, rows in results.items():
            ours = suite_digest(rows)
            procs = (
                {v: "yes" if theirs.get(name, {}).get(v) == d else "NO" for v, d in ours.items()}
                if theirs
                else {}
            )
            summaries = {v: summarize([r for r in rows if r["variant"] == v]) for v in variants}
            print_table(titles[name], summaries, procs)
            report["synthetic"][name] = {"summaries": summaries, "procs": procs, "runs": rows}
    if not args.skip_real:
        rows = run_real(variants, args.real_seeds, repeat=True)
        summaries = {v: summarize([r for r in rows if r["variant"] == v]) for v in variants}
        print_table(
            f"default cell: {len({r['problem'] for r in rows})} problems x {args.real_seeds} "
            "seeds, pybullet checker 0.01 rad",
            summaries,
            {},
        )
        per_problem(rows)
        report["real"] = {"summaries": summaries, "runs": rows}
    if args.json:
        atomic_write_json(args.json, report)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
