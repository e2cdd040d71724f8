"""Designs: the assembled object as a graph, derived by clingo from the task's rules.

A design says which bracket joins which attach points. Brackets are anonymous, so the
encoding labels them by first appearance (``design.lp``); without a layout, identical
structural components are interchangeable too, and the encoding orders them. What is
left of the symmetry is removed here by graph isomorphism (networkx), so the designs
reported are pairwise non-isomorphic: two designs are the same when a renaming of
components and brackets of the same kinds maps one onto the other, keeping slots and
attach-point names.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Callable
from dataclasses import dataclass

import networkx as nx

from asp.geometry import near_pairs
from asp.solver import Program, fact, iter_atoms
from asp.status import DesignStatus
from asp.task import Configuration, Task


@dataclass(frozen=True)
class Connection:
    """One edge of a design: slot ``slot`` of bracket ``bracket`` holds an attach point."""

    bracket: str
    slot: str
    component: str
    attach_point: str


@dataclass(frozen=True)
class Design:
    """The object as a graph: components, brackets and the connections between them."""

    components: tuple[tuple[str, str, str], ...]  # (name, kind, configuration)
    brackets: tuple[tuple[str, str], ...]  # (name, bracket type)
    connections: tuple[Connection, ...]

    def kind_of(self, component: str) -> str:
        """The structural kind of a component."""
        return next(k for n, k, _ in self.components if n == component)

    def config_of(self, component: str) -> str:
        """The configuration a component takes."""
        return next(c for n, _k, c in self.components if n == component)

    def type_of(self, bracket: str) -> str:
        """The type of a bracket instance."""
        return next(t for n, t in self.brackets if n == bracket)

    def joined(self, bracket: str) -> tuple[Connection, ...]:
        """The connections of one bracket."""
        return tuple(c for c in self.connections if c.bracket == bracket)

    def graph(self, attach_points: bool = True) -> nx.Graph:
        """The labelled incidence graph: component and bracket nodes, connection edges.

        Edges carry the slot and, unless ``attach_points`` is false (automorphisms
        ignore attach-point names), the attach point.
        """
        g = nx.Graph()
        for name, kind, _cfg in self.components:
            g.add_node(("c", name), label=f"component:{kind}")
        for name, btype in self.brackets:
            g.add_node(("b", name), label=f"bracket:{btype}")
        for c in self.connections:
            label = f"{c.slot}|{c.attach_point}" if attach_points else c.slot
            g.add_edge(("c", c.component), ("b", c.bracket), label=label)
        return g

    def signature(self) -> Counter[tuple[str, ...]]:
        """What each bracket joins, up to names: its type, and (kind, attach point, slot)s."""
        out: Counter[tuple[str, ...]] = Counter()
        for name, btype in self.brackets:
            parts = sorted(
                f"{self.kind_of(c.component)}[{self.config_of(c.component)}].{c.attach_point}->{c.slot}"
                for c in self.joined(name)
            )
            out[(btype, *parts)] += 1
        return out

    def describe(self) -> list[str]:
        """One line per bracket: what it joins."""
        lines = []
        for name, btype in self.brackets:
            held = ", ".join(
                f"{c.component}.{c.attach_point} ({c.slot})" for c in self.joined(name)
            )
            lines.append(f"{name} ({btype}): {held}")
        return lines


@dataclass(frozen=True)
class DesignResult:
    """The designs the rules admit: status unique, ambiguous or none."""

    status: DesignStatus
    designs: tuple[Design, ...]  # pairwise non-isomorphic, in a stable order
    complete: bool  # every labelled design was enumerated
    labelled: int  # how many labelled designs clingo produced
    reason: str = ""

    def differences(self) -> list[str]:
        """What tells the designs apart, in words."""
        if len(self.designs) < 2:
            return []
        lines = []
        base = self.designs[0].signature()
        for i, d in enumerate(self.designs[1:], 2):
            sig = d.signature()
            only1 = base - sig
            only2 = sig - base
            if only1 or only2:
                a = "; ".join(f"{k[0]} joining {', '.join(k[1:])}" for k in sorted(only1))
                b = "; ".join(f"{k[0]} joining {', '.join(k[1:])}" for k in sorted(only2))
                lines.append(
                    f"design 1 has {a or 'nothing else'} where design {i} has {b or 'nothing else'}"
                )
            else:
                lines.append(
                    f"design 1 and design {i} have brackets joining the same attach points of the same "
                    "kinds, but link the components differently (which attach points of one component "
                    "reach which of another)"
                )
        return lines


def structural_instances(task: Task) -> list[tuple[str, str, str | None]]:
    """Structural instances (name, kind, fixed configuration or None), in a stable order."""
    if task.layout is not None:
        return [(p.name, p.component, p.configuration) for p in task.layout]
    out = []
    for kind in task.components:
        k = 0
        for cfg in task.configurations:
            if cfg.component != kind.name:
                continue
            for _ in range(cfg.recurrence):
                k += 1
                out.append((f"{kind.name}_{k}", kind.name, cfg.name))
    return out


def _slot_mismatch(task: Task) -> str:
    """Why the slots' loads cannot fill whole brackets, or '' when they can."""
    load = task.slot_load()
    needs = task.needs()
    for b in task.brackets:
        n = needs.get(b.name, 0)
        if not n:
            continue
        for s in b.slots:
            have = load.get((b.name, s.name), 0)
            if have != n * s.count:
                return (
                    f"bracket {b.name}: the configurations need {n} of them, whose '{s.name}' slots hold "
                    f"{n * s.count} connections ({s.count} each), but the configurations give that slot "
                    f"{have}"
                )
    return ""


