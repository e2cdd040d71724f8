"""What a solve returns: a frozen :class:`Schedule`, in seconds, with no solver object.

A schedule is returned for every well-formed model, solved or not: its
:class:`SolveStatus` says whether it holds a solution (``optimal``, ``feasible``) or not
(``infeasible``, ``timeout``). :meth:`Schedule.to_dict` gives plain JSON-ready data.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from cpsat.model import AfterOneOf, Agent, Forbidden, Operation, Precedence, Span


class SolveStatus(StrEnum):
    """The outcome of a solve."""

    OPTIMAL = "optimal"
    """A schedule, proven optimal for every objective in turn."""
    FEASIBLE = "feasible"
    """A schedule, not proven optimal within the effort (or the deadline)."""
    INFEASIBLE = "infeasible"
    """Proven to have no schedule; :attr:`Schedule.conflict` names a cause."""
    TIMEOUT = "timeout"
    """No schedule found, and none ruled out, within the effort (or the deadline)."""

    @property
    def has_solution(self) -> bool:
        """Whether a schedule with this status carries operations and times."""
        return self in (SolveStatus.OPTIMAL, SolveStatus.FEASIBLE)


@dataclass(frozen=True)
class ScheduledOperation:
    """A present operation: who does it (``option`` of its agent options), and when."""

    id: str
    kind: str
    agents: tuple[str, ...]
    start: float
    end: float
    option: int
    label: str = ""

    @property
    def seconds(self) -> float:
        """How long it lasts as scheduled (its duration rounded up to a tick)."""
        return self.end - self.start


@dataclass(frozen=True)
class ScheduledSpan:
    """A present occupancy span: the resource it holds, and from when to when."""

    id: str
    resource: str
    start: float
    end: float


@dataclass(frozen=True)
class ObjectiveResult:
    """One lexicographic objective: its value and the proven bound on it.

    Values of the makespan and of sums of end times are in seconds; guard weights are
    in the caller's units. ``status`` is ``optimal`` once the value is proven best
    given the objectives before it, ``timeout`` when the time ran out before this
    objective was improved (its value is then that of the schedule found so far, and
    it has no bound). Without any schedule there is no value either.
    """

    name: str
    status: SolveStatus
    value: float | None
    bound: float | None


Conflict = Operation | Precedence | AfterOneOf | Span | Forbidden


@dataclass(frozen=True)
class Schedule:
    """The result of :func:`cpsat.solve`.

    Attributes
    ----------
    status
        The outcome; only ``optimal`` and ``feasible`` schedules have operations.
    makespan
        End of the last operation, in seconds (``None`` without a solution).
    lower_bound
        A proven lower bound on the makespan, in seconds: the best of CP-SAT's bound
        and the load and chain bounds of :mod:`cpsat.bounds`. When objectives rank
        before the makespan, CP-SAT's part holds given their values.
    gap
        ``(makespan - lower_bound) / makespan`` (0 for an empty schedule, ``None``
        without a solution).
    wall_time, deterministic_time
        Seconds on the clock and CP-SAT deterministic time units spent, over all
        stages. Neither is part of a reproducible output.
    agents
        The model's agents, in order: the lanes of a Gantt chart.
    choices
        ``(choice, option)`` for every choice group.
    orders
        ``(name, value)`` for every order literal.
    operations
        The present operations, by start time.
    spans
        The present occupancy spans, by start time.
    objectives
        One result per objective of the model, in lexicographic order.
    conflict
        When infeasible: model items (guarded operations, precedences, after-one-of
        rules, spans, forbidden combinations) that cannot all hold together.
    seed, workers, effort
        The solver settings used.
    """

    status: SolveStatus
    makespan: float | None
    lower_bound: float
    gap: float | None
    wall_time: float
    deterministic_time: float
    agents: tuple[Agent, ...]
    choices: tuple[tuple[str, str], ...]
    orders: tuple[tuple[str, bool], ...]
    operations: tuple[ScheduledOperation, ...]
    spans: tuple[ScheduledSpan, ...]
    objectives: tuple[ObjectiveResult, ...]
    conflict: tuple[Conflict, ...]
    seed: int
    workers: int
    effort: float

    def operation(self, op_id: str) -> ScheduledOperation:
        """The scheduled operation ``op_id`` (KeyError if it is absent or unknown)."""
        for op in self.operations:
            if op.id == op_id:
                return op
        raise KeyError(op_id)

    def choice(self, name: str) -> str:
        """The option taken by choice group ``name`` (KeyError if unknown)."""
        return dict(self.choices)[name]

    def to_dict(self, *, timing: bool = True) -> dict[str, Any]:
        """Plain data for JSON, in a fixed key order.

        Parameters
        ----------
        timing
            Include ``wall_time`` and ``deterministic_time``. Leave them out to get
            output that a reproducible run repeats byte for byte.
        """
        data: dict[str, Any] = {
            "status": str(self.status),
            "makespan": self.makespan,
            "lower_bound": self.lower_bound,
            "gap": self.gap,
        }
        if timing:
            data["wall_time"] = self.wall_time
            data["deterministic_time"] = self.deterministic_time
        data.update(
            {
                "seed": self.seed,
                "workers": self.workers,
                "effort": self.effort,
                "objectives": [
                    {"name": o.name, "status": str(o.status), "value": o.value, "bound": o.bound}
                    for o in self.objectives
                ],
                "agents": [{"name": a.name, "kind": a.kind} for a in self.agents],
                "choices": dict(self.choices),
                "orders": dict(self.orders),
                "operations": [
                    {
                        "id": op.id,
                        "kind": op.kind,
                        "label": op.label,
                        "agents": list(op.agents),
                        "option": op.option,
                        "start": op.start,
                        "end": op.end,
                    }
                    for op in self.operations
                ],
                "spans": [
                    {"id": s.id, "resource": s.resource, "start": s.start, "end": s.end}
                    for s in self.spans
                ],
                "conflict": [str(item) for item in self.conflict],
            }
        )
        return data
