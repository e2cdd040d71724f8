"""Solve a scheduling model with CP-SAT and return a plain :class:`Schedule`.

Reproducibility, the effort and the deadline
--------------------------------------------
A solve's settings are one :class:`cpsat.SolveParams`, whose fields are named here.
Runs are reproducible by default. ``effort`` is in seconds either way. With
``deterministic=True`` (the default) it becomes a budget of CP-SAT *deterministic
time* (``max_deterministic_time``, a count of work rather than of seconds) of
``DETERMINISTIC_UNITS_PER_SECOND * effort`` units, so where a run stops does not
depend on the machine or its load; and ``interleave_search`` is on: CP-SAT runs its
portfolio of strategies in fixed batches, synchronised between batches, so the result
does not depend on thread timing either. The rate is calibrated so that, with one
worker (the default), a run that uses its whole budget takes about ``effort``
seconds on the 2-core development machine (docs/scheduler.md has the calibration).
Interleaving is worth it even on one worker (docs/scheduler.md: ft10).

The same model, seed and number of workers give the same schedule. The number of
workers is part of the search: interleaved, CP-SAT builds its whole portfolio whatever
the count and runs ``workers`` of its tasks per batch, so each count is another
reproducible search. More workers than cores can pay off on a hard model (docs/scheduler.md,
benchmarks/bench_workers.py). The budget is kept to about a batch's work.
One worker is the default, the count the rate above is calibrated for, and
``deterministic=False`` the choice for every core within a wall-clock limit.

A deterministic run has no wall-clock limit at all unless ``deadline`` is given; then
``max_time_in_seconds`` is what is left until it, and a run it stops is not
reproducible. With ``deterministic=False`` the workers run CP-SAT's ordinary parallel
portfolio within ``effort`` wall-clock seconds (and the deadline): often faster on hard
models, not repeatable.

Lexicographic objectives
------------------------
The model's objectives are minimised one after another. After each, its value is
fixed (``objective <= value``) and the schedule found is the hint for the next. The
budget is shared: each stage gets what the stages before it left. If the budget runs
out, the remaining stages are reported with status ``timeout`` and the value of the
schedule in hand.
"""

from __future__ import annotations

import itertools
import logging
import math
import os
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

from ortools.sat.python import cp_model  # noqa: TID251 (the engine's own package)

from cpsat.builder import Builder, Item, OpVar
from cpsat.errors import CpsatError, ParameterError
from cpsat.model import (
    Guard,
    GuardWeights,
    IdleBefore,
    Makespan,
    Objective,
    SchedulingModel,
    SumOfEnds,
)
from cpsat.params import DEFAULT_PARAMS, SolveParams, seconds_left
from cpsat.schedule import (
    ObjectiveResult,
    Schedule,
    ScheduledOperation,
    ScheduledSpan,
    SolveStatus,
)
from cpsat.time import to_seconds, to_ticks

_LOG = logging.getLogger(__name__)

DETERMINISTIC_UNITS_PER_SECOND = 0.3
"""float: Deterministic time units per second of effort, in deterministic runs."""

_BOUND_TOLERANCE = 1e-6
"""float: Slack when rounding CP-SAT's float objective bound up to an integer."""


