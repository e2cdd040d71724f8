"""Properties over generated models: valid schedules, sound bounds, optimal makespans.

Models are drawn at random with every feature of the model (choices and guards, agent
kinds and joint options, zones, guarded precedences with lags, after-one-of rules,
spans on resources, order literals, forbidden combinations). The oracles are the
independent validator and, on tiny models, a brute-force search written here from the
documented semantics.
"""

from __future__ import annotations

from itertools import permutations, product

from hypothesis import given, settings
from hypothesis import strategies as st

from cpsat import (
    AfterOneOf,
    Agent,
    AgentOption,
    Choice,
    Forbidden,
    Guard,
    Makespan,
    Operation,
    OrderLiteral,
    Precedence,
    Resource,
    Schedule,
    ScheduledOperation,
    ScheduledSpan,
    SchedulingModel,
    SolveStatus,
    Span,
    SumOfEnds,
    solve,
    validate,
)
from cpsat.bounds import lower_bound_ticks
from cpsat.time import to_seconds

ZONES = ("z0", "z1")
RESOURCES = ("q0", "q1")
KINDS = ("transfer", "snap", "move")


@st.composite
def models(draw: st.DrawFn, *, tiny: bool = False) -> SchedulingModel:
    """A well-formed model. ``tiny`` models suit the brute force: at most four
    operations, whole-second durations, capacity-one resources, spans whose start
    operations precede their end operations, and no order literals."""
    humans = draw(st.integers(1, 2))
    robots = draw(st.integers(0, 1))
    agents = tuple(Agent(f"h{i}", "human") for i in range(humans)) + tuple(
        Agent(f"r{i}", "robot") for i in range(robots)
    )
    names = [a.name for a in agents] + sorted({a.kind for a in agents})
    choices = tuple(
        Choice(f"c{i}", ("a", "b")) for i in range(draw(st.integers(0, 2 if tiny else 3)))
    )
    n_ops = draw(st.integers(1, 4 if tiny else 6))
    op_ids = [f"o{i}" for i in range(n_ops)]
    orders = ()
    if not tiny and n_ops > 1:
        pairs = draw(
            st.lists(
                st.tuples(*[st.sampled_from(op_ids)] * 2).filter(lambda p: p[0] != p[1]),
                max_size=2,
                unique=True,
            )
        )
        orders = tuple(OrderLiteral(f"{a}<{b}", a, b) for a, b in pairs)
    pool = [Guard.pick(c.name, o) for c in choices for o in c.options]
    pool += [Guard.order(o.name) for o in orders]
    guard = st.sampled_from(pool).flatmap(lambda g: st.sampled_from([g, ~g])) if pool else None

    def guards(most: int) -> tuple[Guard, ...]:
        return tuple(draw(st.lists(guard, max_size=most))) if guard is not None else ()

    seconds = st.integers(1, 3) if tiny else st.one_of(st.integers(0, 3), st.floats(0, 3))
    agent_entries = st.lists(st.sampled_from(names), min_size=1, max_size=2)
    scratch = SchedulingModel(agents, ())
    operations = []
    for op_id in op_ids:
        options = []
        for _ in range(draw(st.integers(1, 2))):
            entries = draw(
                agent_entries.filter(lambda e: bool(scratch.agent_sets(AgentOption(tuple(e), 1))))
            )
            options.append(AgentOption(tuple(entries), draw(seconds)))
        zones = tuple(draw(st.lists(st.sampled_from(ZONES), max_size=2, unique=True)))
        operations.append(
            Operation(op_id, draw(st.sampled_from(KINDS)), tuple(options), zones, guards(1))
        )
    lag = st.integers(0, 1) if tiny else st.sampled_from([0, 0.5, 1.25])
    ordered_pairs = [(a, b) for i, a in enumerate(op_ids) for b in op_ids[i + 1 :]]
    precedences = (
        [
            Precedence(a, b, guards(1), draw(lag))
            for a, b in draw(st.lists(st.sampled_from(ordered_pairs), unique=True))
        ]
        if ordered_pairs
        else []
    )
    after_one_of = []
    if n_ops > 1 and draw(st.booleans()):
        j = draw(st.integers(1, n_ops - 1))
        candidates = draw(st.lists(st.sampled_from(op_ids[:j]), min_size=1, unique=True))
        after_one_of.append(AfterOneOf(op_ids[j], tuple(candidates), guards(1), draw(lag)))
    resources = tuple(Resource(r, 1 if tiny else draw(st.integers(1, 2))) for r in RESOURCES)
    spans = []
    for i in range(draw(st.integers(0, 2))):
        k = draw(st.integers(0, n_ops - 1))
        starts = draw(st.lists(st.sampled_from(op_ids[: k + 1]), min_size=1, unique=True))
        ends = draw(st.lists(st.sampled_from(op_ids[k:]), min_size=1, unique=True))
        spots = draw(st.lists(st.sampled_from(RESOURCES), min_size=1, unique=True))
        spans.append(Span(f"s{i}", tuple(starts), tuple(ends), tuple(spots), guards(1)))
        if tiny:
            # A span then never ends before it starts, as the brute force assumes.
            precedences += [Precedence(a, b) for a in starts for b in ends if a != b]
    forbidden_pool = [g for g in pool if g.option is not None] if tiny else pool
    forbidden = ()
    if forbidden_pool:
        forbidden = tuple(
            Forbidden(
                tuple(draw(st.lists(st.sampled_from(forbidden_pool), min_size=1, max_size=2)))
            )
            for _ in range(draw(st.integers(0, 2)))
        )
    objectives = (
        (Makespan(),) if tiny else draw(st.sampled_from([(Makespan(),), (Makespan(), SumOfEnds())]))
    )
    return SchedulingModel(
        agents=agents,
        operations=tuple(operations),
        choices=choices,
        precedences=tuple(precedences),
        after_one_of=tuple(after_one_of),
        zones=ZONES,
        resources=resources,
        spans=tuple(spans),
        orders=orders,
        forbidden=forbidden,
        objectives=objectives,
    )


