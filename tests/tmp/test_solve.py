"""`coassembly solve` and `schedule` end to end on small tasks; outputs and their schema."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import jsonschema
import pytest

from asp.design import derive_designs
from asp.recipes import enumerate_recipes
from asp.task import load_task
from cpsat import SolveParams, solve, validate
from tmp.bounds import human_idle_bound, ramp_up_idle
from tmp.cli import main
from tmp.io import atomic_write
from tmp.operations import build_operations
from tmp.scene import load_scene

ROOT = Path(__file__).resolve().parents[2]
TINY = ROOT / "tasks" / "tiny" / "two_designs.yaml"
# The default cell's fixture holds none of the chair's or the console's elements.
ANY = ["--scene", str(ROOT / "scenes" / "fixture_any.yaml")]
SCHEMA = json.loads((ROOT / "docs" / "plans.schema.json").read_text())


def test_solve_writes_valid_plans(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["solve", str(TINY), "--out", str(out), "-q", "--time-limit", "5"]) == 0
    doc = json.loads((out / "plans.json").read_text())
    jsonschema.validate(doc, SCHEMA)
    assert doc["task"] == "two_designs" and doc["method"] == "enumerate" and doc["recipes"] == 4
    makespans = [p["makespan"] for p in doc["plans"]]
    assert makespans == sorted(makespans) and len(doc["plans"]) == min(3, doc["strategies"])
    assert len({p["strategy"] for p in doc["plans"]}) == len(doc["plans"])
    for p in doc["plans"]:
        assert (out / f"plan_{p['rank']}.png").stat().st_size > 1000
        assert (out / f"plan_{p['rank']}.svg").read_text().startswith("<?xml")
        assert (out / f"graph_{p['rank']}.png").exists()
        ids = {op["id"] for op in p["operations"]}
        by_id = {op["id"]: op for op in p["operations"]}
        for op in p["operations"]:
            for before in op["after"]:
                assert before in ids and by_id[before]["end"] <= op["start"] + 1e-9
    assert not list(out.glob(".*.part"))
    summary = capsys.readouterr().out
    assert "plan 1:" in summary and "sequential lead time" in summary


def test_solve_is_reproducible(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["solve", str(TINY), "--json", "-q", "--time-limit", "5"]) == 0
    first = capsys.readouterr().out
    assert main(["solve", str(TINY), "--json", "-q", "--time-limit", "5"]) == 0
    assert capsys.readouterr().out == first


def test_schedule_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    gantt = tmp_path / "g.svg"
    assert main(["schedule", str(TINY), "--json", "-q", "--gantt", str(gantt)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "optimal" and doc["makespan"] >= doc["lower_bound"] > 0
    assert gantt.read_text().startswith("<?xml")


def test_bad_flags_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["solve", str(TINY), "--top", "0"]) == 2
    assert main(["solve", str(TINY), "--time-limit", "-1"]) == 2
    assert main(["solve", str(TINY), "--rules", "missing.lp", "-q"]) == 2
    assert main(["schedule", str(TINY), "--recipe", "rdeadbeef00", "-q"]) == 2
    assert main(["schedule", str(TINY), "--recipe", "T1=plate,X9=rod_a", "-q"]) == 2
    err = capsys.readouterr().err
    assert "--top" in err and "--time-limit" in err and "missing.lp" in err and "rdeadbeef00" in err
    assert "missing F1, T2; unknown X9" in err


def test_interrupted_write_leaves_no_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Ctrl-C while the bytes go to disk: the target keeps its old content (or stays absent)."""
    import os

    target = tmp_path / "plans.json"

    def interrupted(_fd: int) -> None:
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(os, "fsync", interrupted)
        with pytest.raises(KeyboardInterrupt):
            atomic_write(target, "new")
    assert not list(tmp_path.iterdir())
    atomic_write(target, "old")
    with monkeypatch.context() as m:
        m.setattr(os, "fsync", interrupted)
        with pytest.raises(KeyboardInterrupt):
            atomic_write(target, "new")
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["plans.json"]


