"""Symmetry under measured times (tmp.symmetry): exact detection, and ``--symmetric-times``.

A stubbed motion layer gives each leg its own seconds. Symmetry detection compares
durations, so it refuses the swaps of legs whose times differ; rounded up over the
orbits (:func:`tmp.symmetry.orbit_max`), the legs are interchangeable again, and a
schedule of the rounded model is valid for the measured times.
"""

from __future__ import annotations

from dataclasses import replace

from asp.recipes import build_recipe
from cpsat import SolveParams, solve, validate
from tests.shipped import SCENE, load
from tests.tmp.test_robot_times import _stub
from tmp import ids
from tmp.operations import build_operations
from tmp.robot_times import RobotTimes
from tmp.symmetry import orbit_max, symmetry_group

LEGS = ("D_1", "D_2", "D_3", "D_4")


def _times(spread: float) -> tuple:
    """The table's first recipe and stub times in which leg k's operations take
    ``spread * k`` s more (no impossible spot, paths that cross nothing)."""
    task, design = load("table")
    recipe = build_recipe(
        design, {f"F{k}": f"D_{k}" for k in range(1, 5)} | {f"T{k}": "P" for k in range(1, 5)}
    )
    base = _stub(build_operations(task, design, SCENE, recipe))
    results = []
    for op, ms in base.results:
        leg = next((k for k, d in enumerate(LEGS) if d in op), 0)
        results.append(
            (op, tuple(replace(m, seconds=m.seconds + spread * leg, zones=()) for m in ms))
        )
    return task, design, recipe, RobotTimes("stub", tuple(results), base.spots)


def _with_every_spot(times: RobotTimes) -> RobotTimes:
    """The stub's one impossible spot (D_1's move at spot_2) made possible, as its images."""
    results = []
    for op, ms in times.results:
        if op == ids.move_op("D_1"):
            ms = (*ms, replace(ms[0], spot="spot_2"))
            ms = tuple(sorted(ms, key=lambda m: str(m.spot)))
        results.append((op, ms))
    return replace(times, results=tuple(results))


def test_detection_refuses_a_symmetry_whose_durations_differ() -> None:
    task, design, recipe, times = _times(0.7)
    times = _with_every_spot(times)
    om = build_operations(task, design, SCENE, recipe, ("P",), robot_times=times)
    assert len(symmetry_group(design, recipe, om, "P")) == 1  # the identity alone
    equal = _with_every_spot(_times(0.0)[3])
    om = build_operations(task, design, SCENE, recipe, ("P",), robot_times=equal)
    assert len(symmetry_group(design, recipe, om, "P")) > 1


def test_rounded_up_over_the_orbits_the_legs_are_interchangeable_again() -> None:
    task, design, recipe, times = _times(0.7)
    times = _with_every_spot(times)
    rounded = orbit_max(design, recipe, times)
    om = build_operations(task, design, SCENE, recipe, ("P",), robot_times=rounded)
    assert len(symmetry_group(design, recipe, om, "P")) > 1
    # Every leg's move now takes the slowest leg's seconds, at each spot.
    for spot in SCENE.build_spots:
        seconds = {
            m.seconds for d in LEGS for m in rounded.of(ids.move_op(d)) or () if m.spot == spot.name
        }
        assert len(seconds) == 1
        assert seconds == {
            max(m.seconds for d in LEGS for m in times.of(ids.move_op(d)) if m.spot == spot.name)
        }
    # A schedule of the rounded model: each robot operation at least as long as measured.
    s = solve(om.model, SolveParams(effort=3), explain=False)
    assert s.status.has_solution and not validate(om.model, s)
    chosen = dict(s.choices)
    for op in s.operations:
        found = times.of(op.id)
        if not found or op.kind not in ("transfer", "move"):
            continue
        meaning = om.op(op.id)
        spot = chosen.get(ids.spot_choice(om.unit(meaning.element)))
        mine = [m for m in found if m.spot in (spot, None)]
        if om.source(op.id, op.option).source == "motion" and mine:
            assert op.end - op.start >= mine[0].seconds - 1e-9, op.id


def test_an_impossible_spot_for_one_leg_is_impossible_for_its_images() -> None:
    task, design, recipe, times = _times(0.0)  # D_1 cannot move from spot_2
    rounded = orbit_max(design, recipe, times)
    for d in LEGS:
        assert "spot_2" not in {m.spot for m in rounded.of(ids.move_op(d))}


def test_symmetric_times_need_measured_times(capsys) -> None:
    """--symmetric-times rounds measured times: alone it is a bad flag, one line, exit 2."""
    from tests.shipped import ROOT
    from tmp.cli import main

    task = str(ROOT / "tasks" / "table.yaml")
    assert main(["schedule", task, "--symmetric-times", "-q"]) == 2
    assert "--symmetric-times: only with --robot-times motion" in capsys.readouterr().err


def test_the_human_work_bound_holds_whatever_the_robot_times() -> None:
    """The ranking bounds a recipe on measured times before its motion is planned
    (tmp.bounds.human_work_bound): below the nominal bound, and below the makespan of
    its schedules on (stub) measured times, even a much faster robot's."""
    from tmp.bounds import human_work_bound, recipe_bound

    task, design, recipe, _times0 = _times(0.0)
    nominal = build_operations(task, design, SCENE, recipe, ("P",))
    bound = human_work_bound(nominal)
    assert 0 < bound < recipe_bound(nominal)
    for factor in (0.1,):  # a robot ten times faster than measured
        times = _times(0.0)[3]
        fast = replace(
            times,
            results=tuple(
                (op, tuple(replace(m, seconds=m.seconds * factor) for m in ms))
                for op, ms in times.results
            ),
        )
        om = build_operations(task, design, SCENE, recipe, ("P",), robot_times=fast)
        s = solve(om.model, SolveParams(effort=3), explain=False)
        assert s.status.has_solution and s.lower_bound >= 0
        assert s.makespan >= bound - 1e-9
