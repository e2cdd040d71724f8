"""The operations model: a recipe's candidate operations, guarded by choices.

This turns the physical model of DESIGN.md into a generic :class:`cpsat.SchedulingModel`
that the scheduler takes without knowing furniture, plus :class:`OpInfo` records that
keep each operation's furniture meaning (element, bracket, assembly, location) for
graphs and reports. ``docs/operations.md`` states the model and its assumptions.

Choices (CP-SAT decides them):

- ``anchor``: the element built in place in the object area; nothing moves it;
- ``spot:E``: where element E is built: a build spot, ``object`` (exactly when E is the
  anchor) or ``direct`` (an element hosting no bracket goes straight from storage: its
  transfer is its move, counted once);
- order literals ``P<move:E``: neighbour placement P ends before E's move starts; the
  mating and holding rules are stated over them.
"""

from __future__ import annotations

import itertools
import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cache, cached_property

import networkx as nx

from asp.design import Design
from asp.geometry import object_direction
from asp.recipes import Recipe
from asp.task import OperationTemplate, Task, Vec3
from cpsat import (
    AfterOneOf,
    Agent,
    AgentOption,
    Choice,
    Forbidden,
    Guard,
    IdleBefore,
    Operation,
    OrderLiteral,
    Precedence,
    Resource,
    SchedulingModel,
    Span,
    solve,
)
from tmp.errors import TmpError
from tmp.scene import Scene

SPOTS = "build_spots"
"""str: The resource that pools the scene's build spots (see assign_spots)."""

MATING_TOLERANCE_DEG = 15.0
"""float: Two insertion directions closer than this can be mated by one straight move."""

SAME_DIRECTION_DEG = 1e-6
"""float: Directions closer than this are one approach."""


class OperationsError(TmpError):
    """The operations model cannot be built: an operation has no template or agent."""


@dataclass(frozen=True)
class OpInfo:
    """What one candidate operation means in the assembly."""

    id: str
    kind: str  # transfer, move, hold, snap, position_screw, fasten_screw
    subtask: str  # "build:E" or "assembly:A"
    element: str  # the element built, moved, or (for assemblies) the host's element
    where: str  # build_spot, object
    spot: str | None = None  # the build spot, for operations at one
    bracket: str | None = None
    assembly: str | None = None
    component: str | None = None  # the body transferred
    screw: str | None = None
    label: str = ""
    host: str | None = None  # for an assembly made only under one host: that host


@dataclass(frozen=True)
class MatingRule:
    """An order that would need an impossible move, forbidden with its reason."""

    element: str
    neighbours: tuple[str, ...]  # forbidden while all of these are in place
    reason: str
    hosts: tuple[tuple[str, str], ...] = ()  # (bracket, host) under which it applies
    approach: str | None = None  # only when the element moves along this approach


@dataclass(frozen=True)
class HostCut:
    """Hosts that may not all hold, and why (a flat that could not be joined)."""

    hosts: tuple[tuple[str, str], ...]  # (bracket, host)
    reason: str


@dataclass(frozen=True)
class AssemblyInfo:
    """One assembly of the recipe: its id, the two elements, the insertion direction."""

    id: str
    bracket: str
    slot: str
    host: str | None  # None when the host is a choice
    other: str
    attach_point: str
    directions: tuple[Vec3, ...]  # the other's insertion directions, object frame; () if none


@dataclass(frozen=True)
class OperationsModel:
    """A recipe's candidate operations as a scheduling model, with their meaning."""

    task: str
    recipe: Recipe | None  # None when the hosts are choices of the model
    model: SchedulingModel
    info: tuple[OpInfo, ...]
    assemblies: tuple[AssemblyInfo, ...]
    mating: tuple[MatingRule, ...]
    neighbours: tuple[tuple[str, tuple[str, ...]], ...]  # possible neighbours
    candidates: tuple[tuple[str, tuple[str, ...]], ...] = ()  # bracket -> its possible hosts
    spots: tuple[str, ...] = ()  # the scene's build spots, pooled as one resource
    units: tuple[tuple[str, str], ...] = ()  # member of a flat -> the flat (its base)
    cuts: tuple[HostCut, ...] = ()  # host choices under which a flat cannot be joined

    def unit(self, component: str) -> str:
        """The element a component is placed with: its flat, or itself."""
        return self._unit_of.get(component, component)

    def op(self, op_id: str) -> OpInfo:
        """The meaning of one operation."""
        return self._info_by_id[op_id]

    @cached_property
    def _info_by_id(self) -> dict[str, OpInfo]:
        return {i.id: i for i in self.info}

    @cached_property
    def _unit_of(self) -> dict[str, str]:
        return dict(self.units)

    def options(self, choice: str) -> tuple[str, ...]:
        """The options of one choice of the model (``anchor``, ``approach:E``, ...); ()
        when there is no such choice."""
        return self._options.get(choice, ())

    @cached_property
    def _options(self) -> dict[str, tuple[str, ...]]:
        return {c.name: c.options for c in self.model.choices}

    def rules_of(self, element: str) -> tuple[MatingRule, ...]:
        """The mating rules of one element's move."""
        return self._rules_of.get(element, ())

    @cached_property
    def _rules_of(self) -> dict[str, tuple[MatingRule, ...]]:
        grouped: dict[str, list[MatingRule]] = defaultdict(list)
        for r in self.mating:
            grouped[r.element].append(r)
        return {e: tuple(rs) for e, rs in grouped.items()}


