"""Hypothesis generators: random designs, the task files that describe them, brute force.

A generated design is a set of brackets, each holding distinct attach points of
components of the right shape. Its task file gives every component its own kind and a
configuration naming the bracket at each attach point, and a layout that puts the
attach points of one bracket within a millimetre of each other and a metre away from
every other bracket. Loading that file and running the encoding must give back the
design, and the recipes must equal the brute-force product over brackets.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from hypothesis import assume
from hypothesis import strategies as st

BRACKET_TYPES: dict[str, dict[str, tuple[str, int]]] = {
    "A": {"socket": ("dowel", 1), "corner": ("panel", 1)},
    "B": {"socket down": ("dowel", 1), "socket up": ("dowel", 1), "edge": ("panel", 2)},
    "C": {"socket": ("dowel", 1)},
    "D": {"socket down": ("dowel", 1), "socket up": ("dowel", 1), "corner": ("panel", 1)},
}
MAX_POINTS = 4


@dataclass(frozen=True)
class GeneratedDesign:
    """Brackets as (type, ((slot, component, attach point), ...)); components as (name, shape)."""

    components: tuple[tuple[str, str], ...]
    brackets: tuple[tuple[str, tuple[tuple[str, str, str], ...]], ...]

    def groups(self) -> list[tuple[str, tuple[tuple[str, str], ...]]]:
        return sorted((t, tuple(sorted((c, a) for _s, c, a in held))) for t, held in self.brackets)


@st.composite
def designs(draw: st.DrawFn, max_brackets: int = 5) -> GeneratedDesign:
    n = draw(st.integers(1, max_brackets))
    components: list[tuple[str, str]] = []
    used: dict[str, int] = {}
    brackets = []
    for _ in range(n):
        btype = draw(st.sampled_from(sorted(BRACKET_TYPES)))
        held: list[tuple[str, str, str]] = []
        in_bracket: set[str] = set()
        for slot, (shape, count) in BRACKET_TYPES[btype].items():
            for _k in range(count):
                options = [
                    c
                    for c, s in components
                    if s == shape and c not in in_bracket and used[c] < MAX_POINTS
                ]
                # The first slot of every later bracket reuses a component, so that
                # the design stays connected.
                must = bool(brackets) and not held
                reuse = bool(options) and (must or draw(st.booleans()))
                if reuse:
                    comp = draw(st.sampled_from(options))
                else:
                    comp = f"c{len(components)}"
                    components.append((comp, shape))
                    used[comp] = 0
                ap = f"p{used[comp]}"
                used[comp] += 1
                in_bracket.add(comp)
                held.append((slot, comp, ap))
        brackets.append((btype, tuple(held)))
    design = GeneratedDesign(tuple(components), tuple(brackets))
    assume(_connected(design))
    return design


def _connected(design: GeneratedDesign) -> bool:
    seen = {design.components[0][0]}
    changed = True
    while changed:
        changed = False
        for _t, held in design.brackets:
            names = {c for _s, c, _a in held}
            if names & seen and not names <= seen:
                seen |= names
                changed = True
    return len(seen) == len(design.components)


def task_document(design: GeneratedDesign, layout: bool = True) -> dict:
    """The task file that describes ``design`` (see the module docstring)."""
    used_types = sorted({t for t, _ in design.brackets})
    points: dict[str, dict[str, tuple[int, int, str, str]]] = {c: {} for c, _ in design.components}
    for j, (btype, held) in enumerate(design.brackets):
        for k, (slot, comp, ap) in enumerate(held):
            points[comp][ap] = (j, k, btype, slot)
    components = {}
    configurations = []
    for comp, shape in design.components:
        aps = {
            ap: {"position": [float(j) + 0.001 * k, 0.0, 0.0], "insertion": [0.0, 0.0, 1.0]}
            for ap, (j, k, _t, _s) in points[comp].items()
        }
        entry: dict = {"shape": shape, "attach_points": aps}
        if shape == "dowel":
            entry.update(length=0.1, diameter=0.0127)
        else:
            entry["size"] = [0.2, 0.1, 0.003]
        components[comp] = entry
        configurations.append(
            {
                "name": f"cfg_{comp}",
                "component": comp,
                "recurrence": 1,
                "attach": {
                    ap: {"bracket": t, "slot": s} for ap, (_j, _k, t, s) in points[comp].items()
                },
            }
        )
    bom: dict[str, int] = {c: 1 for c, _ in design.components}
    for t, _ in design.brackets:
        bom[t] = bom.get(t, 0) + 1
    doc = {
        "task": "generated",
        "tolerance": 0.015,
        "components": components,
        "brackets": {
            t: {
                "slots": {
                    s: {"takes": shape, "count": n} for s, (shape, n) in BRACKET_TYPES[t].items()
                }
            }
            for t in used_types
        },
        "bill_of_materials": bom,
        "configurations": configurations,
    }
    if layout:
        doc["layout"] = {c: {"component": c, "xyz": [0.0, 0.0, 0.0]} for c, _ in design.components}
    return doc


def brute_force_recipes(
    joined: dict[str, tuple[str, ...]],
    bracket_types: dict[str, str],
    forbidden: set[tuple[str, str]] = frozenset(),  # type: ignore[assignment]
    allowed: dict[str, list[frozenset[str]]] | None = None,
    points: dict[tuple[str, str], str] | None = None,
) -> set[frozenset[tuple[str, str]]]:
    """Every host choice: one host among each bracket's components, then the filters.

    ``forbidden`` holds (component, bracket type) pairs that may not host; ``allowed``
    (manual parts) maps a component to the sets of attach points its element may host,
    with ``points`` mapping (bracket, component) to the attach point it holds.
    """
    names = sorted(joined)
    out = set()
    for choice in itertools.product(*(joined[b] for b in names)):
        hosts = dict(zip(names, choice, strict=True))
        if any((h, bracket_types[b]) in forbidden for b, h in hosts.items()):
            continue
        if allowed is not None:
            assert points is not None
            ok = True
            for comp, options in allowed.items():
                hosted = frozenset(points[(b, comp)] for b, h in hosts.items() if h == comp)
                if hosted not in options:
                    ok = False
            if not ok:
                continue
        out.add(frozenset(hosts.items()))
    return out
