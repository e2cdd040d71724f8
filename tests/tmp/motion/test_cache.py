"""The motion cache (tmp.motion.cache) and its wiring into tmp.motion.requests.Cell.

- the folder follows $COASSEMBLY_CACHE, then $XDG_CACHE_HOME, then ~/.cache;
- a planned result round-trips exactly through the serialiser (``==``, tuples as tuples,
  the status as an enum, every float to the bit), and so does an entry's text;
- a second identical request is served from the cache: equal, much faster, and planning
  does not run (a spy counts the calls); a move and its retreat are one entry; another
  process's entry serves this one;
- a change of one input misses: another spot, another turn, a body the caller added, a
  planning constant, a scene value; the scene's file path, the code's bytes, a URDF's
  meshes are or are not in the key as they should be;
- a corrupt or stale entry is ignored and rebuilt, never an error; a cache that cannot
  be written warns and the result still comes back; no temporary file is left behind,
  even when the write fails; without a cache every request is planned.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tmp.motion import cache as cache_module
from tmp.motion import plan as plan_module
from tmp.motion import requests as requests_module
from tmp.motion.cache import (
    EntryError,
    MotionCache,
    cache_root,
    code_digest,
    entry_results,
    entry_text,
    plain,
    result_from_plain,
    result_to_plain,
    static_digest,
    urdf_digest,
)
from tmp.motion.layout import load_geometry
from tmp.motion.plan import impossible
from tmp.motion.requests import Cell
from tmp.motion.results import MotionKey, MotionResult, MotionStatus
from tmp.motion.sim import Simulation
from tmp.motion.transforms import translation
from tmp.pipeline import find_recipe, load_design

ROOT = Path(__file__).resolve().parents[3]
TABLE = ROOT / "tasks" / "table.yaml"
BRACKET, SPOT = "F2", "spot_2"  # a bracket transfer that plans in about 0.4 s
MOVE = ("D_4", "spot_3", 180, ("P",))  # a move known to work, with its retreat


@pytest.fixture(scope="module")
def table():
    task, design = load_design(TABLE)
    return load_geometry(TABLE), find_recipe(task, design, None)


@pytest.fixture(scope="module")
def world(cell, table):
    """One simulation with the table's parts in storage, no cache (tests attach one)."""
    with Simulation(cell) as sim:
        yield Cell(sim, *table)


@pytest.fixture(scope="module")
def planned(world) -> MotionResult:
    result = world.transfer_to_bay(BRACKET, SPOT)
    assert result.ok, result.reason
    return result


@pytest.fixture
def calls(monkeypatch) -> list:
    """Every plan_operation the Cell runs, counted."""
    seen: list = []

    def spy(sim, request):
        seen.append(request.key)
        return plan_module.plan_operation(sim, request)

    monkeypatch.setattr(requests_module, "plan_operation", spy)
    return seen


def _cached(world, monkeypatch, root: Path) -> MotionCache:
    cache = MotionCache(root)
    monkeypatch.setattr(world, "cache", cache)
    return cache


