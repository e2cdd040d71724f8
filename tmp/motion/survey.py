"""Every robot operation of one recipe, planned over every candidate spot: a survey.

What ``coassembly motion`` runs. Every robot operation of the recipe is planned over
every candidate spot: each body's transfer to each build spot and, as the anchor,
onto the pedestal; each bracket's transfer to its host's bay at each spot and, for an
anchor's brackets, to the object's bay; each element's move from each spot, with its
retreat when the robot holds it (``fixtures_hold: false``). An element's turn on its
cradle is one choice for its transfer, its brackets and its move: the first of 0 and
180 degrees for which both its transfer and its move work. A move's context is the
fewest elements it can join (:func:`move_context`: a neighbour, and with one possible
anchor the chain from the anchor to it), the optimistic context of the motion-schedule
loop. Transfers to a spot or a bay are planned in the fullest cell
(:meth:`tmp.motion.requests.Cell.fullest`).

:func:`survey_document` turns a :class:`Survey` into the JSON document
(``docs/motion.md``), :func:`survey_table` into the summary table, and
:func:`why_not_carried_out` says whether the recipe can be carried out in this cell.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import signal
import statistics
import sys
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from asp.design import Design
from asp.recipes import Recipe
from asp.task import Task
from asp.templates import DEFAULT_OPERATIONS
from tmp import ids
from tmp.motion.cache import MotionCache
from tmp.motion.cell import Workcell, load_workcell
from tmp.motion.certify import world_box
from tmp.motion.layout import object_geometry
from tmp.motion.plan import trajectory
from tmp.motion.requests import Cell
from tmp.motion.results import MotionResult
from tmp.motion.sim import Simulation
from tmp.motion.storage import layout_storage
from tmp.scene import Scene

TURNS = (0, 180)
"""int degrees: the turns of an element on its cradle that are tried, in order."""


@dataclass(frozen=True)
class Survey:
    """The planned robot operations of one recipe: (operation id, result) pairs, with
    what the document and the feasibility check need to read them."""

    task: str
    recipe: str
    entries: tuple[tuple[str, MotionResult], ...]
    cell: Workcell
    world_from_base: tuple[tuple[float, ...], ...]
    hosted: tuple[tuple[str, tuple[str, ...]], ...]
    """Each element's body and the brackets it hosts, in recipe order."""
    spots: tuple[str, ...]
    hold: bool
    """Whether the robot holds a moved element until it is fastened (then a retreat)."""