def _holds(schedule: Schedule, guard: Guard) -> bool:
    """The truth of a guard in a schedule."""
    if guard.option is None:
        value = dict(schedule.orders)[guard.name]
    else:
        value = schedule.choice(guard.name) == guard.option
    return value != guard.negated


@settings(deadline=None)
@given(models())
def test_every_schedule_passes_the_validator(model: SchedulingModel) -> None:
    schedule = solve(model)
    # Models this small are always decided well within the default budget.
    assert schedule.status in (SolveStatus.OPTIMAL, SolveStatus.INFEASIBLE)
    if schedule.status is SolveStatus.OPTIMAL:
        assert validate(model, schedule) == []
        assert schedule.lower_bound <= schedule.makespan
    else:
        assert schedule.conflict, "an infeasible model names a cause"


@settings(deadline=None)
@given(models())
def test_the_makespan_covers_every_load_and_chain(model: SchedulingModel) -> None:
    schedule = solve(model)
    if not schedule.status.has_solution:
        return
    makespan = schedule.makespan
    assert to_seconds(lower_bound_ticks(model)) <= makespan
    for agent in model.agents:
        load = sum(op.seconds for op in schedule.operations if agent.name in op.agents)
        assert load <= makespan + 1e-9
    # The longest chain of the precedences that bind under the chosen options.
    done = {op.id: op for op in schedule.operations}
    finish = {op_id: op.seconds for op_id, op in done.items()}
    binding = [
        p
        for p in model.precedences
        if p.before in done and p.after in done and all(_holds(schedule, g) for g in p.guard)
    ]
    for _ in model.operations:  # relax along the chains, as many rounds as operations
        for p in binding:
            finish[p.after] = max(finish[p.after], finish[p.before] + p.lag + done[p.after].seconds)
    assert max(finish.values(), default=0) <= makespan + 1e-9


def _agent_sets(model: SchedulingModel, option: AgentOption) -> list[tuple[str, ...]]:
    """Distinct agents filling each entry of an option (written apart from the package)."""
    kind_of = {a.name: a.kind for a in model.agents}
    pools = [[a for a in kind_of if entry in (a, kind_of[a])] for entry in option.agents]
    seen: dict[frozenset[str], tuple[str, ...]] = {}
    for combo in product(*pools):
        if len(set(combo)) == len(combo):
            seen.setdefault(frozenset(combo), combo)
    return list(seen.values())


