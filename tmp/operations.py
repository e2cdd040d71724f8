"""The operations model: a recipe's candidate operations, guarded by choices.

This turns the physical model of ``docs/design.md`` (The physical model) into a generic
:class:`cpsat.SchedulingModel` that the scheduler takes without knowing furniture, plus
:class:`OpInfo` records that keep each operation's furniture meaning (element, bracket,
assembly, location) for graphs and reports. ``docs/operations.md`` states the model and
its assumptions. The model is only built here, never solved: its bounds are in
:mod:`tmp.bounds`, the geometry of mating and flats in :mod:`tmp.mating`.

Choices (CP-SAT decides them; ``docs/operations.md``, Choices):

- ``host:X``: the component that hosts bracket X, when the recipe is not given;
- ``anchor``: the element built in place in the object area, one the scene's fixture
  holds (:mod:`tmp.anchoring`); nothing moves it;
- ``route:E``: whether an element that may host nothing is built at a spot or goes
  straight from storage (``direct``: its transfer is its move, counted once);
- ``parent:E``: with host choices, the neighbour that E's move follows;
- ``approach:E``: the direction of E's move, when a slot open in several ways leaves a
  choice (``docs/operations.md``, Mating);
- the span ``spot:E``: which build spot E is built at, from one pool of spots;
- order literals ``P<move:E``: neighbour placement P ends before E's move starts; the
  mating and holding rules are stated over them.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from typing import TYPE_CHECKING

from asp.design import Connection, Design
from asp.geometry import object_direction
from asp.recipes import Recipe
from asp.task import Task, Vec3
from asp.templates import OperationTemplate
from cpsat import (
    AfterOneOf,
    Agent,
    AgentOption,
    Choice,
    Forbidden,
    Guard,
    Operation,
    OrderLiteral,
    Precedence,
    Resource,
    SchedulingModel,
    Span,
)
from tmp import ids
from tmp.anchoring import fixture_report, no_anchor_reason
from tmp.errors import TmpError
from tmp.mating import (
    SAME_DIRECTION_DEG,
    HostCut,
    Requirement,
    admits,
    clustered,
    conflicting_pairs,
    distinct,
    flat_cuts,
    flat_units,
    fmt_direction,
    fmt_directions,
    host_pairs,
    one_approach,
    scaled,
    with_members,
)
from tmp.robot_times import Measured, RobotTimes, measured, scheduled_seconds
from tmp.scene import Scene

if TYPE_CHECKING:
    from tmp.replay import Replayed

SPOTS = "build_spots"
"""str: The resource that pools the scene's build spots (see assign_spots)."""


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
    bracket: str | None = None
    assembly: str | None = None
    component: str | None = None  # the body transferred
    screw: str | None = None
    label: str = ""
    host: str | None = None  # for an assembly made only under one host: that host


@dataclass(frozen=True)
class OptionSource:
    """Where one agent option's seconds come from: ``motion`` (measured, ``key`` the
    motion instance, ``measured`` its seconds before rounding up), ``nominal`` (a robot
    template's placeholder) or ``template`` (a human's or a joint template)."""

    source: str
    key: tuple[tuple[str, object], ...] | None = None  # the MotionKey's fields
    measured: float | None = None


@dataclass(frozen=True)
class MatingRule:
    """An order that would need an impossible move, forbidden with its reason."""

    element: str
    neighbours: tuple[str, ...]  # forbidden while all of these are in place
    reason: str
    hosts: tuple[tuple[str, str], ...] = ()  # (bracket, host) under which it applies
    approach: str | None = None  # only when the element moves along this approach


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
    sources: tuple[tuple[str, tuple[OptionSource, ...]], ...] = ()  # measured ops' options
    # The motion-schedule loop (tmp.replay): its schedule's replays, and rounds (0: none).
    replayed: tuple[Replayed, ...] = ()
    rounds: int = 0

    def source(self, op_id: str, option: int) -> OptionSource:
        """Where the seconds of one option of an operation come from."""
        found = self._sources.get(op_id)
        if found is not None:
            return found[option]
        op = self._op_by_id[op_id]
        kinds = {a.name: a.kind for a in self.model.agents}
        robot = _robot_only(op.options[option], kinds)
        nominal = robot and op.kind in ("transfer", "move", "retreat")
        return OptionSource("nominal" if nominal else "template")

    @cached_property
    def _sources(self) -> dict[str, tuple[OptionSource, ...]]:
        return dict(self.sources)

    @cached_property
    def _op_by_id(self) -> dict[str, Operation]:
        return {op.id: op for op in self.model.operations}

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


def build_operations(
    task: Task,
    design: Design,
    scene: Scene,
    recipe: Recipe | None = None,
    candidates: dict[str, tuple[str, ...]] | None = None,
    anchors: tuple[str, ...] | None = None,
    robot_times: RobotTimes | None = None,
) -> OperationsModel:
    """The candidate operations in one scene, for one recipe or a choice of recipes.

    With ``recipe``, every bracket has its host. Otherwise ``candidates`` maps each
    bracket to the components that may host it (by default every component it joins)
    and the host is a choice ``host:X`` inside the model, every operation guarded by
    the hosts it depends on. The anchor choice's options are the elements the scene's
    fixture holds (:func:`tmp.anchoring.fixture_anchors`; every element when the scene
    has no workcell or the task no layout), or ``anchors`` when given (a caller that has
    chosen among those, or a study of another cell); never a member of a flat.

    Raises
    ------
    OperationsError
        When an operation has no template, the scene lacks the agents it needs, or no
        element may be the anchor (the fixture holds none; the CLI says so with exit
        status 1 before building).
    """
    return _OperationsBuilder(task, design, scene, recipe, candidates, anchors, robot_times).build()