def survey(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    progress: Callable[[str], None] | None = None,
    cache: MotionCache | None = None,
    anchors: Sequence[str] | None = None,
    jobs: int = 1,
) -> Survey:
    """Every robot operation of ``recipe`` (module docstring), planned in ``scene``;
    with ``cache``, each operation planned once (:mod:`tmp.motion.cache`).

    ``anchors``, the elements the fixture can hold (:mod:`tmp.motion.anchors`; None:
    any), leave out what no plan asks for: the pedestal transfer of an element that
    cannot be the anchor, the object's bay for its brackets, and the spot operations of
    an element that is the only possible anchor (it is never moved).

    ``jobs`` > 1 plans in that many worker processes, each with its own simulation.
    Every request is planned on its own (its own seed, the parts put back after it),
    so the results do not depend on ``jobs``: the elements' operations first (a
    bracket's transfer to a spot waits for its host's turn there), then the brackets'."""
    say = progress or (lambda _m: None)
    cell = load_workcell(scene)
    geo = object_geometry(task, design)
    hold = not cell.fixtures_hold
    spots = tuple(s.name for s in cell.build_spots)
    bodies = [u.body for u in geo.units(recipe)]
    moved, anchor_ok = _roles(bodies, anchors)
    setup = _Setup(task, design, scene, recipe, None if cache is None else str(cache.root), moved)
    layout_storage(geo.parts, cell.storage)  # a cell that cannot hold the parts fails here
    with contextlib.ExitStack() as stack:
        # The workers are forked before this call opens a simulation of its own.
        pool = stack.enter_context(_pool(setup, jobs)) if jobs > 1 else None
        sim = stack.enter_context(Simulation(cell))
        world = Cell(sim, geo, recipe, cache=cache, at_spots=moved)
        neighbours = element_neighbours(world)
        unit_of = dict(world.unit_of)
        base = tuple(tuple(float(v) for v in row) for row in sim.world_from_base)
        contexts = {b: move_context(neighbours, b, anchors) for b in moved}
        elements = [
            ("element", (b, spot, contexts[b], hold))
            for b in bodies
            for spot in (spots if b in moved else ())
        ] + [("anchor", (b,)) for b in bodies if anchor_ok[b]]
        run = _Runner(pool, world, cache).run
        found = dict(zip(elements, run(elements, say), strict=True))
        turns = {(a[0], a[1]): found[(k, a)][0] for k, a in elements if k == "element"}
        out: list[tuple[str, MotionResult]] = []
        for body in bodies:
            for spot in spots if body in moved else ():
                out += found[("element", (body, spot, contexts[body], hold))][1]
            if anchor_ok[body]:
                out.append((ids.transfer_op(body, ids.OBJECT), found[("anchor", (body,))]))
            say(f"{task.name}: {body}: its transfers and moves planned")
        brackets = []
        for bracket, host in recipe.hosts:
            body = unit_of[host]
            for spot in spots if body in moved else ():
                op = ids.transfer_op(bracket, ids.at_host(host, ids.SPOT))
                brackets.append((op, ("bay", (bracket, spot, turns[(body, spot)]))))
            if anchor_ok[body]:
                into = ids.transfer_op(bracket, ids.at_host(host, ids.OBJECT))
                brackets.append((into, ("bay", (bracket, ids.OBJECT, 0))))
        out += zip([op for op, _j in brackets], run([j for _op, j in brackets], say), strict=True)
        say(f"{task.name}: the brackets' transfers planned")
    hosted = tuple(
        (body, tuple(b for b, h in recipe.hosts if unit_of[h] == body)) for body in bodies
    )
    return Survey(task.name, recipe.id, tuple(out), cell, base, hosted, spots, hold)


def instance_count(
    task: Task, design: Design, scene: Scene, recipe: Recipe, anchors: Sequence[str] | None
) -> int:
    """How many operation instances :func:`survey` plans for ``recipe`` (its entries),
    without planning any: for a task too large to plan, or one this cell cannot hold."""
    cell = load_workcell(scene)
    units = object_geometry(task, design).units(recipe)
    unit_of = {c: u.body for u in units for c in u.components}
    spots, per_spot = len(cell.build_spots), 3 if not cell.fixtures_hold else 2
    moved, holds = _roles([u.body for u in units], anchors)
    n = sum(spots * per_spot * (b in moved) + holds[b] for b in holds)
    return n + sum(spots * (unit_of[h] in moved) + holds[unit_of[h]] for _x, h in recipe.hosts)


def _roles(
    bodies: Sequence[str], anchors: Sequence[str] | None
) -> tuple[list[str], dict[str, bool]]:
    """The elements that a plan may build at a spot and move (all but the only possible
    anchor), and whether each may be the anchor (``anchors`` None: any may)."""
    moved = [b for b in bodies if anchors is None or tuple(anchors) != (b,)]
    return moved, {b: anchors is None or b in anchors for b in bodies}


@dataclass(frozen=True)
class _Setup:
    """What a worker needs to build its own simulation of the survey's cell."""

    task: Task
    design: Design
    scene: Scene
    recipe: Recipe
    cache_root: str | None
    at_spots: Sequence[str]


_WORLD: Cell | BaseException | None = None  # a worker's cell, or why it has none
_STACK = contextlib.ExitStack()  # a worker's simulation, open for the worker's life


