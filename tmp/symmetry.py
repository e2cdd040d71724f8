"""Symmetry breaking for one recipe with a fixed anchor.

Four legs that carry the same brackets and meet the same panel are interchangeable: a
schedule with two of them swapped is another schedule with the same makespan, and the
solver proves optimality by refuting every mirror image. The design's automorphisms
(asp.strategies) propose the swaps; one that keeps the recipe and the anchor is kept
only if :func:`cpsat.is_symmetry` confirms that the operations model, renamed by it,
is the same model (same durations, zones, precedences, mating rules). The kept swaps
form a group; the start orders below choose one schedule per orbit of schedules, by
the point-stabiliser chain: the first element of each orbit of elements moves no
later than the others of that orbit, then the same within what fixes that element.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from asp.design import Design
from asp.recipes import Recipe
from asp.strategies import Automorphism, act, automorphisms
from cpsat import Schedule, StartOrder, is_symmetry, maps_onto
from tmp import ids
from tmp.operations import OperationsModel
from tmp.robot_times import Measured, RobotTimes


def renaming(design: Design, sigma: Automorphism) -> Callable[[str], str]:
    """The renaming of operation, zone and choice names that ``sigma`` induces.

    Names mention components (``move:D_1``), brackets (``snap:T1@P/spot``) and attach
    points of components (``snap:T1:D_1.top``); an attach point goes where its
    connection goes.
    """
    comp, brk = sigma.comp(), sigma.brk()
    words = {**comp, **brk}
    point_of = {(c.bracket, c.component): c.attach_point for c in design.connections}
    for c in design.connections:
        image = point_of.get((brk[c.bracket], comp[c.component]))
        if image is not None:
            words[ids.attach_point(c.component, c.attach_point)] = ids.attach_point(
                comp[c.component], image
            )
    return ids.renamed(words)


def symmetry_group(
    design: Design, recipe: Recipe, om: OperationsModel, anchor: str
) -> tuple[Automorphism, ...]:
    """The design's automorphisms that keep the recipe and the anchor and that
    :func:`cpsat.is_symmetry` confirms on ``om`` (identity first)."""
    hosts = dict(recipe.hosts)
    return tuple(
        sigma
        for sigma in automorphisms(design)
        if sigma.comp().get(anchor, anchor) == anchor
        and act(sigma, hosts) == hosts
        and is_symmetry(om.model, renaming(design, sigma))
    )


def _chain(design: Design, om: OperationsModel, group: tuple[Automorphism, ...]):
    """The stabiliser chain: (element, its orbit, the group that fixes the elements
    before it) for each element whose move is always present, while the group acts."""
    moves = {op.id for op in om.model.operations if op.kind == "move" and not op.guard}
    current = list(group)
    for element, _kind, _config in design.components:
        if len(current) < 2:
            return
        if ids.move_op(element) not in moves:
            continue
        orbit = sorted({sigma.comp()[element] for sigma in current})
        if len(orbit) > 1:
            yield element, orbit, tuple(current)
        current = [sigma for sigma in current if sigma.comp()[element] == element]


def start_orders(
    design: Design, om: OperationsModel, group: tuple[Automorphism, ...]
) -> tuple[StartOrder, ...]:
    """Start orders that keep one schedule of each orbit: along the stabiliser chain,
    each element moves no later than the others of its orbit."""
    return tuple(
        StartOrder(
            ids.move_op(element),
            ids.move_op(other),
            f"symmetry: {element} moves no later than {other}",
        )
        for element, orbit, _group in _chain(design, om, group)
        for other in orbit
        if other != element
    )


def canonical(
    schedule: Schedule, design: Design, om: OperationsModel, group: tuple[Automorphism, ...]
) -> Schedule:
    """The image of ``schedule`` under the symmetries that satisfies :func:`start_orders`.

    Along the chain, the element of each orbit that moves first is renamed onto the
    orbit's first element by a symmetry fixing the elements before it; the result is a
    schedule of the same model with the same makespan, usable as a hint.
    """
    for element, orbit, current in _chain(design, om, group):
        start = {op.id: op.start for op in schedule.operations}
        first = min(orbit, key=lambda e: (start[ids.move_op(e)], e != element, e))
        sigma = next(s for s in current if s.comp()[first] == element)
        schedule = _renamed(schedule, renaming(design, sigma))
    return schedule


def _renamed(schedule: Schedule, name: Callable[[str], str]) -> Schedule:
    """A schedule with every operation, choice, order literal and span renamed."""
    return replace(
        schedule,
        operations=tuple(
            sorted(
                (replace(op, id=name(op.id)) for op in schedule.operations),
                key=lambda o: (o.start, o.end, o.id),
            )
        ),
        choices=tuple((name(c), name(o)) for c, o in schedule.choices),
        orders=tuple((name(o), v) for o, v in schedule.orders),
        spans=tuple(
            replace(sp, id=name(sp.id), resource=name(sp.resource)) for sp in schedule.spans
        ),
    )


def mirror(
    design: Design,
    recipe: Recipe,
    om: OperationsModel,
    other: Recipe,
    other_om: OperationsModel,
    anchors: tuple[str, str] | None = None,
) -> Automorphism | None:
    """An automorphism that takes ``recipe`` to ``other`` (and anchor ``anchors[0]`` to
    ``anchors[1]``) and its operations model onto ``other_om`` exactly (then the two
    have the same optimum), or None.

    Members of one strategy are images of each other under the design's automorphisms;
    they are the same scheduling problem only when the geometry agrees too (mating),
    which the model comparison decides.
    """
    hosts, wanted = dict(recipe.hosts), dict(other.hosts)
    for sigma in automorphisms(design):
        if anchors is not None and sigma.comp()[anchors[0]] != anchors[1]:
            continue
        if act(sigma, hosts) == wanted and maps_onto(
            om.model, renaming(design, sigma), other_om.model
        ):
            return sigma
    return None


def orbit_max(design: Design, recipe: Recipe, times: RobotTimes) -> RobotTimes:
    """Measured times made symmetric (``--symmetric-times``): each robot operation at
    each spot takes the largest seconds over its orbit under the design's automorphisms
    that keep the recipe, the union of the orbit's zones, and is impossible where any
    image is; what the loop blocked is blocked for every image. Measured durations
    differ from leg to leg, so exact symmetry detection rarely holds; rounded up, the
    legs are interchangeable again and the start orders prune (a schedule on these
    times is valid for the measured ones, the robot waiting where it is early)."""
    hosts = dict(recipe.hosts)
    names = [renaming(design, g) for g in automorphisms(design) if act(g, hosts) == hosts]
    by_id = {op: {m.spot: m for m in ms} for op, ms in times.results}
    out = []
    for op, found in times.results:
        images = [by_id.get(name(op)) for name in names]
        kept = []
        for m in found:
            same = [img.get(m.spot) if img is not None else m for img in images]
            if any(x is None for x in same):
                continue  # impossible for an image
            worst = max(same, key=lambda x: x.seconds)
            zones = tuple(dict.fromkeys(z for x in same for z in x.zones))
            kept.append(Measured(m.spot, worst.seconds, m.key, zones))
        out.append((op, tuple(kept)))
    blocked = tuple(
        dict.fromkeys(
            replace(b, op=name(b.op), anchor=name(b.anchor), before=tuple(map(name, b.before)))
            for b in times.blocked
            for name in names
        )
    )
    return replace(times, results=tuple(out), blocked=blocked)