def _host_candidates(
    design: Design, recipe: Recipe | None, candidates: dict[str, tuple[str, ...]] | None
) -> dict[str, tuple[str, ...]]:
    """Each bracket's possible hosts: the recipe's one, else ``candidates`` or every
    component the bracket joins."""
    if recipe is not None:
        return {b: (h,) for b, h in recipe.hosts}
    joined = {
        b: tuple(sorted({c.component for c in design.joined(b)})) for b, _t in design.brackets
    }
    return {
        b: tuple(candidates[b]) if candidates and b in candidates else joined[b] for b in joined
    }


class _OperationsBuilder:
    """The operations model of one build_operations call, added family by family.

    It holds what every family reads (the design's lookups, the host candidates, the
    elements) and what they add to (the operations with their meaning, the choices,
    precedences and forbidden sets). :meth:`build` adds the families in a fixed order,
    which fixes the order of everything in the model.
    """

    def __init__(
        self,
        task: Task,
        design: Design,
        scene: Scene,
        recipe: Recipe | None,
        candidates: dict[str, tuple[str, ...]] | None,
        anchors: tuple[str, ...] | None,
        robot_times: RobotTimes | None = None,
    ) -> None:
        self.task, self.design, self.scene, self.recipe = task, design, scene, recipe
        # Measured robot times (tmp.robot_times): given, or the scene's when it asks for
        # them and the recipe is known; None: the nominal templates.
        self.times = robot_times
        if robot_times is None and recipe is not None:
            self.times = measured(task, design, scene, recipe)
        self.sources: dict[str, tuple[OptionSource, ...]] = {}
        self.agent_kinds = {a.name: a.kind for a in scene.agents}
        self.spot_ops: dict[str, list[str]] = defaultdict(list)  # E -> its measured spot ops
        self.span_args: list[tuple[str, tuple[str, ...], tuple[Guard, ...]]] = []
        self.cand = _host_candidates(design, recipe, candidates)
        self.spots = [s.name for s in scene.build_spots]
        components = [n for n, _k, _c in design.components]
        self.kind_of = {n: k for n, k, _c in design.components}
        self.config_of = {n: c for n, _k, c in design.components}
        self.placements = {p.name: p for p in task.layout} if task.layout is not None else {}
        self.configs = {c.name: c for c in task.configurations}
        self.conn_slot = {
            (c.bracket, c.component): (c.slot, c.attach_point) for c in design.connections
        }
        self.may_host = {
            e: [b for b, _t in design.brackets if e in self.cand[b]] for e in components
        }
        # Components that share one slot are joined at a build spot and placed as one flat
        # (docs/operations.md, Flats): from here on "element" means a solo component or a
        # flat, named by its base; members of a flat keep their own transfers and builds.
        self.unit_of = flat_units(design)
        self.members: dict[str, list[str]] = defaultdict(list)
        for e in components:
            self.members[self.unit(e)].append(e)
        self.elements = [e for e in components if e in self.members]
        self.anchor_options = self._anchor_options(anchors)
        # What the families add to, in the model's order.
        self.ops: list[Operation] = []
        self.info: list[OpInfo] = []
        self.prec: list[Precedence] = []
        self.after: list[AfterOneOf] = []
        self.choices: list[Choice] = []
        self.forbidden: list[Forbidden] = []
        self.spans: list[Span] = []
        self.orders: dict[str, OrderLiteral] = {}
        self.build_zones: list[str] = []
        self.asm_infos: list[AssemblyInfo] = []
        self.mating: list[MatingRule] = []
        self.cuts: list[HostCut] = []
        # What later families read of earlier ones.
        self.placed: dict[str, list[str]] = defaultdict(list)  # element -> ops putting it in place
        self.bodies: dict[tuple[str, str], str] = {}  # (component, spot|object) -> its transfer
        self.bracket_snaps: dict[str, list[str]] = defaultdict(list)  # bracket -> snaps on a host
        self.requirements: dict[str, list[Requirement]] = defaultdict(list)  # mover -> its needs
        # flat -> (bracket, host, component, the component's insertion directions)
        self.inner: dict[str, list[tuple[str, str, str, tuple[Vec3, ...]]]] = defaultdict(list)
        self.neighbours: dict[str, set[str]] = defaultdict(set)

    def _anchor_options(self, anchors: tuple[str, ...] | None) -> tuple[str, ...]:
        """The options of the anchor choice: ``anchors``, else the elements the scene's
        fixture holds (in the elements' order; every element when it cannot be judged,
        tmp.anchoring); a flat is built at a spot, so it is never the anchor."""
        held = None
        if anchors is None:
            report = fixture_report(self.task, self.design, self.scene)
            if report is not None and not report.anchors:
                raise OperationsError(f"no element may be the anchor: {no_anchor_reason(report)}")
            held = None if report is None else set(report.anchors)
        given = anchors if anchors is not None else self.elements
        options = tuple(
            e for e in given if self.members.get(e) == [e] and (held is None or e in held)
        )
        if not options:
            raise OperationsError(
                "no element may be the anchor: "
                + (
                    f"{', '.join(anchors or ())} are parts of flats (joined at a spot, never the anchor)"
                    if anchors is not None
                    else "every component is part of a flat"
                )
            )
        return options

    def build(self) -> OperationsModel:
        """Add the families in a fixed order, which fixes the order of everything in the model."""
        self.add_host_choices()
        self.add_anchor_choice()
        for e in self.elements:
            self.add_build(e)
        for conn in self.design.connections:
            self.add_assembly(conn)
        self.add_flat_cuts()
        self.add_neighbour_rules()
        self.add_mating_rules()
        self.add_spot_choices()
        self.add_spot_zones()
        self.add_blocked()
        return self.result()

    # ------------------------------------------------------------------ helpers

    def unit(self, c: str) -> str:
        """The element a component is placed with: its flat's base, or itself."""
        return self.unit_of.get(c, c)

    def hosting(self, x: str, h: str) -> tuple[Guard, ...]:
        """The guard "H hosts X": nothing when the host is fixed."""
        return (Guard.pick(ids.host_choice(x), h),) if len(self.cand[x]) > 1 else ()

    def durations(self, kind: str, where: str, **filters: str | None) -> tuple[AgentOption, ...]:
        """The agent options of an operation, from its most specific template."""
        return _options(template_for(self.task, kind, where, **filters), self.scene)

    def robot(
        self,
        op_id: str,
        e: str,
        nominal: tuple[AgentOption, ...],
        at_spot: bool,
        guard: tuple[Guard, ...],
    ) -> tuple[AgentOption, ...]:
        """A robot operation's options: its measured seconds when there are some, one
        option per spot it works at, each taken only when E is built there (at a spot;
        ``guard`` is the operation's), else the template's (``nominal``). One that works
        nowhere is forbidden (into the object) or leaves E no spot (at one,
        :meth:`add_spot_choices`)."""
        found = self.times.of(op_id) if self.times is not None else None
        robots = [o for o in nominal if _robot_only(o, self.agent_kinds)]
        if found is None or not robots:
            return nominal
        agents = robots[0].agents
        # A human (or joint) option of the template stays as it is.
        others = tuple(o for o in nominal if not _robot_only(o, self.agent_kinds))
        kept = tuple(OptionSource("template") for _o in others)
        if not at_spot:
            if not found:
                self.forbidden.append(Forbidden(guard, f"{op_id}: its motion is impossible"))
                return nominal
            m = found[0]
            self.sources[op_id] = (OptionSource("motion", _key(m.key), m.seconds), *kept)
            seconds = scheduled_seconds(m.seconds)
            return (AgentOption(agents, seconds, zones=self.swept(m)), *others)
        self.spot_ops[e].append(op_id)
        options, sources = [], []
        for m in sorted(found, key=lambda m: self.spots.index(str(m.spot))):
            pick = Guard.pick(ids.spot_choice(e), str(m.spot))
            seconds = scheduled_seconds(m.seconds)
            options.append(AgentOption(agents, seconds, guard=(pick,), zones=self.swept(m)))
            sources.append(OptionSource("motion", _key(m.key), m.seconds))
        if not options:  # works at no spot: E is not built at one (add_spot_choices)
            return nominal
        if ids.route_choice(e) in self.route_choices and op_id in (
            ids.move_op(e),
            ids.retreat_op(e),
        ):
            # Straight from storage, the move (and its retreat) is not measured: the
            # template's time.
            direct = Guard.pick(ids.route_choice(e), ids.ROUTE_DIRECT)
            spot = Guard.pick(ids.route_choice(e), ids.ROUTE_SPOT)
            options = [replace(o, guard=(*o.guard, spot)) for o in options]
            options.append(replace(robots[0], guard=(direct,)))
            sources.append(OptionSource("nominal"))
        self.sources[op_id] = (*sources, *kept)
        return (*options, *others)

    def swept(self, m: Measured) -> tuple[str, ...]:
        """The zones a measured motion's swept volume enters, which its option occupies
        besides the operation's own: storage, the object, and the build spots (a path
        from storage to one spot may cross another). A transfer whose path crosses the
        object area keeps the human out of it; one that crosses a spot keeps the human
        off the work there (:meth:`add_spot_zones`)."""
        return tuple(z for z in (ids.STORAGE, *self.spots, ids.OBJECT) if z in m.zones)

    def add_blocked(self) -> None:
        """What the motion-schedule loop found impossible (:class:`tmp.robot_times.Blocked`):
        the operation at that spot with that anchor, after those placements, forbidden."""
        for b in self.times.blocked if self.times is not None else ():
            if b.anchor not in self.anchor_options:
                continue
            guards = [Guard.pick(ids.ANCHOR, b.anchor)]
            if b.spot is not None:
                e = self.op_element(b.op)
                guards.append(Guard.pick(ids.spot_choice(e), b.spot))
                if ids.route_choice(e) in self.route_choices:  # not its move from storage
                    guards.append(Guard.pick(ids.route_choice(e), ids.ROUTE_SPOT))
            for before in b.before:
                name = ids.ends_before(before, b.op)
                self.orders.setdefault(name, OrderLiteral(name, before, b.op))
                guards.append(Guard.order(name))
            self.forbidden.append(Forbidden(tuple(guards), f"{b.op}: {b.reason}"))

    def op_element(self, op_id: str) -> str:
        """The element whose build or move an operation belongs to."""
        return self.unit(next(i.element for i in self.info if i.id == op_id))

    def add_spot_zones(self) -> None:
        """Work at a spot is in its element's build zone; where a measured path crosses a
        spot, the human's work of an element built there also occupies that spot's zone:
        each of its options taken only at its spot (``at:E``), in that spot's zone."""
        # A path's own spot is not a crossing: the work there is its element's.
        crossed = {
            z
            for op in self.ops
            for o in op.options
            for z in o.zones
            if z in self.spots and all(g.option != z for g in o.guard)
        }
        if not crossed:
            return
        chosen = {e for e, _starts, _g in self.span_args}
        for k, (op, info) in enumerate(zip(self.ops, self.info, strict=True)):
            e = self.unit(info.element)
            if info.where != "build_spot" or e not in chosen:
                continue
            given = self.sources.get(op.id)
            options, sources = [], []
            for j, o in enumerate(op.options):
                copies = [o]
                if not _robot_only(o, self.agent_kinds):
                    copies = [
                        replace(
                            o,
                            guard=(*o.guard, Guard.pick(ids.spot_choice(e), spot)),
                            zones=(*o.zones, *((spot,) if spot in crossed else ())),
                        )
                        for spot in self.spots
                    ]
                options += copies
                sources += [given[j]] * len(copies) if given else []
            self.ops[k] = replace(op, options=tuple(options))
            if given:
                self.sources[op.id] = tuple(sources)

    @property
    def route_choices(self) -> set[str]:
        return {c.name for c in self.choices if ids.is_route_choice(c.name)}

    def add_spot_choices(self) -> None:
        """With measured times, each element built at a spot chooses which (``at:E``):
        its operations there take that spot's seconds, and it holds that spot (a span
        on the spot's own resource, capacity 1) from its first transfer until its move.
        A spot where one of its measured operations is impossible is forbidden."""
        for e, starts, g in self.span_args:
            works = [
                s
                for s in self.spots
                if all(
                    any(m.spot == s for m in (self.times.of(op) or ()))  # type: ignore[union-attr]
                    for op in self.spot_ops[e]
                )
            ]
            choice = ids.spot_choice(e)
            self.choices.append(Choice(choice, tuple(self.spots)))
            for s in self.spots:
                pick = Guard.pick(choice, s)
                self.spans.append(
                    Span(
                        ids.spot_span_at(e, s),
                        starts,
                        (ids.move_op(e),),
                        (s,),
                        (*g, pick),
                        f"{s} holds {e} from its first transfer until it moves",
                    )
                )
                if s not in works:
                    why = f"{e} cannot be built at {s}: a robot operation there is impossible"
                    self.forbidden.append(Forbidden((*g, pick), why))

    def literal(self, p: str, e: str) -> Guard:
        """The order literal "placement P ends before E moves", declared on first use."""
        name = ids.order_literal(p, e)
        if name not in self.orders:
            self.orders[name] = OrderLiteral(name, p, ids.move_op(e))
        return Guard.order(name)

    def add(
        self,
        op: Operation,
        subtask: str,
        element: str,
        where: str,
        *,
        label: str,
        bracket: str | None = None,
        assembly: str | None = None,
        component: str | None = None,
        screw: str | None = None,
        host: str | None = None,
    ) -> str:
        """Append an operation and its :class:`OpInfo` (same id and kind); returns its id."""
        self.ops.append(op)
        self.info.append(
            OpInfo(
                op.id,
                op.kind,
                subtask,
                element,
                where,
                bracket=bracket,
                assembly=assembly,
                component=component,
                screw=screw,
                label=label,
                host=host,
            )
        )
        return op.id

    # ------------------------------------------------------------------ choices

    def add_host_choices(self) -> None:
        """Each bracket with several possible hosts gets one choice ``host:X``, in bracket order."""
        for x in sorted(self.cand):
            if len(self.cand[x]) > 1:
                self.choices.append(Choice(ids.host_choice(x), self.cand[x]))

    def add_anchor_choice(self) -> None:
        """Exactly one element is the anchor: one of those allowed that is not a flat."""
        self.choices.append(Choice(ids.ANCHOR, self.anchor_options))

    def add_route_choice(self, e: str) -> tuple[Guard, ...]:
        """Only an element hosting nothing may go direct (``route:E``); returns its spot guard."""
        forced = len(self.members[e]) > 1 or any(len(self.cand[x]) == 1 for x in self.may_host[e])
        if forced:
            return ()
        # An element that may host nothing may go straight from storage: that transfer is
        # its move, counted once.
        self.choices.append(Choice(ids.route_choice(e), (ids.ROUTE_SPOT, ids.ROUTE_DIRECT)))
        for x in self.may_host[e]:
            self.forbidden.append(
                Forbidden(
                    (Guard.pick(ids.route_choice(e), ids.ROUTE_DIRECT), *self.hosting(x, e)),
                    f"{e} hosts {x}, so it is built at a spot",
                )
            )
        return (Guard.pick(ids.route_choice(e), ids.ROUTE_SPOT),)

    # ------------------------------------------------------------ build sub-tasks

    def add_build(self, e: str) -> None:
        """E is built at a spot, or in the object exactly when it is the anchor, before it moves."""
        is_anchor = Guard.pick(ids.ANCHOR, e)
        may_anchor = e in self.anchor_options
        route = self.add_route_choice(e)
        variants = [(ids.SPOT, (*((~is_anchor,) if may_anchor else ()), *route))]
        if may_anchor:
            variants.append((ids.OBJECT, (is_anchor,)))
        ends = [op for loc, g in variants for op in self.add_build_at(e, loc, g)]
        move = self.add_move(e, ends)
        if not self.scene.fixtures_hold:
            self.add_hold(e, move)

    def add_build_at(self, e: str, loc: str, g: tuple[Guard, ...]) -> list[str]:
        """Each member's body and brackets are built at ``loc``; returns what the move waits for."""
        where = "object" if loc == ids.OBJECT else "build_spot"
        # While one element holds a spot nothing else is built there, so the zone of
        # "the spot where E is built" is E's own zone build:E.
        zone = ids.OBJECT if loc == ids.OBJECT else ids.build_zone(e)
        if zone != ids.OBJECT:
            self.build_zones.append(zone)
        starts: list[str] = []
        ends: list[str] = []
        for m in self.members[e]:
            body = self.add_body_transfer(e, m, loc, where, zone, g)
            starts.append(body)
            ends.append(body)
            for x in self.may_host[m]:
                tx, snap, fastens = self.add_bracket_build(x, m, loc, where, zone, g)
                starts.append(tx)
                ends += [snap, *fastens]
        if loc == ids.SPOT and self.spots:
            self.add_span(e, starts, g)
        return ends

    def add_body_transfer(
        self, e: str, m: str, loc: str, where: str, zone: str, g: tuple[Guard, ...]
    ) -> str:
        """A member's body comes from storage to its element's build; in the object it is placed."""
        body = self.add(
            Operation(
                ids.transfer_op(m, loc),
                "transfer",
                self.robot(
                    ids.transfer_op(m, loc),
                    e,
                    self.durations("transfer", where, component=self.kind_of[m]),
                    loc == ids.SPOT,
                    g,
                ),
                (ids.STORAGE, zone),
                g,
                f"transfer {m}",
            ),
            ids.build_subtask(m),
            m,
            where,
            component=m,
            label=f"transfer {m}",
        )
        self.bodies[(m, loc)] = body
        if loc == ids.OBJECT:
            self.placed[e].append(body)
        return body

    def add_bracket_build(
        self, x: str, m: str, loc: str, where: str, zone: str, g: tuple[Guard, ...]
    ) -> tuple[str, str, list[str]]:
        """Bracket X is snapped on host M once both are there, then screwed, whenever M hosts X."""
        btype = self.design.type_of(x)
        slot, _ap = self.conn_slot[(x, m)]
        gx = (*g, *self.hosting(x, m))
        at = ids.at_host(m, loc)
        tx = self.add(
            Operation(
                ids.transfer_op(x, at),
                "transfer",
                self.robot(
                    ids.transfer_op(x, at),
                    self.unit(m),
                    self.durations("transfer", where, bracket=btype, slot=slot),
                    loc == ids.SPOT,
                    gx,
                ),
                (ids.STORAGE, zone),
                gx,
                f"transfer {x}",
            ),
            ids.build_subtask(m),
            m,
            where,
            bracket=x,
            label=f"transfer {x}",
        )
        snap = self.add(
            Operation(
                ids.snap_op(x, at),
                "snap",
                self.durations("snap", where, bracket=btype, slot=slot, component=self.kind_of[m]),
                (zone,),
                gx,
                f"snap {x}",
            ),
            ids.build_subtask(m),
            m,
            where,
            bracket=x,
            label=f"snap {x} on {m}",
        )
        self.bracket_snaps[x].append(snap)
        self.prec += [
            Precedence(
                self.bodies[(m, loc)], snap, reason=f"{m} is there before {x} is snapped on"
            ),
            Precedence(tx, snap),
        ]
        fastens = self.add_screws(
            x,
            ids.candidate_suffix(at),
            where,
            zone,
            gx,
            (btype, slot, self.kind_of[m]),
            (ids.build_subtask(m), m, x, None),
            f"in {x}",
            snap,
        )
        return tx, snap, fastens

    def add_screws(
        self,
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
        """Screws follow the snap, each positioned then fastened, in order; returns the fastens."""
        btype, slot, kind = what
        subtask, element, bracket, assembly = owner
        # The screws of one connection are interchangeable: taking them in order is a sound
        # symmetry break.
        fastens: list[str] = []
        for k, screw in enumerate(_screws(self.task, btype, slot), 1):
            screw_ids = ids.screw_ops(prefix, k, suffix)
            for op_id, op_kind, verb in zip(
                screw_ids, ("position_screw", "fasten_screw"), ("position", "fasten"), strict=True
            ):
                self.add(
                    Operation(
                        op_id,
                        op_kind,
                        self.durations(op_kind, where, bracket=btype, slot=slot, component=kind),
                        (zone,),
                        guard,
                        f"{verb} {screw}",
                    ),
                    subtask,
                    element,
                    where,
                    bracket=bracket,
                    assembly=assembly,
                    screw=screw,
                    host=host,
                    label=f"{verb} {screw} {place}",
                )
            self.prec.extend(
                [Precedence(snap, screw_ids[0]), Precedence(screw_ids[0], screw_ids[1])]
            )
            if k > 1:
                self.prec.extend(
                    [
                        Precedence(ids.screw_ops(prefix, k - 1, suffix)[0], screw_ids[0]),
                        Precedence(ids.screw_ops(prefix, k - 1, suffix)[1], screw_ids[1]),
                    ]
                )
            fastens.append(screw_ids[1])
        return fastens

    def add_span(self, e: str, starts: Sequence[str], g: tuple[Guard, ...]) -> None:
        """E holds a build spot of the pool from its first transfer until its move (with
        measured times, the spot it chooses: :meth:`add_spot_choices`)."""
        if self.times is not None:
            self.span_args.append((e, tuple(starts), g))
            return
        self.spans.append(
            Span(
                ids.spot_span(e),
                tuple(starts),
                (ids.move_op(e),),
                (SPOTS,),
                g,
                f"a build spot holds {e} from its first transfer until it moves",
            )
        )

    def _not_anchor(self, e: str) -> tuple[Guard, ...]:
        """The guard "E is not the anchor": nothing when it never is."""
        return (~Guard.pick(ids.ANCHOR, e),) if e in self.anchor_options else ()

    def add_move(self, e: str, ends: Sequence[str]) -> str:
        """E moves into the object after its build, unless it is the anchor; returns the move."""
        move = self.add(
            Operation(
                ids.move_op(e),
                "move",
                self.robot(
                    ids.move_op(e),
                    e,
                    self.durations("move", "object", component=self.kind_of[e]),
                    True,
                    self._not_anchor(e),
                ),
                (ids.OBJECT,),
                self._not_anchor(e),
                f"move {e}",
            ),
            ids.build_subtask(e),
            e,
            "object",
            label=f"move {with_members(e, self.members[e])} into the object",
        )
        self.placed[e].append(move)
        self.prec += [Precedence(b, move, reason=f"{e} is built before it moves") for b in ends]
        return move

    def add_hold(self, e: str, move: str) -> None:
        """The robot holds a moved element while it is fixed, from the move's end with no
        lag, then retreats from it at once (robot only, in the object's zone) when the
        retreat takes any time (the nominal one is counted in the move)."""
        self.add(
            Operation(
                ids.hold_op(e),
                "hold",
                self.durations("hold", "object", component=self.kind_of[e]),
                (ids.OBJECT,),
                self._not_anchor(e),
                f"hold {e}",
            ),
            ids.build_subtask(e),
            e,
            "object",
            label=f"robot holds {e} while it is fixed",
        )
        hold = Precedence(
            move, ids.hold_op(e), reason=f"the robot holds {e} as it places it", max_lag=0.0
        )
        try:
            nominal = self.durations("retreat", "object", component=self.kind_of[e])
        except OperationsError:  # a task without the defaults nor a retreat: none of its own
            nominal = tuple(replace(o, seconds=0.0) for o in self.durations("move", "object"))
        retreat = self.robot(ids.retreat_op(e), e, nominal, True, self._not_anchor(e))
        if all(o.seconds == 0 for o in retreat):
            # The nominal retreat is counted in the move: an operation of no time is left out.
            self.prec.append(hold)
            return
        self.add(
            Operation(
                ids.retreat_op(e),
                "retreat",
                retreat,
                (ids.OBJECT,),
                self._not_anchor(e),
                f"retreat from {e}",
            ),
            ids.build_subtask(e),
            e,
            "object",
            label=f"robot lets go of {e} and retreats",
        )
        self.prec += [
            hold,
            Precedence(
                ids.hold_op(e),
                ids.retreat_op(e),
                reason=f"the robot lets go of {e} once it is fixed",
                max_lag=0.0,
            ),
        ]

    # --------------------------------------------------------- assembly sub-tasks

    def add_assembly(self, conn: Connection) -> None:
        """A connection whose component may not host its bracket becomes an assembly sub-task."""
        x, c = conn.bracket, conn.component
        others = tuple(h for h in self.cand[x] if h != c)
        if not others:
            return
        aid = ids.assembly_id(x, c, conn.attach_point)
        directions = self._directions(c, conn.attach_point)
        fixed_host = others[0] if len(self.cand[x]) == 1 else None
        self.asm_infos.append(
            AssemblyInfo(aid, x, conn.slot, fixed_host, c, conn.attach_point, directions)
        )
        if all(self.unit(h) != self.unit(c) for h in others):
            ga = (
                (~Guard.pick(ids.host_choice(x), c),)
                if c in self.cand[x] and len(self.cand[x]) > 1
                else ()
            )
            candidates = [("", others, ga)]
        else:
            # Some host is in c's flat (the assembly is made at its spot), some may not be:
            # one candidate operation per host.
            candidates = [(ids.candidate_suffix(h), (h,), self.hosting(x, h)) for h in others]
        for suffix, hosts, ga in candidates:
            owner = fixed_host or (hosts[0] if suffix else c)
            joint = _Joint(conn, aid, suffix, hosts, ga, owner, directions)
            if self.unit(hosts[0]) == self.unit(c):
                self.add_joint_at_spot(joint)
            else:
                self.add_joint_in_object(joint)

    def _directions(self, c: str, attach_point: str) -> tuple[Vec3, ...]:
        """``c``'s insertion directions at an attach point, object frame; () without a layout."""
        if c not in self.placements:
            return ()
        spec = next(
            s for s in self.configs[self.config_of[c]].attach if s.attach_point == attach_point
        )
        return tuple(object_direction(self.placements[c], d) for d in spec.insertions)

    def add_joint_at_spot(self, j: _Joint) -> None:
        """An assembly in a flat is made at its spot, after both members come, before it moves."""
        x, c, h = j.conn.bracket, j.conn.component, j.hosts[0]
        e = self.unit(c)
        zone = ids.build_zone(e)
        snap = self.add_assembly_snap(j, "build_spot", zone, inside=True)
        self.prec += [
            Precedence(self.bodies[(c, ids.SPOT)], snap, reason=f"{c} is at the spot"),
            Precedence(self.bodies[(h, ids.SPOT)], snap, reason=f"{h} is at the spot"),
            *self._after_bracket_build(j, snap),
        ]
        fastens = self.add_assembly_screws(j, "build_spot", zone, snap)
        self.prec += [
            Precedence(b, ids.move_op(e), reason=f"{e} is joined before it moves")
            for b in (snap, *fastens)
        ]
        self.inner[e].append((x, h, c, j.directions))

    def add_joint_in_object(self, j: _Joint) -> None:
        """An assembly in the object is made once both elements are placed, by the later's move."""
        x, c = j.conn.bracket, j.conn.component
        snap = self.add_assembly_snap(j, "object", ids.OBJECT, inside=False)
        for p in self.placed[self.unit(c)]:
            self.prec.append(
                Precedence(p, snap, reason=f"{c} is in place before {j.aid} is snapped")
            )
        for h in j.hosts:
            for p in self.placed[self.unit(h)]:
                self.prec.append(
                    Precedence(
                        p,
                        snap,
                        self.hosting(x, h),
                        reason=f"{h} is in place before {j.aid} is snapped",
                    )
                )
        self.prec += self._after_bracket_build(j, snap)
        self.add_assembly_screws(j, "object", ids.OBJECT, snap)
        self.add_mover_rules(j, snap)

    def add_assembly_snap(self, j: _Joint, where: str, zone: str, inside: bool) -> str:
        """The snap of one assembly candidate, in ``zone`` under the candidate's host guard."""
        x, c = j.conn.bracket, j.conn.component
        return self.add(
            Operation(
                ids.assembly_snap_op(j.aid, j.suffix),
                "snap",
                self.durations(
                    "snap",
                    where,
                    bracket=self.design.type_of(x),
                    slot=j.conn.slot,
                    component=self.kind_of[c],
                ),
                (zone,),
                j.guard,
                f"snap {j.aid}",
            ),
            ids.assembly_subtask(j.aid),
            j.owner,
            where,
            bracket=x,
            assembly=j.aid,
            label=f"snap {c}.{j.conn.attach_point} into {x}" + (" at the spot" if inside else ""),
            host=j.host,
        )

    def _after_bracket_build(self, j: _Joint, snap: str) -> list[Precedence]:
        """The bracket is on its host (every candidate snap of its build) before ``snap``."""
        x = j.conn.bracket
        return [
            Precedence(b, snap, reason=f"{x} is on its host before {j.aid}")
            for b in self.bracket_snaps[x]
        ]

    def add_assembly_screws(self, j: _Joint, where: str, zone: str, snap: str) -> list[str]:
        """The screws of one assembly candidate, after its snap; returns the fastens."""
        x, c = j.conn.bracket, j.conn.component
        return self.add_screws(
            j.aid,
            j.suffix,
            where,
            zone,
            j.guard,
            (self.design.type_of(x), j.conn.slot, self.kind_of[c]),
            (ids.assembly_subtask(j.aid), j.owner, x, j.aid),
            f"at {j.aid}",
            snap,
            j.host,
        )

    def add_mover_rules(self, j: _Joint, snap: str) -> None:
        """The later of the two moves makes the assembly: its mover holds and needs its approach."""
        x, c = j.conn.bracket, j.conn.component
        # The move that makes the assembly: the host's or the component's, whichever is
        # later.
        for h in j.hosts:
            g = self.hosting(x, h)
            for mover, other, sign in (
                (self.unit(c), self.unit(h), 1.0),
                (self.unit(h), self.unit(c), -1.0),
            ):
                if not self.scene.fixtures_hold:
                    for p in self.placed[other]:
                        self.prec.append(
                            Precedence(
                                ids.hold_op(mover),
                                snap,
                                (*g, self.literal(p, mover)),
                                reason=f"{mover}'s move makes {j.aid}",
                            )
                        )
                if j.directions:
                    ds = tuple(scaled(d, sign) for d in j.directions)
                    self.requirements[mover].append(Requirement(ds, other, g, j.aid))

    # ------------------------------------------------------ rules over the moves

    def add_flat_cuts(self) -> None:
        """Host choices under which a flat cannot be joined at its spot are forbidden."""
        for e in self.elements:
            if len(self.members[e]) > 1:
                joining = self._joining(e)
                self.cuts += flat_cuts(e, self.members[e], self.inner[e], self.cand, joining)
        for cut in self.cuts:
            guards = tuple(
                Guard.pick(ids.host_choice(x), h) for x, h in cut.hosts if len(self.cand[x]) > 1
            )
            # With its hosts fixed, a cut rules out every anchor: no schedule at all.
            every_anchor = [(Guard.pick(ids.ANCHOR, a),) for a in self.anchor_options]
            for g in [guards] if guards else every_anchor:
                self.forbidden.append(Forbidden(g, cut.reason))

    def _joining(self, flat: str) -> set[str]:
        """The brackets that join two members of a flat, whichever their hosts."""
        out = set()
        for x, _t in self.design.brackets:
            joined = {c.component for c in self.design.joined(x) if self.unit(c.component) == flat}
            if len(joined) > 1:
                out.add(x)
        return out

    def add_neighbour_rules(self) -> None:
        """Every element but the anchor moves after at least one of its neighbours is in place."""
        shared = self._neighbourhood()
        fixed = all(len(h) == 1 for h in self.cand.values())
        for e in self.elements:
            ns = sorted(self.neighbours[e])
            if not ns:
                continue
            if fixed:
                self.after.append(
                    AfterOneOf(
                        ids.move_op(e),
                        tuple(p for n in ns for p in self.placed[n]),
                        reason=f"{e} moves after at least one neighbour is in place",
                    )
                )
            else:
                self.add_parent_choice(e, ns, shared)

    def _neighbourhood(self) -> dict[tuple[str, str], list[str]]:
        """Each element's possible neighbours; returns the brackets each ordered pair shares."""
        shared: dict[tuple[str, str], list[str]] = defaultdict(list)
        for x, hs in self.cand.items():
            comps = sorted({self.unit(c.component) for c in self.design.joined(x)})
            for h in map(self.unit, hs):
                for c in comps:
                    if c != h:
                        self.neighbours[h].add(c)
                        self.neighbours[c].add(h)
            for i, a in enumerate(comps):
                for b in comps[i + 1 :]:
                    shared[(a, b)].append(x)
                    shared[(b, a)].append(x)
        return shared

    def add_parent_choice(
        self, e: str, ns: Sequence[str], shared: dict[tuple[str, str], list[str]]
    ) -> None:
        """With host choices E follows ``parent:E``: a neighbour under the hosts chosen, or none."""
        may_anchor = e in self.anchor_options
        self.choices.append(
            Choice(ids.parent_choice(e), (*ns, ids.NO_PARENT) if may_anchor else tuple(ns))
        )
        if may_anchor:
            self.forbidden.append(
                Forbidden(
                    (~Guard.pick(ids.ANCHOR, e), Guard.pick(ids.parent_choice(e), ids.NO_PARENT)),
                    f"{e} moves after a neighbour",
                )
            )
        for n in ns:
            gp = Guard.pick(ids.parent_choice(e), n)
            if may_anchor:
                self.forbidden.append(
                    Forbidden((Guard.pick(ids.ANCHOR, e), gp), f"the anchor {e} does not move")
                )
            for p in self.placed[n]:
                self.prec.append(
                    Precedence(
                        p,
                        ids.move_op(e),
                        (gp,),
                        reason=f"{e} moves after its neighbour {n} is in place",
                    )
                )
            # n is no neighbour when every bracket they share is hosted by a third element
            per_bracket = [
                [h for h in self.cand[x] if self.unit(h) not in (e, n)] for x in shared[(e, n)]
            ]
            if all(per_bracket):
                for combo in itertools.product(*per_bracket):
                    guards = (
                        gp,
                        *(
                            Guard.pick(ids.host_choice(x), h)
                            for x, h in zip(shared[(e, n)], combo, strict=True)
                        ),
                    )
                    self.forbidden.append(
                        Forbidden(guards, f"{n} is not a neighbour of {e} under these hosts")
                    )

    def add_mating_rules(self) -> None:
        """No element moves while neighbours are in place whose assemblies no one approach suits."""
        for e in self.elements:
            reqs = self.requirements[e]
            if all(len(r.directions) == 1 for r in reqs) and clustered(reqs):
                self.add_pair_rules(e, reqs)
            elif not one_approach([r.directions for r in reqs]):
                self.add_approach_choice(e, reqs)

    def add_pair_rules(self, e: str, reqs: Sequence[Requirement]) -> None:
        """With one direction each, no two assemblies that disagree are made by one move of E."""
        # A move is then impossible exactly when two of the directions disagree.
        for r1, r2 in conflicting_pairs(reqs):
            others = tuple(sorted({r1.other, r2.other}))
            guards = tuple(dict.fromkeys((*r1.guards, *r2.guards)))
            reason = (
                f"{e} cannot mate with {' and '.join(others)} in one move: {r1.assembly} "
                f"needs the approach {fmt_direction(r1.directions[0])}, {r2.assembly} needs "
                f"{fmt_direction(r2.directions[0])}"
            )
            self.forbid(MatingRule(e, others, reason, host_pairs(guards)), guards)

    def add_approach_choice(self, e: str, reqs: Sequence[Requirement]) -> None:
        """E moves along ``approach:E``, never one that an assembly in place does not admit."""
        # A slot open in several ways: sets of three or more can conflict whose pairs
        # agree, so the move's approach is a choice, and each assembly forbids the
        # approaches it does not admit while its other element is in place.
        approaches = distinct([d for r in reqs for d in r.directions], SAME_DIRECTION_DEG)
        labels = [fmt_direction(d) for d in approaches]
        self.choices.append(Choice(ids.approach_choice(e), tuple(labels)))
        for r in reqs:
            for d, label in zip(approaches, labels, strict=True):
                if admits(r, d):
                    continue
                reason = (
                    f"{e} cannot approach along {label} with {r.other} in place: "
                    f"{r.assembly} needs {fmt_directions(r.directions)}"
                )
                rule = MatingRule(e, (r.other,), reason, host_pairs(r.guards), label)
                self.forbid(rule, (Guard.pick(ids.approach_choice(e), label), *r.guards))

    def forbid(self, rule: MatingRule, guards: tuple[Guard, ...]) -> None:
        """Keep a mating rule, forbidden under ``guards`` for every placement of its neighbours."""
        self.mating.append(rule)
        for ps in itertools.product(*(self.placed[o] for o in rule.neighbours)):
            lits = sorted({self.literal(p, rule.element) for p in ps}, key=str)
            self.forbidden.append(Forbidden(tuple(dict.fromkeys((*guards, *lits))), rule.reason))

    # ------------------------------------------------------------------ result

    def result(self) -> OperationsModel:
        """The scheduling model of everything added, with the meaning of each operation."""
        model = SchedulingModel(
            agents=tuple(Agent(a.name, a.kind) for a in self.scene.agents),
            operations=tuple(self.ops),
            choices=tuple(self.choices),
            precedences=tuple(self.prec),
            after_one_of=tuple(self.after),
            zones=(*self.scene.zones, *self.build_zones),
            # The spots are interchangeable for the schedule (no duration depends on which
            # one): one pool of capacity len(spots) is exact, since intervals that never
            # overlap more than k at a time can always be given k spots (assign_spots), and
            # it spares the solver the k! relabellings of identical spots.
            resources=(
                tuple(Resource(s, 1) for s in self.spots)
                if self.times is not None
                else (Resource(SPOTS, len(self.spots)),)
                if self.spots
                else ()
            ),
            spans=tuple(self.spans),
            orders=tuple(self.orders.values()),
            forbidden=tuple(self.forbidden),
        )
        return OperationsModel(
            self.task.name,
            self.recipe,
            model,
            tuple(self.info),
            tuple(self.asm_infos),
            tuple(self.mating),
            tuple((e, tuple(sorted(self.neighbours[e]))) for e in self.elements),
            tuple(sorted(self.cand.items())),
            tuple(self.spots),
            tuple(sorted(self.unit_of.items())),
            tuple(self.cuts),
            tuple(sorted(self.sources.items())),
        )


@dataclass(frozen=True)
class _Joint:
    """One candidate operation of an assembly: the snap ``snap:AID`` (``AID@H`` when
    there is one per host) and its screws, made when one of ``hosts`` hosts the bracket
    (``guard``), filed under the element ``owner``."""

    conn: Connection
    aid: str
    suffix: str  # "" (one candidate for every host) or "@H" (one per host)
    hosts: tuple[str, ...]
    guard: tuple[Guard, ...]
    owner: str
    directions: tuple[Vec3, ...]  # the component's insertion directions, object frame

    @property
    def host(self) -> str | None:
        """The one host this candidate is made under, when there is one per host."""
        return self.hosts[0] if self.suffix else None


def _robot_only(option: AgentOption, kinds: dict[str, str]) -> bool:
    """Whether an option is the robots' alone (its agents named or by kind)."""
    return bool(option.agents) and all(kinds.get(a, a) == "robot" for a in option.agents)


def _key(key: object) -> tuple[tuple[str, object], ...]:
    """A MotionKey's fields, as plain pairs (what plans.json's ``motion_key`` shows)."""
    return tuple((f.name, getattr(key, f.name)) for f in dataclasses.fields(key))  # type: ignore[arg-type]


def _screws(task: Task, bracket: str, slot: str) -> list[str]:
    """The screws one connection takes, one entry per screw."""
    return [screw for screw, n in task.screws_for(bracket, slot) for _ in range(n)]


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
