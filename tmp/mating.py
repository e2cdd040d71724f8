"""Mating and flats: which moves can make which assemblies, and which components join first.

A move makes every assembly between the moving element and its neighbours in place,
and one straight move can only do so along an approach that suits each of them, within
:data:`MATING_TOLERANCE_DEG` (``docs/operations.md``, Mating). Components that share a
slot form a flat, joined at one build spot and placed as one element
(``docs/operations.md``, Flats). This module holds the geometry of those rules; the
operations model (:mod:`tmp.operations`) states them as choices and forbidden sets.
"""

from __future__ import annotations

import itertools
import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache

import networkx as nx

from asp.design import Design
from asp.task import Vec3
from cpsat import Guard
from tmp import ids

MATING_TOLERANCE_DEG = 15.0
"""float: Two insertion directions closer than this can be mated by one straight move."""

SAME_DIRECTION_DEG = 1e-6
"""float: Directions closer than this are one approach."""


@dataclass(frozen=True)
class HostCut:
    """Hosts that may not all hold, and why (a flat that could not be joined)."""

    hosts: tuple[tuple[str, str], ...]  # (bracket, host)
    reason: str


@dataclass(frozen=True)
class Requirement:
    """What one assembly asks of its mover's move: an approach among ``directions``
    (object frame) when ``other`` is in place, under the host ``guards``."""

    directions: tuple[Vec3, ...]
    other: str
    guards: tuple[Guard, ...]
    assembly: str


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


def with_members(e: str, members: Sequence[str]) -> str:
    """An element in words, with the other members of its flat: ``P with Q, R``."""
    rest = [m for m in members if m != e]
    return f"{e} with {', '.join(rest)}" if rest else e


def flat_cuts(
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
        if not joinable(tuple(members), active):
            joined = nx.Graph([(h, c) for h, c, _ds in active])
            joined.add_nodes_from(members)
            why = (
                "no order of its members moves each onto the others along one approach"
                if nx.is_connected(joined)
                else "they do not join all its members"
            )
            reason = (
                f"the flat {with_members(flat, members)} cannot be joined at its spot with "
                + ", ".join(f"{x} on {h}" for x, h in host.items())
                + f": {why}"
            )
            cuts.append(HostCut(tuple(host.items()), reason))
    return cuts


def joinable(members: tuple[str, ...], active: Sequence[tuple[str, str, tuple[Vec3, ...]]]) -> bool:
    """Whether the members can be joined one by one, each after one it connects to and
    moving onto those already there along one approach (the assemblies ``active``:
    host, component, the component's directions). Dynamic programming over the sets
    joined: a set can be joined when some member can join the rest last."""

    def joins_last(m: str, there: frozenset[str]) -> bool:
        if not any((c == m and h in there) or (h == m and c in there) for h, c, _ds in active):
            return False
        reqs = [ds for h, c, ds in active if c == m and h in there and ds] + [
            tuple(scaled(d, -1.0) for d in ds)
            for h, c, ds in active
            if h == m and c in there and ds
        ]
        return one_approach(reqs)

    @cache
    def feasible(joined: frozenset[str]) -> bool:
        return len(joined) == 1 or any(
            joins_last(m, joined - {m}) and feasible(joined - {m}) for m in sorted(joined)
        )

    return feasible(frozenset(members))


def admits(r: Requirement, d: Vec3) -> bool:
    """Whether a move along ``d`` suits the requirement ``r``."""
    return within(r.directions, d)


def within(directions: Sequence[Vec3], d: Vec3) -> bool:
    """Whether a move along ``d`` suits one of ``directions`` (within the tolerance)."""
    return any(angle(a, d) <= MATING_TOLERANCE_DEG for a in directions)


def one_approach(direction_sets: Sequence[Sequence[Vec3]]) -> bool:
    """Whether one of the directions named suits every set (true when there is none)."""
    if not direction_sets:
        return True
    return any(all(within(ds, d) for ds in direction_sets) for dirs in direction_sets for d in dirs)


def conflicting_pairs(
    reqs: Sequence[Requirement],
) -> list[tuple[Requirement, Requirement]]:
    """The pairs of requirements (one direction each) that no one approach suits;
    pairs of one assembly, or whose host guards contradict, never conflict."""
    return [
        (r1, r2)
        for i, r1 in enumerate(reqs)
        for r2 in reqs[i + 1 :]
        if r1.assembly != r2.assembly
        and not admits(r1, r2.directions[0])
        and not contradicts(r1.guards, r2.guards)
    ]


def distinct(ds: Sequence[Vec3], tolerance: float) -> list[Vec3]:
    """The directions of ``ds`` in order, leaving out any ``tolerance`` degrees of an
    earlier one."""
    out: list[Vec3] = []
    for d in ds:
        if all(angle(d, o) > tolerance for o in out):
            out.append(d)
    return out


def clustered(reqs: Sequence[Requirement]) -> bool:
    """Whether any two directions are either the same or more than twice the tolerance
    apart: then a set of assemblies suits one move exactly when each two of them do,
    and pair rules say it all."""
    ds = distinct([d for r in reqs for d in r.directions], SAME_DIRECTION_DEG)
    return all(
        angle(a, b) > 2 * MATING_TOLERANCE_DEG for i, a in enumerate(ds) for b in ds[i + 1 :]
    )


def contradicts(*gs: tuple[Guard, ...]) -> bool:
    """Host guards that cannot hold together (one bracket, two hosts)."""
    picks = {}
    for g in itertools.chain(*gs):
        if g.option is not None and not g.negated:
            if picks.get(g.name, g.option) != g.option:
                return True
            picks[g.name] = g.option
    return False


def host_pairs(guards: Sequence[Guard]) -> tuple[tuple[str, str], ...]:
    """The (bracket, host) picks of host guards."""
    return tuple(dict.fromkeys((ids.host_of_choice(g.name), g.option or "") for g in guards))


def angle(a: Vec3, b: Vec3) -> float:
    """The angle between two directions, in degrees."""
    dot = sum(x * y for x, y in zip(a, b, strict=True))
    na = math.sqrt(sum(x * x for x in a))
    nb = math.sqrt(sum(x * x for x in b))
    return math.degrees(math.acos(max(-1.0, min(1.0, dot / (na * nb)))))


def scaled(v: Vec3, k: float) -> Vec3:
    """``v`` times ``k``."""
    return (k * v[0], k * v[1], k * v[2])


def fmt_direction(v: Vec3) -> str:
    """A direction in words: ``(+0.00, -0.71, +0.71)``, as mating reasons and approach
    options name it."""
    # round first so that a tiny negative never prints as -0.00
    return "(" + ", ".join(f"{round(x, 2) + 0.0:+.2f}" for x in v) + ")"


def fmt_directions(ds: Sequence[Vec3]) -> str:
    """Several directions in words, joined by ``or``."""
    return " or ".join(fmt_direction(d) for d in ds)
