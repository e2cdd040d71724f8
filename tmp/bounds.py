"""Lower bounds on a recipe's makespan, from its operations model.

The bounds prune recipes that cannot rank and close the gap of a schedule that meets
them (``docs/operations.md``, Scheduling one recipe). Most are arithmetic over the
model's operations: the human's share of the work that every recipe of the model needs
(:func:`human_idle_bound`, from :func:`host_work`) and the robots' load
(:func:`robot_load_bound`). One, :func:`ramp_up_idle`, asks CP-SAT to prove the human's
idle time before the work at the build spots is done: the operations model only builds,
the bounds that need the engine run it here.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, replace

from cpsat import IdleBefore, Operation, SchedulingModel, SolveParams, solve
from tmp import ids
from tmp.operations import OperationsModel

RAMP_EFFORT = 5.0
"""float: Seconds for each solve of :func:`ramp_up_idle`; what counts is the bound CP-SAT
proves within them. The idle is harder to bound than the earliest time by which the
work is done (which overstates the idle when the operation that reaches the work
overshoots it), so the solves get seconds, not a fraction of one."""


@dataclass(frozen=True)
class HostWork:
    """The human's work, in seconds, that one bracket brings on one of its hosts.

    Its build on the host is done at a build spot (``at_spot``), or in the object when
    the host is the anchor (``in_object``); ``assemblies`` are its assemblies to the
    other components it joins, ``hosted`` those made only under this host (a flat's, at
    its spot). Everything else the human does (holds) is the same for every host.
    """

    bracket: str
    host: str
    at_spot: float
    in_object: float
    hosted: float
    assemblies: float


def host_work(om: OperationsModel) -> tuple[HostWork, ...]:
    """The human's work of each (bracket, host) that ``om`` allows, in the order of
    ``om.candidates``: what choosing that host costs the human, whatever the rest."""
    kinds = {a.name: a.kind for a in om.model.agents}
    build: dict[tuple[str, str, str], float] = {}
    assembly: dict[tuple[str, str], float] = {}
    hosted: dict[tuple[str, str], float] = {}
    other_of = {a.id: a.other for a in om.assemblies}
    for op in om.model.operations:
        meaning = om.op(op.id)
        if meaning.bracket is None:
            continue
        seconds = _human_seconds(op, kinds)
        if meaning.assembly is not None and meaning.host is not None:
            # made only under this host (a flat's assemblies): counted for it alone
            key = (meaning.bracket, meaning.host)
            hosted[key] = hosted.get(key, 0.0) + seconds
        elif meaning.assembly is not None:
            key = (meaning.bracket, other_of[meaning.assembly])
            assembly[key] = assembly.get(key, 0.0) + seconds
        else:
            key3 = (meaning.bracket, meaning.element, meaning.where)
            build[key3] = build.get(key3, 0.0) + seconds
    return tuple(
        HostWork(
            bracket,
            h,
            build.get((bracket, h, "build_spot"), 0.0),
            build.get((bracket, h, "object"), 0.0),
            hosted.get((bracket, h), 0.0),
            sum(s for (b, c), s in assembly.items() if b == bracket and c != h),
        )
        for bracket, hosts in om.candidates
        for h in hosts
    )


def _human_seconds(op: Operation, kinds: dict[str, str]) -> float:
    """The least human time ``op`` takes: seconds times the humans, over its options."""
    return min(
        o.seconds * sum(1 for a in o.agents if kinds.get(a, a) == "human") for o in op.options
    )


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
      (at a spot, or in the object for the anchor) and its assemblies to the others
      (:func:`host_work`).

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
    unhosted: list[tuple[Operation, float]] = []  # human work that no bracket brings
    for op in model.operations:
        option_kinds = [{kinds.get(a, a) for a in o.agents} for o in op.options]
        if op.kind == "retreat":
            continue  # robot-only, after a hold: no human work, no head (a bound ignores it)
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
        elif om.op(op.id).bracket is None:
            unhosted.append((op, _human_seconds(op, kinds)))
    if len(transfers) < 2:
        return 0.0
    transfers.sort()
    head = transfers[0] + transfers[1] if robots == 1 else transfers[0]
    if humans == 1:
        head = max(head, ramp)
    # Transfers and moves are robot-only here, so host_work counts the human work alone.
    work: dict[str, list[HostWork]] = defaultdict(list)
    for w in host_work(om):
        work[w.bracket].append(w)
    best = math.inf
    for anchor in om.options(ids.ANCHOR):
        load = 0.0
        for op, seconds in unhosted:
            if _present_with(op, anchor):
                load += seconds
        for x, _hosts in om.candidates:
            load += min(
                (w.in_object if w.host == anchor else w.at_spot) + w.hosted + w.assemblies
                for w in work[x]
            )
        others = [d for e, d in moves.items() if e != anchor]
        best = min(best, load / humans + head + (min(others) if others else 0.0))
    return 0.0 if best is math.inf else best


def ramp_up_idle(
    om: OperationsModel, effort: float = RAMP_EFFORT, deadline: float | None = None
) -> float:
    """A proven idle time of the one human before the build spots' work is done; 0 if
    none is proven or the model is not of that shape.

    For a model with one anchor and one human, minimise the human's idle time before it
    has done W seconds of work (cpsat.IdleBefore), for W the spot work of each element.
    Every element's spot work precedes its move, so this idle comes before the last
    move, during which human_idle_bound counts the human idle too: the two add up. The
    solves are short (``effort`` each, within ``deadline``); what they prove (CP-SAT's
    bound, not a schedule found) is what counts.
    """
    humans = [a.name for a in om.model.agents if a.kind == "human"]
    if len(humans) != 1 or len(om.options(ids.ANCHOR)) != 1:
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
        (
            _proven_idle(om.model, human, work, effort, deadline)
            for work in sorted(set(spot.values()))
        ),
        default=0.0,
    )


def _proven_idle(
    model: SchedulingModel, agent: str, work: float, effort: float, deadline: float | None
) -> float:
    """CP-SAT's proven bound on ``agent``'s idle time before it has done ``work``."""
    s = solve(
        replace(model, objectives=(IdleBefore(agent, work),), known_lower_bound=0.0),
        SolveParams(effort=effort, deadline=deadline),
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
        if any(g.name != ids.ANCHOR for g in op.guard):
            continue
        per_option = [
            o.seconds * sum(1 for a in o.agents if kinds.get(a, a) == "robot") for o in op.options
        ]
        if min(per_option) > 0:
            work.append((op, min(per_option)))
    anchors = om.options(ids.ANCHOR)
    if not anchors:
        return 0.0
    return min(math.fsum(w for op, w in work if _present_with(op, a)) / robots for a in anchors)


def recipe_bound(om: OperationsModel, ramp: float = 0.0) -> float:
    """The better of the human-side bound (with ``ramp``, :func:`ramp_up_idle`) and the
    robots' load."""
    return max(human_idle_bound(om, ramp), robot_load_bound(om))