def design_facts(task: Task) -> list[str]:
    """The input facts of ``design.lp`` (see doc.lp)."""
    facts = []
    instances = structural_instances(task)
    for name, kind, cfg in instances:
        facts.append(fact("instance", name, kind))
        if cfg is not None:
            facts.append(fact("fixed_config", name, cfg))
    for cfg in task.configurations:
        facts.append(fact("config", cfg.name, cfg.component, cfg.recurrence))
        for spec in cfg.attach:
            facts.append(fact("config_ap", cfg.name, spec.attach_point, spec.bracket, spec.slot))
    needs = task.needs()
    for b in task.brackets:
        for s in b.slots:
            facts.append(fact("slot", b.name, s.name, s.count))
        for g in range(1, needs.get(b.name, 0) + 1):
            facts.append(fact("label", b.name, g))
    # The demand order: instances in order, attach points in their kind's order.
    order: dict[str, int] = defaultdict(int)
    for name, kind, _cfg in instances:
        for ap in task.component(kind).attach_points:
            types = sorted(
                {
                    s.bracket
                    for c in task.configurations
                    if c.component == kind
                    for s in c.attach
                    if s.attach_point == ap.name
                }
            )
            for btype in types:
                order[btype] += 1
                facts.append(fact("dorder", btype, order[btype], name, ap.name))
    if task.layout is None:
        by_class: dict[tuple[str, str], list[str]] = defaultdict(list)
        for name, kind, cfg in instances:
            assert cfg is not None
            by_class[(kind, cfg)].append(name)
        for (_kind, cfg_name), members in by_class.items():
            cfg = next(c for c in task.configurations if c.name == cfg_name)
            first = _ordering_point(task, cfg)
            for a, b in zip(members, members[1:], strict=False):
                facts.append(fact("member_next", a, b, first))
    else:
        facts.append(fact("layout"))
        for (i1, a1), (i2, a2), _d in near_pairs(task):
            facts.append(fact("near", i1, a1, i2, a2))
            facts.append(fact("near", i2, a2, i1, a1))
    return facts


def _ordering_point(task: Task, cfg: Configuration) -> str:
    """The attach point by which interchangeable instances of ``cfg`` are ordered.

    Any attach point that is the first of its bracket type in the configuration keeps
    the ordering sound (docs/recipes.md); one whose bracket joins several components
    breaks the most symmetry, since single-connection brackets are ordered already.
    """
    types = {s.attach_point: s.bracket for s in cfg.attach}
    points = [ap.name for ap in task.component(cfg.component).attach_points if ap.name in types]
    firsts = [a for i, a in enumerate(points) if types[a] not in {types[b] for b in points[:i]}]
    for a in firsts:
        if sum(s.count for s in task.bracket(types[a]).slots) > 1:
            return a
    return firsts[0]