def solve(
    model: SchedulingModel,
    params: SolveParams = DEFAULT_PARAMS,
    *,
    hint: Schedule | None = None,
    explain: bool = True,
    export: str | os.PathLike[str] | None = None,
    log: bool = False,
) -> Schedule:
    """Schedule ``model``, minimising its objectives lexicographically.

    Parameters
    ----------
    model
        The model to schedule; it is checked first.
    params
        The effort (``effort``: seconds for the whole solve, a deterministic budget
        equivalent to them when ``deterministic``, wall-clock seconds otherwise), the
        workers, the seed, the mode and the deadline (``deadline``: the wall-clock cap,
        building the CP-SAT model included; a run it stops is not reproducible).
    hint
        A schedule of this or an earlier version of the model, used as a warm start;
        names it has that the model lacks are ignored.
    explain
        When the model is infeasible, find model items that cannot hold together
        (:attr:`Schedule.conflict`).
    export
        Write the CP-SAT model, with its first objective, to this path (``.pbtxt`` for
        text), for debugging.
    log
        Send CP-SAT's search log to the ``cpsat.solve`` logger, at level DEBUG.

    Returns
    -------
    Schedule
        The result, whatever the status.

    Raises
    ------
    ModelError
        If the model refers to unknown names or has impossible values. (Bad settings
        raise :class:`ParameterError` when the :class:`SolveParams` is made.)

    Examples
    --------
    >>> from cpsat.model import Agent, AgentOption, Operation, SchedulingModel
    >>> model = SchedulingModel(
    ...     agents=(Agent("ann", "human"),),
    ...     operations=(Operation("a", "snap", (AgentOption("human", 1.5),)),
    ...                 Operation("b", "snap", (AgentOption("human", 2.0),))),
    ... )
    >>> result = solve(model)
    >>> str(result.status), result.makespan
    ('optimal', 3.5)
    """
    model.check()
    clock = time.perf_counter()
    builder = Builder(model)
    if hint is not None and hint.status.has_solution:
        _hint_schedule(builder, hint)
    return _run(model, builder, clock, params, log=log, export=export, explain=explain)


def _run(
    model: SchedulingModel,
    builder: Builder,
    clock: float,
    params: SolveParams,
    *,
    log: bool = False,
    export: str | os.PathLike[str] | None = None,
    explain: bool = False,
) -> Schedule:
    """Solve a built model within the budget and assemble the schedule; ``clock`` is
    when the call began."""
    budget = _Budget(params)
    outcome = _lexicographic(builder, budget, params.workers, params.seed, log, export)
    conflict: tuple[Item, ...] = ()
    if outcome.status is SolveStatus.INFEASIBLE and explain:
        conflict = _explain(model, budget, params.seed, log)
    return _schedule(
        model,
        outcome,
        conflict,
        wall_time=time.perf_counter() - clock,
        deterministic_time=budget.used_deterministic,
        seed=params.seed,
        workers=params.workers,
        effort=params.effort,
    )


def reschedule_window(
    model: SchedulingModel,
    schedule: Schedule,
    start: float,
    end: float,
    params: SolveParams = DEFAULT_PARAMS,
) -> Schedule:
    """``schedule`` with the operations that start in ``[start, end)`` scheduled again,
    for the shortest makespan; a large-neighbourhood step (:mod:`cpsat.lns`).

    The choices stay as they are. Operations that start before ``start`` keep their
    times and ways; those that start at ``end`` or later keep their ways and their
    times relative to one another, and move earlier together by one shift that CP-SAT
    chooses. Those in the window are free: time, order and way (agents). So a window
    can close an idle gap and pull the rest of the schedule in after it. The result is
    never longer (``schedule`` is the hint and stays feasible). Its ``lower_bound``
    is the model's static bound (:mod:`cpsat.bounds`, the known bound included), never
    the window's (optimal within one window is not optimal) nor ``schedule``'s (which
    may come from a narrower model): the status is OPTIMAL only when the makespan meets
    that bound, FEASIBLE otherwise.

    ``schedule`` must be a schedule of ``model``, with a solution; ``params`` are
    those of :func:`solve`, the objective the makespan alone.
    """
    clock = time.perf_counter()
    builder = _neighbourhood(model, schedule)
    cp, grain = builder.cp, builder.grain
    shift = cp.new_int_var(-builder.horizon, 0, "window_shift")
    cp.add_hint(shift, 0)
    for op, done in _scheduled(builder, schedule):
        if start <= done.start < end:
            continue
        _keep_way(builder, op, done)
        at = to_ticks(done.start) // grain
        cp.add(op.start == (at if done.start < start else at + shift))
    return _never_longer(builder, schedule, clock, params)