def _start_worker(setup: _Setup) -> None:
    """A worker's own simulation; Ctrl-C is the parent's to handle. A failure is kept
    for the first job to raise (a pool whose initializer raises starts workers forever)."""
    global _WORLD
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        sim = _STACK.enter_context(Simulation(load_workcell(setup.scene)))
        cache = None if setup.cache_root is None else MotionCache(setup.cache_root)
        geo = object_geometry(setup.task, setup.design)
        _WORLD = Cell(sim, geo, setup.recipe, cache=cache, at_spots=setup.at_spots)
    except Exception as exc:  # noqa: BLE001 - raised again by the first job
        _WORLD = exc


def _run_job(job: tuple[str, tuple]) -> tuple[Any, list[str], tuple[int, int, int, int]]:
    """One job in this worker's cell: its result, its progress lines, the cache counts."""
    if isinstance(_WORLD, BaseException):
        raise _WORLD
    assert _WORLD is not None
    return _job(_WORLD, job)


def _job(world: Cell, job: tuple[str, tuple]) -> tuple[Any, list[str], tuple[int, int, int, int]]:
    """Plan one job: an element at a spot (its turn and operations), an anchor's
    transfer, a bracket's transfer to a bay, or one of the loop's replays (:func:`replay`);
    with its progress lines and the cache's (hits, misses, rejected, stores) it took."""
    before = _counts(world.cache)
    lines: list[str] = []
    kind, args = job
    result: Any
    if kind == "element":
        body, spot, context, hold = args
        result = _element_at(world, body, spot, context, hold, lines.append)
    elif kind == "anchor":
        result = world.transfer_anchor(args[0])
    elif kind == "move":  # the loop's replays
        body, spot, turn, context, hold = args
        result = world.move(body, spot, turn, context, hold)
        lines.append(f"{body}@{spot}: move replayed with {', '.join(context)} in place")
    elif kind == "bay-replay":
        bracket, context = args
        result = (world.transfer_to_bay(bracket, ids.OBJECT, 0, context),)
        lines.append(f"{bracket}: transfer replayed with {', '.join(context)} in place")
    else:
        bracket, spot, turn = args
        result = world.transfer_to_bay(bracket, spot, turn)
    counts = tuple(a - b for a, b in zip(_counts(world.cache), before, strict=True))
    return result, lines, counts  # type: ignore[return-value]


COUNTS = ("hits", "misses", "rejected", "stores")
"""The :class:`MotionCache` counters a worker's jobs add to the parent's."""


def _counts(cache: MotionCache | None) -> tuple[int, ...]:
    """A cache's counters (none: zeros)."""
    return tuple(0 if cache is None else getattr(cache, name) for name in COUNTS)


@contextlib.contextmanager
def _pool(setup: _Setup, jobs: int) -> Iterator[Any]:
    """``jobs`` worker processes, each with its own simulation; ended at once on the way
    out (Ctrl-C included: the workers ignore it, the parent ends them)."""
    method = "fork" if sys.platform == "linux" else "spawn"  # fork: no re-import of main
    pool = multiprocessing.get_context(method).Pool(jobs, _start_worker, (setup,))
    try:
        yield pool
    finally:
        pool.terminate()
        pool.join()


class _Runner:
    """Runs jobs in this process's ``world`` or in ``pool``: results in the jobs' order,
    progress lines as they come, the workers' cache counts added to ``cache``'s."""

    def __init__(self, pool: Any, world: Cell, cache: MotionCache | None) -> None:
        self.pool, self.world, self.cache = pool, world, cache

    def run(self, jobs: Sequence[tuple[str, tuple]], say: Callable[[str], None]) -> list:
        if self.pool is None:
            return [self._took(_job(self.world, j), say) for j in jobs]
        return [self._took(d, say) for d in self.pool.imap(_run_job, jobs)]

    def _took(self, done: tuple[Any, list[str], tuple[int, int, int, int]], say) -> Any:
        result, lines, counts = done
        for line in lines:
            say(line)
        if self.cache is not None and self.pool is not None:
            for name, n in zip(COUNTS, counts, strict=True):
                setattr(self.cache, name, getattr(self.cache, name) + n)
        return result


