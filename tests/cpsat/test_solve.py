"""Solving: each model feature on a small problem whose optimum is worked out by hand.

Every schedule is checked by the independent validator (the ``solve_valid`` fixture).
"""

from __future__ import annotations

import json
import random
from collections.abc import Callable
from dataclasses import replace

import pytest

from cpsat import (
    AfterOneOf,
    Agent,
    AgentOption,
    Choice,
    Forbidden,
    Guard,
    GuardWeights,
    Makespan,
    ModelError,
    Operation,
    OrderLiteral,
    ParameterError,
    Precedence,
    Resource,
    Schedule,
    SchedulingModel,
    SolveParams,
    SolveStatus,
    Span,
    SumOfEnds,
    solve,
)
from cpsat.jobshop import ft06, jobshop

Solve = Callable[..., Schedule]

ANN, BOB, UR5 = Agent("ann", "human"), Agent("bob", "human"), Agent("ur5", "robot")
TEAM = (ANN, BOB, UR5)


def op(op_id: str, who: str | tuple[str, ...], seconds: float, **fields: object) -> Operation:
    """An operation with one agent option; its kind is its first letter."""
    return Operation(op_id, op_id[0], (AgentOption(who, seconds),), **fields)


def random_jobshop(seed: int, size: int = 10) -> SchedulingModel:
    """A square job shop with durations 1..99, too hard to prove in a tiny budget."""
    rng = random.Random(seed)
    return jobshop(
        [[(m, rng.randint(1, 99)) for m in rng.sample(range(size), size)] for _ in range(size)]
    )


# -- agents and options ---------------------------------------------------------------


def test_a_kind_option_spreads_work_over_the_agents_of_that_kind(solve_valid: Solve) -> None:
    model = SchedulingModel((ANN, BOB), tuple(op(f"s{i}", "human", 2) for i in range(4)))
    schedule = solve_valid(model)
    assert schedule.status is SolveStatus.OPTIMAL
    assert schedule.makespan == 4
    assert sorted(a for o in schedule.operations for a in o.agents) == ["ann"] * 2 + ["bob"] * 2


def test_a_named_agent_option_binds_that_agent(solve_valid: Solve) -> None:
    model = SchedulingModel((ANN, BOB), (op("a", "ann", 2), op("b", "ann", 2)))
    schedule = solve_valid(model)
    assert schedule.makespan == 4
    assert {o.agents for o in schedule.operations} == {("ann",)}


def test_a_joint_operation_takes_both_agents_at_once(solve_valid: Solve) -> None:
    model = SchedulingModel(
        (ANN, UR5), (op("joint", ("robot", "human"), 3), op("h", "ann", 2), op("r", "ur5", 2))
    )
    schedule = solve_valid(model)
    assert schedule.makespan == 5  # h and r side by side, the joint one apart
    assert schedule.operation("joint").agents == ("ann", "ur5")


def test_the_duration_is_that_of_the_option_taken(solve_valid: Solve) -> None:
    snap = Operation("snap", "snap", (AgentOption("human", 5), AgentOption("robot", 2)))
    model = SchedulingModel((ANN, UR5), (snap, op("h", "ann", 4)))
    schedule = solve_valid(model)
    assert schedule.makespan == 4
    assert schedule.operation("snap").agents == ("ur5",)
    assert schedule.operation("snap").option == 1


def test_durations_are_rounded_up_to_a_tick(solve_valid: Solve) -> None:
    model = SchedulingModel((ANN,), (op("a", "ann", 1.234), op("b", "ann", 0.001)))
    assert solve_valid(model).makespan == pytest.approx(1.24 + 0.01)


def test_an_empty_model_has_an_empty_optimal_schedule(solve_valid: Solve) -> None:
    schedule = solve_valid(SchedulingModel((ANN,), ()))
    assert (schedule.status, schedule.makespan, schedule.gap) == (SolveStatus.OPTIMAL, 0, 0)