def _list_schedule(
    model: SchedulingModel,
    order: tuple[str, ...],
    alternative: dict[str, tuple[tuple[str, ...], int]],
    spans: list[tuple[Span, str]],
    precs: dict[str, list[Precedence]],
    rules: dict[str, list[AfterOneOf]],
) -> tuple[dict[str, int], dict[str, int]] | None:
    """Start each operation in ``order`` as early as the ones before it allow.

    Every constraint of a tiny model bounds a start from below by the end of an
    operation that starts strictly earlier in an optimal schedule, so some order gives
    an optimal schedule. None when ``order`` cannot satisfy them.
    """
    kind_of = {a.name: a.kind for a in model.agents}
    zones = {op.id: set(op.zones) for op in model.operations}
    position = {op_id: i for i, op_id in enumerate(order)}
    first = {s.id: min(position[o] for o in s.start_ops if o in position) for s, _ in spans}
    for (s1, r1), (s2, r2) in product(spans, spans):
        if s1.id < s2.id and r1 == r2 and first[s1.id] == first[s2.id]:
            return None  # both would start at once on one resource
    start: dict[str, int] = {}
    end: dict[str, int] = {}
    for op_id in order:
        agents, seconds = alternative[op_id]
        kinds = {kind_of[a] for a in agents}
        t = 0
        for p in precs.get(op_id, ()):
            if p.before not in end:
                return None
            t = max(t, end[p.before] + p.lag)
        for other in end:
            other_agents = alternative[other][0]
            other_kinds = {kind_of[a] for a in other_agents}
            mixed = any(x != y for x in kinds for y in other_kinds)
            if set(agents) & set(other_agents) or (zones[op_id] & zones[other] and mixed):
                t = max(t, end[other])
        for rule in rules.get(op_id, ()):
            ends = [end[c] + rule.lag for c in rule.candidates if c in end]
            if not ends:
                return None
            t = max(t, min(ends))
        for later, resource in spans:
            if op_id not in later.start_ops:
                continue
            for earlier, other_resource in spans:
                if other_resource == resource and first[earlier.id] < first[later.id]:
                    for y in earlier.end_ops:
                        if y in position:
                            if y not in end:
                                return None
                            t = max(t, end[y])
        start[op_id], end[op_id] = t, t + seconds
    return start, end


def brute_force(model: SchedulingModel) -> Schedule | None:
    """An optimal schedule of a tiny model by exhaustive search; None if there is none."""
    best = None
    for combo in product(*(c.options for c in model.choices)):
        picked = dict(zip((c.name for c in model.choices), combo, strict=True))

        def holds(guard: Guard, picked: dict[str, str] = picked) -> bool:
            return (picked[guard.name] == guard.option) != guard.negated

        if any(all(map(holds, f.guards)) for f in model.forbidden):
            continue
        present = [op for op in model.operations if all(map(holds, op.guard))]
        ids = {op.id for op in present}
        spans = [s for s in model.spans if all(map(holds, s.guard))]
        if any(not ids & set(s.start_ops) or not ids & set(s.end_ops) for s in spans):
            continue
        precs: dict[str, list[Precedence]] = {}
        for p in model.precedences:
            if {p.before, p.after} <= ids and all(map(holds, p.guard)):
                precs.setdefault(p.after, []).append(p)
        rules: dict[str, list[AfterOneOf]] = {}
        for rule in model.after_one_of:
            if rule.op in ids and all(map(holds, rule.guard)):
                rules.setdefault(rule.op, []).append(rule)
        choices = [
            [
                (agents, int(o.seconds), i)
                for i, o in enumerate(op.options)
                for agents in _agent_sets(model, o)
            ]
            for op in present
        ]
        for picks in product(*choices):
            alternative = {op.id: (a, s) for op, (a, s, _) in zip(present, picks, strict=True)}
            for held in product(*(s.resources for s in spans)):
                placed = list(zip(spans, held, strict=True))
                for order in permutations(sorted(ids)):
                    result = _list_schedule(model, order, alternative, placed, precs, rules)
                    if result is None:
                        continue
                    makespan = max(result[1].values(), default=0)
                    if best is None or makespan < best[0]:
                        best = (makespan, picked, present, picks, placed, result)
    if best is None:
        return None
    makespan, picked, present, picks, placed, (start, end) = best
    operations = tuple(
        ScheduledOperation(op.id, op.kind, tuple(agents), start[op.id], end[op.id], i)
        for op, (agents, _, i) in zip(present, picks, strict=True)
    )
    spans = tuple(
        ScheduledSpan(
            s.id,
            r,
            min(start[o] for o in s.start_ops if o in start),
            max(end[o] for o in s.end_ops if o in end),
        )
        for s, r in placed
    )
    return Schedule(
        status=SolveStatus.OPTIMAL,
        makespan=makespan,
        lower_bound=0,
        gap=0,
        wall_time=0,
        deterministic_time=0,
        agents=model.agents,
        choices=tuple(picked.items()),
        orders=(),
        operations=operations,
        spans=spans,
        objectives=(),
        conflict=(),
        seed=0,
        workers=1,
        effort=0,
    )


@settings(deadline=None)
@given(models(tiny=True))
def test_tiny_models_reach_the_brute_force_optimum(model: SchedulingModel) -> None:
    expected = brute_force(model)
    schedule = solve(model)
    if expected is None:
        assert schedule.status is SolveStatus.INFEASIBLE
        return
    assert validate(model, expected) == [], "the brute force itself must be valid"
    assert schedule.status is SolveStatus.OPTIMAL
    assert validate(model, schedule) == []
    assert schedule.makespan == expected.makespan
    assert schedule.lower_bound <= expected.makespan
