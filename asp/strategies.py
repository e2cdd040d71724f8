"""Strategies: recipes up to the symmetries of the design.

An automorphism of a design is a renaming of its components and brackets that keeps
component kinds, bracket types and slot specifications, and maps connections onto
connections; attach-point names are ignored (docs/design.md, Words). It acts on recipes by
``(s.h)(s(b)) = s(h(b))``. Two recipes in one orbit are one strategy.

Counting needs no enumeration. A recipe is fixed by ``s`` when ``h(s(b)) = s(h(b))``
for every bracket; along a cycle ``b0 -> b1 -> ... -> b(k-1)`` of ``s`` on the
brackets, ``h(b0)`` decides the rest and must be a component ``c`` joined by ``b0``
with ``s^k(c) = c``. So ``fix(s)`` is a product over cycles, and Burnside's lemma gives
the number of strategies as the average of ``fix`` over the group.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from networkx.algorithms.isomorphism import GraphMatcher

from asp.design import Design
from asp.solver import fact

MAX_GROUP = 50_000


@dataclass(frozen=True)
class Automorphism:
    """A symmetry of a design: where each component and each bracket goes."""

    components: tuple[tuple[str, str], ...]
    brackets: tuple[tuple[str, str], ...]

    def comp(self) -> dict[str, str]:
        """The component map."""
        return dict(self.components)

    def brk(self) -> dict[str, str]:
        """The bracket map."""
        return dict(self.brackets)


def automorphisms(design: Design, limit: int = MAX_GROUP) -> tuple[Automorphism, ...]:
    """The automorphism group of a design, identity first, in a stable order.

    Raises
    ------
    OverflowError
        When the group has more than ``limit`` elements.
    """
    g = design.graph(attach_points=False)
    same = lambda a, b: a["label"] == b["label"]  # noqa: E731
    out = []
    for mapping in GraphMatcher(g, g, node_match=same, edge_match=same).isomorphisms_iter():
        comps = tuple(sorted((a[1], b[1]) for a, b in mapping.items() if a[0] == "c"))
        brks = tuple(sorted((a[1], b[1]) for a, b in mapping.items() if a[0] == "b"))
        out.append(Automorphism(comps, brks))
        if len(out) > limit:
            raise OverflowError(f"the design has more than {limit} automorphisms")
    out.sort(
        key=lambda s: (any(a != b for a, b in s.components + s.brackets), s.components, s.brackets)
    )
    return tuple(out)


def fixed_recipes(design: Design, sigma: Automorphism) -> int:
    """How many recipes ``sigma`` maps onto themselves (module docstring)."""
    comp, brk = sigma.comp(), sigma.brk()
    joined = {b: {c.component for c in design.joined(b)} for b, _t in design.brackets}
    seen: set[str] = set()
    total = 1
    for start, _t in design.brackets:
        if start in seen:
            continue
        cycle = [start]
        while brk[cycle[-1]] != start:
            cycle.append(brk[cycle[-1]])
        seen.update(cycle)
        k = len(cycle)
        options = 0
        for c in joined[start]:
            image = c
            for _ in range(k):
                image = comp[image]
            options += image == c
        total *= options
        if not total:
            return 0
    return total


def count_strategies(design: Design, group: Sequence[Automorphism]) -> int:
    """The number of orbits of recipes under ``group`` (Burnside's lemma)."""
    avg = Fraction(sum(fixed_recipes(design, s) for s in group), len(group))
    if avg.denominator != 1:
        raise ArithmeticError("Burnside's average is not a whole number: the group is not a group")
    return int(avg)


def act(sigma: Automorphism, hosts: dict[str, str]) -> dict[str, str]:
    """The image of a host map under an automorphism."""
    comp, brk = sigma.comp(), sigma.brk()
    return {brk[b]: comp[h] for b, h in hosts.items()}


def _vector(design: Design, hosts: dict[str, str]) -> tuple[int, ...]:
    index = {n: i for i, (n, _k, _c) in enumerate(design.components)}
    return tuple(index[hosts[b]] for b, _t in design.brackets)


def strategy_id(design: Design, group: Sequence[Automorphism], hosts: dict[str, str]) -> str:
    """The id of a recipe's strategy: ``s`` + a hash of its orbit's lex-least member."""
    best = min((_vector(design, act(s, hosts)), act(s, hosts)) for s in group)[1]
    text = ";".join(f"{b}={h}" for b, h in sorted(best.items()))
    return "s" + hashlib.sha1(text.encode("utf-8")).hexdigest()[:10]


def lex_leader_facts(design: Design, group: Sequence[Automorphism]) -> list[str]:
    """Facts for ``distinct.lp``: a recipe must be lex-least in its orbit.

    Brackets are positions (design order) and components values (design order); for
    each non-identity ``s``, ``perm_b(S,I,J)`` says position I of ``s.h`` reads the
    host of position J (``b_J = s^-1(b_I)``) and ``perm_c(S,C,D)`` that ``s(C) = D``.
    """
    facts = []
    pos = {b: i for i, (b, _t) in enumerate(design.brackets, 1)}
    for b, i in pos.items():
        facts.append(fact("pos", i, b))
    for i, (n, _k, _c) in enumerate(design.components, 1):
        facts.append(fact("cidx", n, i))
    for k, sigma in enumerate(group):
        if all(a == b for a, b in sigma.components + sigma.brackets):
            continue
        facts.append(fact("sym", k))
        for b, image in sigma.brackets:
            facts.append(fact("perm_b", k, pos[image], pos[b]))
        for c, image in sigma.components:
            facts.append(fact("perm_c", k, c, image))
    return facts


_STRING = re.compile(r'"((?:[^"\\]|\\.)*)"')


def rule_names(paths: Sequence[str | Path]) -> set[str]:
    """The string constants that user rule files mention."""
    names: set[str] = set()
    for p in paths:
        try:
            names.update(_STRING.findall(Path(p).read_text(encoding="utf-8")))
        except OSError:
            continue  # the rule loader reports unreadable files
    return names


def rule_preserving(
    design: Design, group: Sequence[Automorphism], names: set[str]
) -> tuple[Automorphism, ...]:
    """The automorphisms that map the rule set onto itself.

    A rule that names a component or a bracket is kept by the automorphisms that fix
    it; one that names an attach point by those that map every connection at that
    attach point to a connection at an attach point of the same name. Kinds and types
    are kept by every automorphism. This subgroup is sound for symmetry breaking.
    """
    comps = {n for n, _k, _c in design.components} & names
    brks = {b for b, _t in design.brackets} & names
    aps = {c.attach_point for c in design.connections} & names
    if not (comps or brks or aps):
        return tuple(group)
    at = {(c.bracket, c.component): c.attach_point for c in design.connections}
    kept = []
    for s in group:
        cm, bm = s.comp(), s.brk()
        if any(cm[c] != c for c in comps) or any(bm[b] != b for b in brks):
            continue
        if any(
            (ap in aps or at[(bm[b], cm[c])] in aps) and at[(bm[b], cm[c])] != ap
            for (b, c), ap in at.items()
        ):
            continue
        kept.append(s)
    return tuple(kept)
