"""The names of the operations model: how each id is spelt, and read back.

Every choice, span, zone, sub-task, order literal and operation of
:func:`tmp.operations.build_operations` is named here, and every module that needs a
part of a name back (which bracket a host choice is for, which element a spot span
holds) asks here. Nothing else builds or slices an id.

The grammar: a name is ``kind:subject`` (``move:D_1``, ``host:T1``, ``spot:P``) or, for
an operation of a part at a place, ``kind:part@place`` (``transfer:T1@D_1/spot``);
assemblies are ``bracket:component.attach_point`` (``T1:D_1.top``). The subjects are
the task's instance names: components, brackets and attach points are words of
letters, digits and underscores, so ``:``, ``@``, ``/``, ``.``, ``<`` and ``=`` only
ever separate them. :func:`renamed` relies on that.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping

ANCHOR = "anchor"
"""str: The choice of the anchor (its options are elements)."""

OBJECT = "object"
"""str: The object area's zone, and the place of whatever is in the object."""

STORAGE = "storage"
"""str: The storage zone."""

SPOT = "spot"
"""str: The place "at the element's build spot" (``transfer:T1@D_1/spot``)."""

ROUTE_SPOT, ROUTE_DIRECT = "spot", "direct"
"""str: The options of a route choice: built at a spot, or brought straight in."""

NO_PARENT = "none"
"""str: The option of a parent choice for the anchor."""


# -- choices --------------------------------------------------------------------------


def host_choice(bracket: str) -> str:
    """The choice of the component that hosts ``bracket``."""
    return f"host:{bracket}"


def route_choice(element: str) -> str:
    """The choice of how ``element`` comes in: built at a spot, or straight from storage."""
    return f"route:{element}"


def parent_choice(element: str) -> str:
    """The choice of the neighbour that is in place when ``element`` moves."""
    return f"parent:{element}"


def approach_choice(element: str) -> str:
    """The choice of the direction ``element`` moves in along."""
    return f"approach:{element}"


def spot_choice(element: str) -> str:
    """The choice of the build spot where ``element`` is built (measured robot times,
    which differ per spot)."""
    return f"at:{element}"


HOST, ROUTE, PARENT, APPROACH = "host", "route", "parent", "approach"
"""str: The kinds of choice that :func:`choice_kind` reads back (besides the anchor)."""


def choice_kind(name: str) -> tuple[str, str]:
    """A choice's kind and subject: ``("host", "T1")``, ``("anchor", "")``."""
    kind, _, subject = name.partition(":")
    return kind, subject


def is_route_choice(name: str) -> bool:
    """Whether ``name`` is a route choice."""
    return choice_kind(name)[0] == ROUTE


def hosts_chosen(choices: Iterable[tuple[str, str]]) -> dict[str, str]:
    """The (bracket -> host) picks among (choice, option) pairs."""
    out = {}
    for name, option in choices:
        kind, bracket = choice_kind(name)
        if kind == HOST:
            out[bracket] = option
    return out


def host_of_choice(name: str) -> str:
    """The bracket a host choice is for."""
    kind, subject = choice_kind(name)
    if kind != HOST:
        raise ValueError(f"{name!r} is not a host choice")
    return subject


# -- spans, zones, sub-tasks, order literals ------------------------------------------


def spot_span(element: str) -> str:
    """The span that holds a build spot for ``element`` until it moves."""
    return f"spot:{element}"


def spot_span_at(element: str, spot: str) -> str:
    """The span that holds build spot ``spot`` for ``element``, when it is built there
    (a spot choice)."""
    return f"spot:{element}@{spot}"


def spot_span_element(span_id: str) -> str | None:
    """The element of a spot span (either kind), or None for another span."""
    kind, _, subject = span_id.partition(":")
    return subject.partition("@")[0] if kind == "spot" else None


def build_zone(element: str) -> str:
    """The zone of the build spot where ``element`` is built."""
    return f"build:{element}"


def is_build_zone(zone: str) -> bool:
    """Whether ``zone`` is a build spot's zone (not storage or the object)."""
    return zone.startswith("build:")


def build_subtask(element: str) -> str:
    """The build sub-task of an element (a planning-graph node)."""
    return f"build:{element}"


def assembly_subtask(assembly: str) -> str:
    """The assembly sub-task of an assembly (a planning-graph node)."""
    return f"assembly:{assembly}"


def order_literal(before: str, element: str) -> str:
    """The order literal "operation ``before`` ends before ``element`` moves"."""
    return ends_before(before, move_op(element))


def ends_before(before: str, after: str) -> str:
    """The order literal "operation ``before`` ends before operation ``after`` starts"."""
    return f"{before}<{after}"


# -- operations -----------------------------------------------------------------------


def attach_point(component: str, point: str) -> str:
    """An attach point of a component, as ids write it: ``D_1.top``."""
    return f"{component}.{point}"


def assembly_id(bracket: str, component: str, point: str) -> str:
    """The id of the assembly made at a connection: ``T1:D_1.top``."""
    return f"{bracket}:{attach_point(component, point)}"


def at_host(host: str, place: str) -> str:
    """Where a bracket is built onto ``host``: ``D_1/spot`` or ``D_1/object``."""
    return f"{host}/{place}"


def transfer_op(part: str, place: str) -> str:
    """The transfer of ``part`` (a body, or a bracket onto its host) to ``place``."""
    return f"transfer:{part}@{place}"


def snap_op(bracket: str, place: str) -> str:
    """The snap of ``bracket`` onto its host at ``place`` (:func:`at_host`)."""
    return f"snap:{bracket}@{place}"


def assembly_snap_op(assembly: str, suffix: str) -> str:
    """The snap that makes ``assembly``; ``suffix`` tells its candidates apart."""
    return f"snap:{assembly}{suffix}"


def candidate_suffix(place: str) -> str:
    """The suffix that tells apart the candidates of one operation: ``@D_1/spot`` for a
    bracket's screws at its host's build, ``@P`` for an assembly's snap by host P."""
    return f"@{place}"


def screw_ops(prefix: str, k: int, suffix: str) -> tuple[str, str]:
    """The k-th screw's position and fasten operations of a bracket or an assembly."""
    return f"position:{prefix}:{k}{suffix}", f"fasten:{prefix}:{k}{suffix}"


def move_op(element: str) -> str:
    """The move of ``element`` into the object."""
    return f"move:{element}"


def hold_op(element: str) -> str:
    """The hold of ``element`` while it is fixed."""
    return f"hold:{element}"


def retreat_op(element: str) -> str:
    """The robot's way out after holding ``element``: from the insertion pose, opened, to
    neutral."""
    return f"retreat:{element}"


# -- renaming -------------------------------------------------------------------------

_WORD = r"A-Za-z0-9_"


def renamed(words: Mapping[str, str]) -> Callable[[str], str]:
    """The renaming of names that maps each word of ``words`` (an instance name, or a
    ``component.attach_point``) to its image, whole words only (the grammar above)."""
    changed = {k: v for k, v in words.items() if k != v}
    if not changed:
        return lambda text: text
    keys = sorted(changed, key=lambda k: (-len(k), k))
    pattern = re.compile(rf"(?<![{_WORD}])(" + "|".join(map(re.escape, keys)) + rf")(?![{_WORD}.])")
    return lambda text: pattern.sub(lambda m: changed[m.group(1)], text)
