"""A run's files are one set: staged, renamed into place with the manifest last, the
earlier set's own files cleaned up, nothing else touched, no special file replaced."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from tmp.cli import main
from tmp.io import OutputError, write_set

TINY = Path(__file__).resolve().parents[2] / "tasks" / "tiny" / "pair.yaml"


def _set(names: list[str], tag: str) -> dict[str, bytes]:
    files = {n: f"{tag} {n}".encode() for n in names}
    files["plans.json"] = json.dumps({"files": sorted([*names, "plans.json"])}).encode()
    return files


def test_a_set_is_written_whole_with_no_temporary_file_left(tmp_path):
    write_set(tmp_path, _set(["plan_1.png", "graph_1.png"], "new"), "plans.json")
    assert sorted(os.listdir(tmp_path)) == ["graph_1.png", "plan_1.png", "plans.json"]
    assert (tmp_path / "plan_1.png").read_bytes() == b"new plan_1.png"


def test_a_new_set_removes_only_what_the_earlier_manifest_lists(tmp_path):
    write_set(tmp_path, _set(["plan_1.png", "plan_2.png"], "old"), "plans.json")
    (tmp_path / "notes.txt").write_text("mine")  # not coassembly's
    write_set(tmp_path, _set(["plan_1.png"], "new"), "plans.json")
    assert sorted(os.listdir(tmp_path)) == ["notes.txt", "plan_1.png", "plans.json"]
    assert (tmp_path / "notes.txt").read_text() == "mine"


class _Interrupted(dict):
    """A set whose second file is interrupted (Ctrl-C) while it is being staged."""

    def __getitem__(self, name):
        if name == "graph_1.png":
            raise KeyboardInterrupt
        return super().__getitem__(name)


def test_an_interrupted_run_leaves_the_earlier_set_and_no_temporary_file(tmp_path):
    write_set(tmp_path, _set(["plan_1.png"], "old"), "plans.json")
    before = {n: (tmp_path / n).read_bytes() for n in os.listdir(tmp_path)}
    with pytest.raises(KeyboardInterrupt):
        write_set(tmp_path, _Interrupted(_set(["plan_1.png", "graph_1.png"], "new")), "plans.json")
    assert {n: (tmp_path / n).read_bytes() for n in os.listdir(tmp_path)} == before


@pytest.mark.parametrize("kind", ["folder", "link"])
def test_no_special_file_is_replaced(tmp_path, kind):
    target = tmp_path / "plan_1.png"
    if kind == "folder":
        target.mkdir()
    else:
        (tmp_path / "elsewhere").write_text("keep")
        target.symlink_to(tmp_path / "elsewhere")
    with pytest.raises(OutputError, match="plan_1.png"):
        write_set(tmp_path, _set(["plan_1.png"], "new"), "plans.json")
    assert not (tmp_path / "plans.json").exists()
    assert kind == "folder" or (tmp_path / "elsewhere").read_text() == "keep"


def test_solve_lists_its_files_and_refuses_a_folder_as_plans_json(tmp_path, capsys):
    task = str(TINY)
    out = tmp_path / "out"
    assert main(["solve", task, "--top", "1", "--time-limit", "2", "--out", str(out), "-q"]) == 0
    doc = json.loads((out / "plans.json").read_text())
    assert doc["files"] == sorted(os.listdir(out))
    capsys.readouterr()
    bad = tmp_path / "bad"
    (bad / "plans.json").mkdir(parents=True)
    assert main(["solve", task, "--top", "1", "--time-limit", "2", "--out", str(bad), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "plans.json" in err[0]