def _element_at(
    world: Cell,
    body: str,
    spot: str,
    context: Sequence[str],
    hold: bool,
    say: Callable[[str], None],
) -> tuple[int, list[tuple[str, MotionResult]]]:
    """An element's transfer to ``spot`` and its move from there (and its retreat), at
    the first turn for which all work (else the first turn's)."""
    chosen: tuple[int, MotionResult, tuple[MotionResult, ...]] | None = None
    for turn in TURNS:
        t = world.transfer_to_spot(body, spot, turn)
        m = world.move(body, spot, turn, context, hold)
        say(f"{body}@{spot} turn {turn}: transfer {t.status.value}, move {m[0].status.value}")
        works = t.ok and all(r.ok for r in m)  # the move and, held, its retreat
        if chosen is None or works:
            chosen = (turn, t, m)
        if works:
            break
    assert chosen is not None
    turn, t, m = chosen
    found = [(ids.transfer_op(body, ids.SPOT), t), (ids.move_op(body), m[0])]
    if hold:
        found.append((ids.retreat_op(body), m[1]))  # the robot part after the hold
    return turn, found


def replay(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe,
    requests: Sequence[tuple[str, tuple]],
    progress: Callable[[str], None] | None = None,
    cache: MotionCache | None = None,
    jobs: int = 1,
) -> list[tuple[MotionResult, ...]]:
    """The motion-schedule loop's replay (:mod:`tmp.replay`): each request planned with
    the elements a plan has in place standing in the object, in ``jobs`` worker
    processes when more than one. ``("move", (body, spot, turn, context, hold))``: an
    element's move from its spot and, held, its retreat; ``("bay-replay", (bracket,
    context))``: a bracket's transfer to the object's bay."""
    say = progress or (lambda _m: None)
    geo = object_geometry(task, design)
    bodies = [u.body for u in geo.units(recipe)]
    setup = _Setup(task, design, scene, recipe, None if cache is None else str(cache.root), bodies)
    with contextlib.ExitStack() as stack:
        pool = stack.enter_context(_pool(setup, jobs)) if jobs > 1 and len(requests) > 1 else None
        sim = stack.enter_context(Simulation(load_workcell(scene)))
        world = Cell(sim, geo, recipe, cache=cache, at_spots=bodies)
        found = _Runner(pool, world, cache).run(list(requests), say)
    return [tuple(r) for r in found]


def element_neighbours(world: Cell) -> dict[str, list[str]]:
    """Each element's neighbours (elements it makes an assembly with), in recipe order."""
    order = list(world.units)
    out: dict[str, list[str]] = {b: [] for b in order}
    for site in world.geo.sites:
        a = world.unit_of[site.component]
        b = world.unit_of[world.host[site.bracket]]
        if a != b:
            out[a].append(b)
            out[b].append(a)
    return {k: sorted(set(v), key=order.index) for k, v in out.items()}


def move_context(
    neighbours: dict[str, list[str]], body: str, anchors: Sequence[str] | None
) -> tuple[str, ...]:
    """The elements in the object when ``body`` moves in, at the fewest: its first
    neighbour (which may be the anchor) when any element may be; with one possible
    anchor, the anchor and the shortest chain of elements from it to a neighbour of
    ``body`` (just the anchor when it is one), since the anchor is always there."""
    if anchors is None or len(anchors) != 1 or not neighbours[body]:
        return tuple(neighbours[body][:1])
    anchor = anchors[0]
    came: dict[str, str | None] = {anchor: None}
    frontier = [anchor]
    while frontier:
        step: list[str] = []
        for a in frontier:
            if a in neighbours[body]:
                chain = [a]
                while (before := came[chain[-1]]) is not None:
                    chain.append(before)
                return tuple(reversed(chain))
            for b in neighbours[a]:
                if b != body and b not in came:
                    came[b] = a
                    step.append(b)
        frontier = step
    return tuple(neighbours[body][:1])  # not joined to the anchor: the optimistic one