# -- zones ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("robot_zones", "human_zones", "makespan"),
    [
        (("spot",), ("spot",), 5),  # robot and human share a zone: one after the other
        (("spot",), ("object",), 3),  # different zones: side by side
        (("spot", "object"), ("object",), 5),  # an operation touching two zones
        ((), ("spot",), 3),
    ],
)
@pytest.mark.parametrize("team", [TEAM, (ANN, UR5)], ids=["two humans", "one of each"])
def test_a_robot_and_a_human_operation_in_one_zone_never_overlap(
    solve_valid: Solve,
    team: tuple[Agent, ...],
    robot_zones: tuple[str, ...],
    human_zones: tuple[str, ...],
    makespan: int,
) -> None:
    # With one agent of each kind the zone is one no-overlap; otherwise pairs of kinds.
    model = SchedulingModel(
        team,
        (op("r", "ur5", 3, zones=robot_zones), op("h", "ann", 2, zones=human_zones)),
        zones=("spot", "object"),
    )
    assert solve_valid(model).makespan == makespan


def test_agents_of_one_kind_may_share_a_zone(solve_valid: Solve) -> None:
    model = SchedulingModel(
        TEAM,
        (op("a", "ann", 2, zones=("spot",)), op("b", "bob", 2, zones=("spot",))),
        zones=("spot",),
    )
    assert solve_valid(model).makespan == 2


def test_a_joint_operation_keeps_other_humans_out_of_its_zone(solve_valid: Solve) -> None:
    model = SchedulingModel(
        TEAM,
        (op("hold", ("ur5", "ann"), 3, zones=("object",)), op("snap", "bob", 2, zones=("object",))),
        zones=("object",),
    )
    assert solve_valid(model).makespan == 5


# -- precedences ----------------------------------------------------------------------


def test_a_precedence_with_a_lag(solve_valid: Solve) -> None:
    model = SchedulingModel(
        (ANN, BOB),
        (op("a", "ann", 1), op("b", "bob", 1)),
        precedences=(Precedence("a", "b", lag=0.5),),
    )
    schedule = solve_valid(model)
    assert schedule.operation("b").start == 1.5
    assert schedule.makespan == 2.5


@pytest.mark.parametrize(("banned", "makespan"), [("y", 2), ("x", 1)])
def test_a_guarded_precedence_binds_only_when_its_guard_holds(
    solve_valid: Solve, banned: str, makespan: int
) -> None:
    model = SchedulingModel(
        (ANN, BOB),
        (op("a", "ann", 1), op("b", "bob", 1)),
        choices=(Choice("c", ("x", "y")),),
        precedences=(Precedence("a", "b", guard=(Guard.pick("c", "x"),)),),
        forbidden=(Forbidden((Guard.pick("c", banned),)),),
    )
    assert solve_valid(model).makespan == makespan


def test_after_one_of_follows_the_candidate_that_ends_first(solve_valid: Solve) -> None:
    model = SchedulingModel(
        TEAM,
        (op("a", "ann", 3), op("b", "bob", 1), op("d", "ur5", 3)),
        after_one_of=(AfterOneOf("d", ("a", "b")),),
    )
    schedule = solve_valid(model)
    assert schedule.operation("d").start == 1
    assert schedule.makespan == 4  # after both would be 6


def test_after_one_of_with_no_present_candidate_is_infeasible(solve_valid: Solve) -> None:
    rule = AfterOneOf("d", ("a",), reason="d needs a neighbour in place")
    model = SchedulingModel(
        TEAM,
        (op("a", "ann", 3, guard=(Guard.pick("c", "x"),)), op("d", "ur5", 1)),
        choices=(Choice("c", ("x", "y")),),
        after_one_of=(rule,),
        forbidden=(Forbidden((Guard.pick("c", "x"),)),),
    )
    schedule = solve_valid(model)
    assert schedule.status is SolveStatus.INFEASIBLE
    assert rule in schedule.conflict


# -- choices --------------------------------------------------------------------------


def test_guarded_operations_follow_the_chosen_option(solve_valid: Solve) -> None:
    at = Guard.pick("where", "spot")
    model = SchedulingModel(
        (ANN,),
        (op("s_spot", "ann", 2, guard=(at,)), op("s_object", "ann", 5, guard=(~at,))),
        choices=(Choice("where", ("spot", "object")),),
    )
    schedule = solve_valid(model)
    assert schedule.choice("where") == "spot"
    assert [o.id for o in schedule.operations] == ["s_spot"]


def test_a_forbidden_option_is_never_taken(solve_valid: Solve) -> None:
    at = Guard.pick("where", "spot")
    model = SchedulingModel(
        (ANN,),
        (op("s_spot", "ann", 2, guard=(at,)), op("s_object", "ann", 5, guard=(~at,))),
        choices=(Choice("where", ("spot", "object")),),
        forbidden=(Forbidden((at,), reason="the spot is broken"),),
    )
    schedule = solve_valid(model)
    assert schedule.choice("where") == "object"
    assert schedule.makespan == 5


