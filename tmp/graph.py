"""Planning graphs (thesis §4.3, Fig. 4.9) and the seed's task plans (§4.4).

A planning graph is a networkx ``DiGraph`` for one recipe with a fixed anchor, every
other element built at a build spot. Nodes carry ``node_type`` (``task``,
``assembly_subtask``, ``build_subtask``, ``operation``), ``object`` (the task's name,
an element, or the pair of elements an assembly joins) and ``node_info`` (a plain dict
that serialises to JSON); operations also carry ``kind``, ``agents``, ``seconds`` and
``zones``. Edges carry ``edge_type``: ``hierarchy`` (task → assembly sub-task → its two
build sub-tasks; sub-task → its operations), ``precedence`` (a before b), or
``precedence_any`` (b waits for at least one of the edges into it of one ``group``).
Precedence edges link operations only, so they never mix with the hierarchy.
"""

from __future__ import annotations

import json
import math
import random
from collections import defaultdict
from collections.abc import Iterator
from dataclasses import dataclass

import networkx as nx

from tmp import ids
from tmp.operations import OperationsModel


def default_anchor(om: OperationsModel) -> str:
    """The element with the most hosted brackets (the first such) among those that may
    be the anchor, a natural base."""
    anchors = set(om.options(ids.ANCHOR))
    return max((e for e in om.recipe.elements if e.id in anchors), key=lambda e: len(e.brackets)).id


def _present(om: OperationsModel, anchor: str) -> set[str]:
    """The operations present when ``anchor`` is the anchor and the others use a spot
    (a guard on any other choice or order is taken to hold)."""
    choices = {c.name: ids.ROUTE_SPOT for c in om.model.choices if ids.is_route_choice(c.name)}
    choices[ids.ANCHOR] = anchor
    return {
        op.id
        for op in om.model.operations
        if all(g.holds(choices, {}) for g in op.guard if g.is_set(choices, {}))
    }


def planning_graph(om: OperationsModel, anchor: str | None = None) -> nx.DiGraph:
    """The planning graph of ``om``'s recipe with ``anchor`` built in place."""
    anchor = anchor or default_anchor(om)
    present = _present(om, anchor)
    g = nx.DiGraph(task=om.task, recipe=om.recipe.id, anchor=anchor)
    g.add_node(
        "task",
        node_type="task",
        object=om.task,
        node_info={
            "recipe": om.recipe.id,
            "elements": len(om.recipe.elements),
            "assemblies": len(om.recipe.assemblies),
            "anchor": anchor,
        },
    )
    # Elements in breadth-first order from the anchor and assemblies by the mean
    # position of their elements, so that the layered drawing has few crossings.
    nbrs = dict(om.neighbours)
    order = list(
        nx.bfs_tree(
            nx.Graph([(a, b) for a, bs in nbrs.items() for b in bs] or [(anchor, anchor)]), anchor
        )
    )
    order += [e.id for e in om.recipe.elements if e.id not in order]
    rank = {e: i for i, e in enumerate(order)}
    elements = sorted(om.recipe.elements, key=lambda e: rank[e.id])
    for e in elements:
        where = "object" if e.id == anchor else "build_spot"
        g.add_node(
            ids.build_subtask(e.id),
            node_type="build_subtask",
            object=e.id,
            node_info={
                "element": e.id,
                "body": e.body,
                "kind": e.kind,
                "brackets": list(e.brackets),
                "built_at": where,
            },
        )
    in_assembly: set[str] = set()
    for a in sorted(om.assemblies, key=lambda a: (rank[a.host] + rank[a.other], a.id)):
        node = ids.assembly_subtask(a.id)
        g.add_node(
            node,
            node_type="assembly_subtask",
            object=[a.host, a.other],
            node_info={
                "bracket": a.bracket,
                "slot": a.slot,
                "attach_point": a.attach_point,
                "elements": [a.host, a.other],
            },
        )
        g.add_edge("task", node, edge_type="hierarchy")
        for e in (a.host, a.other):
            g.add_edge(node, ids.build_subtask(e), edge_type="hierarchy")
            in_assembly.add(e)
    for e in om.recipe.elements:
        if e.id not in in_assembly:
            g.add_edge("task", ids.build_subtask(e.id), edge_type="hierarchy")
    for op in om.model.operations:
        if op.id not in present:
            continue
        meaning = om.op(op.id)
        g.add_node(
            op.id,
            node_type="operation",
            kind=op.kind,
            object=meaning.element,
            agents=[list(o.agents) for o in op.options],
            seconds=[o.seconds for o in op.options],
            zones=list(op.zones),
            node_info={
                "label": meaning.label,
                "where": meaning.where,
                "bracket": meaning.bracket,
                "assembly": meaning.assembly,
                "screw": meaning.screw,
            },
        )
        g.add_edge(meaning.subtask, op.id, edge_type="hierarchy")
    for p in om.model.precedences:
        if p.before in present and p.after in present and not p.guard:
            g.add_edge(p.before, p.after, edge_type="precedence")
    for i, r in enumerate(om.model.after_one_of):
        if r.op not in present:
            continue
        cands = [c for c in r.candidates if c in present]
        if len(cands) == 1:
            g.add_edge(cands[0], r.op, edge_type="precedence")
        else:
            for c in cands:
                if not g.has_edge(c, r.op):
                    g.add_edge(c, r.op, edge_type="precedence_any", group=i)
    return g