def _entries(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*") if p.is_file())


# --------------------------------------------------------------------------- where


def test_the_folder_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.setenv("COASSEMBLY_CACHE", str(tmp_path / "own"))
    assert cache_root() == tmp_path / "own"
    assert MotionCache().root == tmp_path / "own"
    monkeypatch.setenv("COASSEMBLY_CACHE", "")  # empty is unset
    assert cache_root() == tmp_path / "xdg" / "coassembly" / "motion"
    monkeypatch.delenv("COASSEMBLY_CACHE")
    assert MotionCache().root == tmp_path / "xdg" / "coassembly" / "motion"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/cache")  # the XDG spec: ignored
    assert cache_root() == tmp_path / "home" / ".cache" / "coassembly" / "motion"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert cache_root() == tmp_path / "home" / ".cache" / "coassembly" / "motion"
    assert cache_root({"COASSEMBLY_CACHE": "/x"}) == Path("/x")


# --------------------------------------------------------------------------- the serialiser


def test_a_planned_result_round_trips_exactly(planned):
    text = json.dumps(result_to_plain(planned))
    back = result_from_plain(json.loads(text))
    assert back == planned
    assert back.status is MotionStatus.OK and isinstance(back.key, MotionKey)
    assert isinstance(back.segments, tuple) and isinstance(back.key.context, tuple)
    edges = [e for s in back.segments for e in s.edges]
    assert edges and all(isinstance(e.qa, tuple) and isinstance(e.s, tuple) for e in edges)
    gripper = [s.gripper for s in back.segments if s.gripper is not None]
    assert gripper and all(isinstance(g, tuple) for g in gripper)
    assert [e.sd for s in planned.segments for e in s.edges] == [e.sd for e in edges]
    # Equality is to the bit: one ulp off in one timing gridpoint is another result.
    doc = json.loads(text)
    sd = doc["segments"][0]["edges"][0]["sd"]
    sd[1] = float(np.nextafter(sd[1], 1.0))
    assert result_from_plain(doc) != planned


def test_an_entry_of_a_move_and_its_retreat_round_trips(planned):
    pair = impossible(dataclasses.replace(planned.key, kind="move"), True, "no way")
    key = "a" * 64
    assert entry_results(entry_text(key, pair), key) == pair
    assert entry_results(entry_text(key, (planned,)), key) == (planned,)


def test_unknown_values_are_refused_not_dropped_from_a_key():
    with pytest.raises(TypeError):
        plain(object())
    assert plain({"b": (1, 2.5), "a": np.float64(0.1)}) == {"b": [1, 2.5], "a": 0.1}


# --------------------------------------------------------------------------- hits


def test_a_second_identical_request_is_served_from_the_cache(world, monkeypatch, tmp_path, calls):
    # Served, not planned: the spy on the planner counts one call (times are for
    # BENCHMARKS.md, not for a test on a busy machine).
    cache = _cached(world, monkeypatch, tmp_path)
    cold = world.transfer_to_bay(BRACKET, SPOT)
    hot = world.transfer_to_bay(BRACKET, SPOT)
    assert cold.ok and hot == cold
    assert len(calls) == 1  # planning ran once
    assert (cache.hits, cache.misses, cache.stores) == (1, 1, 1)
    assert len(_entries(tmp_path)) == 1


def test_a_move_and_its_retreat_are_one_entry(world, monkeypatch, tmp_path, calls):
    cache = _cached(world, monkeypatch, tmp_path)
    first = world.move(*MOVE, True)
    again = world.move(*MOVE, True)
    assert [r.key.kind for r in first] == ["move", "retreat"] and all(r.ok for r in first)
    assert again == first
    assert len(calls) == 1 and cache.hits == 1 and len(_entries(tmp_path)) == 1


def test_another_process_entry_serves_this_one(world, monkeypatch, tmp_path, calls):
    script = (
        "import json, sys\n"
        "from tmp.motion.cache import MotionCache, result_to_plain\n"
        "from tmp.motion.cell import load_workcell\n"
        "from tmp.motion.layout import load_geometry\n"
        "from tmp.motion.requests import Cell\n"
        "from tmp.motion.sim import Simulation\n"
        "from tmp.pipeline import find_recipe, load_design\n"
        f"task, design = load_design({str(TABLE)!r})\n"
        f"geo, recipe = load_geometry({str(TABLE)!r}), find_recipe(task, design, None)\n"
        "with Simulation(load_workcell()) as sim:\n"
        "    cache = MotionCache()\n"  # from $COASSEMBLY_CACHE
        f"    r = Cell(sim, geo, recipe, cache).transfer_to_bay({BRACKET!r}, {SPOT!r})\n"
        "print(json.dumps([cache.stores, result_to_plain(r)]))\n"
    )
    env = {**os.environ, "COASSEMBLY_CACHE": str(tmp_path), "PYTHONHASHSEED": "12345"}
    done = subprocess.run(
        [sys.executable, "-c", script], cwd=ROOT, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    stores, theirs = json.loads(done.stdout.strip().splitlines()[-1])
    assert stores == 1 and len(_entries(tmp_path)) == 1
    cache = _cached(world, monkeypatch, tmp_path)
    mine = world.transfer_to_bay(BRACKET, SPOT)
    assert calls == [] and cache.hits == 1
    assert mine == result_from_plain(theirs)


# --------------------------------------------------------------------------- misses


def test_a_change_of_one_input_misses(world, cell, table, monkeypatch, tmp_path, calls):
    cache = _cached(world, monkeypatch, tmp_path)
    base = world.transfer_to_bay(BRACKET, SPOT)
    world.transfer_to_bay(BRACKET, "spot_1")  # another spot
    world.transfer_to_bay(BRACKET, SPOT, 180)  # another turn of the host on its cradle
    with world.sim.scratch():  # a body the caller added, far from the robot
        world.sim.add_box("crate", (0.1, 0.1, 0.1), translation(3.0, 3.0, 0.05))
        world.transfer_to_bay(BRACKET, SPOT)
    with monkeypatch.context() as patched:  # a planning constant
        patched.setattr(plan_module, "PLANNER_ITERATIONS", 399)
        world.transfer_to_bay(BRACKET, SPOT)
    assert len(calls) == 5 and cache.misses == 5 and len(_entries(tmp_path)) == 5
    assert world.transfer_to_bay(BRACKET, SPOT) == base  # the first entry still serves
    assert len(calls) == 5 and cache.hits == 1
    # A scene value: the gripper's speed (a fresh simulation of the changed cell).
    slower = dataclasses.replace(cell, motion=dataclasses.replace(cell.motion, gripper_speed=0.03))
    with Simulation(slower) as sim:
        other = Cell(sim, *table, cache=MotionCache(tmp_path))
        changed = other.transfer_to_bay(BRACKET, SPOT)
    assert other.cache is not None and other.cache.misses == 1 and len(_entries(tmp_path)) == 6
    assert len(calls) == 6
    close = [s.duration for r in (base, changed) for s in r.segments if s.label == "close"]
    assert close[1] > close[0]


def test_the_scene_counts_by_its_contents_not_its_path(world, cell, monkeypatch):
    first = static_digest(world.sim, world.geo)
    monkeypatch.setattr(world.sim, "cell", dataclasses.replace(cell, source="elsewhere.yaml"))
    assert static_digest(world.sim, world.geo) == first
    moved = dataclasses.replace(world.geo, path="/elsewhere/table.yaml")
    assert static_digest(world.sim, moved) == first
    monkeypatch.setattr(world.sim, "cell", dataclasses.replace(cell, collaborative_tcp_speed=0.2))
    assert static_digest(world.sim, world.geo) != first
    monkeypatch.setattr(
        world.sim, "limits", dataclasses.replace(world.sim.limits, velocity=(1.0,) * 6)
    )
    assert static_digest(world.sim, world.geo) != first


def test_the_code_digest_reads_every_motion_source_but_the_orchestration(monkeypatch, tmp_path):
    for p in (ROOT / "tmp" / "motion").glob("*.py"):
        shutil.copy(p, tmp_path / p.name)
    digests = []
    try:
        with monkeypatch.context() as patched:
            patched.setattr(cache_module, "MOTION_DIR", tmp_path)
            for change in (None, "timing.py", "new.py", "survey.py"):
                if change is not None:
                    with open(tmp_path / change, "ab") as handle:
                        handle.write(b"\n# changed\n")
                code_digest.cache_clear()
                digests.append(code_digest())
    finally:
        code_digest.cache_clear()
    assert digests[0] == code_digest()  # the copies are the sources
    # A request's planning code counts; the orchestration (survey.py) does not.
    assert len(set(digests)) == 3 and digests[3] == digests[2]


def test_a_urdf_counts_with_its_meshes(tmp_path):
    (tmp_path / "meshes").mkdir()
    mesh = tmp_path / "meshes" / "link.stl"
    mesh.write_bytes(b"solid a")
    urdf = tmp_path / "robot.urdf"
    urdf.write_text('<robot><mesh filename="package://meshes/link.stl"/></robot>')
    first = urdf_digest(urdf)
    mesh.write_bytes(b"solid b")
    assert urdf_digest(urdf) != first
    copy = tmp_path / "copy.urdf"  # the same bytes elsewhere: the same digest
    shutil.copy(urdf, copy)
    assert urdf_digest(copy) == urdf_digest(urdf)


# --------------------------------------------------------------------------- safety

CORRUPTIONS = {
    "not JSON": lambda text, doc: b"{not json",
    "truncated": lambda text, doc: text[: len(text) // 2],
    "empty": lambda text, doc: b"",
    "not UTF-8": lambda text, doc: b"\xff\xfe\x00",
    "another schema": lambda text, doc: {**doc, "schema": 0},
    "another key": lambda text, doc: {**doc, "key": "0" * 64},
    "stale code": lambda text, doc: {**doc, "code": "0" * 64},
    "a field missing": lambda text, doc: {
        **doc,
        "results": [{k: v for k, v in doc["results"][0].items() if k != "bound"}],
    },
    "a field of the wrong type": lambda text, doc: {
        **doc,
        "results": [{**doc["results"][0], "duration": "12.5"}],
    },
    "an unknown status": lambda text, doc: {
        **doc,
        "results": [{**doc["results"][0], "status": "maybe"}],
    },
    "no results": lambda text, doc: {**doc, "results": []},
    "a list": lambda text, doc: [doc],
}


@pytest.mark.parametrize("how", list(CORRUPTIONS))
def test_a_corrupt_or_stale_entry_is_ignored_and_rebuilt(planned, tmp_path, how):
    cache, key = MotionCache(tmp_path), "b" * 64
    path = cache.put(key, (planned,))
    assert path is not None and cache.get(key) == (planned,)
    text = path.read_bytes()
    bad = CORRUPTIONS[how](text, json.loads(text))
    path.write_bytes(bad if isinstance(bad, bytes) else json.dumps(bad).encode())
    assert cache.get(key) is None
    assert (cache.hits, cache.rejected) == (1, 1)
    assert cache.put(key, (planned,)) == path  # overwritten
    assert cache.get(key) == (planned,)


def test_an_entry_of_another_operation_is_ignored(planned, tmp_path):
    cache, key = MotionCache(tmp_path), "c" * 64
    cache.put(key, (planned,))
    other = dataclasses.replace(planned.key, spot="spot_1")
    assert cache.get(key, expect=(other,)) is None and cache.rejected == 1
    assert cache.get(key, expect=(planned.key,)) == (planned,)


def test_the_cell_rebuilds_a_corrupt_entry(world, monkeypatch, tmp_path, calls):
    cache = _cached(world, monkeypatch, tmp_path)
    first = world.transfer_to_bay(BRACKET, SPOT)
    (path,) = _entries(tmp_path)
    path.write_bytes(path.read_bytes()[:-40])  # truncated
    rebuilt = world.transfer_to_bay(BRACKET, SPOT)
    assert len(calls) == 2 and cache.rejected == 1 and cache.stores == 2
    assert rebuilt.ok and rebuilt.segments == first.segments  # planning is deterministic
    assert _entries(tmp_path) == [path]
    assert world.transfer_to_bay(BRACKET, SPOT) == rebuilt and len(calls) == 2


def test_a_folder_where_an_entry_goes_is_not_an_error(planned, tmp_path):
    cache, key = MotionCache(tmp_path), "d" * 64
    cache.path(key).mkdir(parents=True)
    assert cache.get(key) is None and cache.rejected == 1
    with pytest.warns(UserWarning, match="not written"):
        assert cache.put(key, (planned,)) is None


def test_a_cache_that_cannot_be_written_still_gives_the_result(world, monkeypatch, tmp_path):
    blocked = tmp_path / "a_file"
    blocked.write_text("not a folder")
    cache = _cached(world, monkeypatch, blocked)
    with pytest.warns(UserWarning, match="not written"):
        result = world.transfer_to_bay(BRACKET, SPOT)
    assert result.ok and cache.stores == 0 and blocked.read_text() == "not a folder"


def test_no_temporary_file_is_left_behind(planned, monkeypatch, tmp_path):
    cache = MotionCache(tmp_path)
    for key in ("e" * 64, "f" * 64, "e" * 64):
        cache.put(key, (planned,))
    assert [p.name for p in _entries(tmp_path)] == [f"{'e' * 64}.json", f"{'f' * 64}.json"]

    def interrupted(src, dst):
        raise OSError("disk full")

    with monkeypatch.context() as patched, pytest.warns(UserWarning, match="disk full"):
        patched.setattr(os, "replace", interrupted)
        assert cache.put("1" * 64, (planned,)) is None
    assert len(_entries(tmp_path)) == 2  # neither the entry nor its temporary file
    assert cache.get("1" * 64) is None


def test_without_a_cache_every_request_is_planned(world, monkeypatch, tmp_path, calls):
    monkeypatch.setenv("COASSEMBLY_CACHE", str(tmp_path))
    assert world.cache is None
    world.transfer_to_bay(BRACKET, SPOT)
    world.transfer_to_bay(BRACKET, SPOT)
    assert len(calls) == 2 and _entries(tmp_path) == []


def test_the_cache_module_does_not_import_pybullet():
    code = (
        "import sys, tmp.motion.cache; "
        "sys.exit(any(m.split('.')[0] in ('pybullet', 'toppra') for m in sys.modules))"
    )
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=False).returncode == 0


def test_an_entry_error_is_a_value_error():
    assert issubclass(EntryError, ValueError)
    with pytest.raises(ValueError):
        entry_results(b"[]", "a" * 64)
