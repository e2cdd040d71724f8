"""Gantt charts of a schedule, as PNG and SVG.

One lane per agent, in model order, then one per resource held by occupancy spans.
Each operation is a bar coloured by its kind and labelled with its label (or id); a
joint operation appears in the lane of every agent it takes, with a heavy outline.
Each lane is shaded grey from 0 to the makespan beneath the bars, so idle time shows
as grey, and its total idle time is written under the agent's name. Time is in
seconds.

Matplotlib is imported when a chart is drawn, not when ``cpsat`` is imported, and
drawing uses the Agg canvas without pyplot, so no global figure state is touched.
Output is reproducible: the SVG carries no date and fixed element ids.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

from cpsat.schedule import Schedule

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

FORMATS = ("png", "svg")
"""tuple of str: The formats that :func:`save_gantt` writes by default."""

_IDLE_COLOUR = "#e6e6e6"
_BAR_HEIGHT = 0.7
_FONT_POINTS = 6.0
_CHAR_INCHES = 0.6 * _FONT_POINTS / 72  # a typical glyph is about 0.6 em wide
_MIN_WIDTH = 11.0
_MAX_WIDTH = 14.0  # inches of time axis per row


def _colours(kinds: list[str]) -> dict[str, tuple[float, ...]]:
    """One colour per operation kind, assigned in sorted order so charts agree."""
    from matplotlib import colormaps

    palette = colormaps["tab10" if len(kinds) <= 10 else "tab20"]
    return {kind: palette(i % palette.N) for i, kind in enumerate(sorted(kinds))}


def plot_gantt(schedule: Schedule, *, title: str | None = None) -> Figure:
    """Draw ``schedule`` as a Gantt chart.

    Parameters
    ----------
    schedule
        A schedule with a solution (status ``optimal`` or ``feasible``).
    title
        The chart's title; by default the makespan, the status and the bound.

    Returns
    -------
    matplotlib.figure.Figure
        A figure on an Agg canvas.

    Raises
    ------
    ValueError
        If the schedule has no solution to draw.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    if not schedule.status.has_solution or schedule.makespan is None:
        raise ValueError(f"a schedule with status {schedule.status} has nothing to draw")
    makespan = schedule.makespan
    resources = list(dict.fromkeys(span.resource for span in schedule.spans))
    lanes = [a.name for a in schedule.agents] + resources
    row = {name: i for i, name in enumerate(lanes)}
    colours = _colours(list({op.kind for op in schedule.operations}))

    durations = sorted(op.seconds for op in schedule.operations if op.seconds > 0)
    typical = durations[len(durations) // 2] if durations else makespan
    # Enough inches of time axis that a typical operation gets half an inch for its
    # label; a long schedule is cut into rows of at most _MAX_WIDTH inches, stacked.
    needed = 0.5 * makespan / max(typical, 1e-3)
    rows = max(1, math.ceil(needed / _MAX_WIDTH))
    axis_inches = min(_MAX_WIDTH, max(_MIN_WIDTH - 4.0, needed / rows))
    lane_inches = 0.55 * max(len(lanes), 1)
    figure = Figure(
        figsize=(axis_inches + 4.0, 0.8 + rows * (lane_inches + 0.6)), layout="constrained"
    )
    FigureCanvasAgg(figure)
    width = max(makespan, 1e-3)
    segment = width * 1.01 / rows
    per_inch = segment / axis_inches  # seconds of schedule per inch of time axis
    all_axes = figure.subplots(rows, 1, squeeze=False)[:, 0]

    labels = _lane_labels(schedule, lanes, makespan)
    for index, axes in enumerate(all_axes):
        window = (index * segment, (index + 1) * segment)
        _draw_row(axes, schedule, row, labels, window, per_inch, colours)
    all_axes[-1].set_xlabel("time [s]")
    handles = [Patch(facecolor=colours[k], label=k) for k in sorted(colours)]
    handles.append(Patch(facecolor=_IDLE_COLOUR, label="idle"))
    if any(len(op.agents) > 1 for op in schedule.operations):
        handles.append(Patch(facecolor="white", edgecolor="black", linewidth=2, label="joint"))
    figure.legend(handles=handles, loc="outside right upper", fontsize="small")
    if title is None:
        title = (
            f"makespan {makespan:g} s ({schedule.status}, lower bound {schedule.lower_bound:g} s)"
        )
    figure.suptitle(title)
    return figure


def _lane_labels(schedule: Schedule, lanes: list[str], makespan: float) -> list[str]:
    """Each lane's label: an agent with its kind and idle time, or a resource."""
    busy = dict.fromkeys(lanes, 0.0)
    for op in schedule.operations:
        for agent in op.agents:
            busy[agent] += op.seconds
    for span in schedule.spans:
        busy[span.resource] += span.end - span.start
    kind_of = {a.name: a.kind for a in schedule.agents}
    labels = []
    for name in lanes:
        if name in kind_of:
            idle = max(makespan - busy[name], 0.0)
            labels.append(f"{name} ({kind_of[name]})\nidle {idle:.2f} s")
        else:
            labels.append(f"resource {name}")
    return labels


def _draw_row(axes, schedule: Schedule, row, labels, window, per_inch, colours) -> None:
    """One row of the chart: the idle lanes, then what shows in ``window`` (seconds)."""
    from matplotlib.patches import Rectangle

    low, high = window
    width = max(schedule.makespan or 0.0, 1e-3)
    for name in row:
        axes.add_patch(
            Rectangle(
                (0, row[name] - _BAR_HEIGHT / 2),
                width,
                _BAR_HEIGHT,
                facecolor=_IDLE_COLOUR,
                edgecolor="none",
            )
        )
    # Only what shows in this row: a long schedule has thousands of bars.
    for op in schedule.operations:
        if op.end < low or op.start > high:
            continue
        text = _fit(op.label or op.id, op.seconds / per_inch)
        for agent in op.agents:
            joint = len(op.agents) > 1
            _bar(axes, row[agent], op.start, op.end, text, colours[op.kind], joint)
    for span in schedule.spans:
        if span.end < low or span.start > high:
            continue
        text = _fit(span.id, (span.end - span.start) / per_inch)
        _bar(axes, row[span.resource], span.start, span.end, text, "#9e9e9e", False)
    axes.set_yticks(range(len(row)), labels)
    axes.set_ylim(len(row) - 0.5, -0.5)
    axes.set_xlim(low, high)
    axes.grid(axis="x", color="#cccccc", linewidth=0.5)
    axes.set_axisbelow(True)


def _fit(text: str, inches: float) -> str:
    """The label if it fits a bar ``inches`` wide; else its last word (the part that
    tells operations of one kind apart, e.g. the screw), else nothing."""
    for candidate in (text, text.split()[-1] if text.split() else ""):
        if len(candidate) * _CHAR_INCHES <= inches * 0.95:
            return candidate
    return ""


def _bar(
    axes: Axes,
    lane: int,
    start: float,
    end: float,
    text: str,
    colour: object,
    joint: bool,
) -> None:
    """One labelled bar; the label is clipped to the bar so neighbours stay legible."""
    from matplotlib.patches import Rectangle

    bar = Rectangle(
        (start, lane - _BAR_HEIGHT / 2),
        end - start,
        _BAR_HEIGHT,
        facecolor=colour,
        edgecolor="black",
        linewidth=2.0 if joint else 0.5,
    )
    axes.add_patch(bar)
    if text:
        axes.text(
            (start + end) / 2,
            lane,
            text,
            ha="center",
            va="center",
            fontsize=_FONT_POINTS,
            clip_on=True,
        )


def save_gantt(
    schedule: Schedule,
    path: str | os.PathLike[str],
    *,
    formats: tuple[str, ...] = FORMATS,
    title: str | None = None,
) -> tuple[Path, ...]:
    """Write the Gantt chart of ``schedule`` once per format.

    Parameters
    ----------
    schedule
        A schedule with a solution.
    path
        Where to write, without suffix (``out/plan`` gives ``out/plan.png`` and
        ``out/plan.svg``); a ``.png`` or ``.svg`` suffix is replaced.
    formats
        Image formats understood by matplotlib.
    title
        As for :func:`plot_gantt`.

    Returns
    -------
    tuple of Path
        The files written, in the order of ``formats``.
    """
    from matplotlib import rc_context

    stem = Path(path)
    if stem.suffix.lower() in {f".{f}" for f in FORMATS}:
        stem = stem.with_suffix("")
    figure = plot_gantt(schedule, title=title)
    written = []
    # A fixed hash salt gives SVG elements the same ids on every run.
    with rc_context({"svg.hashsalt": "cpsat-gantt"}):
        for fmt in formats:
            target = stem.with_name(f"{stem.name}.{fmt}")
            metadata = {"Date": None} if fmt in {"svg", "pdf"} else None
            figure.savefig(target, format=fmt, dpi=150, metadata=metadata)
            written.append(target)
    return tuple(written)
