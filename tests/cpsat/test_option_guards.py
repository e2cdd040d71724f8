"""Agent options that follow a choice: a guard and zones of their own.

An operation's duration and zones may depend on a choice's option (which build spot an
element uses): the solver takes an option only when its guard holds, the validator
rejects one taken against its guard or overlapping a zone only the option has, the
greedy scheme decides a choice it is left, and symmetry checks compare each option's
guard and zones. Also: max-lag chains (a move, the hold right after it, the retreat
right after that) in the greedy scheme.
"""

from __future__ import annotations

from dataclasses import replace
from itertools import pairwise

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cpsat import (
    Agent,
    AgentOption,
    Choice,
    Forbidden,
    Guard,
    ModelError,
    Operation,
    Precedence,
    Resource,
    Schedule,
    ScheduledOperation,
    SchedulingModel,
    SolveStatus,
    Span,
    is_symmetry,
    solve,
    validate,
)
from cpsat.greedy import greedy_schedule, improve_priorities
from tests.cpsat.test_properties import ZONES, models

AGENTS = (Agent("r", "robot"), Agent("h", "human"))
LEFT, RIGHT = Guard.pick("spot", "left"), Guard.pick("spot", "right")
SPOT = Choice("spot", ("left", "right"))


def _bring(op_id: str = "bring", spot: str = "spot") -> Operation:
    """A transfer to the build spot of choice ``spot``: 2 s to the left one, 5 s to the
    right one, in that spot's zone."""
    left, right = Guard.pick(spot, "left"), Guard.pick(spot, "right")
    return Operation(
        op_id,
        "transfer",
        (
            AgentOption("robot", 2.0, guard=(left,), zones=("left",)),
            AgentOption("robot", 5.0, guard=(right,), zones=("right",)),
        ),
    )


def spot_model(sweep: float = 0.0) -> SchedulingModel:
    """The transfer, then a snap; with ``sweep``, the human also sweeps the left spot
    for that long, which keeps the robot out of it meanwhile."""
    ops = [_bring(), Operation("snap", "snap", (AgentOption("human", 1.0),))]
    if sweep:
        ops.append(Operation("sweep", "tidy", (AgentOption("human", sweep),), zones=("left",)))
    return SchedulingModel(
        agents=AGENTS,
        operations=tuple(ops),
        choices=(SPOT,),
        precedences=(Precedence("bring", "snap"),),
        zones=("left", "right"),
    )


def _by_hand(model: SchedulingModel, choices: dict[str, str], ops: list[tuple]) -> Schedule:
    """A schedule written out: ``ops`` are (id, agents, start, end, option)."""
    schedule = solve(model)
    done = tuple(
        ScheduledOperation(op_id, model.operation(op_id).kind, agents, start, end, option)
        for op_id, agents, start, end, option in ops
    )
    return replace(
        schedule,
        choices=tuple(sorted(choices.items())),
        operations=done,
        makespan=max(op.end for op in done),
    )


def test_the_solver_takes_the_faster_option_when_it_is_free(solve_valid) -> None:
    s = solve_valid(spot_model())
    assert s.status is SolveStatus.OPTIMAL and s.makespan == 3.0
    assert s.choice("spot") == "left" and s.operation("bring").option == 0
    # The human sweeps the left spot for 10 s: the robot goes right, where it may work.
    busy = solve_valid(spot_model(sweep=10.0))
    assert busy.status is SolveStatus.OPTIMAL and busy.makespan == 11.0
    assert busy.choice("spot") == "right" and busy.operation("bring").option == 1


def test_the_validator_rejects_an_option_against_its_guard() -> None:
    model = spot_model()
    s = solve(model)
    assert validate(model, s) == []
    wrong = replace(s, choices=(("spot", "right"),))  # the 2 s option is the left one's
    assert any("takes option 0 but its guard spot=left" in v for v in validate(model, wrong))