# -- spans ----------------------------------------------------------------------------


def build_two_elements(resources: tuple[Resource, ...], spots: tuple[str, ...]) -> SchedulingModel:
    """Two elements, each brought, built and moved out, holding a spot meanwhile."""
    operations, precedences, spans = [], [], []
    for i in (1, 2):
        operations += [op(f"t{i}", "ur5", 1), op(f"b{i}", "human", 2), op(f"m{i}", "ur5", 1)]
        precedences += [Precedence(f"t{i}", f"b{i}"), Precedence(f"b{i}", f"m{i}")]
        spans.append(Span(f"spot{i}", (f"t{i}",), (f"m{i}",), spots))
    return SchedulingModel(
        TEAM,
        tuple(operations),
        precedences=tuple(precedences),
        resources=resources,
        spans=tuple(spans),
    )


@pytest.mark.parametrize(
    ("resources", "spots", "makespan"),
    [
        ((Resource("s1"),), ("s1",), 8),  # one spot: the second element waits for the first
        ((Resource("s1"), Resource("s2")), ("s1", "s2"), 5),  # a spot each
        ((Resource("s1", capacity=2),), ("s1",), 5),
    ],
)
def test_spans_hold_a_resource_from_the_first_start_to_the_last_end(
    solve_valid: Solve, resources: tuple[Resource, ...], spots: tuple[str, ...], makespan: int
) -> None:
    schedule = solve_valid(build_two_elements(resources, spots))
    assert schedule.makespan == makespan
    first = next(s for s in schedule.spans if s.id == "spot1")
    assert (first.start, first.end) == (
        schedule.operation("t1").start,
        schedule.operation("m1").end,
    )


def test_a_span_starts_at_the_earliest_of_its_start_operations(solve_valid: Solve) -> None:
    model = SchedulingModel(
        TEAM,
        (op("t1", "ur5", 1), op("t2", "ur5", 1), op("b", "ann", 2)),
        precedences=(Precedence("t1", "b"), Precedence("t2", "b")),
        resources=(Resource("spot"),),
        spans=(Span("spot", ("t1", "t2"), ("b",), ("spot",)),),
    )
    schedule = solve_valid(model)
    (span,) = schedule.spans
    assert (span.start, span.end) == (0, 4)


def test_a_guarded_span_is_absent_when_its_guard_fails(solve_valid: Solve) -> None:
    model = build_two_elements((Resource("s1"),), ("s1",))
    guard = (Guard.pick("c", "x"),)
    model = SchedulingModel(
        model.agents,
        model.operations,
        choices=(Choice("c", ("x", "y")),),
        precedences=model.precedences,
        resources=model.resources,
        spans=(model.spans[0], Span("spot2", ("t2",), ("m2",), ("s1",), guard=guard)),
        forbidden=(Forbidden(guard),),
    )
    schedule = solve_valid(model)
    assert [s.id for s in schedule.spans] == ["spot1"]
    assert schedule.makespan == 5


# -- order literals -------------------------------------------------------------------


def test_a_forbidden_order_reverses_it(solve_valid: Solve) -> None:
    model = SchedulingModel(
        (UR5,),
        (op("m1", "ur5", 1), op("m2", "ur5", 2)),
        orders=(OrderLiteral("m1<m2", "m1", "m2"),),
        forbidden=(Forbidden((Guard.order("m1<m2"),), reason="m2 cannot slide in"),),
    )
    schedule = solve_valid(model)
    assert dict(schedule.orders) == {"m1<m2": False}
    assert schedule.operation("m2").end <= schedule.operation("m1").start


def test_a_mating_rule_over_two_orders(solve_valid: Solve) -> None:
    """m3 may not come after both m1 and m2, yet m1 and m2 must come first by choice."""
    m1_m3, m2_m3 = Guard.order("m1<m3"), Guard.order("m2<m3")
    model = SchedulingModel(
        (UR5,),
        (op("m1", "ur5", 1), op("m2", "ur5", 1), op("m3", "ur5", 1)),
        orders=(OrderLiteral("m1<m3", "m1", "m3"), OrderLiteral("m2<m3", "m2", "m3")),
        forbidden=(Forbidden((m1_m3, m2_m3), reason="no approach suits both"),),
        precedences=(Precedence("m1", "m2"),),
    )
    schedule = solve_valid(model)
    assert dict(schedule.orders) != {"m1<m3": True, "m2<m3": True}
    assert schedule.makespan == 3