def counts(g: nx.DiGraph) -> dict[str, int]:
    """Operations by kind, and sub-tasks by type."""
    out: dict[str, int] = defaultdict(int)
    for _n, d in g.nodes(data=True):
        key = d["kind"] if d["node_type"] == "operation" else d["node_type"]
        out[key] += 1
    return dict(sorted(out.items()))


# ---------------------------------------------------------------------- export


def to_json(g: nx.DiGraph) -> dict:
    """The node-link form of the graph, JSON-ready."""
    return nx.node_link_data(g, edges="edges")


def to_graphml(g: nx.DiGraph) -> str:
    """GraphML text; list and dict attributes are stored as JSON strings."""
    h = nx.DiGraph()
    h.graph.update({k: str(v) for k, v in g.graph.items()})
    for n, d in g.nodes(data=True):
        h.add_node(
            n,
            **{
                k: v if isinstance(v, str | int | float) else json.dumps(v, sort_keys=True)
                for k, v in d.items()
            },
        )
    for a, b, d in g.edges(data=True):
        h.add_edge(
            a,
            b,
            **{k: v if isinstance(v, str | int | float) else json.dumps(v) for k, v in d.items()},
        )
    return "\n".join(nx.generate_graphml(h)) + "\n"


def _dot_id(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def to_dot(g: nx.DiGraph, expand: bool = False) -> str:
    """Graphviz DOT text: the sub-task level, or every operation with ``expand``."""
    shapes = {
        "task": "doubleoctagon",
        "assembly_subtask": "box",
        "build_subtask": "ellipse",
        "operation": "note",
    }
    lines = [f"digraph {_dot_id(g.graph.get('recipe', 'plan'))} {{", "  rankdir=TB;"]
    keep = [n for n, d in g.nodes(data=True) if expand or d["node_type"] != "operation"]
    per = _op_counts(g)
    for n in keep:
        d = g.nodes[n]
        label = _label(n, d, per)
        lines.append(f"  {_dot_id(n)} [shape={shapes[d['node_type']]}, label={_dot_id(label)}];")
    for a, b, d in g.edges(data=True):
        if a in keep and b in keep:
            style = {"hierarchy": "solid", "precedence": "dashed", "precedence_any": "dotted"}[
                d["edge_type"]
            ]
            lines.append(f"  {_dot_id(a)} -> {_dot_id(b)} [style={style}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _op_counts(g: nx.DiGraph) -> dict[str, dict[str, int]]:
    per: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for a, b, d in g.edges(data=True):
        if d["edge_type"] == "hierarchy" and g.nodes[b]["node_type"] == "operation":
            per[a][g.nodes[b]["kind"]] += 1
    return per


_SHORT = {
    "transfer": "T",
    "snap": "S",
    "position_screw": "P",
    "fasten_screw": "F",
    "move": "M",
    "hold": "H",
    "retreat": "R",
}


def _label(n: str, d: dict, per: dict[str, dict[str, int]]) -> str:
    if d["node_type"] == "task":
        return f"{d['object']}\n{d['node_info']['recipe']}"
    if d["node_type"] == "operation":
        return d["node_info"]["label"]
    ops = per.get(n, {})
    summary = " ".join(f"{_SHORT[k]}{v}" for k, v in sorted(ops.items()))
    if d["node_type"] == "build_subtask":
        info = d["node_info"]
        head = f"build {info['element']}" + (" (anchor)" if info["built_at"] == "object" else "")
        brackets = ", ".join(info["brackets"]) or "no brackets"
        return f"{head}\n{brackets}\n{summary}"
    a, b = d["object"]
    return f"{d['node_info']['bracket']}: {a}-{b}\n{summary}"


def draw_png(g: nx.DiGraph, expand: bool = False) -> bytes:
    """A layered drawing as PNG bytes (the caller writes them atomically)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    layer = {"task": 0, "assembly_subtask": 1, "build_subtask": 2, "operation": 3}
    keep = [n for n, d in g.nodes(data=True) if expand or d["node_type"] != "operation"]
    h = _induced(g, keep)
    for _n, d in h.nodes(data=True):
        d["layer"] = layer[d["node_type"]]
    pos = _stacked_positions(h) if expand else _layered_positions(h)
    per = _op_counts(g)
    if expand:
        subtasks = sum(1 for d in h.nodes.values() if d["layer"] in (1, 2))
        tallest = max(
            len([b for b in h.successors(n) if h.nodes[b]["layer"] == 3])
            for n in h.nodes
            if h.nodes[n]["layer"] in (1, 2)
        )
        fig_w, fig_h = max(10.0, min(80.0, 1.9 * subtasks)), max(6.0, 2.5 + 0.32 * tallest)
    else:
        widest = max(sum(1 for d in h.nodes.values() if d["layer"] == k) for k in range(3))
        fig_w, fig_h = max(8.0, min(60.0, 1.6 * widest)), 6.5
    fig, ax = plt.subplots(figsize=(fig_w, fig_h))
    hier = [(a, b) for a, b, d in h.edges(data=True) if d["edge_type"] == "hierarchy"]
    nx.draw_networkx_edges(
        h, pos, edgelist=hier, ax=ax, edge_color="#999999", arrows=True, arrowsize=8, width=0.8
    )
    if expand:
        prec = [(a, b) for a, b, d in h.edges(data=True) if d["edge_type"] != "hierarchy"]
        nx.draw_networkx_edges(
            h,
            pos,
            edgelist=prec,
            ax=ax,
            edge_color="#d62728",
            style="dashed",
            alpha=0.35,
            arrows=True,
            arrowsize=6,
            width=0.6,
        )
    colours = {"task": "#ffd92f", "assembly_subtask": "#8da0cb", "build_subtask": "#66c2a5"}
    agent_colour = {"robot": "#fc8d62", "human": "#a6d854"}
    node_colours = []
    for n in h.nodes:
        d = h.nodes[n]
        if d["node_type"] == "operation":
            kinds = {a for opt in d["agents"] for a in opt}
            node_colours.append(
                "#e78ac3"
                if len(d["agents"][0]) > 1
                else agent_colour.get(next(iter(sorted(kinds))), "#bbbbbb")
            )
        else:
            node_colours.append(colours[d["node_type"]])
    sizes = [
        60 if h.nodes[n]["node_type"] == "operation" else (1500 if expand else 2400)
        for n in h.nodes
    ]
    nx.draw_networkx_nodes(
        h, pos, ax=ax, node_color=node_colours, node_size=sizes, node_shape="s", alpha=0.95
    )
    labels = {
        n: _label(n, h.nodes[n], per) for n in h.nodes if h.nodes[n]["node_type"] != "operation"
    }
    nx.draw_networkx_labels(h, pos, labels=labels, ax=ax, font_size=6 if expand else 7)
    if expand:
        for n in h.nodes:
            if h.nodes[n]["node_type"] == "operation":
                x, y = pos[n]
                ax.text(
                    x + 0.06,
                    y,
                    h.nodes[n]["node_info"]["label"],
                    fontsize=5.5,
                    va="center",
                    ha="left",
                )
    title = f"{g.graph.get('task')} recipe {g.graph.get('recipe')}, anchor {g.graph.get('anchor')}"
    legend = (
        "T transfer, S snap, P position screw, F fasten screw, M move, H hold, R retreat"
        if not expand
        else "robot (orange), human (green), joint (pink); dashed: precedence"
    )
    ax.set_title(f"{title}\n{legend}", fontsize=10)
    ax.axis("off")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return buf.getvalue()


def _induced(g: nx.DiGraph, keep: list[str]) -> nx.DiGraph:
    """The subgraph on ``keep``, nodes and edges in ``g``'s order. (networkx's
    ``subgraph`` iterates a small subgraph in the order of a set, which changes with
    the process's hash seed, and so would the drawing.)"""
    kept = set(keep)
    h = nx.DiGraph(**g.graph)
    h.add_nodes_from((n, dict(g.nodes[n])) for n in keep)
    h.add_edges_from((a, b, dict(d)) for a, b, d in g.edges(data=True) if a in kept and b in kept)
    return h


def _layered_positions(h: nx.DiGraph) -> dict[str, tuple[float, float]]:
    """Layers top to bottom; builds in insertion order, each assembly near the mean of
    its two builds, operations under their sub-task: few crossings, stable output."""
    rows: dict[int, list[str]] = defaultdict(list)
    for n, d in h.nodes(data=True):
        rows[d["layer"]].append(n)
    builds = rows.get(2, [])
    x: dict[str, float] = {n: float(i) for i, n in enumerate(builds)}
    width = max(len(builds) - 1, 1)

    def spread(nodes: list[str], key: dict[str, float]) -> None:
        ordered = sorted(nodes, key=lambda n: (key[n], n))
        for i, n in enumerate(ordered):
            x[n] = width * (i + 0.5) / len(ordered) - 0.5 if len(ordered) > 1 else width / 2

    asm = rows.get(1, [])
    ups: dict[str, list[str]] = defaultdict(list)
    for a in asm:
        for b in h.successors(a):
            if b in x:
                ups[b].append(a)

    def mean(values: list[float], default: float) -> float:
        return sum(values) / len(values) if values else default

    # Barycentric sweeps: assemblies under the mean of their builds, builds under the
    # mean of their assemblies, a few times over.
    for _ in range(6):
        spread(asm, {a: mean([x[b] for b in h.successors(a) if b in x], 0.0) for a in asm})
        key = {b: mean([x[a] for a in ups[b]], x[b]) for b in builds}
        for i, b in enumerate(sorted(builds, key=lambda n: (key[n], n))):
            x[b] = float(i)
    spread(asm, {a: mean([x[b] for b in h.successors(a) if b in x], 0.0) for a in asm})
    ops = rows.get(3, [])
    if ops:
        owner = {
            b: a for a, b, d in h.edges(data=True) if d.get("edge_type") == "hierarchy" and b in ops
        }
        spread(ops, {n: x.get(owner.get(n, ""), 0.0) for n in ops})
    for n in rows.get(0, []):
        x[n] = width / 2
    return {n: (x[n], -float(h.nodes[n]["layer"])) for n in h.nodes}


def _stacked_positions(h: nx.DiGraph) -> dict[str, tuple[float, float]]:
    """Every sub-task a column (builds, then assemblies), its operations stacked below
    it in precedence order: the expanded graph stays readable at any size."""
    builds = [n for n, d in h.nodes(data=True) if d["layer"] == 2]
    asms = [n for n, d in h.nodes(data=True) if d["layer"] == 1]
    columns = builds + asms
    pos: dict[str, tuple[float, float]] = {}
    order = {
        n: i
        for i, n in enumerate(
            nx.topological_sort(
                nx.DiGraph(
                    [(a, b) for a, b, d in h.edges(data=True) if d["edge_type"] != "hierarchy"]
                )
            )
        )
    }
    for i, col in enumerate(columns):
        pos[col] = (float(i), -1.0 if h.nodes[col]["layer"] == 2 else -0.6)
        ops = sorted(
            (b for b in h.successors(col) if h.nodes[b]["layer"] == 3),
            key=lambda n: (order.get(n, 0), n),
        )
        for j, op in enumerate(ops):
            pos[op] = (float(i) - 0.3, -1.6 - 0.32 * j)
    for n, d in h.nodes(data=True):
        if d["layer"] == 0:
            pos[n] = ((len(columns) - 1) / 2, 0.0)
    return pos


# ------------------------------------------------------------------- task plans


@dataclass(frozen=True)
class PlanCount:
    """How many task plans a graph has: exact, or estimated and how."""

    value: float
    exact: bool
    method: str


def order_constraints(
    g: nx.DiGraph,
) -> tuple[list[str], dict[str, set[str]], dict[str, list[set[str]]]]:
    """A planning graph's operations (sorted), each one's plain predecessors, and its
    "after at least one of" groups: what any order of the operations must respect."""
    ops = sorted(n for n, d in g.nodes(data=True) if d["node_type"] == "operation")
    preds: dict[str, set[str]] = {n: set() for n in ops}
    groups: dict[str, dict[int, set[str]]] = {n: defaultdict(set) for n in ops}
    for a, b, d in g.edges(data=True):
        if d["edge_type"] == "precedence":
            preds[b].add(a)
        elif d["edge_type"] == "precedence_any":
            groups[b][d["group"]].add(a)
    return ops, preds, {n: list(v.values()) for n, v in groups.items()}


def is_ready(
    n: str, done: set[str], preds: dict[str, set[str]], anyof: dict[str, list[set[str]]]
) -> bool:
    """Whether operation ``n`` may come next once ``done`` are done."""
    return preds[n] <= done and all(grp & done for grp in anyof[n])


def task_plans(g: nx.DiGraph) -> Iterator[list[str]]:
    """Task plans lazily: orders of the operations that respect every precedence, with
    each sub-task node (and the task node first) placed just before its first operation."""
    ops, preds, anyof = order_constraints(g)
    parent = {}
    for a, b, d in g.edges(data=True):
        if d["edge_type"] == "hierarchy" and g.nodes[b]["node_type"] == "operation":
            parent[b] = a

    def rec(done: set[str], order: list[str]) -> Iterator[list[str]]:
        if len(done) == len(ops):
            yield _with_subtasks(g, order, parent)
            return
        for n in ops:
            if n not in done and is_ready(n, done, preds, anyof):
                done.add(n)
                order.append(n)
                yield from rec(done, order)
                order.pop()
                done.remove(n)

    yield from rec(set(), [])


def _with_subtasks(g: nx.DiGraph, order: list[str], parent: dict[str, str]) -> list[str]:
    out = ["task"]
    seen = {"task"}
    for n in order:
        p = parent[n]
        if p not in seen:
            out.append(p)
            seen.add(p)
        out.append(n)
    return out


EXACT_LIMIT = 22


def count_plans(g: nx.DiGraph, samples: int = 2000, seed: int = 0) -> PlanCount:
    """The number of task plans (orders of the operations; sub-task nodes are placed
    deterministically): exact by dynamic programming over sets of done operations for
    graphs of at most ``EXACT_LIMIT`` operations, otherwise estimated with Knuth's
    estimator (the mean, over random greedy orders, of the product of the number of
    ready operations at each step; unbiased)."""
    ops, preds, anyof = order_constraints(g)
    if len(ops) <= EXACT_LIMIT:
        index = {n: i for i, n in enumerate(ops)}
        memo: dict[int, int] = {}

        def ways(mask: int) -> int:
            if mask == (1 << len(ops)) - 1:
                return 1
            if mask in memo:
                return memo[mask]
            done = {ops[i] for i in range(len(ops)) if mask >> i & 1}
            total = sum(
                ways(mask | 1 << index[n])
                for n in ops
                if n not in done and is_ready(n, done, preds, anyof)
            )
            memo[mask] = total
            return total

        return PlanCount(
            float(ways(0)), True, "exact (dynamic programming over sets of done operations)"
        )
    rng = random.Random(seed)
    logs = []
    for _ in range(samples):
        done: set[str] = set()
        log_product = 0.0
        while len(done) < len(ops):
            ready = [n for n in ops if n not in done and is_ready(n, done, preds, anyof)]
            log_product += math.log(len(ready))
            done.add(rng.choice(ready))
        logs.append(log_product)
    top = max(logs)
    mean = top + math.log(sum(math.exp(x - top) for x in logs) / len(logs))
    return PlanCount(
        math.exp(mean),
        False,
        f"estimate: Knuth's estimator over {samples} random greedy orders (seed {seed})",
    )