def test_the_validator_rejects_an_overlap_in_an_option_zone() -> None:
    model = spot_model(sweep=10.0)
    # The robot's transfer to the left spot overlaps the human's sweep there; the left
    # zone is the option's, not the operation's.
    overlap = _by_hand(
        model,
        {"spot": "left"},
        [
            ("bring", ("r",), 0.0, 2.0, 0),
            ("sweep", ("h",), 0.0, 10.0, 0),
            ("snap", ("h",), 10.0, 11.0, 0),
        ],
    )
    violations = validate(model, overlap)
    assert len(violations) == 1 and "zone 'left': 'bring' (robot) overlaps" in violations[0]
    # The right spot's option is not in the left zone: the same times are valid there,
    # with its own duration.
    right = _by_hand(
        model,
        {"spot": "right"},
        [
            ("bring", ("r",), 0.0, 5.0, 1),
            ("sweep", ("h",), 0.0, 10.0, 0),
            ("snap", ("h",), 10.0, 11.0, 0),
        ],
    )
    assert validate(model, right) == []


def test_the_checker_reads_option_guards_and_zones() -> None:
    def with_option(option: AgentOption) -> SchedulingModel:
        return replace(
            spot_model(), operations=(Operation("x", "snap", (option,)),), precedences=()
        )

    with pytest.raises(ModelError, match="option 0: unknown zone 'moon'"):
        with_option(AgentOption("human", 1.0, zones=("moon",))).check()
    with pytest.raises(ModelError, match="option 0: guard where=left: unknown choice"):
        with_option(AgentOption("human", 1.0, guard=(Guard.pick("where", "left"),))).check()
    with pytest.raises(ModelError, match="has no option 'up'"):
        with_option(AgentOption("human", 1.0, guard=(Guard.pick("spot", "up"),))).check()
    with pytest.raises(ModelError, match="unknown order literal"):
        with_option(AgentOption("human", 1.0, guard=(Guard.order("a<b"),))).check()
    assert AgentOption("human", 1.0) == AgentOption(("human",), 1.0, (), ())


def test_an_operation_with_no_option_left_is_infeasible() -> None:
    """Two transfers whose only options need the spot on either side: no schedule, and
    the conflict names one of them."""
    only = [
        Operation("a", "transfer", (AgentOption("robot", 1.0, guard=(LEFT,)),)),
        Operation("b", "transfer", (AgentOption("robot", 1.0, guard=(RIGHT,)),)),
    ]
    model = replace(spot_model(), operations=tuple(only), precedences=())
    s = solve(model)
    assert s.status is SolveStatus.INFEASIBLE
    assert any(isinstance(item, Operation) for item in s.conflict)
    assert greedy_schedule(model, {"spot": "left"}, {}, priority=lambda op: (op,)) is None
    assert greedy_schedule(model, {}, {}, priority=lambda op: (op,)) is None
    forbidden = replace(spot_model(), forbidden=(Forbidden((LEFT,)), Forbidden((RIGHT,))))
    assert solve(forbidden).status is SolveStatus.INFEASIBLE


def test_the_greedy_honours_or_decides_the_choice() -> None:
    model = spot_model()
    given_right = greedy_schedule(model, {"spot": "right"}, {}, priority=lambda op: (op,))
    assert given_right is not None and validate(model, given_right) == []
    assert given_right.operation("bring").option == 1 and given_right.makespan == 6.0
    decided = greedy_schedule(model, {}, {}, priority=lambda op: (op,))
    assert decided is not None and validate(model, decided) == []
    assert decided.choice("spot") == "left" and decided.makespan == 3.0
    # The sweep goes first and keeps the robot out of the left spot until 10 s: the
    # transfer ends first on the right.
    busy = spot_model(sweep=10.0)
    rank = {"sweep": 0, "bring": 1, "snap": 2}
    s = greedy_schedule(busy, {}, {}, rank.__getitem__)
    assert s is not None and validate(busy, s) == []
    assert s.choice("spot") == "right" and s.makespan == 11.0