def test_an_order_literal_guards_a_precedence(solve_valid: Solve) -> None:
    """If m1 goes before m2, a check must follow m2; the robot is faster the other way."""
    model = SchedulingModel(
        (ANN, UR5),
        (op("m1", "ur5", 1), op("m2", "ur5", 1), op("check", "ann", 5)),
        orders=(OrderLiteral("m1<m2", "m1", "m2"),),
        precedences=(Precedence("m2", "check", guard=(Guard.order("m1<m2"),)),),
    )
    schedule = solve_valid(model)
    assert dict(schedule.orders) == {"m1<m2": False}
    assert schedule.makespan == 5


# -- objectives -----------------------------------------------------------------------


def test_sum_of_ends_after_the_makespan_starts_slack_work_early(solve_valid: Solve) -> None:
    model = SchedulingModel(
        (ANN, BOB),
        (op("a", "ann", 1), op("b", "ann", 1), op("c", "bob", 3)),
        objectives=(Makespan(), SumOfEnds()),
    )
    schedule = solve_valid(model)
    assert [(o.name, o.value, o.status) for o in schedule.objectives] == [
        ("makespan", 3, SolveStatus.OPTIMAL),
        ("sum_of_ends", 6, SolveStatus.OPTIMAL),
    ]
    assert sorted(o.end for o in schedule.operations) == [1, 2, 3]


def test_guard_weights_break_ties_after_the_makespan(solve_valid: Solve) -> None:
    colour = Choice("colour", ("red", "blue"))
    preference = GuardWeights(((Guard.pick("colour", "red"), 5), (Guard.pick("colour", "blue"), 1)))
    model = SchedulingModel(
        (ANN,), (op("a", "ann", 1),), choices=(colour,), objectives=(Makespan(), preference)
    )
    schedule = solve_valid(model)
    assert schedule.choice("colour") == "blue"
    assert schedule.objectives[1].value == 1


@pytest.mark.parametrize(
    ("objectives", "how", "makespan"),
    [
        ((Makespan(),), "fast", 1),
        ((GuardWeights(((Guard.pick("how", "fast"), 1),)), Makespan()), "slow", 3),
    ],
)
def test_objectives_rank_in_the_order_given(
    solve_valid: Solve, objectives: tuple, how: str, makespan: int
) -> None:
    fast = Guard.pick("how", "fast")
    model = SchedulingModel(
        (ANN,),
        (op("fast", "ann", 1, guard=(fast,)), op("slow", "ann", 3, guard=(~fast,))),
        choices=(Choice("how", ("fast", "slow")),),
        objectives=objectives,
    )
    schedule = solve_valid(model)
    assert (schedule.choice("how"), schedule.makespan) == (how, makespan)
    assert [o.name for o in schedule.objectives] == [o.name for o in objectives]


# -- statuses, bounds and conflicts ---------------------------------------------------


def test_a_precedence_cycle_is_infeasible_and_named(solve_valid: Solve) -> None:
    cycle = (
        Precedence("a", "b"),
        Precedence("b", "c"),
        Precedence("c", "a", reason="c before a closes the loop"),
    )
    model = SchedulingModel(
        (ANN,),
        (op("a", "ann", 1), op("b", "ann", 1), op("c", "ann", 1), op("d", "ann", 1)),
        precedences=(*cycle, Precedence("a", "d")),
    )
    schedule = solve_valid(model)
    assert schedule.status is SolveStatus.INFEASIBLE
    assert schedule.makespan is None and schedule.operations == ()
    assert schedule.conflict == cycle
    assert schedule.to_dict()["conflict"] == [
        "precedence a -> b",
        "precedence b -> c",
        "c before a closes the loop",
    ]
    assert solve(model, explain=False).conflict == ()


def test_no_solution_within_a_tiny_budget_is_a_timeout() -> None:
    schedule = solve(random_jobshop(7), SolveParams(effort=1e-9))
    assert schedule.status is SolveStatus.TIMEOUT
    assert schedule.makespan is None and schedule.gap is None
    assert schedule.lower_bound > 0