def template_for(
    task: Task,
    kind: str,
    where: str,
    bracket: str | None = None,
    slot: str | None = None,
    component: str | None = None,
) -> OperationTemplate:
    """The most specific template matching an operation (later wins among equals)."""
    best: OperationTemplate | None = None
    for t in task.operations:
        if t.kind != kind or t.where not in ("any", where):
            continue
        if t.bracket is not None and t.bracket != bracket:
            continue
        if t.slot is not None and t.slot != slot:
            continue
        if t.component is not None and t.component != component:
            continue
        if best is None or t.specificity() >= best.specificity():
            best = t
    if best is None:
        what = " ".join(x for x in (bracket, slot, component) if x)
        raise OperationsError(
            f"{task.path}: operations: no template for {kind} of {what or 'anything'} at {where}"
        )
    return best


def _options(t: OperationTemplate, scene: Scene) -> tuple[AgentOption, ...]:
    names = {a.name for a in scene.agents} | {a.kind for a in scene.agents}
    usable = [(a, s) for a, s in t.agents if a in names]
    if t.joint:
        if len(usable) < len(t.agents):
            missing = ", ".join(a for a, _ in t.agents if a not in names)
            raise OperationsError(f"the scene has no agent for the joint {t.kind} ({missing})")
        return (AgentOption(tuple(a for a, _ in usable), max(s for _, s in usable)),)
    if not usable:
        raise OperationsError(
            f"the scene has none of the agents that can do {t.kind}: {', '.join(a for a, _ in t.agents)}"
        )
    return tuple(AgentOption((a,), s) for a, s in usable)


def _angle(a: Vec3, b: Vec3) -> float:
    dot = sum(x * y for x, y in zip(a, b, strict=True))
    na = math.sqrt(sum(x * x for x in a))
    nb = math.sqrt(sum(x * x for x in b))
    return math.degrees(math.acos(max(-1.0, min(1.0, dot / (na * nb)))))


def _fmt(v: Vec3) -> str:
    # round first so that a tiny negative never prints as -0.00
    return "(" + ", ".join(f"{round(x, 2) + 0.0:+.2f}" for x in v) + ")"


def assembly_id(bracket: str, component: str, attach_point: str) -> str:
    """The id of the assembly made at a connection: ``T1:D_1.top``."""
    return f"{bracket}:{component}.{attach_point}"