def test_the_greedy_decides_a_choice_whose_spot_is_taken() -> None:
    """Two elements, each built at the spot of its own choice: the left spot, which is
    faster, has room for one at a time, from the transfer until the element moves. Both
    transfers go first: the second finds the left spot held by the first."""
    ops, precs, spans = [], [], []
    for e in ("x", "y"):
        ops += [_bring(f"bring_{e}", f"spot_{e}")]
        ops += [Operation(f"move_{e}", "move", (AgentOption("robot", 1.0),))]
        precs.append(Precedence(f"bring_{e}", f"move_{e}", lag=3.0))
        for side in ("left", "right"):
            guard = (Guard.pick(f"spot_{e}", side),)
            spans.append(Span(f"{e}@{side}", (f"bring_{e}",), (f"move_{e}",), (side,), guard))
    model = SchedulingModel(
        agents=AGENTS,
        operations=tuple(ops),
        choices=(Choice("spot_x", SPOT.options), Choice("spot_y", SPOT.options)),
        precedences=tuple(precs),
        zones=("left", "right"),
        resources=(Resource("left"), Resource("right")),
        spans=tuple(spans),
    )
    s = greedy_schedule(model, {}, {}, priority=lambda op: (op.startswith("move"), op))
    assert s is not None and validate(model, s) == []
    assert dict(s.choices) == {"spot_x": "left", "spot_y": "right"}
    optimum = solve(model)
    assert validate(model, optimum) == [] and optimum.makespan <= s.makespan


def test_the_greedy_checks_a_span_that_started_before_its_choice() -> None:
    """The left spot's span starts with a preparation placed before the choice is made;
    by then the spot was taken by another span, so the choice goes right."""
    ops = (
        Operation("a", "move", (AgentOption("robot", 1.0),)),
        Operation("b", "move", (AgentOption("robot", 1.0),)),
        Operation("prep", "tidy", (AgentOption("human", 1.0),)),
        _bring(),
    )
    model = SchedulingModel(
        agents=AGENTS,
        operations=ops,
        choices=(SPOT,),
        precedences=(Precedence("a", "b"), Precedence("prep", "bring")),
        zones=("left", "right"),
        resources=(Resource("pool"),),
        spans=(
            Span("ab", ("a",), ("b",), ("pool",)),
            Span("prep@left", ("prep",), ("bring",), ("pool",), (LEFT,)),
        ),
    )
    rank = {"a": 0, "prep": 1, "b": 2, "bring": 3}
    s = greedy_schedule(model, {}, {}, rank.__getitem__)
    assert s is not None and validate(model, s) == []
    assert s.choice("spot") == "right"


def chain_model() -> SchedulingModel:
    """The robot moves an element, holds it with the human right after, and retreats
    right after that; meanwhile it could fetch, and the human snaps first."""
    return SchedulingModel(
        agents=AGENTS,
        operations=(
            Operation("snap", "snap", (AgentOption("human", 3.0),)),
            Operation("move", "move", (AgentOption("robot", 2.0),), ("object",)),
            Operation("hold", "hold", (AgentOption(("robot", "human"), 1.5),), ("object",)),
            Operation("retreat", "move", (AgentOption("robot", 1.0),), ("exit",)),
            Operation("fetch", "transfer", (AgentOption("robot", 4.0),)),
            Operation("inspect", "check", (AgentOption("human", 2.0),), ("exit",)),
        ),
        precedences=(
            Precedence("move", "hold", max_lag=0.0),
            Precedence("hold", "retreat", max_lag=0.0),
        ),
        zones=("object", "exit"),
    )


@pytest.mark.parametrize(
    "order",
    [
        ("move", "fetch", "snap", "inspect", "hold", "retreat"),
        ("snap", "inspect", "move", "fetch", "hold", "retreat"),
        ("inspect", "fetch", "snap", "move", "retreat", "hold"),
    ],
)
def test_the_greedy_places_a_max_lag_chain(order: tuple[str, ...]) -> None:
    """Placed in one piece: the hold right after the move, the retreat right after the
    hold, however the fetch, the snap and the inspection compete for the agents."""
    model = chain_model()
    rank = {op: k for k, op in enumerate(order)}
    s = greedy_schedule(model, {}, {}, rank.__getitem__)
    assert s is not None and validate(model, s) == []
    assert s.operation("hold").start == s.operation("move").end
    assert s.operation("retreat").start == s.operation("hold").end
    better = improve_priorities(model, {}, {}, s, tries=30, seed=1)
    assert validate(model, better) == [] and better.makespan <= s.makespan
    assert solve(model).makespan <= better.makespan