def test_a_short_budget_gives_a_feasible_schedule_with_its_gap(solve_valid: Solve) -> None:
    schedule = solve_valid(random_jobshop(7), SolveParams(effort=0.05))
    assert schedule.status is SolveStatus.FEASIBLE
    assert 0 < schedule.lower_bound < schedule.makespan
    assert schedule.gap == pytest.approx(
        (schedule.makespan - schedule.lower_bound) / schedule.makespan
    )


def test_the_lower_bound_includes_the_load_and_chain_bounds() -> None:
    # A budget too small to search: what is left is the bound given to the model.
    model = SchedulingModel(
        (ANN, BOB),
        tuple(op(f"s{i}", "human", 3) for i in range(5)),
        precedences=(Precedence("s0", "s1"),),
    )
    assert solve(model, SolveParams(effort=1e-9)).lower_bound >= 7.5


def test_output_is_json_without_nan() -> None:
    schedule = solve(random_jobshop(7), SolveParams(effort=1e-9))
    json.dumps(schedule.to_dict(), allow_nan=False)


# -- reproducibility and parameters ---------------------------------------------------


@pytest.mark.parametrize("workers", [1, 2])
def test_the_same_solve_twice_gives_the_same_bytes(workers: int) -> None:
    # Stopped by the budget, not by a proof: where it stops must not depend on the clock.
    model = random_jobshop(7)
    first, second = (solve(model, SolveParams(effort=0.05, workers=workers)) for _ in range(2))
    assert first.status is SolveStatus.FEASIBLE
    assert json.dumps(first.to_dict(timing=False)) == json.dumps(second.to_dict(timing=False))


def test_timing_is_left_out_on_request() -> None:
    data = solve(ft06()).to_dict(timing=False)
    assert "wall_time" not in data and "deterministic_time" not in data
    assert {"status", "makespan", "lower_bound", "gap", "operations"} <= data.keys()


def test_the_settings_used_are_reported(solve_valid: Solve) -> None:
    schedule = solve_valid(ft06(), SolveParams(effort=2, workers=2, seed=5))
    assert (schedule.effort, schedule.workers, schedule.seed) == (2, 2, 5)


