"""The CP-SAT model of a :class:`~cpsat.model.SchedulingModel`.

:class:`Builder` turns the plain model into CP-SAT variables and constraints, one
private method per constraint family. Every variable is named by its key
(``start[op]``, ``pick[choice=option]``), so an exported model can be read.

The encoding, in short:

- an operation has ``present``, ``start`` and ``end``; each way of doing it (an option
  carried out by one set of agents) is an optional interval, exactly one of them
  present when the operation is, and present only when its option's guard holds;
  with several ways, each interval has a start variable of its own, tied to the
  operation's when its presence literal holds, since optional intervals sharing
  variables made CP-SAT 9.15 report wrong optima;
- each agent has a no-overlap over the intervals that use it;
- a way is in the operation's zones and its option's; in a zone, two operations done
  by agents of different kinds are kept apart by a no-overlap of each such pair of
  their intervals (a joint operation is one operation, so it never conflicts with
  itself); when each kind has a single agent, no two operations of the zone may
  overlap, and one no-overlap over the zone's intervals says so;
- a span is an interval on each resource it may use, exactly one present, tied to the
  first start and the last end of its operations, under a cumulative per resource.

Time is counted in *grains*: the greatest common divisor of every duration and lag in
ticks (one tick when they share none). Models with durations in whole seconds then
solve in seconds, which matters: CP-SAT is many times slower when every number is a
hundred times larger (docs/scheduler.md, Ticks). The one consequence
for the schedule is that its times are multiples of the grain, which only a strict
order ("``b`` starts before ``a`` ends", a false order literal) can notice.

With ``explain=True`` every precedence, after-one-of rule, span and forbidden
combination (and, with ``relax_guards``, the presence rule and option guards of every
operation that has either) also gets an enforcement literal, so that a solve with those literals as assumptions can
name the items that make the model infeasible.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from ortools.sat.python import cp_model  # noqa: TID251 (the engine's own package)

from cpsat.bounds import lower_bound_ticks
from cpsat.model import (
    AfterOneOf,
    Forbidden,
    Guard,
    GuardWeights,
    IdleBefore,
    Makespan,
    Objective,
    Operation,
    Precedence,
    SchedulingModel,
    Span,
    SumOfEnds,
)
from cpsat.time import to_ticks

Literal = cp_model.IntVar | cp_model.NotBooleanVariable
Item = Operation | Precedence | AfterOneOf | Span | Forbidden


@dataclass(frozen=True)
class AltVar:
    """One way of doing an operation: option ``option`` by ``agents``, ``length`` grains,
    in ``zones`` (the operation's and the option's).

    Its interval has a start variable of its own, equal to the operation's start when
    this way is taken.
    """

    option: int
    agents: tuple[str, ...]
    length: int
    present: cp_model.IntVar
    interval: cp_model.IntervalVar
    zones: frozenset[str]


@dataclass(frozen=True)
class OpVar:
    """The variables of one operation."""

    present: cp_model.IntVar
    start: cp_model.IntVar
    end: cp_model.IntVar
    alts: tuple[AltVar, ...]


@dataclass(frozen=True)
class SpanVar:
    """The variables of one span; ``on`` maps each candidate resource to its literal."""

    occupies: cp_model.IntVar
    start: cp_model.IntVar
    end: cp_model.IntVar
    on: dict[str, cp_model.IntVar]
    intervals: dict[str, cp_model.IntervalVar]


class Builder:
    """Build the CP-SAT model of a checked scheduling model.

    Parameters
    ----------
    model
        A model that passed :meth:`SchedulingModel.check`.
    explain
        Give each relaxable item an enforcement literal (see :attr:`enforcers`).
    relax_guards
        With ``explain``, make the presence rules of guarded operations relaxable too.

    Attributes
    ----------
    cp
        The CP-SAT model.
    grain
        Ticks per unit of time in the CP-SAT model.
    horizon
        Grains that always suffice for a schedule.
    static_ticks, static_bound
        The lower bound of :mod:`cpsat.bounds` on the makespan, in ticks and in grains.
    variables
        Every integer and Boolean variable, in creation order (for solution hints).
    enforcers
        With ``explain``, the enforcement literal of each relaxable item.
    """

    def __init__(
        self, model: SchedulingModel, *, explain: bool = False, relax_guards: bool = False
    ) -> None:
        self.model = model
        self.explain = explain
        self.relax_guards = explain and relax_guards
        self.cp = cp_model.CpModel()
        self.grain = _grain(model)
        # A false order literal may need one operation to start a grain before another
        # ends, even when both last 0 s: one more grain per order literal.
        self.horizon = model.horizon_ticks() // self.grain + len(model.orders)
        self.static_ticks = lower_bound_ticks(model)
        self.static_bound = -(-self.static_ticks // self.grain)
        self.variables: list[cp_model.IntVar] = []
        self.enforcers: list[tuple[cp_model.IntVar, Item]] = []
        self.picks: dict[tuple[str, str], cp_model.IntVar] = {}
        self.orders: dict[str, cp_model.IntVar] = {}
        self.ops: dict[str, OpVar] = {}
        self.spans: dict[str, SpanVar] = {}
        self._kind_of = {a.name: a.kind for a in model.agents}
        self._kind_size: dict[str, int] = {}
        for agent in model.agents:
            self._kind_size[agent.kind] = self._kind_size.get(agent.kind, 0) + 1
        self._ends_or_zero: dict[str, cp_model.IntVar] = {}

        self._choices()
        self._order_literal_vars()
        self._operations()
        self._agent_no_overlap()
        self._zones()
        self._order_literals()
        self._precedences()
        self._start_orders()
        self._after_one_of()
        self._spans()
        self._capacities()
        self._forbidden()
        self.makespan = self._makespan()
        self._load_bounds()

    # -- helpers ---------------------------------------------------------------------

    def length(self, seconds: float) -> int:
        """A duration or lag in grains (exact: the grain divides every one of them)."""
        return to_ticks(seconds) // self.grain

    def _bool(self, name: str) -> cp_model.IntVar:
        """A new Boolean variable, registered for hints."""
        var = self.cp.new_bool_var(name)
        self.variables.append(var)
        return var

    def _int(self, lower: int, upper: int, name: str) -> cp_model.IntVar:
        """A new integer variable, registered for hints."""
        var = self.cp.new_int_var(lower, upper, name)
        self.variables.append(var)
        return var

    def literal(self, guard: Guard) -> Literal:
        """The CP-SAT literal of a guard."""
        if guard.option is None:
            var = self.orders[guard.name]
        else:
            var = self.picks[guard.name, guard.option]
        return ~var if guard.negated else var

    def _all_of(
        self,
        var: cp_model.IntVar,
        guards: tuple[Guard, ...],
        enforce: Sequence[cp_model.IntVar] = (),
    ) -> None:
        """``var`` holds exactly when every guard holds (always, with no guard).

        With ``enforce`` literals, only when they hold (an operation's relaxable guard).
        """
        lits = [self.literal(g) for g in guards]
        self.cp.add_bool_and(lits).only_enforce_if([var, *enforce])
        self.cp.add_bool_or([~lit for lit in lits] + [var]).only_enforce_if(enforce)

    def _enforcer(self, item: Item, key: str) -> list[cp_model.IntVar]:
        """With ``explain``, a new enforcement literal for ``item``; otherwise none."""
        if not self.explain:
            return []
        var = self._bool(f"enforce[{key}]")
        self.enforcers.append((var, item))
        return [var]

    # -- constraint families ---------------------------------------------------------

    def _choices(self) -> None:
        """Every choice group takes exactly one option."""
        for choice in self.model.choices:
            lits = []
            for option in choice.options:
                var = self._bool(f"pick[{choice.name}={option}]")
                self.picks[choice.name, option] = var
                lits.append(var)
            self.cp.add_exactly_one(lits)

    def _order_literal_vars(self) -> None:
        """Order literals exist before any guard refers to them."""
        for literal in self.model.orders:
            self.orders[literal.name] = self._bool(f"order[{literal.name}]")

    def _operations(self) -> None:
        """A present operation is done by exactly one agent set of one of its options,
        an option whose guard holds."""
        horizon = self.horizon
        for op in self.model.operations:
            present = self._bool(f"present[{op.id}]")
            # A guard can conflict with order literals on its own, so it is relaxable;
            # so can option guards (every option's may fail while the operation is present).
            relax = self.relax_guards and (op.guard or any(o.guard for o in op.options))
            enforce = self._enforcer(op, f"operation {op.id}") if relax else []
            self._all_of(present, op.guard, enforce)
            start = self._int(0, horizon, f"start[{op.id}]")
            end = self._int(0, horizon, f"end[{op.id}]")
            ways = [
                (index, agents, self.length(option.seconds))
                for index, option in enumerate(op.options)
                for agents in self.model.agent_sets(option)
            ]
            alts = []
            for index, agents, length in ways:
                option = op.options[index]
                key = f"{op.id},{index},{'+'.join(agents)}"
                if len(ways) == 1:
                    chosen = present
                    own_start = start
                else:
                    # Several ways: each interval gets a start of its own, tied to the
                    # operation's when chosen. Optional intervals sharing one start
                    # variable met CP-SAT presolve bugs (see docs/scheduler.md).
                    chosen = self._bool(f"alt[{key}]")
                    own_start = self._int(0, horizon, f"alt_start[{key}]")
                    self.cp.add(own_start == start).only_enforce_if(chosen)
                if option.guard:
                    # Taken only when its guard holds (with one way: present only then).
                    lits = [self.literal(g) for g in option.guard]
                    self.cp.add_bool_and(lits).only_enforce_if([chosen, *enforce])
                interval = self.cp.new_optional_fixed_size_interval_var(
                    own_start, length, chosen, f"interval[{key}]"
                )
                self.cp.add(end == start + length).only_enforce_if(chosen)
                zones = frozenset(op.zones) | frozenset(option.zones)
                alts.append(AltVar(index, agents, length, chosen, interval, zones))
            self.cp.add(sum(alt.present for alt in alts) == present)
            self.ops[op.id] = OpVar(present, start, end, tuple(alts))

    def _agent_no_overlap(self) -> None:
        """No agent does two operations at once (a joint operation uses all its agents)."""
        for agent in self.model.agents:
            intervals = [
                alt.interval
                for op in self.ops.values()
                for alt in op.alts
                if agent.name in alt.agents
            ]
            if len(intervals) > 1:
                self.cp.add_no_overlap(intervals)

    def _kinds(self, alt: AltVar) -> set[str]:
        """The agent kinds that take part in one way of doing an operation."""
        return {self._kind_of[a] for a in alt.agents}

    def _zones(self) -> None:
        """In a zone, operations done by agents of different kinds never overlap.

        A way is in a zone when its operation or its option names the zone, so each
        member of a zone is the list of an operation's ways that are in it.
        """
        for zone in self.model.zones:
            members = [
                alts
                for op in self.ops.values()
                if (alts := [alt for alt in op.alts if zone in alt.zones])
            ]
            kinds = {kind for alts in members for alt in alts for kind in self._kinds(alt)}
            if all(self._kind_size[kind] == 1 for kind in kinds):
                # One agent per kind: two operations in the zone share an agent or differ
                # in kind, so none may overlap, and one global no-overlap says so strongly.
                intervals = [alt.interval for alts in members for alt in alts]
                if len(members) > 1:
                    self.cp.add_no_overlap(intervals)
                continue
            for i, first in enumerate(members):
                for second in members[i + 1 :]:
                    for alt_a in first:
                        for alt_b in second:
                            mixed = any(
                                x != y for x in self._kinds(alt_a) for y in self._kinds(alt_b)
                            )
                            if mixed and not set(alt_a.agents) & set(alt_b.agents):
                                self.cp.add_no_overlap([alt_a.interval, alt_b.interval])

    def _order_literals(self) -> None:
        """An order literal holds exactly when both operations are present and in order."""
        for literal in self.model.orders:
            lit = self.orders[literal.name]
            before, after = self.ops[literal.before], self.ops[literal.after]
            self.cp.add_implication(lit, before.present)
            self.cp.add_implication(lit, after.present)
            self.cp.add(before.end <= after.start).only_enforce_if(lit)
            self.cp.add(after.start + 1 <= before.end).only_enforce_if(
                [before.present, after.present, ~lit]
            )

    def _precedences(self) -> None:
        """A guarded precedence between present operations holds, with its lag (and max lag)."""
        for i, prec in enumerate(self.model.precedences):
            before, after = self.ops[prec.before], self.ops[prec.after]
            lits = [self.literal(g) for g in prec.guard] + [before.present, after.present]
            lits += self._enforcer(prec, f"precedence {i}")
            self.cp.add(after.start >= before.end + self.length(prec.lag)).only_enforce_if(lits)
            if prec.max_lag is not None:
                self.cp.add(after.start <= before.end + self.length(prec.max_lag)).only_enforce_if(
                    lits
                )

    def _start_orders(self) -> None:
        """Symmetry-breaking start orders between present operations."""
        for order in self.model.start_orders:
            first, then = self.ops[order.first], self.ops[order.then]
            self.cp.add(then.start >= first.start).only_enforce_if([first.present, then.present])

    def _after_one_of(self) -> None:
        """A bound after-one-of operation follows at least one present candidate."""
        for i, rule in enumerate(self.model.after_one_of):
            op = self.ops[rule.op]
            lag = self.length(rule.lag)
            satisfied = []
            for candidate in rule.candidates:
                other = self.ops[candidate]
                sat = self._bool(f"after[{i},{rule.op},{candidate}]")
                self.cp.add_implication(sat, other.present)
                self.cp.add(op.start >= other.end + lag).only_enforce_if(sat)
                satisfied.append(sat)
            lits = [self.literal(g) for g in rule.guard] + [op.present]
            lits += self._enforcer(rule, f"after-one-of {i}")
            self.cp.add_bool_or(satisfied).only_enforce_if(lits)

    def _spans(self) -> None:
        """A present span holds one resource from its first start to its last end."""
        horizon = self.horizon
        for span in self.model.spans:
            present = self._bool(f"span_present[{span.id}]")
            self._all_of(present, span.guard)
            enforce = self._enforcer(span, f"span {span.id}")
            if enforce:
                occupies = self._bool(f"span_occupies[{span.id}]")
                self.cp.add_implication(occupies, present)
                self.cp.add_bool_or([~present, ~enforce[0], occupies])
            else:
                occupies = present
            start = self._int(0, horizon, f"span_start[{span.id}]")
            end = self._int(0, horizon, f"span_end[{span.id}]")
            self.cp.add(end >= start).only_enforce_if(occupies)
            on, intervals = {}, {}
            for resource in span.resources:
                key = f"{span.id},{resource}"
                if len(span.resources) == 1:
                    held = on[resource] = occupies
                    own_start, own_end = start, end
                else:
                    # Own start and end per resource, as for operations (_operations).
                    held = on[resource] = self._bool(f"span_on[{key}]")
                    own_start = self._int(0, horizon, f"span_start[{key}]")
                    own_end = self._int(0, horizon, f"span_end[{key}]")
                    self.cp.add(own_start == start).only_enforce_if(held)
                    self.cp.add(own_end == end).only_enforce_if(held)
                size = self._int(0, horizon, f"span_size[{key}]")
                intervals[resource] = self.cp.new_optional_interval_var(
                    own_start, size, own_end, held, f"span_interval[{key}]"
                )
            self.cp.add(sum(on.values()) == occupies)
            self._tie(span.id, "first", start, span.start_ops, occupies, at_end=False)
            self._tie(span.id, "last", end, span.end_ops, occupies, at_end=True)
            self.spans[span.id] = SpanVar(occupies, start, end, on, intervals)

    def _tie(
        self,
        span_id: str,
        role: str,
        point: cp_model.IntVar,
        op_ids: tuple[str, ...],
        occupies: cp_model.IntVar,
        *,
        at_end: bool,
    ) -> None:
        """``point`` is the earliest start (or latest end) of the present ``op_ids``."""
        witnesses = []
        for op_id in op_ids:
            op = self.ops[op_id]
            time = op.end if at_end else op.start
            bound = point >= time if at_end else point <= time
            self.cp.add(bound).only_enforce_if([occupies, op.present])
            witness = self._bool(f"span_{role}[{span_id},{op_id}]")
            self.cp.add_implication(witness, op.present)
            self.cp.add(point == time).only_enforce_if(witness)
            witnesses.append(witness)
        self.cp.add_bool_or(witnesses).only_enforce_if(occupies)

    def _capacities(self) -> None:
        """At most ``capacity`` spans hold a resource at any time."""
        for resource in self.model.resources:
            intervals = [
                span.intervals[resource.name]
                for span in self.spans.values()
                if resource.name in span.intervals
            ]
            if intervals:
                self.cp.add_cumulative(intervals, [1] * len(intervals), resource.capacity)

    def _forbidden(self) -> None:
        """The guards of a forbidden combination never all hold."""
        for i, rule in enumerate(self.model.forbidden):
            lits = [~self.literal(g) for g in rule.guards]
            self.cp.add_bool_or(lits).only_enforce_if(self._enforcer(rule, f"forbidden {i}"))

    def _makespan(self) -> cp_model.IntVar:
        """The makespan is the latest end of a present operation, and at least the bound."""
        upper = self.horizon if self.ops else 0
        makespan = self._int(min(self.static_bound, upper), upper, "makespan")
        for op in self.ops.values():
            self.cp.add(makespan >= op.end).only_enforce_if(op.present)
        return makespan

    def _load_bounds(self) -> None:
        """The makespan covers each agent's load, and each kind's load over its agents."""
        kinds: dict[str, int] = {}
        for agent in self.model.agents:
            kinds[agent.kind] = kinds.get(agent.kind, 0) + 1
            terms = [
                alt.length * alt.present
                for op in self.ops.values()
                for alt in op.alts
                if agent.name in alt.agents
            ]
            if terms:
                self.cp.add(sum(terms) <= self.makespan)
        for kind, count in kinds.items():
            terms = [
                alt.length * sum(self._kind_of[a] == kind for a in alt.agents) * alt.present
                for op in self.ops.values()
                for alt in op.alts
                if any(self._kind_of[a] == kind for a in alt.agents)
            ]
            if terms and count > 1:
                self.cp.add(sum(terms) <= count * self.makespan)

    # -- objectives ------------------------------------------------------------------

    def _end_or_zero(self, op_id: str) -> cp_model.IntVar:
        """The end of ``op_id`` when present, 0 when absent."""
        if op_id not in self._ends_or_zero:
            op = self.ops[op_id]
            var = self._int(0, self.horizon, f"end_or_zero[{op_id}]")
            self.cp.add(var == op.end).only_enforce_if(op.present)
            self.cp.add(var == 0).only_enforce_if(~op.present)
            self._ends_or_zero[op_id] = var
        return self._ends_or_zero[op_id]

    def objective(self, objective: Objective) -> cp_model.LinearExprT:
        """The linear expression that ``objective`` minimises, in grains or weights."""
        if isinstance(objective, Makespan):
            return self.makespan
        if isinstance(objective, SumOfEnds):
            op_ids = objective.ops or tuple(self.ops)
            return sum(self._end_or_zero(op_id) for op_id in op_ids)
        if isinstance(objective, GuardWeights):
            return sum(weight * self.literal(guard) for guard, weight in objective.terms)
        if isinstance(objective, IdleBefore):
            return self._idle_before(objective)
        raise TypeError(f"not an objective: {objective!r}")

    def _idle_before(self, objective: IdleBefore) -> cp_model.LinearExprT:
        """The agent's idle time before its finished work adds up to the seconds."""
        agent = objective.agent
        by = self._int(0, self.horizon, f"idle_before[{agent},{objective.seconds}].by")
        terms = []
        for op_id, op in self.ops.items():
            for alt in op.alts:
                if agent in alt.agents:
                    done = self._bool(f"done_by[{op_id},{alt.option},{agent}]")
                    self.cp.add_implication(done, alt.present)
                    self.cp.add(op.end <= by).only_enforce_if(done)
                    terms.append(alt.length * done)
        need = -(-to_ticks(objective.seconds) // self.grain)
        done = sum(terms)
        self.cp.add(done >= need)
        # Redundant for the search, which needs no more: the agent's finished work fits
        # before ``by``, and the first end at which it reaches ``need`` overshoots by
        # less than one operation.
        self.cp.add(done <= by)
        longest = max((alt.length for op in self.ops.values() for alt in op.alts), default=0)
        self.cp.add(done <= need + max(longest - 1, 0))
        return by - done


def _grain(model: SchedulingModel) -> int:
    """The greatest common divisor of every duration and lag in ticks (at least 1)."""
    lengths = [to_ticks(o.seconds) for op in model.operations for o in op.options]
    lengths += [to_ticks(p.lag) for p in model.precedences]
    lengths += [to_ticks(p.max_lag) for p in model.precedences if p.max_lag is not None]
    lengths += [to_ticks(r.lag) for r in model.after_one_of]
    return math.gcd(*lengths) or 1