def test_a_chain_delayed_by_its_last_member() -> None:
    """The inspection, 1.5 s after the snap, takes the exit zone from 4.5 s: the
    retreat cannot follow a hold at 3 s, and the hold cannot overlap the inspection,
    so the whole chain waits for it."""
    base = chain_model()
    model = replace(base, precedences=(*base.precedences, Precedence("snap", "inspect", lag=1.5)))
    rank = {op: k for k, op in enumerate(("snap", "inspect", "move", "hold", "retreat", "fetch"))}
    s = greedy_schedule(model, {}, {}, rank.__getitem__)
    assert s is not None and validate(model, s) == []
    assert s.operation("hold").start == s.operation("move").end
    assert s.operation("retreat").start == s.operation("hold").end
    assert s.operation("move").start == 4.5


@pytest.mark.parametrize("window", [0.0, 5.0])
def test_a_follower_that_waits_keeps_its_window(window: float) -> None:
    """The move goes first, but its hold also waits for the snap, placed after it: the
    hold comes once the snap is done, within the move's window, or there is none."""
    model = SchedulingModel(
        agents=AGENTS,
        operations=(
            Operation("move", "move", (AgentOption("robot", 2.0),)),
            Operation("snap", "snap", (AgentOption("human", 3.0),)),
            Operation("hold", "hold", (AgentOption(("robot", "human"), 1.0),)),
        ),
        precedences=(Precedence("move", "hold", max_lag=window), Precedence("snap", "hold")),
    )
    rank = {"move": 0, "snap": 1, "hold": 2}
    s = greedy_schedule(model, {}, {}, rank.__getitem__)
    if window == 0.0:
        assert s is None  # the move would have to wait for the snap
        assert solve(model).makespan == 4.0
    else:
        assert s is not None and validate(model, s) == []
        assert s.operation("hold").start == 3.0


def test_a_chain_that_never_fits_is_stuck() -> None:
    """The retreat must start right after the hold and also 1 s after a check that
    follows the hold: never, so None, not a loop."""
    model = replace(
        chain_model(),
        operations=(
            *chain_model().operations,
            Operation("check", "check", (AgentOption("human", 1.0),)),
        ),
        precedences=(
            *chain_model().precedences,
            Precedence("hold", "check", max_lag=0.0),
            Precedence("check", "retreat", lag=1.0),
        ),
    )
    assert greedy_schedule(model, {}, {}, priority=lambda op: (op,)) is None
    assert solve(model).status is SolveStatus.INFEASIBLE


def _swap_model(x: tuple[float, float], y: tuple[float, float]) -> SchedulingModel:
    """Two transfers, each to the spot of its own choice; ``x`` and ``y`` are the
    seconds each takes to the left spot and to the right one (listed fastest first)."""
    ops = []
    for op_id, (left, right) in (("x", x), ("y", y)):
        options = [
            AgentOption("robot", left, guard=(Guard.pick(f"spot_{op_id}", "left"),)),
            AgentOption("robot", right, guard=(Guard.pick(f"spot_{op_id}", "right"),)),
        ]
        ops.append(Operation(op_id, "transfer", tuple(sorted(options, key=lambda o: o.seconds))))
    return SchedulingModel(
        agents=AGENTS,
        operations=tuple(ops),
        choices=(Choice("spot_x", SPOT.options), Choice("spot_y", SPOT.options)),
    )


def test_a_symmetry_must_keep_option_guards_and_zones() -> None:
    names = {"x": "y", "y": "x", "spot_x": "spot_y", "spot_y": "spot_x"}
    swap = names.get
    assert is_symmetry(_swap_model((2.0, 5.0), (2.0, 5.0)), swap)
    # The same durations in the same order, but y is the faster to the right spot.
    assert not is_symmetry(_swap_model((2.0, 5.0), (5.0, 2.0)), swap)
    # Swapping the operations without their choices breaks the option guards.
    assert not is_symmetry(_swap_model((2.0, 5.0), (2.0, 5.0)), {"x": "y", "y": "x"}.get)
    # Option zones are renamed and compared too.
    model = _swap_model((2.0, 5.0), (2.0, 5.0))
    zoned = replace(
        model,
        zones=("zx", "zy"),
        operations=tuple(
            replace(op, options=(replace(op.options[0], zones=(f"z{op.id}",)), op.options[1]))
            for op in model.operations
        ),
    )
    assert is_symmetry(zoned, lambda t: {**names, "zx": "zy", "zy": "zx"}.get(t, t))
    assert not is_symmetry(zoned, swap)