def human_work_bound(om: OperationsModel) -> float:
    """A bound that holds whatever the robots' durations: the human-side bound of ``om``
    with every robot-only option taking no time. Measured robot times are not known
    before a recipe's motion is planned, and planning it for every recipe only to bound
    it costs more than scheduling the few that rank (tmp.enumerate)."""
    kinds = {a.name: a.kind for a in om.model.agents}
    ops = tuple(
        replace(
            op,
            options=tuple(
                replace(o, seconds=0.0) if all(kinds.get(a, a) == "robot" for a in o.agents) else o
                for o in op.options
            ),
        )
        for op in om.model.operations
    )
    return human_idle_bound(replace(om, model=replace(om.model, operations=ops)))


def with_bound(om: OperationsModel) -> OperationsModel:
    """The model with the recipe's proven bound (:func:`recipe_bound`: the human's side
    or the robots' load) as a known lower bound."""
    bound = recipe_bound(om)
    if bound <= 0:
        return om
    return replace(om, model=replace(om.model, known_lower_bound=bound))


def _present_with(op: Operation, anchor: str) -> bool:
    """Whether ``op`` is present when ``anchor`` is the anchor (other guards: maybe)."""
    choices = {ids.ANCHOR: anchor}
    return all(g.holds(choices, {}) for g in op.guard if g.is_set(choices, {}))
