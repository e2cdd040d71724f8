"""A greedy schedule of a model whose choices are decided: a start for CP-SAT.

CP-SAT can take long to find a first schedule of a large model with tight couplings
(an operation that must start right after another, zones, spans on a pool). When the
caller knows every choice and the value of every order literal, a serial schedule
generation scheme finds one at once: operations are taken in a priority order that
respects the precedences, each at the earliest time its agents, its zones and its
span's resource allow, in any gap left by those before it; an operation that must
follow another within a max lag is placed together with it. The result is a valid
schedule or None, never optimal: use it as ``solve(..., hint=...)``.

Spans are kept within capacity conservatively: a span starts only when fewer spans
than the capacity are open or end after that moment, since its own end is not known
yet. Order literals are given, not decided here: a true one is kept as a precedence;
a false one, and forbidden combinations, are the caller's to make hold (the validator
says if they do not).
"""

from __future__ import annotations

import heapq
import math
import random
from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence

from cpsat.model import Guard, SchedulingModel
from cpsat.params import cut
from cpsat.schedule import ObjectiveResult, Schedule, ScheduledOperation, ScheduledSpan, SolveStatus
from cpsat.time import to_seconds, to_ticks


def greedy_schedule(
    model: SchedulingModel,
    choices: Mapping[str, str],
    orders: Mapping[str, bool],
    priority: Callable[[str], tuple],
) -> Schedule | None:
    """A schedule of ``model`` with these choices and order values, or None if the
    scheme gets stuck (a span with no room, without a present operation to start or
    end it, or ending before it starts; a max-lag successor that waits for another
    operation; an after-one-of rule with no candidate).

    ``priority`` maps an operation id to a sort key: among the operations whose
    predecessors are placed, the least key goes first.
    """
    return _Greedy(model, dict(choices), dict(orders)).run(priority)


GAP_STEPS = 0.8
"""float: The share of :func:`improve_priorities`' steps that pull work into an idle
gap of the busiest agent; the others redraw one operation's tie-breaker."""

GAP_WAITS = 0.3
"""float: The share of gap-filling steps that pull the operation ending the gap, with
its predecessors, ahead of an operation that starts during the gap (one agent serves
another's later need first while that agent waits)."""

GAP_REACH = 7
"""int: A gap-filling step pulls one of the busiest agent's next this many operations
after the gap."""

Key = tuple[float, float]


def improve_priorities(
    model: SchedulingModel,
    choices: Mapping[str, str],
    orders: Mapping[str, bool],
    start: Schedule,
    tries: int,
    seed: int,
    deadline: float | None = None,
) -> Schedule:
    """A schedule no longer than ``start`` (one of this model with these choices and
    orders), by local search over the scheme's priorities.

    The serial scheme places an operation as early as it can in the gaps left by those
    it placed before; an operation that must follow another within a max lag (a hold
    right after a move) is placed together with it. So the busiest agent idles in gaps
    that no operation placed later fits exactly: a one-second sliver before every hold
    when the work that could fill a ten-second move comes in threes. Placing a little
    of that later work first closes the gap: the pair then starts once that work is
    done. So a step takes an idle gap of the busiest agent, the operation that ends it
    (or, for a max-lag follower, the operation it follows), and one of the agent's
    next GAP_REACH operations, and gives that operation and every predecessor keyed
    after it a key just ahead. Some of those steps (GAP_WAITS) instead key the operation
    that ends the gap, with its predecessors, just ahead of an operation that starts
    during the gap, so that the work it waited for waits instead. The other steps
    (1 - GAP_STEPS) redraw one operation's tie-breaker. A trial schedule no longer than
    the current one replaces it, so the search walks plateaus. Keys start as the
    operations' start times in ``start`` (ties by end), from which the scheme usually
    rebuilds ``start``; the result is ``start`` unless a shorter schedule is found.

    ``tries`` trial schedules with ``random.Random(seed)``, fewer when ``deadline``
    (the wall-clock cap, :attr:`cpsat.SolveParams.deadline`) comes first:
    reproducible unless it cuts.
    """
    shape = _Greedy(model, dict(choices), dict(orders))
    leader = {f: op for op, followers in shape.follow.items() for f, _lo, _hi in followers}
    ids = sorted(shape.ops)
    first = {o.id: (o.start, o.end) for o in start.operations}
    keys: dict[str, Key] = {op: first.get(op, (math.inf, math.inf)) for op in ids}
    best = start
    current = greedy_schedule(model, choices, orders, keys.__getitem__)
    if not ids or current is None or current.makespan is None or start.makespan is None:
        return best
    rng = random.Random(seed)
    for _ in range(tries):
        if cut(deadline):
            break
        trial = dict(keys)
        gaps = _gaps(current)
        if gaps and rng.random() < GAP_STEPS:
            after, ops = rng.choice(gaps)
            root = leader.get(ops[after].id, ops[after].id)
            opened = ops[after - 1].end if after else 0.0
            during = [
                o.id
                for o in current.operations
                if opened <= o.start < ops[after].start and o.id != root
            ]
            if during and rng.random() < GAP_WAITS:
                # The gap's end waited for work done during it: have that wait instead.
                target = rng.choice(during)
                _pull(trial, shape.preds, root, (trial[target][0], trial[target][1] - rng.random()))
            else:
                pulled = rng.choice(ops[after + 1 : after + 1 + GAP_REACH] or [ops[after]])
                key = (trial[root][0], trial[root][1] - rng.random())
                _pull(trial, shape.preds, pulled.id, key)
        else:
            op = rng.choice(ids)
            trial[op] = (trial[op][0], rng.uniform(-1.0, float(len(ids))))
        s = greedy_schedule(model, choices, orders, trial.__getitem__)
        if s is not None and s.makespan is not None and s.makespan <= current.makespan:
            current, keys = s, trial
            if s.makespan < (best.makespan or math.inf):
                best = s
    return best