def why_not_carried_out(s: Survey, anchors: Sequence[str] | None = None) -> str:
    """Why the recipe cannot be carried out in this cell, or "" when it can: some
    anchor (of ``anchors``, default every element) is placed on the pedestal with its
    brackets in the object's bay, and every other element has a spot where its
    transfer, its brackets' transfers, its move and its retreat all work."""
    ok = {(r.key.kind, r.key.part, r.key.spot): r.ok for _op, r in s.entries}
    candidates = [b for b, _h in s.hosted if anchors is None or b in anchors]
    if not candidates:
        return "no element may be the anchor in this cell"
    stuck = {b: _no_spot(s, ok, b, brackets) for b, brackets in s.hosted}
    reasons = []
    for anchor in candidates:
        brackets = dict(s.hosted)[anchor]
        if not ok.get(("transfer", anchor, "object")):
            reasons.append(f"anchor {anchor}: its transfer onto the pedestal is impossible")
            continue
        if not all(ok.get(("transfer", b, "object")) for b in brackets):
            reasons.append(
                f"anchor {anchor}: a bracket's transfer to the object's bay is impossible"
            )
            continue
        others = [stuck[b] for b, _h in s.hosted if b != anchor and stuck[b]]
        if not others:
            return ""
        reasons.append(f"anchor {anchor}: {others[0]}")
    return "; ".join(reasons)


def _no_spot(s: Survey, ok: dict, body: str, brackets: Sequence[str]) -> str:
    """Why no spot works for an element's transfer, brackets, move and retreat, or ""."""
    for spot in s.spots:
        needed = [("transfer", body, spot), ("move", body, spot)]
        needed += [("transfer", b, spot) for b in brackets]
        if s.hold:
            needed.append(("retreat", body, spot))
        if all(ok.get(k) for k in needed):
            return ""
    return f"{body}: no spot where its transfer, its brackets, its move and its retreat all work"


NOMINAL = {t.kind: dict(t.agents)["robot"] for t in DEFAULT_OPERATIONS if "robot" in dict(t.agents)}
"""The nominal robot seconds of each kind of operation, for comparison."""


def nominal(kind: str) -> float | None:
    """The nominal robot time of a kind (the hold's robot share for a retreat: none)."""
    return NOMINAL.get(kind) if kind != "retreat" else None


def survey_document(s: Survey, samples: float | None = None) -> dict[str, Any]:
    """The survey as one JSON-ready document; each ``ok`` operation's timed
    trajectory sampled at ``samples`` Hz when given."""
    cell = s.cell
    lo, hi = world_box(cell.collaborative_region)
    return {
        "task": s.task,
        "recipe": s.recipe,
        "world_from_base": [[round(v, 9) for v in row] for row in s.world_from_base],
        "limits": {
            "velocity": list(cell.robot.limits.velocity),
            "acceleration": list(cell.robot.limits.acceleration),
        },
        "collaborative_tcp_speed": cell.collaborative_tcp_speed,
        "collaborative_region": {"min": lo.tolist(), "max": hi.tolist()},
        "insertion_speed": cell.motion.insertion_speed,
        "operations": [_entry(op_id, r, samples) for op_id, r in s.entries],
    }


def _entry(op_id: str, r: MotionResult, samples: float | None) -> dict[str, Any]:
    """One operation instance of the document."""
    e: dict[str, Any] = {
        "id": op_id,
        "kind": r.key.kind,
        "part": r.key.part,
        "spot": r.key.spot,
        "bay": r.key.bay,
        "turn": r.key.turn,
        "context": list(r.key.context),
        "status": r.status.value,
        "reason": r.reason,
        "duration": round(r.duration, 4),
        "nominal": nominal(r.key.kind),
        "segments": [{"label": g.label, "duration": round(g.duration, 4)} for g in r.segments],
        "zones": list(r.zones),
        "neutral_time": round(r.neutral_time, 4),
        "grasp": r.grasp,
        "bound": round(r.bound, 4),
        "checks": {
            "velocity": r.checks.velocity,
            "acceleration": r.checks.acceleration,
            "cap": r.checks.cap,
            "retimed": r.checks.retimed,
            "excess": r.checks.excess,
        },
        "compute": {
            "planning": round(r.compute.planning, 4),
            "timing": round(r.compute.timing, 4),
            "certification": round(r.compute.certification, 4),
        },
    }
    if samples and r.ok:
        t, q = trajectory(r, samples)
        # Nine decimals: finite differences of the samples at 100 Hz stay within 1e-5 of
        # the true velocity and acceleration (six would add 1 % to an acceleration).
        e["trajectory"] = {"t": [round(float(v), 9) for v in t], "q": np.round(q, 9).tolist()}
    return e