def build_operations(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe | None = None,
    candidates: dict[str, tuple[str, ...]] | None = None,
    anchors: tuple[str, ...] | None = None,
) -> OperationsModel:
    """The candidate operations in one scene, for one recipe or a choice of recipes.

    With ``recipe``, every bracket has its host. Otherwise ``candidates`` maps each
    bracket to the components that may host it (by default every component it joins)
    and the host is a choice ``host:X`` inside the model, every operation guarded by
    the hosts it depends on. ``anchors`` restricts the anchor choice.

    Raises
    ------
    OperationsError
        When an operation has no template or the scene lacks the agents it needs.
    """
    if recipe is not None:
        cand = {b: (h,) for b, h in recipe.hosts}
    else:
        joined = {
            b: tuple(sorted({c.component for c in design.joined(b)})) for b, _t in design.brackets
        }
        cand = {
            b: tuple(candidates[b]) if candidates and b in candidates else joined[b] for b in joined
        }
    spots = [s.name for s in scene.build_spots]
    elements = [n for n, _k, _c in design.components]
    kind_of = {n: k for n, k, _c in design.components}
    placements = {p.name: p for p in task.layout} if task.layout is not None else {}
    config_of = {n: c for n, _k, c in design.components}
    configs = {c.name: c for c in task.configurations}
    conn_slot = {(c.bracket, c.component): (c.slot, c.attach_point) for c in design.connections}
    may_host = {e: [b for b, _t in design.brackets if e in cand[b]] for e in elements}
    # Components that share one slot are joined at a build spot and placed as one flat
    # (docs/operations.md, Flats): from here on "element" means a solo component or a
    # flat, named by its base; members of a flat keep their own transfers and builds.
    unit_of = flat_units(design)
    members: dict[str, list[str]] = defaultdict(list)
    for e in elements:
        members[unit_of.get(e, e)].append(e)
    elements = [e for e in elements if e in members]

    def unit(c: str) -> str:
        return unit_of.get(c, c)

    ops: list[Operation] = []
    info: list[OpInfo] = []
    prec: list[Precedence] = []
    after: list[AfterOneOf] = []
    choices: list[Choice] = []
    forbidden: list[Forbidden] = []
    spans: list[Span] = []
    orders: dict[str, OrderLiteral] = {}

    def add(op: Operation, meaning: OpInfo) -> str:
        ops.append(op)
        info.append(meaning)
        return op.id

    def durations(kind: str, where: str, **filters: str | None) -> tuple[AgentOption, ...]:
        return _options(template_for(task, kind, where, **filters), scene)

    def add_screws(
        prefix: str,
        suffix: str,
        where: str,
        zone: str,
        guard: tuple[Guard, ...],
        what: tuple[str, str, str],
        owner: tuple[str, str, str, str | None],
        place: str,
        snap: str,
        host: str | None = None,
    ) -> list[str]:
        """Position and fasten each screw of one connection, after its snap; the screws
        of one connection are interchangeable, so they go in order (a sound symmetry
        break). Returns the fasten operations."""
        btype, slot, kind = what
        subtask, element, bracket, assembly = owner
        fastens: list[str] = []
        for k, screw in enumerate(_screws(task, btype, slot), 1):
            ids = (f"position:{prefix}:{k}{suffix}", f"fasten:{prefix}:{k}{suffix}")
            for op_id, op_kind, verb in zip(
                ids, ("position_screw", "fasten_screw"), ("position", "fasten"), strict=True
            ):
                add(
                    Operation(
                        op_id,
                        op_kind,
                        durations(op_kind, where, bracket=btype, slot=slot, component=kind),
                        (zone,),
                        guard,
                        f"{verb} {screw}",
                    ),
                    OpInfo(
                        op_id,
                        op_kind,
                        subtask,
                        element,
                        where,
                        bracket=bracket,
                        assembly=assembly,
                        screw=screw,
                        host=host,
                        label=f"{verb} {screw} {place}",
                    ),
                )
            prec.extend([Precedence(snap, ids[0]), Precedence(ids[0], ids[1])])
            if k > 1:
                prec.extend(
                    [
                        Precedence(f"position:{prefix}:{k - 1}{suffix}", ids[0]),
                        Precedence(f"fasten:{prefix}:{k - 1}{suffix}", ids[1]),
                    ]
                )
            fastens.append(ids[1])
        return fastens

    def hosting(x: str, h: str) -> tuple[Guard, ...]:
        """The guard "H hosts X": nothing when the host is fixed."""
        return (Guard.pick(f"host:{x}", h),) if len(cand[x]) > 1 else ()

    for x in sorted(cand):
        if len(cand[x]) > 1:
            choices.append(Choice(f"host:{x}", cand[x]))
    # A flat is built at a spot: it is never the anchor.
    anchor_options = tuple(
        e for e in (anchors if anchors is not None else elements) if members.get(e) == [e]
    )
    if not anchor_options:
        raise OperationsError(
            "no element may be the anchor: "
            + (
                f"{', '.join(anchors or ())} are parts of flats (joined at a spot, never the anchor)"
                if anchors is not None
                else "every component is part of a flat"
            )
        )
    choices.append(Choice("anchor", anchor_options))

    # ------------------------------------------------------------- build sub-tasks
    # An element is built at a build spot (the span below picks which) or, as the
    # anchor, in the object. While one element holds a spot nothing else is built
    # there, so the zone of "the spot where E is built" is E's own zone build:E.
    placed: dict[str, list[str]] = defaultdict(list)  # element -> ops that put it in place
    bodies: dict[tuple[str, str], str] = {}  # (component, spot|object) -> its transfer
    bracket_snaps: dict[str, list[str]] = defaultdict(list)  # bracket -> its snaps on a host
    build_zones: list[str] = []
    for e in elements:
        kind = kind_of[e]
        is_anchor = Guard.pick("anchor", e)
        variants: list[tuple[str, tuple[Guard, ...]]] = [
            ("spot", (~is_anchor,) if e in anchor_options else ())
        ]
        if e in anchor_options:
            variants.append(("object", (is_anchor,)))
        forced = len(members[e]) > 1 or any(len(cand[x]) == 1 for x in may_host[e])
        if not forced:
            # An element that may host nothing may go straight from storage: that
            # transfer is its move, counted once.
            choices.append(Choice(f"route:{e}", ("spot", "direct")))
            variants[0] = ("spot", (*variants[0][1], Guard.pick(f"route:{e}", "spot")))
            for x in may_host[e]:
                forbidden.append(
                    Forbidden(
                        (Guard.pick(f"route:{e}", "direct"), *hosting(x, e)),
                        f"{e} hosts {x}, so it is built at a spot",
                    )
                )
        ends: list[str] = []
        for loc, g in variants:
            where = "object" if loc == "object" else "build_spot"
            zone = "object" if loc == "object" else f"build:{e}"
            if zone != "object":
                build_zones.append(zone)
            starts: list[str] = []
            for m in members[e]:
                mkind = kind_of[m]
                body = add(
                    Operation(
                        f"transfer:{m}@{loc}",
                        "transfer",
                        durations("transfer", where, component=mkind),
                        ("storage", zone),
                        g,
                        f"transfer {m}",
                    ),
                    OpInfo(
                        f"transfer:{m}@{loc}",
                        "transfer",
                        f"build:{m}",
                        m,
                        where,
                        component=m,
                        label=f"transfer {m}",
                    ),
                )
                bodies[(m, loc)] = body
                if loc == "object":
                    placed[e].append(body)
                starts.append(body)
                ends.append(body)
                for x in may_host[m]:
                    btype = design.type_of(x)
                    slot, _ap = conn_slot[(x, m)]
                    gx = (*g, *hosting(x, m))
                    at = f"{m}/{loc}"
                    tx = add(
                        Operation(
                            f"transfer:{x}@{at}",
                            "transfer",
                            durations("transfer", where, bracket=btype, slot=slot),
                            ("storage", zone),
                            gx,
                            f"transfer {x}",
                        ),
                        OpInfo(
                            f"transfer:{x}@{at}",
                            "transfer",
                            f"build:{m}",
                            m,
                            where,
                            bracket=x,
                            label=f"transfer {x}",
                        ),
                    )
                    starts.append(tx)
                    snap = add(
                        Operation(
                            f"snap:{x}@{at}",
                            "snap",
                            durations("snap", where, bracket=btype, slot=slot, component=mkind),
                            (zone,),
                            gx,
                            f"snap {x}",
                        ),
                        OpInfo(
                            f"snap:{x}@{at}",
                            "snap",
                            f"build:{m}",
                            m,
                            where,
                            bracket=x,
                            label=f"snap {x} on {m}",
                        ),
                    )
                    bracket_snaps[x].append(snap)
                    prec += [
                        Precedence(body, snap, reason=f"{m} is there before {x} is snapped on"),
                        Precedence(tx, snap),
                    ]
                    ends.append(snap)
                    ends += add_screws(
                        x,
                        f"@{at}",
                        where,
                        zone,
                        gx,
                        (btype, slot, mkind),
                        (f"build:{m}", m, x, None),
                        f"in {x}",
                        snap,
                    )
            if loc == "spot" and spots:
                spans.append(
                    Span(
                        f"spot:{e}",
                        tuple(starts),
                        (f"move:{e}",),
                        (SPOTS,),
                        g,
                        f"a build spot holds {e} from its first transfer until it moves",
                    )
                )
        mg = (~is_anchor,) if e in anchor_options else ()
        move = add(
            Operation(
                f"move:{e}",
                "move",
                durations("move", "object", component=kind),
                ("object",),
                mg,
                f"move {e}",
            ),
            OpInfo(
                f"move:{e}",
                "move",
                f"build:{e}",
                e,
                "object",
                label=f"move {_with(e, members[e])} into the object",
            ),
        )
        placed[e].append(move)
        prec += [Precedence(b, move, reason=f"{e} is built before it moves") for b in ends]
        if not scene.fixtures_hold:
            add(
                Operation(
                    f"hold:{e}",
                    "hold",
                    durations("hold", "object", component=kind),
                    ("object",),
                    mg,
                    f"hold {e}",
                ),
                OpInfo(
                    f"hold:{e}",
                    "hold",
                    f"build:{e}",
                    e,
                    "object",
                    label=f"robot holds {e} while it is fixed",
                ),
            )
            prec.append(
                # The robot does not let go between placing the element and holding it.
                Precedence(
                    move, f"hold:{e}", reason=f"the robot holds {e} as it places it", max_lag=0.0
                )
            )

    def literal(p: str, e: str) -> Guard:
        name = f"{p}<move:{e}"
        if name not in orders:
            orders[name] = OrderLiteral(name, p, f"move:{e}")
        return Guard.order(name)

    # ---------------------------------------------------------- assembly sub-tasks
    # A connection of bracket X to component C is an assembly unless C hosts X.
    asm_infos: list[AssemblyInfo] = []
    requirements: dict[str, list[_Requirement]] = defaultdict(list)
    # flat -> (bracket, host, component, the component's insertion directions)
    inner: dict[str, list[tuple[str, str, str, tuple[Vec3, ...]]]] = defaultdict(list)
    for conn in design.connections:
        x, c = conn.bracket, conn.component
        others = [h for h in cand[x] if h != c]
        if not others:
            continue
        aid = assembly_id(x, c, conn.attach_point)
        directions: tuple[Vec3, ...] = ()
        if c in placements:
            spec = next(
                s for s in configs[config_of[c]].attach if s.attach_point == conn.attach_point
            )
            directions = tuple(object_direction(placements[c], d) for d in spec.insertions)
        fixed_host = others[0] if len(cand[x]) == 1 else None
        asm_infos.append(
            AssemblyInfo(aid, x, conn.slot, fixed_host, c, conn.attach_point, directions)
        )
        btype = design.type_of(x)
        kind = kind_of[c]
        if all(unit(h) != unit(c) for h in others):
            ga = (~Guard.pick(f"host:{x}", c),) if c in cand[x] and len(cand[x]) > 1 else ()
            variants_a = [("", others, ga)]
        else:
            # Some host is in c's flat (the assembly is made at its spot), some may not
            # be: one candidate operation per host.
            variants_a = [(f"@{h}", [h], hosting(x, h)) for h in others]
        for suffix, hosts, ga in variants_a:
            owner = fixed_host or (hosts[0] if suffix else c)
            inside = unit(hosts[0]) == unit(c)
            where = "build_spot" if inside else "object"
            zone = f"build:{unit(c)}" if inside else "object"
            snap = add(
                Operation(
                    f"snap:{aid}{suffix}",
                    "snap",
                    durations("snap", where, bracket=btype, slot=conn.slot, component=kind),
                    (zone,),
                    ga,
                    f"snap {aid}",
                ),
                OpInfo(
                    f"snap:{aid}{suffix}",
                    "snap",
                    f"assembly:{aid}",
                    owner,
                    where,
                    bracket=x,
                    assembly=aid,
                    label=f"snap {c}.{conn.attach_point} into {x}"
                    + (" at the spot" if inside else ""),
                    host=hosts[0] if suffix else None,
                ),
            )
            if inside:
                h = hosts[0]
                e = unit(c)
                prec += [
                    Precedence(bodies[(c, "spot")], snap, reason=f"{c} is at the spot"),
                    Precedence(bodies[(h, "spot")], snap, reason=f"{h} is at the spot"),
                    *(
                        Precedence(b, snap, reason=f"{x} is on its host before {aid}")
                        for b in bracket_snaps[x]
                    ),
                ]
                fastens = add_screws(
                    aid,
                    suffix,
                    "build_spot",
                    zone,
                    ga,
                    (btype, conn.slot, kind),
                    (f"assembly:{aid}", owner, x, aid),
                    f"at {aid}",
                    snap,
                    h,
                )
                prec += [
                    Precedence(b, f"move:{e}", reason=f"{e} is joined before it moves")
                    for b in (snap, *fastens)
                ]
                inner[e].append((x, h, c, directions))
                continue
            for p in placed[unit(c)]:
                prec.append(Precedence(p, snap, reason=f"{c} is in place before {aid} is snapped"))
            for h in hosts:
                for p in placed[unit(h)]:
                    prec.append(
                        Precedence(
                            p,
                            snap,
                            hosting(x, h),
                            reason=f"{h} is in place before {aid} is snapped",
                        )
                    )
            prec += [
                Precedence(b, snap, reason=f"{x} is on its host before {aid}")
                for b in bracket_snaps[x]
            ]
            add_screws(
                aid,
                suffix,
                "object",
                "object",
                ga,
                (btype, conn.slot, kind),
                (f"assembly:{aid}", owner, x, aid),
                f"at {aid}",
                snap,
                hosts[0] if suffix else None,
            )
            # The move that makes the assembly: the host's or the component's, whichever
            # is later.
            for h in hosts:
                g = hosting(x, h)
                for mover, other, sign in ((unit(c), unit(h), 1.0), (unit(h), unit(c), -1.0)):
                    if not scene.fixtures_hold:
                        for p in placed[other]:
                            prec.append(
                                Precedence(
                                    f"hold:{mover}",
                                    snap,
                                    (*g, literal(p, mover)),
                                    reason=f"{mover}'s move makes {aid}",
                                )
                            )
                    if directions:
                        ds = tuple(_scaled(d, sign) for d in directions)
                        requirements[mover].append(_Requirement(ds, other, g, aid))

    # A flat is joined at its spot in some order in which every member moves onto the
    # members there along one approach: host choices that leave none are forbidden.
    cuts: list[HostCut] = []
    for e in elements:
        if len(members[e]) > 1:
            # the brackets that join two members, whichever their hosts
            joining = {
                x
                for x, _t in design.brackets
                if len({c.component for c in design.joined(x) if unit(c.component) == e}) > 1
            }
            cuts += _flat_cuts(e, members[e], inner[e], cand, joining)
    for cut in cuts:
        guards = tuple(Guard.pick(f"host:{x}", h) for x, h in cut.hosts if len(cand[x]) > 1)
        # With its hosts fixed, a cut rules out every anchor: no schedule at all.
        for g in [guards] if guards else [(Guard.pick("anchor", a),) for a in anchor_options]:
            forbidden.append(Forbidden(g, cut.reason))

    # ---------------------------------------------- moves after a neighbour, mating
    neighbours: dict[str, set[str]] = defaultdict(set)
    shared: dict[tuple[str, str], list[str]] = defaultdict(list)
    for x, hs in cand.items():
        comps = sorted({unit(c.component) for c in design.joined(x)})
        for h in map(unit, hs):
            for c in comps:
                if c != h:
                    neighbours[h].add(c)
                    neighbours[c].add(h)
        for i, a in enumerate(comps):
            for b in comps[i + 1 :]:
                shared[(a, b)].append(x)
                shared[(b, a)].append(x)
    fixed = all(len(h) == 1 for h in cand.values())
    for e in elements:
        ns = sorted(neighbours[e])
        if not ns:
            continue
        if fixed:
            after.append(
                AfterOneOf(
                    f"move:{e}",
                    tuple(p for n in ns for p in placed[n]),
                    reason=f"{e} moves after at least one neighbour is in place",
                )
            )
            continue
        # With host choices, the neighbour a move follows is a choice of its own, and it
        # must be a neighbour under the hosts chosen.
        opts = (*ns, "none") if e in anchor_options else tuple(ns)
        choices.append(Choice(f"parent:{e}", opts))
        if e in anchor_options:
            forbidden.append(
                Forbidden(
                    (~Guard.pick("anchor", e), Guard.pick(f"parent:{e}", "none")),
                    f"{e} moves after a neighbour",
                )
            )
        for n in ns:
            gp = Guard.pick(f"parent:{e}", n)
            if e in anchor_options:
                forbidden.append(
                    Forbidden((Guard.pick("anchor", e), gp), f"the anchor {e} does not move")
                )
            for p in placed[n]:
                prec.append(
                    Precedence(
                        p,
                        f"move:{e}",
                        (gp,),
                        reason=f"{e} moves after its neighbour {n} is in place",
                    )
                )
            per_bracket = [[h for h in cand[x] if unit(h) not in (e, n)] for x in shared[(e, n)]]
            if all(per_bracket):
                for combo in itertools.product(*per_bracket):
                    guards = (
                        gp,
                        *(
                            Guard.pick(f"host:{x}", h)
                            for x, h in zip(shared[(e, n)], combo, strict=True)
                        ),
                    )
                    forbidden.append(
                        Forbidden(guards, f"{n} is not a neighbour of {e} under these hosts")
                    )

    mating: list[MatingRule] = []

    def forbid(rule: MatingRule, guards: tuple[Guard, ...]) -> None:
        mating.append(rule)
        for ps in itertools.product(*(placed[o] for o in rule.neighbours)):
            lits = sorted({literal(p, rule.element) for p in ps}, key=str)
            forbidden.append(Forbidden(tuple(dict.fromkeys((*guards, *lits))), rule.reason))

    for e in elements:
        reqs = requirements[e]
        if all(len(r.directions) == 1 for r in reqs) and _clustered(reqs):
            # One direction each: a move is impossible exactly when two of them disagree.
            for r1, r2 in _conflicting_pairs(reqs):
                others = tuple(sorted({r1.other, r2.other}))
                guards = tuple(dict.fromkeys((*r1.guards, *r2.guards)))
                reason = (
                    f"{e} cannot mate with {' and '.join(others)} in one move: {r1.assembly} "
                    f"needs the approach {_fmt(r1.directions[0])}, {r2.assembly} needs "
                    f"{_fmt(r2.directions[0])}"
                )
                forbid(MatingRule(e, others, reason, _host_pairs(guards)), guards)
            continue
        # A slot open in several ways: sets of three or more can conflict whose pairs
        # agree, so the move's approach is a choice, and each assembly forbids the
        # approaches it does not admit while its other element is in place.
        if _one_approach([r.directions for r in reqs]):
            continue
        approaches = _distinct([d for r in reqs for d in r.directions], SAME_DIRECTION_DEG)
        labels = [_fmt(d) for d in approaches]
        choices.append(Choice(f"approach:{e}", tuple(labels)))
        for r in reqs:
            for d, label in zip(approaches, labels, strict=True):
                if _admits(r, d):
                    continue
                reason = (
                    f"{e} cannot approach along {label} with {r.other} in place: "
                    f"{r.assembly} needs {_fmt_all(r.directions)}"
                )
                rule = MatingRule(e, (r.other,), reason, _host_pairs(r.guards), label)
                forbid(rule, (Guard.pick(f"approach:{e}", label), *r.guards))

    agents = tuple(Agent(a.name, a.kind) for a in scene.agents)
    model = SchedulingModel(
        agents=agents,
        operations=tuple(ops),
        choices=tuple(choices),
        precedences=tuple(prec),
        after_one_of=tuple(after),
        zones=(*scene.zones, *build_zones),
        # The spots are interchangeable for the schedule (no duration depends on which
        # one): one pool of capacity len(spots) is exact, since intervals that never
        # overlap more than k at a time can always be given k spots (assign_spots), and
        # it spares the solver the k! relabellings of identical spots.
        resources=(Resource(SPOTS, len(spots)),) if spots else (),
        spans=tuple(spans),
        orders=tuple(orders.values()),
        forbidden=tuple(forbidden),
    )
    return OperationsModel(
        task.name,
        recipe,
        model,
        tuple(info),
        tuple(asm_infos),
        tuple(mating),
        tuple((e, tuple(sorted(neighbours[e]))) for e in elements),
        tuple(sorted(cand.items())),
        tuple(spots),
        tuple(sorted(unit_of.items())),
        tuple(cuts),
    )