def busiest_agent(s: Schedule) -> str | None:
    """The agent with the most work in ``s`` (the first by name among equals; None when
    nothing is scheduled): its idle gaps are where a shorter schedule is found."""
    busy: dict[str, float] = defaultdict(float)
    for op in s.operations:
        for a in op.agents:
            busy[a] += op.end - op.start
    return max(sorted(busy), key=busy.__getitem__) if busy else None


def busiest_ops(s: Schedule) -> list[ScheduledOperation]:
    """The operations, by start, of :func:`busiest_agent` (none when nothing is
    scheduled)."""
    agent = busiest_agent(s)
    if agent is None:
        return []
    return sorted((op for op in s.operations if agent in op.agents), key=lambda o: o.start)


def gap_ends(ops: Sequence[ScheduledOperation]) -> list[tuple[int, float]]:
    """The idle gaps of one agent before its operations ``ops`` (by start): for each,
    the index of the operation that ends it and the time it begins."""
    gaps, free = [], 0.0
    for i, op in enumerate(ops):
        if op.start > free + 1e-9:
            gaps.append((i, free))
        free = max(free, op.end)
    return gaps


def _gaps(s: Schedule) -> list[tuple[int, list[ScheduledOperation]]]:
    """The idle gaps of the agent with the most work in ``s``: (index of the operation
    that ends the gap, that agent's operations by start)."""
    ops = busiest_ops(s)
    return [(i, ops) for i, _ in gap_ends(ops)]


def _pull(
    keys: dict[str, Key], preds: Mapping[str, list[tuple[str, int]]], op: str, key: Key
) -> None:
    """Key ``op`` at ``key`` and every predecessor keyed after it just ahead, so that
    the scheme has them all placed before whatever is keyed at ``key`` or later."""
    stack, seen = [op], set()
    while stack:
        o = stack.pop()
        if o in seen:
            continue
        seen.add(o)
        if keys[o] > key:
            keys[o] = (key[0], key[1] - 1e-3 * len(seen))
            stack.extend(b for b, _lag in preds[o])


