"""The documents ``coassembly solve`` writes: ``plans.json`` (docs/outputs.md).

Plain dicts built from frozen results; the CLI writes them atomically. Times are in
seconds. The JSON Schema is ``docs/plans.schema.json``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from cpsat import Schedule
from tmp import ids
from tmp.operations import OperationsModel, assign_spots
from tmp.ranked import Plan, Ranking, sequential_time

SCHEMA_VERSION = 4
PLANS_JSON = "plans.json"
"""str: The manifest of a run's set of files in ``--out``, written last."""


def waits_for(om: OperationsModel, schedule: Schedule) -> dict[str, list[str]]:
    """For every scheduled operation, the operations it waits for under the choices made."""
    choices = dict(schedule.choices)
    orders = dict(schedule.orders)
    present = {op.id: op for op in schedule.operations}
    out: dict[str, list[str]] = {op_id: [] for op_id in present}
    for p in om.model.precedences:
        if (
            p.before in present
            and p.after in present
            and all(g.holds(choices, orders) for g in p.guard)
        ):
            out[p.after].append(p.before)
    for rule in om.model.after_one_of:
        if rule.op not in present:
            continue
        done = [
            c
            for c in rule.candidates
            if c in present and present[c].end <= present[rule.op].start + 1e-9
        ]
        if done:
            out[rule.op].append(max(done, key=lambda c: (present[c].end, c)))
    return {k: sorted(set(v)) for k, v in out.items()}


def plan_document(plan: Plan) -> dict[str, Any]:
    """One plan of ``plans.json``."""
    s = plan.schedule
    om = plan.scheduled_in
    after = waits_for(om, s)
    model_ops = {op.id: op for op in om.model.operations}
    spot_of = {
        element: sp.resource
        for sp in with_spots(om, s).spans
        if (element := ids.spot_span_element(sp.id)) is not None
    }
    assert s.makespan is not None
    replayed = {r.op: r.replayed for r in om.replayed}
    operations = []
    for op in s.operations:
        meaning = om.op(op.id)
        spot = spot_of.get(om.unit(meaning.element)) if meaning.where == "build_spot" else None
        source = om.source(op.id, op.option)
        taken = model_ops[op.id]
        # The operation's zones and those its option occupies (a measured path's).
        zones = list(dict.fromkeys((*taken.zones, *taken.options[op.option].zones)))
        operations.append(
            {
                "id": op.id,
                "kind": op.kind,
                "label": meaning.label,
                "subtask": meaning.subtask,
                "agents": list(op.agents),
                "start": op.start,
                "end": op.end,
                "after": after[op.id],
                "zones": list(
                    dict.fromkeys(spot if ids.is_build_zone(z) and spot else z for z in zones)
                ),
                "spot": spot,
                "duration_source": source.source,
                "motion_key": None if source.key is None else dict(source.key),
                "measured": source.measured,
                "replayed": replayed.get(op.id),
            }
        )
    agents = []
    for a in s.agents:
        busy = sum(op.end - op.start for op in s.operations if a.name in op.agents)
        agents.append({"name": a.name, "kind": a.kind, "busy": busy, "idle": s.makespan - busy})
    return {
        "rank": plan.rank,
        "recipe": plan.recipe.to_dict(),
        "strategy": plan.strategy,
        "members_scheduled": plan.members_scheduled,
        "makespan": s.makespan,
        "lower_bound": s.lower_bound,
        "gap": s.gap,
        "status": str(s.status),
        "sequential": sequential_time(s),
        "anchor": dict(s.choices)[ids.ANCHOR],
        "motion_rounds": om.rounds,
        "agents": agents,
        "operations": operations,
    }


def plans_document(
    ranking: Ranking, settings: dict[str, Any], files: Sequence[str] = ()
) -> dict[str, Any]:
    """The whole ``plans.json``: best plans first; ``files``, the run's set of files
    (names in ``--out``, itself included; none without ``--out``)."""
    return {
        "schema_version": SCHEMA_VERSION,
        "files": list(files),
        "task": ranking.task,
        "method": ranking.method,
        "recipes": ranking.recipes,
        "strategies": ranking.strategies,
        "scheduled": ranking.scheduled,
        "cuts": ranking.cuts,
        "spread": None
        if ranking.spread is None
        else {"best": ranking.spread[0], "worst": ranking.spread[1], "over": ranking.spread_note},
        "settings": settings,
        "reason": ranking.reason,
        "proven": ranking.proven,
        "unproven": list(ranking.unproven),
        "pruned": ranking.pruned,
        "mirrors": ranking.mirrors,
        "unscheduled": ranking.unscheduled,
        "cut": ranking.cut,
        "plans": [plan_document(p) for p in ranking.plans],
    }


def with_spots(om: OperationsModel, schedule: Schedule) -> Schedule:
    """The schedule with each build-spot span on a concrete spot (for Gantt charts)."""
    spans = [
        (element, sp.start, sp.end)
        for sp in schedule.spans
        if (element := ids.spot_span_element(sp.id)) is not None
    ]
    spot_of = assign_spots(spans, om.spots)
    renamed = tuple(
        sp
        if (element := ids.spot_span_element(sp.id)) is None or sp.resource in om.spots
        else replace(sp, resource=spot_of[element])  # a pooled span: a spot of the pool
        for sp in schedule.spans
    )
    return replace(schedule, spans=renamed)
