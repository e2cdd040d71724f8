"""An independent check that a schedule obeys its model.

:func:`validate` re-reads the model's rules from the plain dataclasses and tests the
schedule against them, in seconds. It shares no code with the CP-SAT builder or the
solver (it imports neither), so a bug in the encoding shows up as a violation here
rather than being confirmed by the same code. It is the oracle of every scheduling
test.

Semantics checked, as the model documents them: intervals are half-open
``[start, end)``; two operations overlap when each starts before the other ends (so a
zero-length operation strictly inside another overlaps it); a resource's load counts
spans of positive length only.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from decimal import Decimal
from itertools import combinations, permutations

from cpsat.model import AgentOption, Guard, SchedulingModel
from cpsat.schedule import Schedule, ScheduledOperation
from cpsat.time import TICKS_PER_SECOND

_EPS = 1e-9
"""float: Slack for comparing times printed from integer ticks."""


def validate(model: SchedulingModel, schedule: Schedule) -> list[str]:
    """Every way in which ``schedule`` breaks ``model``; empty when it is valid.

    Checked: each choice group has one known option; order literals have the value
    the times give them; exactly the present operations are scheduled, once each, by
    agents that fit one of their options, an option whose guard holds, for that
    option's duration (rounded up to at most one tick more); no agent does two things
    at once; no two operations of agents of different kinds overlap in a zone (that of
    the operation or of the option it takes) unless they are one operation; every
    guarded precedence and after-one-of rule that binds holds with its lag; present
    spans run from the first start to the last end of their operations on an allowed
    resource; resources stay within capacity; no forbidden combination holds; the
    makespan is the last end.

    Parameters
    ----------
    model
        The model the schedule claims to solve; it is checked first.
    schedule
        The schedule; one without a solution is reported as such.

    Returns
    -------
    list of str
        One message per violation, naming the items involved.

    Raises
    ------
    ModelError
        If the model itself is malformed.
    """
    model.check()
    if not schedule.status.has_solution:
        return [f"status {schedule.status}: there is no schedule to check"]
    return _Validation(model, schedule).run()


def _overlap(a: ScheduledOperation, b: ScheduledOperation) -> bool:
    """Whether two scheduled intervals share some time (half-open intervals)."""
    return a.start < b.end - _EPS and b.start < a.end - _EPS


class _Validation:
    """One validation: each method checks one family and appends to ``violations``."""

    def __init__(self, model: SchedulingModel, schedule: Schedule) -> None:
        self.model = model
        self.schedule = schedule
        self.violations: list[str] = []
        self.kind_of = {a.name: a.kind for a in model.agents}
        self.picked = dict(schedule.choices)
        self.order_values = dict(schedule.orders)
        self.present = {op.id: all(map(self.holds, op.guard)) for op in model.operations}
        self.times: dict[str, ScheduledOperation] = {}

    def fail(self, message: str) -> None:
        self.violations.append(message)

    def holds(self, guard: Guard) -> bool:
        """The truth of a guard in the schedule (false when its value is missing)."""
        return guard.is_set(self.picked, self.order_values) and guard.holds(
            self.picked, self.order_values
        )

    def run(self) -> list[str]:
        self._choices()
        self._orders_known()
        self._presence()
        self._operations()
        self._makespan()
        self._agents()
        self._zones()
        self._order_values()
        self._precedences()
        self._start_orders()
        self._after_one_of()
        self._spans()
        self._forbidden()
        return self.violations

    def _choices(self) -> None:
        """Each choice group has exactly one option, one of its own."""
        counts = Counter(name for name, _ in self.schedule.choices)
        known = {c.name: c for c in self.model.choices}
        for name, count in counts.items():
            if name not in known:
                self.fail(f"choice {name!r} is not in the model")
            elif count > 1:
                self.fail(f"choice {name!r} takes {count} options")
        for choice in self.model.choices:
            if choice.name not in self.picked:
                self.fail(f"choice {choice.name!r} takes no option")
            elif self.picked[choice.name] not in choice.options:
                self.fail(
                    f"choice {choice.name!r} takes unknown option {self.picked[choice.name]!r}"
                )

    def _orders_known(self) -> None:
        """Each order literal has one value, and no other literal is reported."""
        known = {o.name for o in self.model.orders}
        for name, count in Counter(name for name, _ in self.schedule.orders).items():
            if name not in known:
                self.fail(f"order literal {name!r} is not in the model")
            elif count > 1:
                self.fail(f"order literal {name!r} has {count} values")
        for name in sorted(known - set(self.order_values)):
            self.fail(f"order literal {name!r} has no value")

    def _presence(self) -> None:
        """Exactly the present operations are scheduled, each once."""
        counts = Counter(op.id for op in self.schedule.operations)
        for op_id, count in counts.items():
            if op_id not in self.present:
                self.fail(f"operation {op_id!r} is not in the model")
            elif count > 1:
                self.fail(f"operation {op_id!r} is scheduled {count} times")
            elif not self.present[op_id]:
                self.fail(f"operation {op_id!r} is scheduled but its guard does not hold")
        for op_id, present in self.present.items():
            if present and op_id not in counts:
                self.fail(f"operation {op_id!r} is present but not scheduled")
        self.times = {
            op.id: op for op in self.schedule.operations if self.present.get(op.id, False)
        }

    def _fits(self, option: AgentOption, agents: tuple[str, ...]) -> bool:
        """Whether ``agents`` (distinct, known) can fill the entries of ``option``."""
        if len(agents) != len(option.agents) or len(set(agents)) != len(agents):
            return False
        if any(a not in self.kind_of for a in agents):
            return False
        return any(
            all(
                entry in (agent, self.kind_of[agent])
                for entry, agent in zip(option.agents, p, strict=True)
            )
            for p in permutations(agents)
        )

    def _operations(self) -> None:
        """Each scheduled operation takes an option whose guard holds, with agents that
        fit it, for its duration."""
        for op_id, done in self.times.items():
            op = self.model.operation(op_id)
            if not 0 <= done.option < len(op.options):
                self.fail(f"operation {op_id!r}: no option {done.option}")
                continue
            option = op.options[done.option]
            failed = [str(g) for g in option.guard if not self.holds(g)]
            if failed:
                self.fail(
                    f"operation {op_id!r} takes option {done.option} but its guard "
                    f"{' and '.join(failed)} does not hold"
                )
            if not self._fits(option, done.agents):
                self.fail(
                    f"operation {op_id!r}: agents {list(done.agents)} do not fit option "
                    f"{done.option} {list(option.agents)}"
                )
            if done.start < -_EPS:
                self.fail(f"operation {op_id!r} starts before 0 ({done.start})")
            if not self._rounded_up(done.end - done.start, option.seconds):
                self.fail(
                    f"operation {op_id!r} lasts {done.end - done.start:g} s, "
                    f"not {option.seconds:g} s rounded up to a tick"
                )

    @staticmethod
    def _rounded_up(length: float, seconds: float) -> bool:
        """Whether ``length`` is a whole number of ticks, the least lasting ``seconds``.

        Exact: ``seconds`` is read as the decimal it prints as, in whole ticks.
        """
        ticks = round(length * TICKS_PER_SECOND)
        if abs(ticks / TICKS_PER_SECOND - length) > _EPS:
            return False
        exact = Decimal(repr(float(seconds))) * TICKS_PER_SECOND
        return ticks - 1 < exact <= ticks

    def _makespan(self) -> None:
        """The makespan is the last end of an operation."""
        last = max((op.end for op in self.schedule.operations), default=0.0)
        if self.schedule.makespan is None or abs(self.schedule.makespan - last) > _EPS:
            self.fail(f"makespan {self.schedule.makespan} is not the last end {last}")

    def _agents(self) -> None:
        """No agent does two operations at once."""
        by_agent: dict[str, list[ScheduledOperation]] = defaultdict(list)
        for done in self.times.values():
            for agent in done.agents:
                by_agent[agent].append(done)
        for agent, ops in by_agent.items():
            for a, b in combinations(ops, 2):
                if _overlap(a, b):
                    self.fail(f"agent {agent!r} does {a.id!r} and {b.id!r} at once")

    def _zone_names(self, done: ScheduledOperation) -> set[str]:
        """The zones a scheduled operation occupies: its own and its option's."""
        op = self.model.operation(done.id)
        zones = set(op.zones)
        if 0 <= done.option < len(op.options):
            zones.update(op.options[done.option].zones)
        return zones

    def _zones(self) -> None:
        """In a zone, operations by agents of different kinds do not overlap."""
        occupied = {done.id: self._zone_names(done) for done in self.times.values()}
        for zone in self.model.zones:
            members = [
                (done, {self.kind_of.get(a) for a in done.agents})
                for done in self.times.values()
                if zone in occupied[done.id]
            ]
            for (a, kinds_a), (b, kinds_b) in combinations(members, 2):
                if _overlap(a, b) and any(x != y for x in kinds_a for y in kinds_b):
                    self.fail(
                        f"zone {zone!r}: {a.id!r} ({', '.join(sorted(kinds_a))}) overlaps "
                        f"{b.id!r} ({', '.join(sorted(kinds_b))})"
                    )

    def _order_values(self) -> None:
        """An order literal holds exactly when both are present and the first ends first."""
        for literal in self.model.orders:
            if literal.name not in self.order_values:
                continue
            a, b = self.times.get(literal.before), self.times.get(literal.after)
            truth = a is not None and b is not None and a.end <= b.start + _EPS
            if self.order_values[literal.name] != truth:
                self.fail(
                    f"order literal {literal.name!r} is {self.order_values[literal.name]} "
                    f"but {literal.before!r} ending before {literal.after!r} starts is {truth}"
                )

    def _precedences(self) -> None:
        """Every binding precedence holds with its lag and its max lag."""
        for prec in self.model.precedences:
            a, b = self.times.get(prec.before), self.times.get(prec.after)
            if a is None or b is None or not all(map(self.holds, prec.guard)):
                continue
            if b.start < a.end + prec.lag - _EPS:
                self.fail(
                    f"{prec}: {prec.after!r} starts at {b.start:g} s, before "
                    f"{prec.before!r} ends at {a.end:g} s plus lag {prec.lag:g} s"
                )
            if prec.max_lag is not None and b.start > a.end + prec.max_lag + _EPS:
                self.fail(
                    f"{prec}: {prec.after!r} starts at {b.start:g} s, more than "
                    f"{prec.max_lag:g} s after {prec.before!r} ends at {a.end:g} s"
                )

    def _start_orders(self) -> None:
        """Every start order between present operations holds."""
        for order in self.model.start_orders:
            a, b = self.times.get(order.first), self.times.get(order.then)
            if a is not None and b is not None and b.start < a.start - _EPS:
                self.fail(
                    f"{order}: {order.then!r} starts at {b.start:g} s, before "
                    f"{order.first!r} starts at {a.start:g} s"
                )

    def _after_one_of(self) -> None:
        """Every binding after-one-of rule has a present candidate that ends in time."""
        for rule in self.model.after_one_of:
            op = self.times.get(rule.op)
            if op is None or not all(map(self.holds, rule.guard)):
                continue
            ends = [self.times[c].end for c in rule.candidates if c in self.times]
            if not any(op.start >= end + rule.lag - _EPS for end in ends):
                self.fail(f"{rule}: no present candidate ends in time before {rule.op!r}")

    def _spans(self) -> None:
        """Present spans are reported once, tight, on an allowed resource, within capacity."""
        reported = Counter(s.id for s in self.schedule.spans)
        spans = {s.id: s for s in self.model.spans}
        present = {s.id: all(map(self.holds, s.guard)) for s in self.model.spans}
        for span_id, count in reported.items():
            if span_id not in spans:
                self.fail(f"span {span_id!r} is not in the model")
            elif count > 1:
                self.fail(f"span {span_id!r} is reported {count} times")
            elif not present[span_id]:
                self.fail(f"span {span_id!r} is reported but its guard does not hold")
        for span_id, is_present in present.items():
            if is_present and span_id not in reported:
                self.fail(f"span {span_id!r} is present but not reported")
        loads: dict[str, list[tuple[float, float]]] = defaultdict(list)
        for done in self.schedule.spans:
            span = spans.get(done.id)
            if span is None or not present[done.id] or reported[done.id] > 1:
                continue
            if done.resource not in span.resources:
                self.fail(f"span {done.id!r} holds {done.resource!r}, not one of its resources")
            starts = [self.times[o].start for o in span.start_ops if o in self.times]
            ends = [self.times[o].end for o in span.end_ops if o in self.times]
            if not starts or not ends:
                self.fail(f"span {done.id!r} has no present start or end operation")
                continue
            if abs(done.start - min(starts)) > _EPS or abs(done.end - max(ends)) > _EPS:
                self.fail(
                    f"span {done.id!r} runs {done.start:g}-{done.end:g} s, not "
                    f"{min(starts):g}-{max(ends):g} s"
                )
            if max(ends) < min(starts) - _EPS:
                self.fail(f"span {done.id!r} ends before it starts")
            loads[done.resource].append((done.start, done.end))
        for resource in self.model.resources:
            peak = _peak(loads[resource.name])
            if peak > resource.capacity:
                self.fail(
                    f"resource {resource.name!r} holds {peak} spans at once, "
                    f"capacity {resource.capacity}"
                )

    def _forbidden(self) -> None:
        """No forbidden combination holds."""
        for rule in self.model.forbidden:
            if all(map(self.holds, rule.guards)):
                self.fail(f"{rule}: the combination holds")


def _peak(intervals: list[tuple[float, float]]) -> int:
    """The most half-open intervals of positive length that share a moment."""
    events = sorted(
        [(end, -1) for start, end in intervals if end > start + _EPS]
        + [(start, 1) for start, end in intervals if end > start + _EPS]
    )
    load = peak = 0
    for _, change in events:
        load += change
        peak = max(peak, load)
    return peak
