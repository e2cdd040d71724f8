"""Lower bounds on the makespan that hold whatever the choices are.

CP-SAT proves optimality faster when the makespan variable starts at a good bound, and
the bound reported with a schedule is never weaker than these. They count only what is
certain: operations without a guard, and precedences without a guard between them.

- An agent's load: the operations that every option gives to that agent.
- A kind's load: the least work each certain operation gives agents of that kind,
  shared among them (rounded up).
- The longest chain of certain precedences, each operation at its shortest.
- The caller's own proven bound, ``SchedulingModel.known_lower_bound``.

All values are in ticks.
"""

from __future__ import annotations

from graphlib import CycleError, TopologicalSorter

from cpsat.model import Operation, SchedulingModel
from cpsat.time import to_seconds, to_ticks


def _alternatives(model: SchedulingModel, op: Operation) -> list[tuple[tuple[str, ...], int]]:
    """Every (agent set, ticks) that can carry out ``op``."""
    return [
        (agents, to_ticks(option.seconds))
        for option in op.options
        for agents in model.agent_sets(option)
    ]


def agent_load_bound(model: SchedulingModel) -> int:
    """The largest load that some agent carries whatever options are chosen."""
    load = dict.fromkeys((a.name for a in model.agents), 0)
    for op in model.operations:
        if op.guard:
            continue
        alternatives = _alternatives(model, op)
        shortest = min(ticks for _, ticks in alternatives)
        for agent in set.intersection(*(set(agents) for agents, _ in alternatives)):
            load[agent] += shortest
    return max(load.values(), default=0)


def kind_load_bound(model: SchedulingModel) -> int:
    """The largest least load of an agent kind, divided among its agents."""
    kind_of = {a.name: a.kind for a in model.agents}
    sizes: dict[str, int] = {}
    for kind in kind_of.values():
        sizes[kind] = sizes.get(kind, 0) + 1
    load = dict.fromkeys(sizes, 0)
    for op in model.operations:
        if op.guard:
            continue
        alternatives = _alternatives(model, op)
        for kind in load:
            load[kind] += min(
                ticks * sum(kind_of[a] == kind for a in agents) for agents, ticks in alternatives
            )
    return max((-(-load[k] // sizes[k]) for k in load), default=0)


def chain_bound(model: SchedulingModel) -> int:
    """The longest chain of unguarded precedences between unguarded operations.

    A cycle among them makes the model infeasible; the solver proves that, so the bound
    is 0 then.
    """
    certain = {op.id: op for op in model.operations if not op.guard}
    shortest = {
        op_id: min(ticks for _, ticks in _alternatives(model, op)) for op_id, op in certain.items()
    }
    preds: dict[str, list[tuple[str, int]]] = {op_id: [] for op_id in certain}
    for prec in model.precedences:
        if not prec.guard and prec.before in certain and prec.after in certain:
            preds[prec.after].append((prec.before, to_ticks(prec.lag)))
    graph = {op_id: [before for before, _ in edges] for op_id, edges in preds.items()}
    try:
        order = list(TopologicalSorter(graph).static_order())
    except CycleError:
        return 0
    finish: dict[str, int] = {}
    for op_id in order:
        ready = max((finish[b] + lag for b, lag in preds[op_id]), default=0)
        finish[op_id] = ready + shortest[op_id]
    return max(finish.values(), default=0)


def known_bound(model: SchedulingModel) -> int:
    """The caller's proven bound in whole ticks, rounded down so that it stays a bound.

    :func:`cpsat.time.to_ticks` rounds up; one tick less unless the bound is a whole
    number of ticks.
    """
    seconds = model.known_lower_bound
    ticks = to_ticks(seconds)
    return ticks if to_seconds(ticks) <= seconds else ticks - 1


def lower_bound_ticks(model: SchedulingModel) -> int:
    """The best of the agent-load, kind-load, chain and caller's bounds, in ticks."""
    return max(
        agent_load_bound(model), kind_load_bound(model), chain_bound(model), known_bound(model)
    )