def flat_units(design: Design) -> dict[str, str]:
    """The flats of a design: each component that shares one slot with another (the
    abutting corners of two panels in a straight edge slot), mapped to its flat's
    base, the member that shares slots with the most others (then the first by name).

    Such components are joined at a build spot and placed as one: each of them alone
    would have to slide into slots on opposite edges at once.
    """
    parent: dict[str, str] = {}

    def root(c: str) -> str:
        while parent.get(c, c) != c:
            c = parent[c]
        return c

    partners: dict[str, set[str]] = defaultdict(set)
    by_slot: dict[tuple[str, str], list[str]] = defaultdict(list)
    for conn in design.connections:
        by_slot[(conn.bracket, conn.slot)].append(conn.component)
    for comps in by_slot.values():
        for a, b in itertools.combinations(sorted(set(comps)), 2):
            partners[a].add(b)
            partners[b].add(a)
            parent[root(a)] = root(b)
    flats: dict[str, list[str]] = defaultdict(list)
    for c in partners:
        flats[root(c)].append(c)
    out: dict[str, str] = {}
    for group in flats.values():
        base = min(group, key=lambda c: (-len(partners[c]), c))
        out.update({c: base for c in group})
    return out


def _with(e: str, members: Sequence[str]) -> str:
    rest = [m for m in members if m != e]
    return f"{e} with {', '.join(rest)}" if rest else e