class _Greedy:
    """One run of the scheme, in integer ticks."""

    def __init__(self, model: SchedulingModel, choices: dict[str, str], orders: dict[str, bool]):
        self.model = model
        self.choices = choices
        self.orders = orders
        self.kind = {a.name: a.kind for a in model.agents}
        self.ops = {op.id: op for op in model.operations if self.holds_all(op.guard)}
        self.preds: dict[str, list[tuple[str, int]]] = defaultdict(list)
        self.follow: dict[str, list[tuple[str, int, int]]] = defaultdict(list)  # max-lag
        for p in model.precedences:
            if p.before in self.ops and p.after in self.ops and self.holds_all(p.guard):
                if p.max_lag is not None:
                    self.follow[p.before].append((p.after, to_ticks(p.lag), to_ticks(p.max_lag)))
                self.preds[p.after].append((p.before, to_ticks(p.lag)))
        for o in model.orders:
            if orders.get(o.name) and o.before in self.ops and o.after in self.ops:
                self.preds[o.after].append((o.before, 0))
        self.any_of = [
            (r.op, [c for c in r.candidates if c in self.ops], to_ticks(r.lag))
            for r in model.after_one_of
            if r.op in self.ops and self.holds_all(r.guard)
        ]
        self.spans = [s for s in model.spans if self.holds_all(s.guard)]
        self.capacity = {r.name: r.capacity for r in model.resources}
        self.busy: dict[str, list[tuple[int, int]]] = defaultdict(list)  # agent
        self.zone: dict[str, list[tuple[int, int, frozenset[str]]]] = defaultdict(list)
        self.done: dict[str, tuple[int, int, int, tuple[str, ...]]] = {}  # start, end, option

    def holds_all(self, guards: tuple[Guard, ...]) -> bool:
        return all(g.holds(self.choices, self.orders) for g in guards)

    def ways(self, op_id: str) -> list[tuple[int, tuple[str, ...], int]]:
        """(option, agents, ticks) for every way of doing an operation."""
        return [
            (i, agents, to_ticks(option.seconds))
            for i, option in enumerate(self.ops[op_id].options)
            for agents in self.model.agent_sets(option)
        ]

    def fit(self, op_id: str, agents: tuple[str, ...], t: int, length: int) -> int:
        """The earliest start from ``t`` with the agents and the zones free."""
        kinds = frozenset(self.kind[a] for a in agents)
        moved = True
        while moved:
            moved = False
            for a in agents:
                for s, e in self.busy[a]:
                    if s < t + length and t < e:
                        t, moved = e, True
            for z in self.ops[op_id].zones:
                for s, e, other in self.zone[z]:
                    if s < t + length and t < e and any(x != y for x in kinds for y in other):
                        t, moved = e, True
        return t

    def put(self, op_id: str, way: tuple[int, tuple[str, ...], int], start: int) -> None:
        option, agents, length = way
        self.done[op_id] = (start, start + length, option, agents)
        for a in agents:
            self.busy[a].append((start, start + length))
        kinds = frozenset(self.kind[a] for a in agents)
        for z in self.ops[op_id].zones:
            self.zone[z].append((start, start + length, kinds))

    def run(self, priority: Callable[[str], tuple]) -> Schedule | None:
        waiting = {op_id: len({b for b, _ in self.preds[op_id]}) for op_id in self.ops}
        needs_one = {op: cands for op, cands, _lag in self.any_of}
        if any(not c for c in needs_one.values()):
            return None
        if any(
            not any(o in self.ops for o in ends) or not any(o in self.ops for o in starts)
            for starts, ends in ((s.start_ops, s.end_ops) for s in self.spans)
        ):
            return None  # a present span without a present operation to start or end it
        after: dict[str, set[str]] = defaultdict(set)
        for op_id, preds in self.preds.items():
            for b, _ in preds:
                after[b].add(op_id)
        for op, cands, _lag in self.any_of:
            for c in cands:
                after[c].add(op)
        ready = [(priority(o), o) for o in self.ops if not waiting[o] and o not in needs_one]
        heapq.heapify(ready)
        while ready:
            _key, op_id = heapq.heappop(ready)
            if op_id in self.done:
                continue
            if not self.place(op_id):
                return None
            for placed in [op_id, *(f for f, _lo, _hi in self.follow[op_id])]:
                for nxt in after[placed]:
                    if nxt in self.done:
                        continue
                    waiting[nxt] -= placed in {b for b, _ in self.preds[nxt]}
                    if not waiting[nxt] and (
                        nxt not in needs_one or any(c in self.done for c in needs_one[nxt])
                    ):
                        heapq.heappush(ready, (priority(nxt), nxt))
        if len(self.done) < len(self.ops):
            return None
        schedule = self.schedule()
        if any(span.end < span.start for span in schedule.spans):
            return None  # nothing orders a span's end after its start, and the scheme did not
        return schedule

    def release(self, op_id: str) -> int:
        """The earliest start the predecessors and after-one-of rules allow."""
        t = max((self.done[b][1] + lag for b, lag in self.preds[op_id]), default=0)
        for op, cands, lag in self.any_of:
            if op == op_id:
                t = max(t, min(self.done[c][1] + lag for c in cands if c in self.done))
        return t

    def span_floor(self, op_id: str, t: int) -> int | None:
        """The earliest start from ``t`` that the spans ``op_id`` starts allow."""
        for span in self.spans:
            if op_id not in span.start_ops:
                continue
            opened = [o for o in span.start_ops if o in self.done]
            if opened:
                t = max(t, min(self.done[o][0] for o in opened))
                continue
            resource = span.resources[0]
            open_now, ends = 0, []
            for other in self.spans:
                if other is span or other.resources[0] != resource:
                    continue
                started = [self.done[o][0] for o in other.start_ops if o in self.done]
                if not started:
                    continue
                pending = [o for o in other.end_ops if o in self.ops and o not in self.done]
                if pending:
                    open_now += 1
                else:
                    ends.append(max(self.done[o][1] for o in other.end_ops if o in self.done))
            room = self.capacity[resource] - 1 - open_now
            if room < 0:
                return None
            later = sorted(e for e in ends if e > t)
            if len(later) > room:
                t = later[len(later) - room - 1]
        return t

    def place(self, op_id: str) -> bool:
        """Place an operation, and its max-lag successors right after it."""
        best: tuple[int, list] | None = None
        t0 = self.release(op_id)
        for way in self.ways(op_id):
            t = t0
            while True:
                floor = self.span_floor(op_id, t)
                if floor is None:
                    return False
                t = self.fit(op_id, way[1], floor, way[2])
                if self.span_floor(op_id, t) != t:
                    continue
                tail = self.followers_at(op_id, t + way[2])
                if tail is None:
                    return False
                if tail[0] == 0:
                    break
                t += tail[0]
            end = t + way[2]
            if best is None or end < best[0]:
                best = (end, [(op_id, way, t), *tail[1]])
        assert best is not None
        for placed, way, start in best[1]:
            self.put(placed, way, start)
        return True

    def followers_at(self, op_id: str, end: int) -> tuple[int, list] | None:
        """Where the max-lag successors go when ``op_id`` ends at ``end``: (0, places),
        or (ticks to delay ``op_id`` by, []) when one does not fit in its window."""
        places = []
        for f, lo, hi in self.follow[op_id]:
            if any(b != op_id and b not in self.done for b, _ in self.preds[f]):
                return None
            start = max(end + lo, self.release_without(f, op_id))
            found = None
            for way in self.ways(f):
                t = self.fit(f, way[1], start, way[2])
                if t <= end + hi and (found is None or t < found[1]):
                    found = (way, t)
            if found is None:
                fits = [self.fit(f, way[1], start, way[2]) for way in self.ways(f)]
                return (max(1, min(fits) - end - hi), [])
            places.append((f, found[0], found[1]))
        return (0, places)

    def release_without(self, op_id: str, pending: str) -> int:
        """The earliest start of ``op_id`` from its placed predecessors other than ``pending``."""
        return max(
            (self.done[b][1] + lag for b, lag in self.preds[op_id] if b != pending), default=0
        )

    def schedule(self) -> Schedule:
        ops = tuple(
            ScheduledOperation(
                op_id,
                self.ops[op_id].kind,
                agents,
                to_seconds(start),
                to_seconds(end),
                option,
                self.ops[op_id].label,
            )
            for op_id, (start, end, option, agents) in sorted(
                self.done.items(), key=lambda kv: (kv[1][0], kv[1][1], kv[0])
            )
        )
        orders = tuple(
            (
                o.name,
                o.before in self.done
                and o.after in self.done
                and self.done[o.before][1] <= self.done[o.after][0],
            )
            for o in self.model.orders
        )
        spans = tuple(
            sorted(
                (
                    ScheduledSpan(
                        s.id,
                        s.resources[0],
                        to_seconds(min(self.done[o][0] for o in s.start_ops if o in self.done)),
                        to_seconds(max(self.done[o][1] for o in s.end_ops if o in self.done)),
                    )
                    for s in self.spans
                ),
                key=lambda s: (s.start, s.end, s.id),
            )
        )
        makespan = max((op.end for op in ops), default=0.0)
        return Schedule(
            status=SolveStatus.FEASIBLE,
            makespan=makespan,
            lower_bound=0.0,
            gap=1.0 if makespan else 0.0,
            wall_time=0.0,
            deterministic_time=0.0,
            agents=self.model.agents,
            choices=tuple(sorted(self.choices.items())),
            orders=orders,
            operations=ops,
            spans=spans,
            objectives=tuple(
                ObjectiveResult(o.name, SolveStatus.FEASIBLE, None, None)
                for o in self.model.objectives
            ),
            conflict=(),
            seed=0,
            workers=0,
            effort=0.0,
        )
