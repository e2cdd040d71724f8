"""Symmetry breaking in design.lp loses no design: against brute force without a layout.

Without a layout the encoding orders interchangeable brackets and components. Brute
force here assigns every demand to every bracket label, keeps the assignments that fill
each slot exactly with distinct components, and counts isomorphism classes; the
encoding must find the same number of non-isomorphic designs.
"""

from __future__ import annotations

import itertools
from collections import defaultdict

import networkx as nx
from hypothesis import given
from hypothesis import strategies as st

from asp.design import Connection, Design, derive_designs, structural_instances
from asp.task import parse_task

SLOTS = {
    "A": {"socket": ("dowel", 1), "corner": ("panel", 1)},
    "B": {"socket down": ("dowel", 1), "socket up": ("dowel", 1), "edge": ("panel", 2)},
    "C": {"socket": ("dowel", 1)},
}
ROD_POINTS = ("bottom", "top")
PLATE_POINTS = ("corner_ne", "corner_nw", "corner_sw", "corner_se")


@st.composite
def symmetric_tasks(draw: st.DrawFn) -> dict:
    """A random design over two shared kinds, described by configurations only.

    Components of one kind that take the same brackets at the same attach points share
    a configuration, so the task has interchangeable instances and often several
    non-isomorphic designs; sizes stay small enough for brute force.
    """
    components: list[tuple[str, list[str]]] = []  # (shape, free attach points)
    taken: list[dict[str, tuple[str, str]]] = []
    for _ in range(draw(st.integers(1, 3))):
        btype = draw(st.sampled_from(sorted(SLOTS)))
        here: set[int] = set()
        for slot, (shape, count) in SLOTS[btype].items():
            for _k in range(count):
                options = [
                    i
                    for i, (sh, free) in enumerate(components)
                    if sh == shape and free and i not in here
                ]
                if options and draw(st.booleans()):
                    i = draw(st.sampled_from(options))
                else:
                    components.append(
                        (shape, list(ROD_POINTS if shape == "dowel" else PLATE_POINTS))
                    )
                    taken.append({})
                    i = len(components) - 1
                ap = draw(st.sampled_from(components[i][1]))
                components[i][1].remove(ap)
                taken[i][ap] = (btype, slot)
                here.add(i)
    by_signature: dict[tuple, int] = defaultdict(int)
    for (shape, _free), attach in zip(components, taken, strict=True):
        by_signature[(shape, tuple(sorted(attach.items())))] += 1
    configs = [
        {
            "name": f"k{i}",
            "component": "rod" if shape == "dowel" else "plate",
            "recurrence": n,
            "attach": {ap: {"bracket": b, "slot": sl} for ap, (b, sl) in attach},
        }
        for i, ((shape, attach), n) in enumerate(sorted(by_signature.items()))
    ]
    return {
        "task": "sym",
        "components": {
            "rod": {"shape": "dowel", "length": 0.1, "diameter": 0.0127},
            "plate": {"shape": "panel", "size": [0.2, 0.1, 0.003]},
        },
        "brackets": {
            b: {"slots": {s: {"takes": sh, "count": n} for s, (sh, n) in slots.items()}}
            for b, slots in SLOTS.items()
        },
        "bill_of_materials": {"rod": 10, "plate": 10, "A": 10, "B": 10, "C": 10},
        "configurations": configs,
    }


def _brute_force_classes(task) -> int | None:
    instances = structural_instances(task)
    cfg = {c.name: c for c in task.configurations}
    demands: dict[str, list[tuple[str, str, str]]] = defaultdict(list)
    for name, _kind, cname in instances:
        for spec in cfg[cname].attach:
            demands[spec.bracket].append((name, spec.attach_point, spec.slot))
    needs = task.needs()
    if sum(len(d) for d in demands.values()) > 8:
        return None
    per_type: dict[str, list[list[tuple[str, tuple]]]] = {}
    for btype, ds in demands.items():
        n = needs[btype]
        slots = {s.name: s.count for s in task.bracket(btype).slots}
        options = []
        for labels in itertools.product(range(n), repeat=len(ds)):
            groups = defaultdict(list)
            for d, g in zip(ds, labels, strict=True):
                groups[g].append(d)
            if len(groups) != n:
                continue
            ok = all(
                sorted(x[2] for x in members)
                == sorted(s for s, c in slots.items() for _ in range(c))
                and len({x[0] for x in members}) == len(members)
                for members in groups.values()
            )
            if ok:
                options.append(list(groups.items()))
        per_type[btype] = options
    reps: list[nx.Graph] = []
    for combo in itertools.product(*per_type.values()):
        conns = []
        brackets = []
        for btype, groups in zip(per_type, combo, strict=True):
            for g, members in groups:
                bname = f"{btype}{g}"
                brackets.append((bname, btype))
                conns += [Connection(bname, slot, inst, ap) for inst, ap, slot in members]
        d = Design(tuple((n, k, c) for n, k, c in instances), tuple(brackets), tuple(conns))
        g = d.graph()
        if not nx.is_connected(g):
            continue
        same = lambda a, b: a.get("label") == b.get("label")  # noqa: E731
        if not any(nx.is_isomorphic(g, h, node_match=same, edge_match=same) for h in reps):
            reps.append(g)
    return len(reps)


@given(symmetric_tasks())
def test_non_isomorphic_designs_equal_brute_force(doc: dict) -> None:
    task = parse_task(doc, "sym.yaml")
    expected = _brute_force_classes(task)
    if expected is None:
        return
    result = derive_designs(task, limit=0)
    assert result.complete
    if expected == 0:
        assert result.status == "none"
    else:
        assert len(result.designs) == expected
