"""Every robot operation of one recipe, planned over every candidate spot: a survey.

What ``coassembly motion`` runs. Every robot operation of the recipe is planned over
every candidate spot: each body's transfer to each build spot and, as the anchor,
onto the pedestal; each bracket's transfer to its host's bay at each spot and, for an
anchor's brackets, to the object's bay; each element's move from each spot, with its
retreat when the robot holds it (``fixtures_hold: false``). An element's turn on its
cradle is one choice for its transfer, its brackets and its move: the first of 0 and
180 degrees for which both its transfer and its move work. A move's context is one
neighbour in place, the first in recipe order (the optimistic context of the
motion-schedule loop).

:func:`survey_document` turns a :class:`Survey` into the JSON document
(``docs/motion.md``), :func:`survey_table` into the summary table, and
:func:`why_not_carried_out` says whether the recipe can be carried out in this cell.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Sequence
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
) -> Survey:
    """Every robot operation of ``recipe`` (module docstring), planned in ``scene``;
    with ``cache``, each operation planned once (:mod:`tmp.motion.cache`).

    ``anchors``, the elements the fixture can hold (:mod:`tmp.motion.anchors`; None:
    any), leave out what no plan asks for: the pedestal transfer of an element that
    cannot be the anchor, the object's bay for its brackets, and the spot operations of
    an element that is the only possible anchor (it is never moved)."""
    say = progress or (lambda _m: None)
    cell = load_workcell(scene)
    geo = object_geometry(task, design)
    hold = not cell.fixtures_hold
    spots = tuple(s.name for s in cell.build_spots)
    out: list[tuple[str, MotionResult]] = []
    bodies = [u.body for u in geo.units(recipe)]
    anchor_ok = {b: anchors is None or b in anchors for b in bodies}
    moved = {b: anchors is None or tuple(anchors) != (b,) for b in bodies}
    with Simulation(cell) as sim:
        world = Cell(sim, geo, recipe, cache=cache, at_spots=[b for b in bodies if moved[b]])
        neighbours = element_neighbours(world)
        turns: dict[tuple[str, str], int] = {}
        for body in world.units:
            for spot in spots if moved[body] else ():
                turn, found = _element_at(world, body, spot, neighbours[body][:1], hold, say)
                turns[(body, spot)] = turn
                out += found
            if anchor_ok[body]:
                out.append((ids.transfer_op(body, ids.OBJECT), world.transfer_anchor(body)))
            say(f"{task.name}: {body}: its transfers and moves planned")
        for bracket, host in recipe.hosts:
            body = world.unit_of[host]
            op = ids.transfer_op(bracket, ids.at_host(host, ids.SPOT))
            for spot in spots if moved[body] else ():
                out.append((op, world.transfer_to_bay(bracket, spot, turns[(body, spot)])))
            if anchor_ok[body]:
                into = ids.transfer_op(bracket, ids.at_host(host, ids.OBJECT))
                out.append((into, world.transfer_to_bay(bracket, ids.OBJECT)))
            say(f"{task.name}: {bracket}: its transfers planned")
        hosted = tuple(
            (body, tuple(b for b, h in recipe.hosts if world.unit_of[h] == body))
            for body in world.units
        )
        base = tuple(tuple(float(v) for v in row) for row in sim.world_from_base)
    return Survey(task.name, recipe.id, tuple(out), cell, base, hosted, spots, hold)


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
        found.append((f"retreat:{body}", m[1]))  # the hold's robot part (no id yet)
    return turn, found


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