@pytest.mark.parametrize("name", ["tiny/two_designs", "tiny/pair"])
def test_human_idle_bound_is_sound(name: str) -> None:
    """The bound never exceeds an optimum that CP-SAT proves without it."""
    task = load_task(ROOT / "tasks" / f"{name}.yaml")
    design = derive_designs(task).designs[0]
    for recipe in enumerate_recipes(task, design, limit=0).recipes:
        om = build_operations(task, design, load_scene(), recipe)
        plain = solve(om.model, SolveParams(effort=20))
        assert str(plain.status) == "optimal"
        bound = human_idle_bound(om)
        assert bound <= plain.makespan + 1e-9
        hinted = solve(replace(om.model, known_lower_bound=bound), SolveParams(effort=20))
        assert hinted.makespan == plain.makespan and not validate(om.model, hinted)


def test_ramp_up_bound_is_sound() -> None:
    """With the ramp-up idle the bound stays at most the optimum that CP-SAT proves
    without it, for every recipe and anchor of the tiny task; and it is sharper on some."""
    task = load_task(ROOT / "tasks" / "tiny" / "two_designs.yaml")
    design = derive_designs(task).designs[0]
    sharper = 0
    for recipe in enumerate_recipes(task, design, limit=0).recipes:
        for element in recipe.elements:
            om = build_operations(task, design, load_scene(), recipe, anchors=(element.id,))
            plain = solve(om.model, SolveParams(effort=20), explain=False)
            if plain.makespan is None:
                continue
            assert str(plain.status) == "optimal"
            ramped = human_idle_bound(om, ramp_up_idle(om))
            assert ramped <= plain.makespan + 1e-9
            sharper += ramped > human_idle_bound(om)
    assert sharper >= 2


def test_branch_and_bound_ranking_equals_scheduling_every_recipe() -> None:
    """The best-first ranking (pruning by bounds, skipping mirror images) gives the same
    best strategies as scheduling every recipe of the tiny task to optimality."""
    from tmp.best_schedule import schedule_one
    from tmp.ranking import rank

    task = load_task(ROOT / "tasks" / "tiny" / "two_designs.yaml")
    design = derive_designs(task).designs[0]
    scene = load_scene()
    best: dict[str, float] = {}
    for recipe in enumerate_recipes(task, design, limit=0).recipes:
        result = schedule_one(
            task, design, scene, recipe, SolveParams(effort=10, workers=1, seed=0)
        )
        assert result is not None
        s = result[1]
        if s.makespan is not None:
            assert str(s.status) == "optimal"
            best[recipe.strategy] = min(best.get(recipe.strategy, s.makespan), s.makespan)
    ranking = rank(task, design, scene, SolveParams(effort=10), top=2)
    assert ranking.proven and ranking.method == "enumerate"
    assert [p.makespan for p in ranking.plans] == sorted(best.values())[:2]
    assert all(best[p.strategy] == p.makespan for p in ranking.plans)


def test_a_recipe_without_placement_order_is_explained_at_once(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The console's first recipe puts every straight bracket on a post, so its levels
    cannot be joined flat: exit 1 and the reason, without CP-SAT.
    The chair's first recipe has no order under the mating rules: the reason names the
    elements and the approach directions (both in the cell that holds any element)."""
    assert main(["schedule", str(ROOT / "tasks" / "console.yaml"), *ANY, "-q"]) == 1
    out = capsys.readouterr().out
    assert "the flat P_bottom_mid" in out and "do not join all its members" in out
    code = main(["schedule", str(ROOT / "tasks" / "chair.yaml"), *ANY, "-q"])
    out = capsys.readouterr().out
    assert code == 1 and "placement order" in out and "needs (" in out, out


def test_a_ranking_cut_short_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    """With one recipe scheduled (the chair's first, which has no placement order) and
    no plan, the reason names the limit that stopped the search rather than calling
    every recipe infeasible: exit 1."""
    chair = str(ROOT / "tasks" / "chair.yaml")
    assert main(["solve", chair, *ANY, "--effort", "1", "--max-recipes", "1", "-q"]) == 1
    out = capsys.readouterr().out
    assert "no plan: no schedule found" in out and "323 not scheduled within --max-recipes" in out
    assert "every one is infeasible" not in out


def test_a_ranking_the_time_limit_cut_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    """A time limit that comes before any plan: exit 1, the status line and
    plans.json say the search was cut, and why there is no plan."""
    chair = str(ROOT / "tasks" / "chair.yaml")
    assert main(["solve", chair, *ANY, "--time-limit", "0.5", "--json", "-q"]) == 1
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["cut"] is True and doc["plans"] == [] and "time limit" in doc["reason"]
    assert "--time-limit 0.5 s cut the search" in captured.err