def _design_from_model(
    task: Task, model: tuple, instances: list[tuple[str, str, str | None]]
) -> Design:
    index = {name: i for i, (name, _k, _c) in enumerate(instances)}
    uses = dict(iter_atoms(model, "uses"))
    ap_index = {
        (name, ap.name): j
        for name, kind, _c in instances
        for j, ap in enumerate(task.component(kind).attach_points)
    }
    groups: dict[tuple[str, int], list[tuple[str, str]]] = defaultdict(list)
    for inst, ap, btype, g in iter_atoms(model, "at"):
        groups[(str(btype), int(g))].append((str(inst), str(ap)))
    slot_of = {
        (name, s.attach_point): s.slot
        for name, _k, _c in instances
        for cfg in task.configurations
        if cfg.name == uses[name]
        for s in cfg.attach
    }
    # Name brackets by content: within a type, by the first attach point they hold.
    by_type: dict[str, list[list[tuple[str, str]]]] = defaultdict(list)
    for (btype, _g), members in groups.items():
        by_type[btype].append(sorted(members, key=lambda m: (index[m[0]], ap_index[m])))
    brackets = []
    connections = []
    for b in task.brackets:
        for k, members in enumerate(
            sorted(
                by_type.get(b.name, []), key=lambda ms: [(index[m[0]], ap_index[m]) for m in ms]
            ),
            1,
        ):
            bname = f"{b.name}_{k}" if b.name[-1].isdigit() else f"{b.name}{k}"
            brackets.append((bname, b.name))
            for inst, ap in members:
                connections.append(Connection(bname, slot_of[(inst, ap)], inst, ap))
    components = tuple((name, kind, str(uses[name])) for name, kind, _c in instances)
    return Design(components, tuple(brackets), tuple(connections))


def _canonical_text(d: Design) -> str:
    return "\n".join(
        sorted(f"{c.bracket}:{c.slot}:{c.component}.{c.attach_point}" for c in d.connections)
    )


def derive_designs(
    task: Task, limit: int = 2000, progress: Callable[[str], None] | None = None
) -> DesignResult:
    """The non-isomorphic designs that the task's rules (and layout) admit.

    Enumerates at most ``limit`` labelled designs; ``complete`` says whether that was
    all of them.
    """
    why = _slot_mismatch(task)
    if why:
        return DesignResult(DesignStatus.NONE, (), True, 0, f"no design: {why}")
    instances = structural_instances(task)
    prog = Program(["design.lp"], design_facts(task))
    prog.ground()

    def tick(n: int) -> None:
        if progress is not None and n % 5000 == 0:
            progress(f"designs: {n} labelled designs so far")

    out = prog.solve(limit=limit, on_model=tick)
    if not out.models:
        reason = "no design: no way to join the attach points with the brackets"
        if task.layout is not None:
            reason += " under the layout (are the attach points that share a bracket within the tolerance?)"
        return DesignResult(DesignStatus.NONE, (), True, 0, reason)
    designs = [_design_from_model(task, m, instances) for m in out.models]
    classes: dict[str, list[tuple[Design, nx.Graph]]] = defaultdict(list)
    reps: list[Design] = []
    for d in designs:
        g = d.graph()
        h = nx.weisfeiler_lehman_graph_hash(g, node_attr="label", edge_attr="label", iterations=4)
        bucket = classes[h]
        if any(
            nx.is_isomorphic(g, g2, node_match=_same_label, edge_match=_same_label)
            for _d2, g2 in bucket
        ):
            continue
        bucket.append((d, g))
        reps.append(d)
    reps.sort(key=_canonical_text)
    # An assembled object is one piece: designs whose brackets leave it in several are dropped.
    whole = [d for d in reps if nx.is_connected(d.graph())]
    if not whole:
        g = reps[0].graph()
        parts = sorted(
            sorted(n for kind, n in comp if kind == "c") for comp in nx.connected_components(g)
        )
        words = "; ".join(", ".join(p) for p in parts)
        return DesignResult(
            DesignStatus.NONE,
            (),
            out.exhausted,
            len(out.models),
            f"no design: the brackets join the components into {len(parts)} separate pieces ({words})",
        )
    reps = whole
    complete = out.exhausted
    status = DesignStatus.UNIQUE if len(reps) == 1 and complete else DesignStatus.AMBIGUOUS
    reason = ""
    if status is DesignStatus.AMBIGUOUS:
        more = "" if complete else " at least"
        reason = f"the rules admit{more} {len(reps)} non-isomorphic designs; add a layout or pick one with --design N"
    return DesignResult(status, tuple(reps), complete, len(out.models), reason)


def _same_label(a: dict, b: dict) -> bool:
    return a.get("label") == b.get("label")