def _flat_cuts(
    flat: str,
    members: Sequence[str],
    inner: Sequence[tuple[str, str, str, tuple[Vec3, ...]]],
    cand: dict[str, tuple[str, ...]],
    joining: set[str],
) -> list[HostCut]:
    """The host choices of a flat's shared brackets under which it cannot be joined.

    ``inner`` lists the assemblies the flat may make at its spot: (bracket, host,
    component, the component's insertion directions). For each choice of hosts of
    those brackets, the members must be connected by them and join in some order in
    which each (after the first) moves onto the members there along one approach.
    """
    brackets = sorted(joining | {x for x, _h, _c, _d in inner})
    cuts: list[HostCut] = []
    for picks in itertools.product(*(cand[x] for x in brackets)):
        host = dict(zip(brackets, picks, strict=True))
        active = [(h, c, ds) for x, h, c, ds in inner if host[x] == h]
        if not _joinable(tuple(members), active):
            joined = nx.Graph([(h, c) for h, c, _ds in active])
            joined.add_nodes_from(members)
            why = (
                "no order of its members moves each onto the others along one approach"
                if nx.is_connected(joined)
                else "they do not join all its members"
            )
            reason = (
                f"the flat {_with(flat, members)} cannot be joined at its spot with "
                + ", ".join(f"{x} on {h}" for x, h in host.items())
                + f": {why}"
            )
            cuts.append(HostCut(tuple(host.items()), reason))
    return cuts


