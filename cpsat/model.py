"""The scheduling model: plain frozen dataclasses, with no solver object in them.

A :class:`SchedulingModel` states *what* must be scheduled; :func:`cpsat.solve` decides
*how*. Nothing here knows about furniture: a caller describes its problem with

- agents (each of a kind, such as ``"human"`` or ``"robot"``), which do one thing at a
  time;
- choice groups, of which exactly one option holds, and order literals ("``a`` ends
  before ``b`` starts"); both can be used as :class:`Guard` literals;
- operations, each done by one of its :class:`AgentOption` (an agent, an agent kind,
  or several of them at once for a joint operation), present only when its guards
  hold, and touching zones;
- precedences (plain, guarded, or "after at least one of"), occupancy spans on
  resources of limited capacity, and forbidden combinations of guards;
- lexicographic objectives, the makespan first by default.

Times are in seconds here; :mod:`cpsat.time` turns them into integer ticks.
:meth:`SchedulingModel.check` rejects a model that refers to unknown names or has
impossible values, naming the offending item.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from itertools import product

from cpsat.errors import ModelError
from cpsat.time import HORIZON_MAX_TICKS, to_ticks


def _freeze(obj: object, *names: str) -> None:
    """Store the named fields of a frozen dataclass as tuples (callers may pass lists)."""
    for name in names:
        object.__setattr__(obj, name, tuple(getattr(obj, name)))


@dataclass(frozen=True)
class Agent:
    """An agent that does one operation at a time: a person or a robot."""

    name: str
    kind: str


@dataclass(frozen=True)
class Choice:
    """A choice group: exactly one of ``options`` holds in every schedule."""

    name: str
    options: tuple[str, ...]

    def __post_init__(self) -> None:
        _freeze(self, "options")


@dataclass(frozen=True)
class Guard:
    """A literal that the solver decides, used to guard presence and constraints.

    ``Guard(choice, option)`` holds when the choice group ``choice`` takes ``option``.
    ``Guard(name)``, with no option, holds when the order literal ``name`` holds.
    ``negated`` flips the literal; ``~guard`` does the same.

    Examples
    --------
    >>> str(Guard.pick("spot", "left")), str(~Guard.order("a<b"))
    ('spot=left', 'not a<b')
    """

    name: str
    option: str | None = None
    negated: bool = False

    @classmethod
    def pick(cls, choice: str, option: str) -> Guard:
        """The literal "choice ``choice`` takes ``option``"."""
        return cls(choice, option)

    @classmethod
    def order(cls, name: str) -> Guard:
        """The literal of the order literal ``name``."""
        return cls(name)

    def __invert__(self) -> Guard:
        """The negated literal."""
        return replace(self, negated=not self.negated)

    def holds(self, choices: Mapping[str, str], orders: Mapping[str, bool]) -> bool:
        """Whether the literal holds under these values: the choice takes its option in
        ``choices``, the order literal is true in ``orders``.

        A choice with no value takes no option and an order literal with no value is
        false, so the negation of an unset literal holds (:meth:`is_set` tells them
        apart). The one evaluation of a guard: the solver's solutions, the validator,
        the greedy scheme and the outputs all call it.
        """
        if self.option is None:
            value = orders.get(self.name, False)
        else:
            value = choices.get(self.name) == self.option
        return value != self.negated

    def is_set(self, choices: Mapping[str, str], orders: Mapping[str, bool]) -> bool:
        """Whether the literal has a value in these."""
        return self.name in (orders if self.option is None else choices)

    def __str__(self) -> str:
        text = self.name if self.option is None else f"{self.name}={self.option}"
        return f"not {text}" if self.negated else text


@dataclass(frozen=True)
class AgentOption:
    """One way to do an operation: the agents it needs at once and how long it takes.

    Each entry of ``agents`` is an agent name or an agent kind ("any agent of that
    kind"). One entry is a single-agent operation; two or more make a joint operation
    that occupies every one of those agents at once, e.g. ``("robot", "human")``.

    An option may follow a choice, so that one operation's duration and zones depend
    on it (a transfer to the build spot its element uses): it may be taken only when
    every ``guard`` literal holds, and when taken the operation occupies its own zones
    and the option's ``zones``. A present operation whose options' guards all fail
    makes the model infeasible.

    Examples
    --------
    >>> left = AgentOption("robot", 3.4, guard=(Guard.pick("spot", "left"),), zones=("left",))
    >>> left.agents, [str(g) for g in left.guard], left.zones
    (('robot',), ['spot=left'], ('left',))
    """

    agents: tuple[str, ...]
    seconds: float
    guard: tuple[Guard, ...] = ()
    zones: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if isinstance(self.agents, str):
            object.__setattr__(self, "agents", (self.agents,))
        _freeze(self, "agents", "guard", "zones")


@dataclass(frozen=True)
class Operation:
    """A primitive action of one agent, or of several at once.

    The operation is present exactly when all its ``guard`` literals hold (always, when
    the guard is empty). A present operation is done once, by one of its ``options``
    whose guard holds, and occupies its ``zones`` and that option's.
    ``kind`` colours it in Gantt charts; ``label`` is the text shown on its bar.
    """

    id: str
    kind: str
    options: tuple[AgentOption, ...]
    zones: tuple[str, ...] = ()
    guard: tuple[Guard, ...] = ()
    label: str = ""

    def __post_init__(self) -> None:
        _freeze(self, "options", "zones", "guard")

    def __str__(self) -> str:
        guard = " and ".join(map(str, self.guard)) or "always"
        return f"operation {self.id} (present when {guard})"


@dataclass(frozen=True)
class Precedence:
    """``after`` starts at least ``lag`` seconds after ``before`` ends, and, with a
    ``max_lag``, at most that many seconds after (``max_lag=0``: right away, as a robot
    holding what it has just placed).

    It binds when both operations are present and every ``guard`` literal holds.
    """

    before: str
    after: str
    guard: tuple[Guard, ...] = ()
    lag: float = 0.0
    reason: str = ""
    max_lag: float | None = None

    def __post_init__(self) -> None:
        _freeze(self, "guard")

    def __str__(self) -> str:
        return self.reason or f"precedence {self.before} -> {self.after}"


@dataclass(frozen=True)
class AfterOneOf:
    """``op`` starts ``lag`` seconds after the end of at least one present candidate.

    It binds when ``op`` is present and every ``guard`` literal holds; a present
    candidate must then exist.
    """

    op: str
    candidates: tuple[str, ...]
    guard: tuple[Guard, ...] = ()
    lag: float = 0.0
    reason: str = ""

    def __post_init__(self) -> None:
        _freeze(self, "candidates", "guard")

    def __str__(self) -> str:
        return self.reason or f"{self.op} after one of {', '.join(self.candidates)}"


@dataclass(frozen=True)
class Resource:
    """A resource that at most ``capacity`` occupancy spans hold at once."""

    name: str
    capacity: int = 1


@dataclass(frozen=True)
class Span:
    """An occupancy of one resource, from the first start to the last end of operations.

    A present span (all ``guard`` literals hold) runs from the earliest start among its
    present ``start_ops`` to the latest end among its present ``end_ops``; at least one
    of each must be present, and the span may not end before it starts. It holds one
    unit of one of ``resources``, chosen by the solver. When the chosen resource must
    drive other decisions, use a :class:`Choice` and one guarded span per option instead.
    """

    id: str
    start_ops: tuple[str, ...]
    end_ops: tuple[str, ...]
    resources: tuple[str, ...]
    guard: tuple[Guard, ...] = ()
    reason: str = ""

    def __post_init__(self) -> None:
        _freeze(self, "start_ops", "end_ops", "resources", "guard")

    def __str__(self) -> str:
        return self.reason or f"span {self.id}"


@dataclass(frozen=True)
class OrderLiteral:
    """A literal that holds exactly when ``before`` and ``after`` are present and
    ``before`` ends no later than ``after`` starts; name it in a :class:`Guard`."""

    name: str
    before: str
    after: str


@dataclass(frozen=True)
class StartOrder:
    """``then`` starts no earlier than ``first`` starts, when both are present.

    Meant for symmetry breaking: when the caller has proven that the model maps onto
    itself under a renaming (:func:`cpsat.symmetry.is_symmetry`), ordering the starts
    of interchangeable operations removes mirror-image schedules without losing the
    optimum. As with ``known_lower_bound``, a wrong one makes a wrong proof.
    """

    first: str
    then: str
    reason: str = ""

    def __str__(self) -> str:
        return self.reason or f"{self.then} starts no earlier than {self.first}"


@dataclass(frozen=True)
class Forbidden:
    """A combination of guard literals that may not all hold at once (a mating rule)."""

    guards: tuple[Guard, ...]
    reason: str = ""

    def __post_init__(self) -> None:
        _freeze(self, "guards")

    def __str__(self) -> str:
        return self.reason or "forbidden " + " and ".join(map(str, self.guards))


@dataclass(frozen=True)
class Makespan:
    """Objective: the end of the last operation (the lead time)."""

    name: str = "makespan"


@dataclass(frozen=True)
class SumOfEnds:
    """Objective: the sum of the end times of the present ``ops`` (all when empty).

    Used after the makespan, it pulls every operation as early as it can go.
    """

    ops: tuple[str, ...] = ()
    name: str = "sum_of_ends"

    def __post_init__(self) -> None:
        _freeze(self, "ops")


@dataclass(frozen=True)
class GuardWeights:
    """Objective: the sum of the weights of the guard literals that hold.

    A caller's preferences (a weight per choice option, say) become one of these.
    """

    terms: tuple[tuple[Guard, int], ...]
    name: str = "guard_weights"

    def __post_init__(self) -> None:
        object.__setattr__(self, "terms", tuple((g, w) for g, w in self.terms))


@dataclass(frozen=True)
class IdleBefore:
    """Objective: the time ``agent`` is idle before it has done ``seconds`` of work.

    In a schedule, take the first end of one of the agent's operations at which its
    finished operations add up to at least ``seconds``; the objective is that time
    minus their total. Idle time only grows, so whatever the schedule the agent idles
    at least the optimum (and CP-SAT's proven bound) before it has done that much
    work. Callers turn this into makespan bounds.
    """

    agent: str
    seconds: float
    name: str = "idle_before"


Objective = Makespan | SumOfEnds | GuardWeights | IdleBefore


@dataclass(frozen=True)
class SchedulingModel:
    """Everything to schedule. Call :meth:`check` (``solve`` does) before using it.

    ``objectives`` are minimised lexicographically, in order; the makespan is
    reported whatever they are.
    """

    agents: tuple[Agent, ...]
    operations: tuple[Operation, ...]
    choices: tuple[Choice, ...] = ()
    precedences: tuple[Precedence, ...] = ()
    after_one_of: tuple[AfterOneOf, ...] = ()
    zones: tuple[str, ...] = ()
    resources: tuple[Resource, ...] = ()
    spans: tuple[Span, ...] = ()
    orders: tuple[OrderLiteral, ...] = ()
    forbidden: tuple[Forbidden, ...] = ()
    objectives: tuple[Objective, ...] = field(default=(Makespan(),))
    known_lower_bound: float = 0.0
    """A lower bound on the makespan, in seconds, that the caller has proven from what
    it knows of its problem (the solver may use it to prove optimality sooner; it is
    rounded down to a tick). A wrong bound makes a wrong proof: give only proven ones."""
    start_orders: tuple[StartOrder, ...] = ()

    def __post_init__(self) -> None:
        _freeze(
            self,
            "agents",
            "operations",
            "choices",
            "precedences",
            "after_one_of",
            "zones",
            "resources",
            "spans",
            "orders",
            "forbidden",
            "objectives",
            "start_orders",
        )

    def operation(self, op_id: str) -> Operation:
        """The operation named ``op_id`` (KeyError if there is none)."""
        for op in self.operations:
            if op.id == op_id:
                return op
        raise KeyError(op_id)

    def agent_sets(self, option: AgentOption) -> tuple[tuple[str, ...], ...]:
        """The sets of distinct agents that can carry out ``option``, in model order.

        Each entry of the option stands for its agent, or for every agent of its kind;
        a set never uses one agent twice.

        Examples
        --------
        >>> m = SchedulingModel((Agent("h1", "human"), Agent("h2", "human"),
        ...                      Agent("r", "robot")), ())
        >>> m.agent_sets(AgentOption(("robot", "human"), 1.0))
        (('h1', 'r'), ('h2', 'r'))
        """
        rank = {agent.name: i for i, agent in enumerate(self.agents)}
        pools = []
        for entry in option.agents:
            if entry in rank:
                pools.append((entry,))
            else:
                pools.append(tuple(a.name for a in self.agents if a.kind == entry))
        sets: dict[frozenset[str], tuple[str, ...]] = {}
        for combo in product(*pools):
            members = frozenset(combo)
            if len(members) == len(combo) and members not in sets:
                sets[members] = tuple(sorted(combo, key=rank.__getitem__))
        return tuple(sorted(sets.values(), key=lambda s: [rank[a] for a in s]))

    def horizon_ticks(self) -> int:
        """Ticks for every operation at its longest, one after another, with every lag.

        With order literals, the solver allows one grain more per literal, since a false
        one makes an operation start strictly before another ends.
        """
        ticks = sum(max(to_ticks(o.seconds) for o in op.options) for op in self.operations)
        ticks += sum(to_ticks(p.lag) for p in self.precedences)
        ticks += sum(to_ticks(r.lag) for r in self.after_one_of)
        return ticks

    def check(self) -> None:
        """Raise :class:`ModelError` naming the first bad reference or value.

        Raises
        ------
        ModelError
            If a name is duplicated or unknown, a duration or lag is negative or not
            finite, an option needs more agents than exist, a collection that must not
            be empty is, or the horizon exceeds ``HORIZON_MAX_TICKS``.
        """
        _Checker(self).run()


class _Checker:
    """Referential and value checks of one model; each method checks one family."""

    def __init__(self, model: SchedulingModel) -> None:
        self.model = model
        self.agents = {a.name for a in model.agents}
        self.kinds = {a.kind for a in model.agents}
        self.ops = {op.id for op in model.operations}
        self.choices = {c.name: set(c.options) for c in model.choices}
        self.orders = {o.name for o in model.orders}

    def run(self) -> None:
        self._agents()
        self._choices_and_orders()
        self._operations()
        self._precedences()
        self._resources_and_spans()
        self._forbidden()
        self._objectives()
        self._horizon()

    def _unique(self, what: str, names: list[str]) -> None:
        """Names of one family are distinct and not empty."""
        seen: set[str] = set()
        for name in names:
            if not isinstance(name, str) or not name:
                raise ModelError(f"{what}: a name must be a non-empty string, not {name!r}")
            if name in seen:
                raise ModelError(f"{what} {name!r} is defined twice")
            seen.add(name)

    def _op(self, where: str, op_id: str) -> None:
        """``op_id`` names an operation."""
        if op_id not in self.ops:
            raise ModelError(f"{where}: unknown operation {op_id!r}")

    def _seconds(self, where: str, value: float) -> None:
        """A duration or lag is a finite number of seconds, not negative."""
        if not isinstance(value, int | float) or not math.isfinite(value) or value < 0:
            raise ModelError(f"{where}: seconds must be finite and >= 0, not {value!r}")

    def _guards(self, where: str, guards: tuple[Guard, ...]) -> None:
        """Every guard names a choice option or an order literal that exists."""
        for guard in guards:
            if not isinstance(guard, Guard):
                raise ModelError(f"{where}: a guard must be a Guard, not {guard!r}")
            if guard.option is None:
                if guard.name not in self.orders:
                    raise ModelError(f"{where}: guard {guard}: unknown order literal")
            elif guard.name not in self.choices:
                raise ModelError(f"{where}: guard {guard}: unknown choice {guard.name!r}")
            elif guard.option not in self.choices[guard.name]:
                raise ModelError(
                    f"{where}: guard {guard}: choice {guard.name!r} has no option {guard.option!r}"
                )

    def _agents(self) -> None:
        """Agent names are distinct and never equal to a kind (an entry must be clear)."""
        self._unique("agent", [a.name for a in self.model.agents])
        for agent in self.model.agents:
            if not isinstance(agent.kind, str) or not agent.kind:
                raise ModelError(f"agent {agent.name!r}: kind must be a non-empty string")
            if agent.name in self.kinds:
                raise ModelError(f"agent {agent.name!r}: the name is also an agent kind")

    def _choices_and_orders(self) -> None:
        """Choices have distinct options; order literals relate two known operations."""
        self._unique("choice", [c.name for c in self.model.choices])
        for choice in self.model.choices:
            if not choice.options:
                raise ModelError(f"choice {choice.name!r} has no option")
            self._unique(f"choice {choice.name!r}: option", list(choice.options))
        self._unique("order literal", [o.name for o in self.model.orders])
        for literal in self.model.orders:
            if literal.name in self.choices:
                raise ModelError(f"order literal {literal.name!r}: the name is also a choice")
            where = f"order literal {literal.name!r}"
            self._op(where, literal.before)
            self._op(where, literal.after)
            if literal.before == literal.after:
                raise ModelError(f"{where}: relates {literal.before!r} to itself")

    def _operations(self) -> None:
        """Operations have options that some agents can carry out, and known zones and
        guards, an option's own included."""
        self._unique("operation", [op.id for op in self.model.operations])
        self._unique("zone", list(self.model.zones))
        zones = set(self.model.zones)
        for op in self.model.operations:
            where = f"operation {op.id!r}"
            if not op.options:
                raise ModelError(f"{where}: has no agent option")
            for i, option in enumerate(op.options):
                here = f"{where}: option {i}"
                if not isinstance(option, AgentOption):
                    raise ModelError(f"{here}: must be an AgentOption, not {option!r}")
                if not option.agents:
                    raise ModelError(f"{here}: names no agent")
                for entry in option.agents:
                    if entry not in self.agents and entry not in self.kinds:
                        raise ModelError(f"{here}: {entry!r} is neither an agent nor a kind")
                if not self.model.agent_sets(option):
                    raise ModelError(f"{here}: needs more distinct agents than the model has")
                self._seconds(here, option.seconds)
                self._zones(here, option.zones, zones)
                self._guards(here, option.guard)
            self._zones(where, op.zones, zones)
            self._guards(where, op.guard)

    def _zones(self, where: str, names: tuple[str, ...], zones: set[str]) -> None:
        """Every zone an operation or option names is declared."""
        for zone in names:
            if zone not in zones:
                raise ModelError(f"{where}: unknown zone {zone!r}")

    def _precedences(self) -> None:
        """Precedences relate known, distinct operations with a valid lag and guard."""
        for i, prec in enumerate(self.model.precedences):
            where = f"precedence {i} ({prec.before} -> {prec.after})"
            self._op(where, prec.before)
            self._op(where, prec.after)
            if prec.before == prec.after:
                raise ModelError(f"{where}: an operation cannot precede itself")
            self._seconds(where, prec.lag)
            if prec.max_lag is not None:
                self._seconds(where, prec.max_lag)
                if prec.max_lag < prec.lag:
                    raise ModelError(f"{where}: max_lag {prec.max_lag} is below lag {prec.lag}")
            self._guards(where, prec.guard)
        for i, order in enumerate(self.model.start_orders):
            where = f"start order {i} ({order.first} -> {order.then})"
            self._op(where, order.first)
            self._op(where, order.then)
            if order.first == order.then:
                raise ModelError(f"{where}: an operation cannot be ordered after itself")
        for i, rule in enumerate(self.model.after_one_of):
            where = f"after-one-of {i} ({rule.op})"
            self._op(where, rule.op)
            if not rule.candidates:
                raise ModelError(f"{where}: has no candidate")
            for candidate in rule.candidates:
                self._op(where, candidate)
            if rule.op in rule.candidates:
                raise ModelError(f"{where}: an operation cannot follow itself")
            self._seconds(where, rule.lag)
            self._guards(where, rule.guard)

    def _resources_and_spans(self) -> None:
        """Resources have a positive capacity; spans use known operations and resources."""
        self._unique("resource", [r.name for r in self.model.resources])
        for resource in self.model.resources:
            capacity = resource.capacity
            if isinstance(capacity, bool) or not isinstance(capacity, int) or capacity < 1:
                raise ModelError(
                    f"resource {resource.name!r}: capacity must be an integer >= 1, "
                    f"not {capacity!r}"
                )
        resources = {r.name for r in self.model.resources}
        self._unique("span", [s.id for s in self.model.spans])
        for span in self.model.spans:
            where = f"span {span.id!r}"
            for what, ops in (("start_ops", span.start_ops), ("end_ops", span.end_ops)):
                if not ops:
                    raise ModelError(f"{where}: {what} is empty")
                for op_id in ops:
                    self._op(f"{where}: {what}", op_id)
            if not span.resources:
                raise ModelError(f"{where}: has no resource")
            self._unique(f"{where}: resource", list(span.resources))
            for name in span.resources:
                if name not in resources:
                    raise ModelError(f"{where}: unknown resource {name!r}")
            self._guards(where, span.guard)

    def _forbidden(self) -> None:
        """Forbidden combinations name at least one valid guard."""
        for i, rule in enumerate(self.model.forbidden):
            where = f"forbidden {i}" + (f" ({rule.reason})" if rule.reason else "")
            if not rule.guards:
                raise ModelError(f"{where}: has no guard")
            self._guards(where, rule.guards)

    def _objectives(self) -> None:
        """There is an objective, and each refers to known operations or guards."""
        bound = self.model.known_lower_bound
        if (
            isinstance(bound, bool)
            or not isinstance(bound, int | float)
            or not math.isfinite(bound)
            or bound < 0
        ):
            raise ModelError(
                f"known_lower_bound: expected a finite number of seconds >= 0, not {bound!r}"
            )
        if not self.model.objectives:
            raise ModelError("objectives: at least one objective is needed")
        for objective in self.model.objectives:
            where = f"objective {objective.name!r}"
            if isinstance(objective, SumOfEnds):
                for op_id in objective.ops:
                    self._op(where, op_id)
            elif isinstance(objective, GuardWeights):
                self._guards(where, tuple(g for g, _ in objective.terms))
                for guard, weight in objective.terms:
                    if isinstance(weight, bool) or not isinstance(weight, int):
                        raise ModelError(f"{where}: weight of {guard} must be an integer")
            elif isinstance(objective, IdleBefore):
                if objective.agent not in {a.name for a in self.model.agents}:
                    raise ModelError(f"{where}: no agent named {objective.agent!r}")
                self._seconds(where, objective.seconds)
            elif not isinstance(objective, Makespan):
                raise ModelError(f"objectives: {objective!r} is not an objective")

    def _horizon(self) -> None:
        """Doing everything one after another, with every lag, fits in the horizon."""
        ticks = self.model.horizon_ticks()
        if ticks > HORIZON_MAX_TICKS:
            raise ModelError(f"the horizon of {ticks} ticks exceeds {HORIZON_MAX_TICKS}")