def retime(
    model: SchedulingModel,
    schedule: Schedule,
    sequences: Mapping[str, Sequence[str]],
    params: SolveParams = DEFAULT_PARAMS,
    *,
    shorter: bool = False,
) -> Schedule:
    """The shortest schedule that does what ``schedule`` does, in the same order for
    each agent, except for the agents of ``sequences``, which take their operations
    in the order given there; a large-neighbourhood step (:mod:`cpsat.lns`).

    The choices and every operation's way (agents) stay as they are; the times are
    all free. With each agent's order fixed what is left is mostly a network of
    precedences (the zones and spans shared between agents still to decide), which
    CP-SAT solves to optimality far faster than the whole model (BENCHMARKS.md): so a
    change of order is judged by the best schedule it allows, not by a greedy
    placement. The
    result is never longer than ``schedule`` and its status follows the model's own
    bound, as for :func:`reschedule_window`; it is ``schedule`` itself when the orders
    allow no schedule or nothing shorter is found in the budget.

    ``sequences`` maps an agent to every operation of ``schedule`` that it takes
    part in, each once; ``params`` are those of :func:`solve`. With ``shorter``, only
    schedules shorter than ``schedule`` are sought: CP-SAT then proves quickly that most orders allow none, where finding the
    best one in such an order takes much longer.

    Raises
    ------
    ParameterError
        If a sequence names an unknown agent, or does not list that agent's operations
        of ``schedule`` exactly once each; or if ``schedule`` has no solution.
    """
    clock = time.perf_counter()
    builder = _neighbourhood(model, schedule)
    orders: dict[str, list[str]] = {a.name: [] for a in model.agents}
    for done in sorted(schedule.operations, key=lambda o: (o.start, o.end, o.id)):
        for agent in done.agents:
            orders[agent].append(done.id)
    for agent, sequence in sequences.items():
        if agent not in orders:
            raise ParameterError(f"retime: no agent {agent!r} in the model")
        if sorted(sequence) != sorted(orders[agent]):
            raise ParameterError(
                f"retime: the sequence of {agent!r} must list each of its "
                f"{len(orders[agent])} operations in the schedule once"
            )
        orders[agent] = list(sequence)
    for op, done in _scheduled(builder, schedule):
        _keep_way(builder, op, done)
    for sequence in orders.values():
        for first, then in itertools.pairwise(sequence):
            builder.cp.add(builder.ops[first].end <= builder.ops[then].start)
    if shorter and schedule.makespan is not None:
        builder.cp.add(builder.makespan < -(-to_ticks(schedule.makespan) // builder.grain))
    return _never_longer(builder, schedule, clock, params)


def _neighbourhood(model: SchedulingModel, schedule: Schedule) -> Builder:
    """The CP-SAT model of a large-neighbourhood step around ``schedule``: the makespan
    as the one objective, ``schedule`` as the hint, its choices fixed and every
    operation present that it schedules, and only those."""
    model.check()
    if not schedule.status.has_solution:
        raise ParameterError("a neighbourhood step needs a schedule with a solution")
    builder = Builder(replace(model, objectives=(Makespan(),)))
    _hint_schedule(builder, schedule)
    chosen = dict(schedule.choices)
    for (choice, option), var in builder.picks.items():
        builder.cp.add(var == int(chosen.get(choice) == option))
    scheduled = {op.id for op in schedule.operations}
    for op_id, op in builder.ops.items():
        builder.cp.add(op.present == int(op_id in scheduled))
    return builder


def _scheduled(builder: Builder, schedule: Schedule) -> list[tuple[OpVar, ScheduledOperation]]:
    """The variables of each operation that ``schedule`` schedules, with it."""
    scheduled = {op.id: op for op in schedule.operations}
    return [(op, scheduled[op_id]) for op_id, op in builder.ops.items() if op_id in scheduled]


def _keep_way(builder: Builder, op: OpVar, done: ScheduledOperation) -> None:
    """Fix the way (option and agents) in which ``done`` was carried out."""
    for alt in op.alts:
        builder.cp.add(alt.present == int((done.option, done.agents) == (alt.option, alt.agents)))


def _never_longer(
    builder: Builder, schedule: Schedule, clock: float, params: SolveParams
) -> Schedule:
    """Solve a neighbourhood step's model: its result, or ``schedule`` when that is not
    shorter or has no solution, with the model's static bound and the status it gives."""
    result = _run(builder.model, builder, clock, params)
    if result.makespan is None or (
        schedule.makespan is not None and result.makespan > schedule.makespan
    ):
        # The budget ran out before CP-SAT had the hint back: the schedule as it was.
        result = replace(
            schedule,
            wall_time=result.wall_time,
            deterministic_time=result.deterministic_time,
            seed=params.seed,
            workers=params.workers,
            effort=params.effort,
        )
    bound = to_seconds(builder.static_ticks)
    makespan = result.makespan or 0.0
    return replace(
        result,
        status=SolveStatus.OPTIMAL if bound >= makespan - 1e-9 else SolveStatus.FEASIBLE,
        lower_bound=min(bound, makespan),
        gap=(makespan - min(bound, makespan)) / makespan if makespan else 0.0,
    )


@dataclass(frozen=True)
class _Outcome:
    """What the lexicographic stages found: the status, the best solution, the bounds."""

    status: SolveStatus
    solution: _Solution | None
    stages: tuple[ObjectiveResult, ...]
    lower_bound: int


def _lexicographic(
    builder: Builder,
    budget: _Budget,
    workers: int,
    seed: int,
    log: bool,
    export: str | os.PathLike[str] | None,
) -> _Outcome:
    """Minimise each objective in turn, fixing its value before the next."""
    objectives = builder.model.objectives
    stages: list[ObjectiveResult] = []
    solution: _Solution | None = None
    lower_bound = builder.static_ticks
    for index, objective in enumerate(objectives):
        if solution is not None and budget.exhausted:
            stages.append(_stage(objective, SolveStatus.TIMEOUT, solution, None))
            continue
        expr = builder.objective(objective)
        builder.cp.minimize(expr)
        if index == 0 and export is not None and not builder.cp.export_to_file(os.fspath(export)):
            raise OSError(f"cannot write the CP-SAT model to {os.fspath(export)!r}")
        solver = _solver(budget, workers, seed, log, interleave=True)
        status = _status(_interruptible(solver, builder.cp))
        budget.spend(solver)
        bound = _bound(builder, objective, solver.best_objective_bound)
        if isinstance(objective, Makespan) and bound is not None:
            lower_bound = max(lower_bound, bound)
        if solution is None and not status.has_solution:
            # The first stage decides whether there is a schedule at all.
            stages.append(_stage(objective, status, None, bound))
            stages += [_stage(o, status, None, None) for o in objectives[1:]]
            return _Outcome(status, None, tuple(stages), lower_bound)
        if status is SolveStatus.INFEASIBLE:
            raise CpsatError(f"objective {objective.name!r}: the schedule in hand was lost")
        if status.has_solution:
            solution = _Solution.read(builder, solver)
            value = solution.objective(objective)
            grains = value if isinstance(objective, GuardWeights) else value // builder.grain
            builder.cp.add(expr <= grains)
            builder.cp.clear_hints()
            for var, hinted in zip(builder.variables, solution.values, strict=True):
                builder.cp.add_hint(var, hinted)
            stages.append(_stage(objective, status, solution, bound))
        else:
            stages.append(_stage(objective, SolveStatus.TIMEOUT, solution, None))
    optimal = all(stage.status is SolveStatus.OPTIMAL for stage in stages)
    status = SolveStatus.OPTIMAL if optimal else SolveStatus.FEASIBLE
    return _Outcome(status, solution, tuple(stages), lower_bound)


def _bound(builder: Builder, objective: Objective, bound: float) -> int | None:
    """CP-SAT's bound on an objective in ticks (weights stay as they are); None if none.

    The objective is an integer, so its float bound is rounded up, past float noise.
    """
    if not math.isfinite(bound):
        return None
    grains = math.ceil(bound - _BOUND_TOLERANCE)
    return grains if isinstance(objective, GuardWeights) else grains * builder.grain


class _Budget:
    """What is left for the stages of one solve: deterministic time (or, in the
    nondeterministic mode, wall-clock seconds of effort) and the time to the deadline."""

    def __init__(self, params: SolveParams) -> None:
        self.deterministic = params.deterministic
        self.limit = DETERMINISTIC_UNITS_PER_SECOND * params.effort
        self.deadline = params.deadline
        self.effort_wall = math.inf if params.deterministic else params.effort
        self.used_deterministic = 0.0
        self.used_wall = 0.0

    def spend(self, solver: cp_model.CpSolver) -> None:
        """Account for one finished CP-SAT run."""
        self.used_deterministic += solver.deterministic_time
        self.used_wall += solver.wall_time

    @property
    def wall_left(self) -> float:
        """Wall-clock seconds left: of the effort (nondeterministic runs) and until the
        deadline, whichever is less; inf when neither limits the run."""
        return min(self.effort_wall - self.used_wall, seconds_left(self.deadline))

    @property
    def deterministic_left(self) -> float:
        """Deterministic time units left of the budget."""
        return self.limit - self.used_deterministic

    @property
    def exhausted(self) -> bool:
        """Whether no time is left for another run."""
        left = self.deterministic_left if self.deterministic else self.wall_left
        return left <= 0 or self.wall_left <= 0


def _solver(
    budget: _Budget, workers: int, seed: int, log: bool, *, interleave: bool
) -> cp_model.CpSolver:
    """A CP-SAT solver with the budget, the workers and the seed always set.

    ``interleave`` asks for the deterministic portfolio when runs are deterministic.
    """
    solver = cp_model.CpSolver()
    params = solver.parameters
    params.catch_sigint_signal = False  # Ctrl-C stops the whole command (_interruptible)
    if math.isfinite(budget.wall_left):
        params.max_time_in_seconds = max(budget.wall_left, 0.0)
    params.num_workers = workers
    params.random_seed = seed
    if budget.deterministic:
        params.max_deterministic_time = max(budget.deterministic_left, 0.0)
        params.interleave_search = interleave
    if log:
        # Library code never prints: CP-SAT's log goes to this module's logger.
        params.log_search_progress = True
        params.log_to_stdout = False
        solver.log_callback = _LOG.debug
    return solver


def _interruptible(solver: cp_model.CpSolver, cp: cp_model.CpModel) -> cp_model.CpSolverStatus:
    """``solver.solve(cp)`` in a thread, so that Ctrl-C (KeyboardInterrupt, which Python
    delivers only between bytecodes of the main thread) stops the search at once and
    propagates, instead of waiting for the solve to end. The search has ended when this
    returns or raises (the worker says so through an event, not ``Thread.join``, which
    an interrupt can leave reporting a live thread)."""
    out: list[cp_model.CpSolverStatus] = []
    failed: list[BaseException] = []
    done = threading.Event()

    def work() -> None:
        try:
            out.append(solver.solve(cp))
        except BaseException as exc:  # re-raised in the caller's thread
            failed.append(exc)
        finally:
            done.set()

    threading.Thread(target=work, name="cp-sat", daemon=True).start()
    try:
        while not done.wait(0.05):
            pass
    except KeyboardInterrupt:
        solver.stop_search()
        while not done.wait(0.05):
            pass
        raise
    if failed:
        raise failed[0]
    return out[0]


def _status(status: cp_model.CpSolverStatus) -> SolveStatus:
    """Translate CP-SAT's status (the only place that does)."""
    if status == cp_model.OPTIMAL:
        return SolveStatus.OPTIMAL
    if status == cp_model.FEASIBLE:
        return SolveStatus.FEASIBLE
    if status == cp_model.INFEASIBLE:
        return SolveStatus.INFEASIBLE
    if status == cp_model.UNKNOWN:
        return SolveStatus.TIMEOUT
    # MODEL_INVALID: the builder wrote something CP-SAT rejects, a bug of this package.
    raise CpsatError(f"CP-SAT rejected the model it was given (status {status})")


@dataclass(frozen=True)
class _OpValue:
    """A present operation in a solution, in ticks."""

    id: str
    option: int
    agents: tuple[str, ...]
    start: int
    end: int


@dataclass(frozen=True)
class _Solution:
    """The values of one CP-SAT solution, read out of the solver into plain data."""

    choices: tuple[tuple[str, str], ...]
    orders: tuple[tuple[str, bool], ...]
    ops: tuple[_OpValue, ...]
    spans: tuple[tuple[str, str, int, int], ...]
    values: tuple[int, ...]
    kinds: dict[str, str]  # agent name -> kind

    @classmethod
    def read(cls, builder: Builder, solver: cp_model.CpSolver) -> _Solution:
        """Read the solution that ``solver`` holds for ``builder``'s model, in ticks."""
        grain = builder.grain
        choices = tuple(
            (choice.name, option)
            for choice in builder.model.choices
            for option in choice.options
            if solver.boolean_value(builder.picks[choice.name, option])
        )
        orders = tuple(
            (name, bool(solver.boolean_value(var))) for name, var in builder.orders.items()
        )
        ops = []
        for op_id, op in builder.ops.items():
            for alt in op.alts:
                if solver.boolean_value(alt.present):
                    start = solver.value(op.start) * grain
                    end = start + alt.length * grain
                    ops.append(_OpValue(op_id, alt.option, alt.agents, start, end))
        spans = []
        for span_id, span in builder.spans.items():
            for resource, on in span.on.items():
                if solver.boolean_value(on):
                    start, end = solver.value(span.start), solver.value(span.end)
                    spans.append((span_id, resource, start * grain, end * grain))
        values = tuple(solver.value(var) for var in builder.variables)
        kinds = {a.name: a.kind for a in builder.model.agents}
        return cls(choices, orders, tuple(ops), tuple(spans), values, kinds)

    def holds(self, guard: Guard) -> bool:
        """Whether ``guard`` holds in this solution (every literal has a value)."""
        return guard.holds(dict(self.choices), dict(self.orders))

    @property
    def makespan(self) -> int:
        """The latest end, in ticks (0 with no operation)."""
        return max((op.end for op in self.ops), default=0)

    def objective(self, objective: Objective) -> int:
        """The value of ``objective`` for this solution, in ticks or weight units."""
        if isinstance(objective, Makespan):
            return self.makespan
        if isinstance(objective, SumOfEnds):
            wanted = set(objective.ops)
            return sum(op.end for op in self.ops if not wanted or op.id in wanted)
        if isinstance(objective, GuardWeights):
            return sum(weight for guard, weight in objective.terms if self.holds(guard))
        if isinstance(objective, IdleBefore):
            need = to_ticks(objective.seconds)
            done = 0
            for op in sorted(self.ops, key=lambda o: o.end):
                if need > 0 and objective.agent in op.agents:
                    done += op.end - op.start
                    if done >= need:
                        return op.end - done
            return 0  # nothing to do (a solution always reaches ``need``)
        raise TypeError(f"not an objective: {objective!r}")


def _in_seconds(objective: Objective, value: float) -> float:
    """An objective value or bound in the unit reported: seconds, or weight units."""
    return float(value) if isinstance(objective, GuardWeights) else to_seconds(value)


def _stage(
    objective: Objective,
    status: SolveStatus,
    solution: _Solution | None,
    bound: float | None,
) -> ObjectiveResult:
    """The result of one lexicographic stage (no value without a solution)."""
    value = None if solution is None else _in_seconds(objective, solution.objective(objective))
    proven = None if bound is None else _in_seconds(objective, bound)
    return ObjectiveResult(objective.name, status, value, proven)


def _hint_schedule(builder: Builder, hint: Schedule) -> None:
    """Hint the choices, agents and start times of an earlier schedule.

    An operation done one way only uses its presence literal for that way, so hints
    are gathered per variable first: CP-SAT rejects a variable hinted twice.
    """
    hints: dict[int, tuple[cp_model.IntVar, int]] = {}

    def put(var: cp_model.IntVar, value: int) -> None:
        hints.setdefault(var.index, (var, value))

    chosen = dict(hint.choices)
    for (choice, option), var in builder.picks.items():
        if choice in chosen:
            put(var, int(chosen[choice] == option))
    scheduled = {op.id: op for op in hint.operations}
    for op_id, op in builder.ops.items():
        done = scheduled.get(op_id)
        put(op.present, int(done is not None))
        for alt in op.alts:
            taken = done is not None and (done.option, done.agents) == (alt.option, alt.agents)
            put(alt.present, int(taken))
        if done is not None:
            put(op.start, min(to_ticks(done.start) // builder.grain, builder.horizon))
    for var, value in hints.values():
        builder.cp.add_hint(var, value)


def _explain(model: SchedulingModel, budget: _Budget, seed: int, log: bool) -> tuple[Item, ...]:
    """Model items that cannot all hold: an assumption core, shrunk while time allows.

    Every relaxable item gets an enforcement literal, assumed true. CP-SAT returns a
    sufficient set of them for infeasibility; chunks of that set are then dropped while
    the rest stays infeasible, down to single items if time allows. The presence rules of
    guarded operations are relaxed only when the other items cannot explain the
    infeasibility, since there are many of them and they are rarely the cause.
    """
    for relax_guards in (False, True):
        if budget.exhausted:
            return ()
        builder = Builder(model, explain=True, relax_guards=relax_guards)
        core = _core(builder, budget, seed, log)
        if core:
            return core
    return ()


def _core(builder: Builder, budget: _Budget, seed: int, log: bool) -> tuple[Item, ...]:
    """A small set of the builder's relaxable items that are infeasible together.

    Empty when relaxing all of them leaves the model infeasible, or time runs out.
    """
    items = {var.index: (position, item) for position, (var, item) in enumerate(builder.enforcers)}

    def infeasible(indices: list[int]) -> list[int] | None:
        """The sufficient subset of ``indices`` if they are infeasible together."""
        builder.cp.clear_assumptions()
        builder.cp.add_assumptions([builder.cp.get_bool_var_from_proto_index(i) for i in indices])
        # Interleaved search ignores assumptions (google/or-tools#4875); one plain
        # worker is sequential, hence deterministic, and honours them.
        solver = _solver(budget, 1, seed, log, interleave=False)
        status = _interruptible(solver, builder.cp)
        budget.spend(solver)
        if status != cp_model.INFEASIBLE:
            return None
        return sorted(solver.sufficient_assumptions_for_infeasibility())

    core = infeasible(sorted(items))
    if not core:
        return ()
    # Drop chunks of the core, halving the chunk when none can go: a few solves remove
    # most of a large core, and chunks of one leave a core from which nothing can go.
    size = max(1, len(core) // 2)
    while not budget.exhausted:
        dropped = False
        start = 0
        while start < len(core) and not budget.exhausted:
            chunk = set(core[start : start + size])
            rest = [i for i in core if i not in chunk]
            smaller = infeasible(rest) if rest else None
            if smaller is None:
                start += size
            else:
                core, dropped = smaller, True
        if size == 1 and not dropped:
            break
        if not dropped:
            size = max(1, size // 2)
    return tuple(item for _, item in sorted(items[i] for i in core))


def _schedule(
    model: SchedulingModel,
    outcome: _Outcome,
    conflict: tuple[Item, ...],
    *,
    wall_time: float,
    deterministic_time: float,
    seed: int,
    workers: int,
    effort: float,
) -> Schedule:
    """Assemble the plain schedule, in seconds."""
    solution = outcome.solution
    bound_ticks = outcome.lower_bound
    lower_bound = to_seconds(bound_ticks)
    if solution is None:
        makespan = gap = None
        operations: tuple[ScheduledOperation, ...] = ()
        spans: tuple[ScheduledSpan, ...] = ()
        choices: tuple[tuple[str, str], ...] = ()
        orders: tuple[tuple[str, bool], ...] = ()
    else:
        ticks = solution.makespan
        makespan = to_seconds(ticks)
        gap = (ticks - bound_ticks) / ticks if ticks > 0 else 0.0
        by_id = {op.id: op for op in model.operations}
        operations = tuple(
            ScheduledOperation(
                op.id,
                by_id[op.id].kind,
                op.agents,
                to_seconds(op.start),
                to_seconds(op.end),
                op.option,
                by_id[op.id].label,
            )
            for op in sorted(solution.ops, key=lambda o: (o.start, o.end, o.id))
        )
        spans = tuple(
            ScheduledSpan(span_id, resource, to_seconds(start), to_seconds(end))
            for span_id, resource, start, end in sorted(
                solution.spans, key=lambda s: (s[2], s[3], s[0])
            )
        )
        choices, orders = solution.choices, solution.orders
    return Schedule(
        status=outcome.status,
        makespan=makespan,
        lower_bound=lower_bound,
        gap=gap,
        wall_time=wall_time,
        deterministic_time=deterministic_time,
        agents=model.agents,
        choices=choices,
        orders=orders,
        operations=operations,
        spans=spans,
        objectives=outcome.stages,
        conflict=conflict,
        seed=seed,
        workers=workers,
        effort=float(effort),
    )