def survey_table(doc: dict[str, Any]) -> str:
    """The document as a table, one line per operation instance, and a summary."""
    lines = [
        f"{doc['task']}: recipe {doc['recipe']}, {len(doc['operations'])} operation instances",
        f"{'id':<24} {'spot':<8} {'bay':>3} {'turn':>4} {'status':<10} {'s':>7} {'nominal':>7} "
        f"{'neutral':>7} {'ratio':>5} {'compute':>7}  segments / reason",
    ]
    for e in doc["operations"]:
        comp = sum(e["compute"].values())
        ratio = e["duration"] / e["bound"] if e["bound"] else 0.0
        segs = " ".join(f"{g['label']} {g['duration']:.2f}" for g in e["segments"])
        tail = segs if e["status"] == "ok" else e["reason"][:140]
        lines.append(
            f"{e['id']:<24} {e['spot']:<8} {'' if e['bay'] is None else e['bay']:>3} "
            f"{e['turn']:>4} {e['status']:<10} {e['duration']:>7.2f} {e['nominal'] or 0:>7.1f} "
            f"{e['neutral_time']:>7.2f} {ratio:>5.2f} {comp:>7.2f}  {tail}"
        )
    lines.extend(survey_summary(doc))
    return "\n".join(lines)


def survey_summary(doc: dict[str, Any]) -> list[str]:
    """The survey's figures: statuses, compute, the sampled checks, neutral share."""
    ops = doc["operations"]
    ok = [e for e in ops if e["status"] == "ok"]
    out = [f"ok {len(ok)} of {len(ops)}; impossible {len(ops) - len(ok)}"]
    if not ok:
        return out
    planned = [e for e in ops if sum(e["compute"].values()) > 0]
    for stage in ("planning", "timing", "certification"):
        vals = [e["compute"][stage] for e in planned]
        out.append(
            f"compute {stage}: median {statistics.median(vals):.3f} s, worst {max(vals):.3f} s"
        )
    comp = [sum(e["compute"].values()) for e in planned]
    out.append(
        f"compute per operation: median {statistics.median(comp):.3f} s, worst {max(comp):.3f} s"
    )
    for key in ("velocity", "acceleration", "cap"):
        out.append(f"worst sampled {key} ratio: {max(e['checks'][key] for e in ok):.6f}")
    retimed = sum(e["checks"]["retimed"] for e in ok)
    excess = max(e["checks"]["excess"] for e in ok)
    out.append(f"edges re-timed: {retimed}; largest first-timing excess {excess * 100:.3f} %")
    share = sum(e["neutral_time"] for e in ok) / sum(e["duration"] for e in ok)
    out.append(f"share of time to and from neutral: {share * 100:.1f} %")
    ratios = [e["duration"] / e["bound"] for e in ok if e["bound"]]
    out.append(
        f"duration / joint-limit bound: median {statistics.median(ratios):.2f}, "
        f"min {min(ratios):.2f}, max {max(ratios):.2f}"
    )
    for kind in ("transfer", "move", "retreat"):
        d = [e["duration"] for e in ok if e["kind"] == kind]
        if d:
            base = nominal(kind)
            out.append(
                f"{kind}: {len(d)} ok, {min(d):.2f}-{max(d):.2f} s, median {statistics.median(d):.2f} s"
                + (f" (nominal {base:.1f} s)" if base else "")
            )
    return out
