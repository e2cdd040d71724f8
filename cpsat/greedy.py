"""A greedy schedule of a model whose choices are decided: a start for CP-SAT.

CP-SAT can take long to find a first schedule of a large model with tight couplings
(an operation that must start right after another, zones, spans on a pool). When the
caller knows every choice and the value of every order literal, a serial schedule
generation scheme finds one at once: operations are taken in a priority order that
respects the precedences, each at the earliest time its agents, its zones and its
span's resource allow, in any gap left by those before it; an operation that must
follow another within a max lag is placed together with it, and so is a chain of them
(a move, the hold right after it, the retreat right after that; one that waits for
another operation is placed once that one is, within its window). The result is a valid
schedule or None, never optimal: use it as ``solve(..., hint=...)``.

An operation is done only by options whose guard holds, in its zones and the option's.
A choice that guards options (a transfer that lasts longer to the far build spot) may
be left to the scheme: it is decided when the first operation whose options it guards
is placed, by trying each of its options and keeping the one that ends that operation
(then its chain) first, ties to the first; from then on it holds, and the spans it
guards with it (one that started already must have had room then).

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
from itertools import product

from cpsat.model import Guard, SchedulingModel, Span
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
    end it, or ending before it starts; a max-lag successor that cannot start within
    its window; an after-one-of rule with no candidate; an operation with no option
    whose guard holds; a choice left open that guards options and also an operation,
    a precedence or an after-one-of rule).

    A choice missing from ``choices`` that guards an option of a present operation
    is decided by the scheme (module docstring) and reported in the schedule's
    choices; any other missing choice takes no option (its literals are false).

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
    (or, for a max-lag follower, the first of its chain), and one of the agent's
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
    leader = _leaders(shape.follow)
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


def _leaders(follow: Mapping[str, list[tuple[str, int, int]]]) -> dict[str, str]:
    """The operation that each max-lag follower is placed with: the first of its chain
    (a retreat right after a hold right after a move is placed with the move)."""
    parent = {f: op for op, followers in follow.items() for f, _lo, _hi in followers}
    leaders = {}
    for f in parent:
        op, seen = f, {f}
        while op in parent and parent[op] not in seen:
            op = parent[op]
            seen.add(op)
        leaders[f] = op
    return leaders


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


Way = tuple[int, tuple[str, ...], int]
"""A way of doing an operation: (option index, agents, ticks)."""

Placement = tuple[str, Way, int]
"""An operation placed: (id, way, start in ticks)."""


class _Greedy:
    """One run of the scheme, in integer ticks.

    A choice that the caller leaves open and that guards a way (an agent option) of a
    present operation is decided by :meth:`place`; :attr:`stuck` says that one of them
    also guards an operation, a precedence or an after-one-of rule, which the scheme
    cannot revisit once it has placed what they bind.
    """

    def __init__(self, model: SchedulingModel, choices: dict[str, str], orders: dict[str, bool]):
        self.model = model
        self.choices = choices
        self.orders = orders
        self.kind = {a.name: a.kind for a in model.agents}
        self.ops = {op.id: op for op in model.operations if self.holds_all(op.guard)}
        self.options = {c.name: c.options for c in model.choices}
        self.open = {
            g.name
            for op in self.ops.values()
            for option in op.options
            for g in option.guard
            if g.option is not None and g.name in self.options and g.name not in choices
        }
        bound = [op.guard for op in model.operations] + [p.guard for p in model.precedences]
        bound += [r.guard for r in model.after_one_of]
        self.stuck = bool(self.open) and any(map(self.undecided, bound))
        self.preds: dict[str, list[tuple[str, int]]] = defaultdict(list)
        self.follow: dict[str, list[tuple[str, int, int]]] = defaultdict(list)  # max-lag
        self.windows: dict[str, list[tuple[str, int]]] = defaultdict(list)  # (before, max lag)
        for p in model.precedences:
            if p.before in self.ops and p.after in self.ops and self.holds_all(p.guard):
                if p.max_lag is not None:
                    self.follow[p.before].append((p.after, to_ticks(p.lag), to_ticks(p.max_lag)))
                    self.windows[p.after].append((p.before, to_ticks(p.max_lag)))
                self.preds[p.after].append((p.before, to_ticks(p.lag)))
        for o in model.orders:
            if orders.get(o.name) and o.before in self.ops and o.after in self.ops:
                self.preds[o.after].append((o.before, 0))
        self.any_of = [
            (r.op, [c for c in r.candidates if c in self.ops], to_ticks(r.lag))
            for r in model.after_one_of
            if r.op in self.ops and self.holds_all(r.guard)
        ]
        self.spans: list[Span] = []
        self.starts_of: dict[str, list[Span]] = {}  # the present spans each operation starts
        self.set_spans()
        self.capacity = {r.name: r.capacity for r in model.resources}
        lags = [lag for edges in self.preds.values() for _b, lag in edges]
        self.longest_lag = max(lags + [lag for _op, _c, lag in self.any_of], default=0)
        self.latest = 0  # the latest end placed
        self._ways: dict[str, list[Way]] = {}
        self._zones: dict[tuple[str, int], tuple[str, ...]] = {}
        self.busy: dict[str, list[tuple[int, int]]] = defaultdict(list)  # agent
        self.zone: dict[str, list[tuple[int, int, frozenset[str]]]] = defaultdict(list)
        self.done: dict[str, tuple[int, int, int, tuple[str, ...]]] = {}  # start, end, option

    def holds_all(self, guards: tuple[Guard, ...]) -> bool:
        return all(g.holds(self.choices, self.orders) for g in guards)

    def undecided(self, guards: tuple[Guard, ...]) -> bool:
        """Whether a guard names a choice that the scheme has yet to decide."""
        return any(g.option is not None and g.name in self.open for g in guards)

    def set_spans(self) -> None:
        """The present spans: those whose guards hold, of those whose choices are all
        decided; and which of them each operation starts."""
        self.spans = [
            s for s in self.model.spans if not self.undecided(s.guard) and self.holds_all(s.guard)
        ]
        self.starts_of = defaultdict(list)
        for span in self.spans:
            for op_id in span.start_ops:
                self.starts_of[op_id].append(span)

    def ways(self, op_id: str) -> list[Way]:
        """(option, agents, ticks) for every way of doing an operation that its option's
        guard allows (computed once for each operation, the guards evaluated each time)."""
        if op_id not in self._ways:
            self._ways[op_id] = [
                (i, agents, to_ticks(option.seconds))
                for i, option in enumerate(self.ops[op_id].options)
                for agents in self.model.agent_sets(option)
            ]
        options = self.ops[op_id].options
        if not any(option.guard for option in options):
            return self._ways[op_id]
        return [way for way in self._ways[op_id] if self.holds_all(options[way[0]].guard)]

    def zones_of(self, op_id: str, option: int) -> tuple[str, ...]:
        """The zones an operation occupies when done by its option ``option``."""
        key = (op_id, option)
        if key not in self._zones:
            op = self.ops[op_id]
            self._zones[key] = tuple(dict.fromkeys((*op.zones, *op.options[option].zones)))
        return self._zones[key]

    def fit(self, op_id: str, way: Way, t: int) -> int:
        """The earliest start from ``t`` with the way's agents and zones free."""
        option, agents, length = way
        kinds = frozenset(self.kind[a] for a in agents)
        zones = self.zones_of(op_id, option)
        moved = True
        while moved:
            moved = False
            for a in agents:
                for s, e in self.busy[a]:
                    if s < t + length and t < e:
                        t, moved = e, True
            for z in zones:
                for s, e, other in self.zone[z]:
                    if s < t + length and t < e and any(x != y for x in kinds for y in other):
                        t, moved = e, True
        return t

    def put(self, op_id: str, way: Way, start: int) -> None:
        option, agents, length = way
        self.done[op_id] = (start, start + length, option, agents)
        for a in agents:
            self.busy[a].append((start, start + length))
        kinds = frozenset(self.kind[a] for a in agents)
        for z in self.zones_of(op_id, option):
            self.zone[z].append((start, start + length, kinds))

    def unput(self, op_id: str) -> None:
        """Undo the latest :meth:`put` (tentative placements are undone last first)."""
        _start, _end, option, agents = self.done.pop(op_id)
        for a in agents:
            self.busy[a].pop()
        for z in self.zones_of(op_id, option):
            self.zone[z].pop()

    def run(self, priority: Callable[[str], tuple]) -> Schedule | None:
        if self.stuck:
            return None  # an open choice guards what the scheme places once and for all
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
            placed = self.place(op_id)
            if placed is None:
                return None
            for done in placed:
                for nxt in after[done]:
                    if nxt in self.done:
                        continue
                    waiting[nxt] -= done in {b for b, _ in self.preds[nxt]}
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

    def pool(self, span: Span) -> tuple[int, list[int]]:
        """The other present spans on ``span``'s resource that have started: how many
        are still open (a present end operation is not placed), and the ends of the
        others."""
        resource = span.resources[0]
        open_now, ends = 0, []
        for other in self.spans:
            if other is span or other.resources[0] != resource:
                continue
            if not any(o in self.done for o in other.start_ops):
                continue
            if any(o in self.ops and o not in self.done for o in other.end_ops):
                open_now += 1
            else:
                ends.append(max(self.done[o][1] for o in other.end_ops if o in self.done))
        return open_now, ends

    def span_floor(self, op_id: str, t: int) -> int | None:
        """The earliest start from ``t`` that the spans ``op_id`` starts allow."""
        starts = self.starts_of.get(op_id, ())
        opens = [s for s in starts if not any(o in self.done for o in s.start_ops)]
        for span in starts:
            opened = [o for o in span.start_ops if o in self.done]
            if opened:
                t = max(t, min(self.done[o][0] for o in opened))
                continue
            open_now, ends = self.pool(span)
            # The other spans that op_id opens on this resource open with this one.
            open_now += sum(o is not span and o.resources[0] == span.resources[0] for o in opens)
            room = self.capacity[span.resources[0]] - 1 - open_now
            if room < 0:
                return None
            later = sorted(e for e in ends if e > t)
            if len(later) > room:
                t = later[len(later) - room - 1]
        return t

    def settle(self, op_id: str, way: Way, t: int) -> int | None:
        """The earliest start from ``t`` at which the way's agents and zones are free
        and the spans allow it; None when a span it starts has no room."""
        if op_id not in self.starts_of:
            return self.fit(op_id, way, t)
        while True:
            floor = self.span_floor(op_id, t)
            if floor is None:
                return None
            t = self.fit(op_id, way, floor)
            if self.span_floor(op_id, t) == t:
                return t

    def place(self, op_id: str) -> list[str] | None:
        """Place an operation and its max-lag chain (the ids placed, in order), or None
        when no way of doing them fits.

        The open choices that guard a way of one of them are decided here: each
        combination of their options is tried, the one whose placement ends first is
        kept (ties: the first), and it holds from then on.
        """
        names = []
        if self.open:
            options = [o for op in self.chain_of(op_id) for o in self.ops[op].options]
            guarding = {g.name for o in options for g in o.guard if g.option is not None}
            names = [c.name for c in self.model.choices if c.name in self.open & guarding]
        if names:
            best, chosen = self.best_decision(op_id, names)
        else:
            best, chosen = self.best_placement(op_id), {}
        if best is None:
            return None
        self.decide(chosen)
        for placed, way, start in best[1]:
            self.put(placed, way, start)
            self.latest = max(self.latest, start + way[2])
        return [placed for placed, _way, _start in best[1]]

    def best_decision(
        self, op_id: str, names: list[str]
    ) -> tuple[tuple[tuple[int, int], list[Placement]] | None, dict[str, str]]:
        """The best placement of ``op_id`` (:meth:`best_placement`) over every
        combination of options of the open choices ``names``, with that combination
        (the first of those that end first); (None, {}) when none admits one."""
        best, chosen = None, {}
        for values in product(*(self.options[n] for n in names)):
            trial = dict(zip(names, values, strict=True))
            self.decide(trial)
            found = self.best_placement(op_id) if self.admits(trial) else None
            self.undecide(trial)
            if found is not None and (best is None or found[0] < best[0]):
                best, chosen = found, trial
        return best, chosen

    def decide(self, values: dict[str, str]) -> None:
        """Let these open choices take these options (the spans they guard follow)."""
        self.choices.update(values)
        self.open -= set(values)
        if values:
            self.set_spans()

    def undecide(self, values: dict[str, str]) -> None:
        """Open these choices again (a trial of :meth:`place` is over)."""
        for name in values:
            del self.choices[name]
        self.open |= set(values)
        if values:
            self.set_spans()

    def admits(self, decided: dict[str, str]) -> bool:
        """Whether the choices just ``decided`` keep what is placed valid: no forbidden
        combination they complete holds, and each span they make present has present
        operations to start and end it and, if it has started, had room then."""
        if not decided:
            return True
        for rule in self.model.forbidden:
            if any(g.option is not None and g.name in decided for g in rule.guards) and all(
                g.is_set(self.choices, self.orders) and g.holds(self.choices, self.orders)
                for g in rule.guards
            ):
                return False
        new = [
            s
            for s in self.spans
            if any(g.option is not None and g.name in decided for g in s.guard)
        ]
        if any(
            not any(o in self.ops for o in s.start_ops) or not any(o in self.ops for o in s.end_ops)
            for s in new
        ):
            return False
        for span in new:
            starts = [self.done[o][0] for o in span.start_ops if o in self.done]
            if starts:
                open_now, ends = self.pool(span)
                room = self.capacity[span.resources[0]] - 1 - open_now
                if room < 0 or sum(e > min(starts) for e in ends) > room:
                    return False
        return True

    def best_placement(self, op_id: str) -> tuple[tuple[int, int], list[Placement]] | None:
        """The placement of ``op_id`` and its max-lag chain by the way that ends first
        (ties: the chain's last end, then the first way), with that key; None if none."""
        best = None
        t0 = self.release(op_id)
        # A follower placed after its leader (it waited for another operation) must
        # still start within its windows.
        windows = self.windows.get(op_id, ())
        upper = min((self.done[b][1] + hi for b, hi in windows), default=math.inf)
        # From this start on, every operation placed ends before the chain and every
        # lag from them is over: a later start only shifts the chain as it is.
        settled = self.latest + self.longest_lag
        for way in self.ways(op_id):
            t: int | None = t0
            while t is not None:
                t = self.settle(op_id, way, t)
                if t is None or t > upper:
                    break
                tail = self.chain_at(op_id, way, t)
                if tail is None:
                    break
                delay, places = tail
                if not delay:
                    last = max(s + w[2] for _, w, s in places) if places[1:] else t + way[2]
                    key = (t + way[2], last)
                    if best is None or key < best[0]:
                        best = (key, places)
                    break
                t = t + delay if t < settled else None
        return best

    def chain_of(self, op_id: str) -> list[str]:
        """``op_id`` and the operations that follow it within a max lag, transitively
        (a move, the hold right after it, the retreat right after that), in the order
        found."""
        if not self.follow[op_id]:
            return [op_id]
        chain, seen, k = [op_id], {op_id}, 0
        while k < len(chain):
            for f, _lo, _hi in self.follow[chain[k]]:
                if f not in seen and f not in self.done:
                    seen.add(f)
                    chain.append(f)
            k += 1
        return chain

    def chain_at(self, op_id: str, way: Way, start: int) -> tuple[int, list[Placement]] | None:
        """Where the max-lag chain of ``op_id`` goes when it starts at ``start`` this way:
        (0, places), each member as early as its predecessors, its windows and those
        placed before it allow; (ticks to delay ``op_id`` by, []) when a member does not
        fit in the window of another; None when one can never fit. A member that waits
        for an operation outside the chain is left, with what follows it, to be placed
        when that operation is (:meth:`best_placement` keeps it in its windows). Nothing
        stays placed."""
        placed: list[Placement] = [(op_id, way, start)]
        pending = self.chain_of(op_id)[1:]
        if not pending:
            return (0, placed)
        self.put(op_id, way, start)
        outcome: tuple[int, list[Placement]] | None = None
        while True:
            ready = [f for f in pending if self.can_start(f)]
            if not ready:
                outcome = (0, list(placed))
                break
            pending.remove(ready[0])
            found = self.follower(ready[0], {p for p, _w, _s in placed})
            if found is None or found[1] is None:
                outcome = None if found is None else (found[0], [])
                break
            placed.append(found[1])
            self.put(*found[1])
        for p, _way, _start in reversed(placed):
            self.unput(p)
        return outcome

    def can_start(self, op_id: str) -> bool:
        """Whether the predecessors of ``op_id`` are placed, and a candidate of each of
        its after-one-of rules."""
        return all(b in self.done for b, _ in self.preds[op_id]) and all(
            any(c in self.done for c in cands) for op, cands, _lag in self.any_of if op == op_id
        )

    def follower(self, f: str, chain: set[str]) -> tuple[int, Placement | None] | None:
        """The earliest placement of ``f``, which can start, within the max-lag windows
        of its predecessors: (0, placement); (ticks, None) when it misses a window of
        ``chain`` by that much; None when it misses one of an operation placed before,
        or no way of doing it fits."""
        lower = self.release(f)
        windows = [(b in chain, self.done[b][1] + hi) for b, hi in self.windows[f]]
        fixed = min((end for moves, end in windows if not moves), default=math.inf)
        moving = min((end for moves, end in windows if moves), default=math.inf)
        best: Placement | None = None
        earliest = math.inf
        for way in self.ways(f):
            t = self.settle(f, way, lower)
            if t is None:
                continue
            earliest = min(earliest, t)
            if t <= min(fixed, moving) and (best is None or t < best[2]):
                best = (f, way, t)
        if best is not None:
            return (0, best)
        if math.isinf(earliest) or earliest > fixed:
            return None  # a later start of the chain only makes it later
        return (max(1, int(earliest - moving)), None)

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
