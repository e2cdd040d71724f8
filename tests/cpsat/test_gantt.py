"""Gantt charts: PNG and SVG files, a lane per agent, idle time shown, reproducible."""

from __future__ import annotations

from pathlib import Path

import pytest

from cpsat import (
    Agent,
    AgentOption,
    Operation,
    Precedence,
    Resource,
    Schedule,
    SchedulingModel,
    SolveParams,
    Span,
    plot_gantt,
    save_gantt,
    solve,
)

MODEL = SchedulingModel(
    agents=(Agent("ann", "human"), Agent("ur5", "robot"), Agent("bob", "human")),
    operations=(
        Operation("t", "transfer", (AgentOption("robot", 2),), label="bring panel"),
        Operation("s", "snap", (AgentOption("ann", 3),), label="snap bracket"),
        Operation("h", "hold", (AgentOption(("robot", "ann"), 1.5),), label="hold"),
    ),
    precedences=(Precedence("t", "s"), Precedence("s", "h")),
    resources=(Resource("spot"),),
    spans=(Span("at spot", ("t",), ("h",), ("spot",)),),
)


@pytest.fixture(scope="module")
def schedule() -> Schedule:
    return solve(MODEL)


def test_png_and_svg_are_written(schedule: Schedule, tmp_path: Path) -> None:
    written = save_gantt(schedule, tmp_path / "plan.png")
    assert written == (tmp_path / "plan.png", tmp_path / "plan.svg")
    assert written[0].read_bytes().startswith(b"\x89PNG")
    assert b"<svg" in written[1].read_bytes()


def test_lanes_are_the_agents_in_model_order_then_resources(schedule: Schedule) -> None:
    (axes,) = plot_gantt(schedule).axes
    lanes = [t.get_text().split("\n")[0] for t in axes.get_yticklabels()]
    assert lanes == ["ann (human)", "ur5 (robot)", "bob (human)", "resource spot"]


def test_idle_time_is_written_on_each_lane(schedule: Schedule) -> None:
    (axes,) = plot_gantt(schedule).axes
    idle = [t.get_text().split("\n")[1] for t in axes.get_yticklabels()[:3]]
    # 6.5 s in all: ann works 3 + 1.5, the robot 2 + 1.5, bob nothing.
    assert idle == ["idle 2.00 s", "idle 3.00 s", "idle 6.50 s"]


def test_operations_are_labelled_and_joint_ones_drawn_in_both_lanes(schedule: Schedule) -> None:
    figure = plot_gantt(schedule)
    (axes,) = figure.axes
    texts = [t.get_text() for t in axes.texts]
    assert texts.count("hold") == 2
    assert {"bring panel", "snap bracket", "at spot"} <= set(texts)
    (legend,) = figure.legends
    assert [t.get_text() for t in legend.get_texts()] == [
        "hold",
        "snap",
        "transfer",
        "idle",
        "joint",
    ]


def test_a_long_schedule_wraps_into_rows_and_labels_never_overlap() -> None:
    """Forty 1 s operations in a row: several rows, each label narrower than its bar."""
    ops = tuple(
        Operation(f"op{i}", "snap", (AgentOption("human", 1.0),), label=f"snap bracket {i}")
        for i in range(40)
    )
    model = SchedulingModel(
        (Agent("ann", "human"),),
        ops,
        precedences=tuple(Precedence(f"op{i}", f"op{i + 1}") for i in range(39)),
    )
    s = solve(model, SolveParams(effort=5))
    figure = plot_gantt(s)
    assert len(figure.axes) >= 2
    renderer = figure.canvas.get_renderer()
    for axes in figure.axes:
        boxes = [t.get_window_extent(renderer) for t in axes.texts if t.get_text()]
        boxes.sort(key=lambda b: b.x0)
        assert all(a.x1 <= b.x0 + 1 for a, b in zip(boxes, boxes[1:], strict=False))


def test_the_time_axis_is_in_seconds(schedule: Schedule) -> None:
    (axes,) = plot_gantt(schedule).axes
    assert axes.get_xlabel() == "time [s]"
    assert axes.get_xlim()[1] >= schedule.makespan


def test_the_same_chart_twice_gives_the_same_svg(schedule: Schedule, tmp_path: Path) -> None:
    first = save_gantt(schedule, tmp_path / "a", formats=("svg",))[0].read_bytes()
    second = save_gantt(schedule, tmp_path / "b", formats=("svg",))[0].read_bytes()
    assert first == second


def test_a_schedule_without_solution_cannot_be_drawn() -> None:
    cycle = SchedulingModel(
        MODEL.agents, MODEL.operations, precedences=(Precedence("t", "s"), Precedence("s", "t"))
    )
    with pytest.raises(ValueError, match="infeasible"):
        plot_gantt(solve(cycle))