def _joinable(
    members: tuple[str, ...], active: Sequence[tuple[str, str, tuple[Vec3, ...]]]
) -> bool:
    """Whether the members can be joined one by one, each after one it connects to and
    moving onto those already there along one approach (the assemblies ``active``:
    host, component, the component's directions). Dynamic programming over the sets
    joined: a set can be joined when some member can join the rest last."""

    def joins_last(m: str, there: frozenset[str]) -> bool:
        if not any((c == m and h in there) or (h == m and c in there) for h, c, _ds in active):
            return False
        reqs = [ds for h, c, ds in active if c == m and h in there and ds] + [
            tuple(_scaled(d, -1.0) for d in ds)
            for h, c, ds in active
            if h == m and c in there and ds
        ]
        return _one_approach(reqs)

    @cache
    def feasible(joined: frozenset[str]) -> bool:
        return len(joined) == 1 or any(
            joins_last(m, joined - {m}) and feasible(joined - {m}) for m in sorted(joined)
        )

    return feasible(frozenset(members))


@dataclass(frozen=True)
class _Requirement:
    """What one assembly asks of its mover's move: an approach among ``directions``
    (object frame) when ``other`` is in place, under the host ``guards``."""

    directions: tuple[Vec3, ...]
    other: str
    guards: tuple[Guard, ...]
    assembly: str