def test_a_non_deterministic_run_still_solves(solve_valid: Solve) -> None:
    assert solve_valid(ft06(), SolveParams(workers=2, deterministic=False)).makespan == 55


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"effort": 0}, "effort"),
        ({"effort": float("inf")}, "effort"),
        ({"workers": 0}, "workers"),
        ({"workers": 1.5}, "workers"),
        ({"seed": -1}, "seed"),
    ],
)
def test_bad_parameters_are_rejected(options: dict, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        solve(ft06(), SolveParams(**options))


def test_solve_checks_the_model() -> None:
    with pytest.raises(ModelError, match="unknown operation 'z'"):
        solve(SchedulingModel((ANN,), (op("a", "ann", 1),), precedences=(Precedence("a", "z"),)))


def test_a_hint_from_an_earlier_schedule_is_accepted(solve_valid: Solve) -> None:
    first = solve_valid(ft06())
    again = solve_valid(ft06(), hint=first)
    assert again.makespan == first.makespan == 55


def test_a_hint_from_another_model_is_ignored_where_it_does_not_fit(solve_valid: Solve) -> None:
    other = solve_valid(ft06())
    schedule = solve_valid(build_two_elements((Resource("s1"),), ("s1",)), hint=other)
    assert schedule.makespan == 8


def test_the_cp_sat_model_can_be_exported(tmp_path) -> None:
    target = tmp_path / "model.pbtxt"
    solve(build_two_elements((Resource("s1"),), ("s1",)), export=target)
    text = target.read_text()
    assert "start[t1]" in text and "span_start[spot1]" in text
    assert "objective" in text  # the makespan, set before the export


def test_without_a_schedule_every_objective_reports_the_status() -> None:
    model = SchedulingModel(
        (ANN,),
        (op("a", "ann", 1), op("b", "ann", 1)),
        precedences=(Precedence("a", "b"), Precedence("b", "a")),
        objectives=(Makespan(), SumOfEnds()),
    )
    stages = solve(model).objectives
    assert [(o.name, o.status, o.value) for o in stages] == [
        ("makespan", SolveStatus.INFEASIBLE, None),
        ("sum_of_ends", SolveStatus.INFEASIBLE, None),
    ]


def test_the_search_log_goes_to_the_logger_not_stdout(
    caplog: pytest.LogCaptureFixture, capsys: pytest.CaptureFixture[str]
) -> None:
    with caplog.at_level("DEBUG", logger="cpsat.solve"):
        solve(ft06(), log=True)
    assert any("CP-SAT" in r.getMessage() for r in caplog.records)
    assert capsys.readouterr().out == ""


def test_options_of_one_agent_keep_the_optimum_regression(solve_valid: Solve) -> None:
    """Found by the brute-force property test: with the intervals of both options
    sharing the operation's start, CP-SAT 9.15's presolve claimed 4 s optimal."""
    two_ways = (AgentOption("ann", 1), AgentOption("ann", 2))
    model = SchedulingModel(
        (ANN,),
        (
            Operation("o0", "t", two_ways),
            op("o1", "ann", 1),
            Operation("o2", "t", two_ways),
            op("o3", "ann", 1, guard=(Guard.pick("c", "a"),)),
        ),
        choices=(Choice("c", ("a", "b")),),
        precedences=(Precedence("o0", "o1"), Precedence("o0", "o2")),
        resources=(Resource("q"),),
        spans=(Span("s", ("o0",), ("o0", "o1", "o2"), ("q",)),),
    )
    schedule = solve_valid(model)
    assert schedule.makespan == 3
    assert schedule.status is SolveStatus.OPTIMAL


def test_zero_length_operations_keep_a_sound_bound_regression(solve_valid: Solve) -> None:
    """Found by the property tests: with intervals sharing variables, CP-SAT 9.15's
    reduced-cost worker proved a bound of 0.5 s on this model, whose optimum is 0."""
    model = SchedulingModel(
        (ANN, UR5),
        (
            op("o0", "ann", 0),
            Operation(
                "o1", "t", (AgentOption(("ann", "ur5"), 0), AgentOption(("ann", "ur5"), 0.5))
            ),
        ),
        choices=(Choice("c", ("a", "b")),),
        precedences=(Precedence("o0", "o1", guard=(Guard.pick("c", "a"),), lag=0.5),),
        orders=(OrderLiteral("o0<o1", "o0", "o1"), OrderLiteral("o1<o0", "o1", "o0")),
    )
    schedule = solve_valid(model)
    assert (schedule.status, schedule.makespan, schedule.lower_bound) == (SolveStatus.OPTIMAL, 0, 0)


def test_a_false_order_literal_gets_room_beyond_the_durations_regression(
    solve_valid: Solve,
) -> None:
    """Found by the property tests: b is present only if a does not end before b starts,
    and both last 0 s, so b must start a tick before a; a horizon of the durations alone
    (0) made this feasible model infeasible."""
    model = SchedulingModel(
        (ANN,),
        (op("a", "ann", 0), op("b", "ann", 0, guard=(~Guard.order("a<b"),))),
        orders=(OrderLiteral("a<b", "a", "b"),),
    )
    schedule = solve_valid(model)
    assert schedule.status is SolveStatus.OPTIMAL
    assert schedule.makespan == 0.01


def test_a_bound_the_caller_knows_is_used_and_reported() -> None:
    model = SchedulingModel((ANN, BOB), (op("a", "ann", 2), op("b", "bob", 1)))
    # A budget too small to search: the bound comes from the model alone.
    assert solve(model, SolveParams(effort=1e-9)).lower_bound == 2
    assert solve(replace(model, known_lower_bound=2.5), SolveParams(effort=1e-9)).lower_bound == 2.5


def test_guards_that_contradict_the_orders_are_named(solve_valid: Solve) -> None:
    """Each operation is present only if it does not end before the other starts; two
    zero-length operations cannot both start before each other ends."""
    model = SchedulingModel(
        (ANN,),
        (
            op("a", "ann", 0, guard=(~Guard.order("a<b"),)),
            op("b", "ann", 0, guard=(~Guard.order("b<a"),)),
        ),
        orders=(OrderLiteral("a<b", "a", "b"), OrderLiteral("b<a", "b", "a")),
    )
    schedule = solve_valid(model)
    assert schedule.status is SolveStatus.INFEASIBLE
    assert schedule.to_dict()["conflict"] == [
        "operation a (present when not a<b)",
        "operation b (present when not b<a)",
    ]