def _without_orders(model: SchedulingModel) -> SchedulingModel:
    """``model`` without order literals (and its forbidden combinations): the greedy
    scheme takes order values as given, and one it is given wrong makes its schedule
    invalid (that is the caller's to avoid), so the property below has none."""

    def keep(guards: tuple[Guard, ...]) -> tuple[Guard, ...]:
        return tuple(g for g in guards if g.option is not None)

    return replace(
        model,
        orders=(),
        forbidden=(),
        operations=tuple(replace(op, guard=keep(op.guard)) for op in model.operations),
        precedences=tuple(replace(p, guard=keep(p.guard)) for p in model.precedences),
        after_one_of=tuple(replace(r, guard=keep(r.guard)) for r in model.after_one_of),
        spans=tuple(replace(s, guard=keep(s.guard)) for s in model.spans),
    )


@st.composite
def guarded_models(draw: st.DrawFn) -> SchedulingModel:
    """A generated model (test_properties, without order literals) whose options may
    follow a choice ``spot`` that guards only options, a span and perhaps a forbidden
    option, or one of the model's own choices; each option may have zones of its own;
    its first few operations may form a max-lag chain."""
    model = _without_orders(draw(models()))
    spot = Choice("spot", ("p", "q", "s"))
    pool = [Guard.pick(spot.name, o) for o in spot.options]
    pool += [Guard.pick(c.name, o) for c in model.choices for o in c.options]
    guard = st.sampled_from(pool).flatmap(lambda g: st.sampled_from([g, g, ~g]))
    zones = st.lists(st.sampled_from(ZONES), max_size=2, unique=True).map(tuple)
    ops = []
    for op in model.operations:
        options = tuple(
            replace(
                o,
                guard=tuple(draw(st.lists(guard, max_size=1))),
                zones=draw(zones) if draw(st.booleans()) else (),
            )
            for o in op.options
        )
        if draw(st.booleans()):
            # A copy of an option for another spot, slower or faster.
            extra = replace(options[0], seconds=draw(st.integers(0, 4)), guard=(draw(guard),))
            options += (extra,)
        ops.append(replace(op, options=options))
    spans = model.spans
    if draw(st.booleans()):
        held = draw(st.sampled_from(model.operations)).id
        spans += (Span("at_p", (held,), (held,), ("q0",), (pool[0],)),)
    forbidden = (Forbidden((pool[1],)),) if draw(st.booleans()) else ()
    # A chain of operations each right after the one before (a move, a hold, a retreat).
    chain = [op.id for op in model.operations][: draw(st.integers(0, 3))]
    precedences = model.precedences + tuple(
        Precedence(a, b, max_lag=0.0) for a, b in pairwise(chain)
    )
    return replace(
        model,
        operations=tuple(ops),
        choices=(*model.choices, spot),
        precedences=precedences,
        spans=spans,
        forbidden=forbidden,
    )


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(guarded_models())
def test_guarded_options_give_valid_schedules(model: SchedulingModel) -> None:
    """Every schedule the solver returns, and every greedy one (its choices given but
    ``spot``, which it decides), passes the validator; the solver's optimum is never
    longer than the greedy schedule, and a model with a greedy schedule is feasible."""
    model.check()
    schedule = solve(model)
    assert schedule.status in (SolveStatus.OPTIMAL, SolveStatus.INFEASIBLE)
    if schedule.status.has_solution:
        assert validate(model, schedule) == []
    choices = {c.name: c.options[0] for c in model.choices if c.name != "spot"}
    present = [op for op in model.operations if all(g.holds(choices, {}) for g in op.guard)]
    if not any(g.name == "spot" for op in present for o in op.options for g in o.guard):
        choices["spot"] = "p"  # the scheme decides only choices that guard options
    orders: dict[str, bool] = {}
    greedy = greedy_schedule(model, choices, orders, priority=lambda op: (op,))
    if greedy is None:
        return
    assert validate(model, greedy) == []
    assert greedy.choice("spot") in ("p", "q", "s")
    assert schedule.status is SolveStatus.OPTIMAL
    assert schedule.makespan <= greedy.makespan + 1e-9
    better = improve_priorities(model, choices, orders, greedy, tries=5, seed=0)
    assert validate(model, better) == [] and better.makespan <= greedy.makespan