def _admits(r: _Requirement, d: Vec3) -> bool:
    return _within(r.directions, d)


def _within(directions: Sequence[Vec3], d: Vec3) -> bool:
    """Whether a move along ``d`` suits one of ``directions`` (within the tolerance)."""
    return any(_angle(a, d) <= MATING_TOLERANCE_DEG for a in directions)


def _one_approach(direction_sets: Sequence[Sequence[Vec3]]) -> bool:
    """Whether one of the directions named suits every set (true when there is none)."""
    if not direction_sets:
        return True
    return any(
        all(_within(ds, d) for ds in direction_sets) for dirs in direction_sets for d in dirs
    )


def _conflicting_pairs(
    reqs: Sequence[_Requirement],
) -> list[tuple[_Requirement, _Requirement]]:
    """The pairs of requirements (one direction each) that no one approach suits;
    pairs of one assembly, or whose host guards contradict, never conflict."""
    return [
        (r1, r2)
        for i, r1 in enumerate(reqs)
        for r2 in reqs[i + 1 :]
        if r1.assembly != r2.assembly
        and not _admits(r1, r2.directions[0])
        and not _contradicts(r1.guards, r2.guards)
    ]


def _distinct(ds: Sequence[Vec3], within: float) -> list[Vec3]:
    """The directions of ``ds`` in order, leaving out any ``within`` degrees of an
    earlier one."""
    out: list[Vec3] = []
    for d in ds:
        if all(_angle(d, o) > within for o in out):
            out.append(d)
    return out


def _clustered(reqs: Sequence[_Requirement]) -> bool:
    """Whether any two directions are either the same or more than twice the tolerance
    apart: then a set of assemblies suits one move exactly when each two of them do,
    and pair rules say it all."""
    ds = _distinct([d for r in reqs for d in r.directions], SAME_DIRECTION_DEG)
    return all(
        _angle(a, b) > 2 * MATING_TOLERANCE_DEG for i, a in enumerate(ds) for b in ds[i + 1 :]
    )


def _host_pairs(guards: Sequence[Guard]) -> tuple[tuple[str, str], ...]:
    """The (bracket, host) picks of host guards."""
    return tuple(dict.fromkeys((g.name[len("host:") :], g.option or "") for g in guards))


def _scaled(v: Vec3, k: float) -> Vec3:
    return (k * v[0], k * v[1], k * v[2])


def _fmt_all(ds: Sequence[Vec3]) -> str:
    return " or ".join(_fmt(d) for d in ds)


def _contradicts(*gs: tuple[Guard, ...]) -> bool:
    """Host guards that cannot hold together (one bracket, two hosts)."""
    picks = {}
    for g in itertools.chain(*gs):
        if g.option is not None and not g.negated:
            if picks.get(g.name, g.option) != g.option:
                return True
            picks[g.name] = g.option
    return False


def _screws(task: Task, bracket: str, slot: str) -> list[str]:
    """The screws one connection takes, one entry per screw."""
    return [screw for screw, n in task.screws_for(bracket, slot) for _ in range(n)]


def human_idle_bound(om: OperationsModel, ramp: float = 0.0) -> float:
    """A lower bound on the makespan from the human side, in seconds; 0 when unsure.

    ``ramp`` is a proven idle time of the one human before the work at the build spots
    is done (:func:`ramp_up_idle`); it replaces the head below when larger.

    Valid when transfers and moves are robot-only and every other operation needs a
    human (the default templates). Then, whatever the anchor ``a`` and the hosts:

    - before the first human operation the robots bring at least a body and a bracket
      (a snap needs both; everything else waits for a snap or a move): two transfers
      in a row with one robot, one with several;
    - during the last move every human is idle: the move blocks the object area, and
      every build at a spot is finished before its element moves;
    - the humans share their work: at least its total divided by their number, where
      each bracket costs the least, over its possible hosts, of its build on the host
      (at a spot, or in the object for the anchor) and its assemblies to the others.

    The bound is the least over the anchors of load / humans + head + the shortest
    move of a non-anchor element.
    """
    model = om.model
    kinds = {a.name: a.kind for a in model.agents}
    humans = sum(1 for k in kinds.values() if k == "human")
    robots = sum(1 for k in kinds.values() if k == "robot")
    if not humans or not robots:
        return 0.0
    transfers: list[float] = []
    moves: dict[str, float] = {}
    human: dict[str, float] = {}
    for op in model.operations:
        option_kinds = [{kinds.get(a, a) for a in o.agents} for o in op.options]
        if op.kind in ("transfer", "move"):
            if any(k != {"robot"} for k in option_kinds):
                return 0.0
            shortest = min(o.seconds for o in op.options)
            if op.kind == "transfer":
                transfers.append(shortest)
            else:
                moves[om.op(op.id).element] = shortest
        elif any("human" not in k for k in option_kinds):
            return 0.0
        else:
            human[op.id] = min(
                o.seconds * sum(1 for a in o.agents if kinds.get(a, a) == "human")
                for o in op.options
            )
    if len(transfers) < 2:
        return 0.0
    transfers.sort()
    head = transfers[0] + transfers[1] if robots == 1 else transfers[0]
    if humans == 1:
        head = max(head, ramp)
    cand = dict(om.candidates)
    anchors = om.options("anchor")
    best = math.inf
    for anchor in anchors:
        # build[x][h]: the bracket's build operations on host h; asm[x][c]: its assembly to c.
        build: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
        asm: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
        # asm_on[x][h]: assemblies of x made only when h hosts it (flats: one per host)
        asm_on: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
        other = 0.0
        for op in model.operations:
            if op.id not in human or not _present_with(op, anchor):
                continue
            meaning = om.op(op.id)
            if meaning.assembly is not None and meaning.host is not None:
                asm_on[meaning.bracket or ""][meaning.host] += human[op.id]
            elif meaning.assembly is not None:
                c = meaning.assembly.split(":", 1)[1].rsplit(".", 1)[0]
                asm[meaning.bracket or ""][c] += human[op.id]
            elif meaning.bracket is not None:
                build[meaning.bracket][meaning.element] += human[op.id]
            else:
                other += human[op.id]
        load = other
        for x, hosts in cand.items():
            load += min(
                build[x][h] + asm_on[x][h] + sum(v for c, v in asm[x].items() if c != h)
                for h in hosts
            )
        others = [d for e, d in moves.items() if e != anchor]
        best = min(best, load / humans + head + (min(others) if others else 0.0))
    return 0.0 if best is math.inf else best


