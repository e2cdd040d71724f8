"""Recipes of the shipped objects: counts, known answers under rules, ids, explanations."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from asp.design import derive_designs
from asp.errors import RuleFileError
from asp.recipes import enumerate_recipes
from asp.task import load_task
from tmp.cli import main

ROOT = Path(__file__).resolve().parents[2]


def _setup(name: str):
    task = load_task(ROOT / "tasks" / f"{name}.yaml")
    return task, derive_designs(task).designs[0]


def _rule(tmp_path: Path, text: str, name: str = "rule.lp") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("name", "count", "elements", "assemblies"),
    [("table", 16, 5, 4), ("shelf", 1296, 10, 12), ("chair", 324, 9, 10)],
)
def test_all_recipes(name: str, count: int, elements: int, assemblies: int) -> None:
    task, design = _setup(name)
    result = enumerate_recipes(task, design, limit=0)
    assert result.status == "ok" and not result.truncated
    assert result.count == result.enumerated == count
    assert len({r.id for r in result.recipes}) == count
    for r in result.recipes:
        assert len(r.elements) == elements and len(r.assemblies) == assemblies


def test_console_is_counted_without_enumerating() -> None:
    task, design = _setup("console")
    result = enumerate_recipes(task, design, limit=50)
    # 2^4 (T) * 3^4 (T180) * 3^12 (S90) * 4^4 (S180): F joins one dowel.
    assert result.count == 2**4 * 3**4 * 3**12 * 4**4 == 176_319_369_216
    assert result.enumerated == 50 and result.truncated


@pytest.mark.parametrize(
    ("name", "text", "count"),
    [
        ("table", ':- host(X,I), bracket(X,"T"), component(I,"panel_6x8").\n', 1),
        (
            "table",
            ':- #count{ X : host(X,I), bracket(X,"T"), component(I,"panel_6x8") } > 2.\n',
            11,
        ),
        ("shelf", ':- host(X,"P_low"), bracket(X,"S90").\n', 256),
    ],
)
def test_known_answers_under_rules(tmp_path: Path, name: str, text: str, count: int) -> None:
    task, design = _setup(name)
    result = enumerate_recipes(task, design, [_rule(tmp_path, text)], limit=0)
    assert result.count == result.enumerated == count


def test_ids_do_not_depend_on_rules_or_limit(tmp_path: Path) -> None:
    task, design = _setup("table")
    every = {r.id: r for r in enumerate_recipes(task, design, limit=0).recipes}
    ruled = enumerate_recipes(
        task, design, [_rule(tmp_path, ':- host(X,I), bracket(X,"T"), component(I,"panel_6x8").\n')]
    )
    (only,) = ruled.recipes
    assert every[only.id] == only
    first = enumerate_recipes(task, design, limit=3).recipes
    assert all(every[r.id] == r for r in first)


def test_preferences_keep_the_optimal_recipes(tmp_path: Path) -> None:
    task, design = _setup("table")
    pref = _rule(
        tmp_path, '#minimize{ 1,X : host(X,I), bracket(X,"T"), component(I,"dowel_6in") }.\n'
    )
    result = enumerate_recipes(task, design, [pref], limit=0)
    assert result.optimal_only and result.count == 1
    assert all(h == "P" for b, h in result.recipes[0].hosts if b.startswith("T"))


def test_no_recipe_names_the_rules_and_the_bracket(tmp_path: Path) -> None:
    task, design = _setup("table")
    a = _rule(
        tmp_path, '% comment\n:- host(X,I), bracket(X,"T"), component(I,"panel_6x8").\n', "a.lp"
    )
    b = _rule(tmp_path, ':- host(X,I), bracket(X,"T"), component(I,"dowel_6in").\n', "b.lp")
    harmless = _rule(tmp_path, ':- host("F1","P").\n', "c.lp")
    result = enumerate_recipes(task, design, [a, b, harmless])
    assert result.status == "none"
    assert f"{a}:2" in result.reason and f"{b}:1" in result.reason
    assert "bracket T" in result.reason and "needs a host" in result.reason
    assert str(harmless) not in result.reason  # the core is minimal
    assert len(result.core) == 3


def test_manual_parts_with_no_match_are_explained(tmp_path: Path) -> None:
    import yaml

    doc = yaml.safe_load((ROOT / "tasks" / "table.yaml").read_text())
    doc["parts"] = {
        "mode": "manual",
        "allowed": [{"component": "dowel_6in", "hosts": ["bottom", "top"]}],
    }
    path = tmp_path / "manual.yaml"
    path.write_text(yaml.safe_dump(doc))
    task = load_task(path)
    result = enumerate_recipes(task, derive_designs(task).designs[0])
    # Every dowel must host both its brackets, so the panel hosts none: allowed for the
    # panel? No: the panel has no allowed part at all.
    assert result.status == "none" and "component P" in result.reason
    doc["parts"]["allowed"].append({"component": "panel_6x8", "hosts": []})
    path.write_text(yaml.safe_dump(doc))
    task = load_task(path)
    result = enumerate_recipes(task, derive_designs(task).designs[0])
    assert result.count == 1


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        (':- host(X,I) bracket(X,"T").\n', 1, "syntax error"),
        ("% ok\n:- hots(X,I).\n", 2, "hots/2 is not a predicate"),
        ("p(X) :- component(X,_).\n:- host(X,I), not p(Y).\n", 2, "unsafe"),
    ],
)
def test_rule_file_errors_name_file_and_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, line: int, words: str
) -> None:
    bad = _rule(tmp_path, text)
    task, design = _setup("table")
    with pytest.raises(RuleFileError, match=words) as info:
        enumerate_recipes(task, design, [bad])
    assert info.value.line == line
    assert main(["recipes", str(ROOT / "tasks" / "table.yaml"), "--rules", str(bad), "-q"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:{line}" in err and "Traceback" not in err


def test_missing_rule_file_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["recipes", str(ROOT / "tasks" / "table.yaml"), "--rules", "nope.lp", "-q"]) == 2
    assert "nope.lp: no such rule file" in capsys.readouterr().err


def test_json_output(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["recipes", str(ROOT / "tasks" / "table.yaml"), "--json", "-q"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["task"] == "table" and doc["designs"] == 1
    assert doc["count"] == 16 and doc["count_at_least"] == 16 and doc["enumerated"] == 16
    assert doc["truncated"] is False
    r = doc["recipes"][0]
    assert set(r) >= {"id", "elements", "assemblies"}
    assert {"id", "body", "brackets"} <= set(r["elements"][0])
    assert {"bracket", "elements"} <= set(r["assemblies"][0]) and len(
        r["assemblies"][0]["elements"]
    ) == 2


def test_json_limit_says_truncated(capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        main(["recipes", str(ROOT / "tasks" / "shelf.yaml"), "--json", "-q", "--limit", "10"]) == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["truncated"] is True and doc["enumerated"] == 10 and doc["count"] == 1296


def test_json_count_null_when_rules_and_truncated(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rule = _rule(tmp_path, ':- host(X,"P_low"), bracket(X,"S90").\n')
    assert (
        main(
            [
                "recipes",
                str(ROOT / "tasks" / "shelf.yaml"),
                "--json",
                "-q",
                "--limit",
                "10",
                "--rules",
                str(rule),
            ]
        )
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["count"] is None and doc["count_at_least"] == 10 and doc["truncated"] is True