RAMP_TIME_LIMIT = 5.0
"""float: Seconds for each solve of :func:`ramp_up_idle`. The idle is harder to bound
than the earliest time by which the work is done (which overstates the idle when the
operation that reaches the work overshoots it): on the table's recipe r69202cbd99 with
the top as anchor, CP-SAT proves 20 s of idle before 24 s of work in 4.4 s, none in 1 s."""


def ramp_up_idle(om: OperationsModel, time_limit: float = RAMP_TIME_LIMIT) -> float:
    """A proven idle time of the one human before the build spots' work is done; 0 if
    none is proven or the model is not of that shape.

    For a model with one anchor and one human, minimise the human's idle time before it
    has done W seconds of work (cpsat.IdleBefore), for W the spot work of each element.
    Every element's spot work precedes its move, so this idle comes before the last
    move, during which human_idle_bound counts the human idle too: the two add up. The
    solves are short (``time_limit`` each); what they prove
    (CP-SAT's bound, not a schedule found) is what counts.
    """
    humans = [a.name for a in om.model.agents if a.kind == "human"]
    if len(humans) != 1 or len(om.options("anchor")) != 1:
        return 0.0
    human = humans[0]
    kinds = {a.name: a.kind for a in om.model.agents}
    spot: dict[str, float] = defaultdict(float)
    for op in om.model.operations:
        meaning = om.op(op.id)
        if meaning.where != "build_spot" or meaning.kind in ("transfer", "move"):
            continue
        if op.guard or any(kinds.get(a, a) != "human" for o in op.options for a in o.agents):
            return 0.0  # spot work that may not happen, or not by the human alone
        spot[om.unit(meaning.element)] += min(o.seconds for o in op.options)
    return max(
        (_idle_bound(om.model, human, work, time_limit) for work in sorted(set(spot.values()))),
        default=0.0,
    )


def _idle_bound(model: SchedulingModel, agent: str, work: float, time_limit: float) -> float:
    """CP-SAT's proven bound on ``agent``'s idle time before it has done ``work``."""
    s = solve(
        replace(model, objectives=(IdleBefore(agent, work),), known_lower_bound=0.0),
        time_limit=time_limit,
        explain=False,
    )
    return s.objectives[0].bound if s.objectives and s.objectives[0].bound is not None else 0.0


def robot_load_bound(om: OperationsModel) -> float:
    """A lower bound on the makespan from the robots' side, in seconds: the least, over
    the anchors, of the robot work that must be done, shared among the robots.

    An operation counts when every way to do it takes a robot and its only guards are
    the anchor's (others, such as a route or a host, may leave it out: not counted).
    Robot-bound tasks (many transfers, little human work) need it; the shipped objects
    are bound by the human's side.
    """
    model = om.model
    kinds = {a.name: a.kind for a in model.agents}
    robots = sum(1 for k in kinds.values() if k == "robot")
    if not robots:
        return 0.0
    work: list[tuple[Operation, float]] = []
    for op in model.operations:
        if any(g.name != "anchor" for g in op.guard):
            continue
        per_option = [
            o.seconds * sum(1 for a in o.agents if kinds.get(a, a) == "robot") for o in op.options
        ]
        if min(per_option) > 0:
            work.append((op, min(per_option)))
    anchors = om.options("anchor")
    if not anchors:
        return 0.0
    return min(math.fsum(w for op, w in work if _present_with(op, a)) / robots for a in anchors)


def recipe_bound(om: OperationsModel, ramp: float = 0.0) -> float:
    """The better of the human-side bound (with ``ramp``, :func:`ramp_up_idle`) and the
    robots' load."""
    return max(human_idle_bound(om, ramp), robot_load_bound(om))


def _present_with(op: Operation, anchor: str) -> bool:
    """Whether ``op`` is present when ``anchor`` is the anchor (other guards: maybe)."""
    return not any(g.name == "anchor" and (g.option == anchor) == g.negated for g in op.guard)


def assign_spots(
    schedule_spans: Sequence[tuple[str, float, float]], spots: Sequence[str]
) -> dict[str, str]:
    """Give each element's build-spot span a concrete spot: first free, by start time.

    ``schedule_spans`` holds (element, start, end). Interval graphs are perfect, so the
    pool's capacity (never more spans at once than spots) guarantees this succeeds.
    """
    free_at = dict.fromkeys(spots, -math.inf)
    out: dict[str, str] = {}
    for element, start, end in sorted(schedule_spans, key=lambda t: (t[1], t[2], t[0])):
        spot = next(s for s in spots if free_at[s] <= start + 1e-9)
        out[element] = spot
        free_at[spot] = end
    return out
