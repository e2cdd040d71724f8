"""A cache of motion results on disk, keyed by everything a result depends on.

Planning one robot operation takes 0.3–25 s; its :class:`~tmp.motion.results.MotionResult`
is a pure function of its inputs, so it is kept. :class:`MotionCache` stores each
:meth:`tmp.motion.requests.Cell` request's results (one, or a move and its retreat) as
one JSON file, ``<root>/<key[:2]>/<key>.json``, under :func:`cache_root`.

**The key** is the sha256 of a canonical JSON document (sorted keys, no whitespace,
floats as ``repr`` gives them, so equal documents hash equally and any change of a bit
does not) of

- ``static`` (:func:`static_digest`, once per :class:`~tmp.motion.requests.Cell`): the
  workcell as loaded, its contents and not its file path (tables, storage, spots, object
  area, zones, motion settings, collaborative speed, ``fixtures_hold``); the robot the
  simulation loaded: the URDF's bytes and every file it references (meshes), the joint
  limits, the neutral configuration, the base pose, the gripper model, the tool offset,
  the mount table, the self-collision pairs; the object's geometry (every part's spec
  and pose in the object, the sites, the flats, the storage parts), without the task's
  file path;
- ``operation``: the public method, its arguments, and the recipe's element composition
  it uses (the host's :class:`~tmp.motion.layout.BuildUnit` for a bracket, the moved
  element's and the context elements' units for a move);
- ``request``: the :class:`~tmp.motion.plan.Request` as planned: the
  :class:`~tmp.motion.results.MotionKey` (kind, part, slot, spot, bay place, turn,
  context), the payload (specs and rigid offsets), the pick and the place (poses,
  directions, distances, supports, speed caps), the candidate grasps in order, ``hold``;
- ``state`` (:func:`sim_state`): what stands where as the simulation has it when the
  request is planned, every body by name with its pose and its world box (the context
  placed, the rest in storage, and any body a caller added or moved), the arm's joints,
  the finger opening and what it holds;
- ``code``: the sha256 of every ``tmp/motion/*.py`` but the orchestration
  (:data:`ORCHESTRATION`) read as bytes (a package version does not change while the
  code does), ``constants``: the current values of the planning
  modules' upper-case module constants (a patched ``PLANNER_ITERATIONS`` is another key),
  ``libraries``: the versions of Python, numpy, pybullet, toppra and scipy.

**Safety.** An entry is written atomically (:func:`tmp.io.atomic_write`: a temporary
file in the same folder, flushed, fsynced, ``os.replace``), and only if it reads back
equal to what was planned. An entry that cannot be read, is not JSON, has another
schema, carries another key or another code digest, or does not hold the requested
operation is ignored (a miss, counted in :attr:`MotionCache.rejected`) and overwritten by
the next :meth:`MotionCache.put`; it is never an error. A write that fails (a read-only
folder) warns and the result is still returned.

This module does not import pybullet: it reads the simulation through its methods.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import os
import platform
import re
import sys
import warnings
from collections.abc import Mapping, Sequence
from functools import lru_cache
from importlib import metadata
from pathlib import Path, PurePath
from typing import TYPE_CHECKING, Any

import numpy as np

from tmp.io import OutputError, atomic_write
from tmp.motion.results import (
    Checks,
    Compute,
    Edge,
    MotionKey,
    MotionResult,
    MotionStatus,
    Segment,
)

if TYPE_CHECKING:
    from tmp.motion.cell import Workcell
    from tmp.motion.layout import ObjectGeometry
    from tmp.motion.sim import Simulation

SCHEMA = 1  # the entry format and the key document's layout; bump on any change
MOTION_DIR = Path(__file__).resolve().parent
LIBRARIES = ("numpy", "pybullet", "toppra", "scipy")
# The modules whose constants steer planning (all imported by tmp.motion.requests).
PLANNING_MODULES = (
    "cell",
    "certify",
    "components",
    "grasps",
    "kinematics",
    "layout",
    "placements",
    "plan",
    "planner",
    "requests",
    "sim",
    "storage",
    "timing",
    "transforms",
    "urdf",
)
_KEY = re.compile(r"[0-9a-f]{64}")
_REFERENCE = re.compile(rb"""filename\s*=\s*["']([^"']+)["']""")


# --------------------------------------------------------------------------- where


def cache_root(environ: Mapping[str, str] | None = None) -> Path:
    """The folder of the motion cache: ``$COASSEMBLY_CACHE`` if set, else
    ``$XDG_CACHE_HOME/coassembly/motion`` (an absolute path, as the XDG spec asks), else
    ``~/.cache/coassembly/motion``. The one place this is decided."""
    env = os.environ if environ is None else environ
    own = env.get("COASSEMBLY_CACHE")
    if own:
        return Path(own).expanduser()
    xdg = env.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg and Path(xdg).is_absolute() else Path.home() / ".cache"
    return base / "coassembly" / "motion"


# --------------------------------------------------------------------------- the key


def file_digest(path: str | os.PathLike[str]) -> str:
    """The sha256 of a file's bytes (``absent`` for a file that is not there)."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return "absent"


def urdf_digest(path: str | os.PathLike[str]) -> str:
    """The sha256 of a URDF's bytes and of every file it references (``filename="..."``:
    meshes), those resolved against the URDF's folder (``package://`` and ``file://``
    prefixes dropped). A reference that cannot be read counts as ``absent``."""
    urdf = Path(path)
    h = hashlib.sha256()
    try:
        data = urdf.read_bytes()
    except OSError:
        return "absent"
    h.update(data)
    for ref in sorted(set(_REFERENCE.findall(data))):
        name = ref.decode("utf-8", "replace")
        for prefix in ("package://", "file://"):
            name = name.removeprefix(prefix)
        h.update(ref + b"\0" + file_digest(urdf.parent / name).encode() + b"\0")
    return h.hexdigest()


def plain(value: Any) -> Any:
    """``value`` as JSON-ready data for the key: a frozen dataclass as its fields (and
    type name), tuples and arrays as lists, enums as their values, numpy scalars as
    Python numbers, sets sorted, a path as the digest of its file's contents (never the
    path itself). Raises TypeError for anything else, so no input is dropped silently."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, enum.Enum):
        return plain(value.value)
    if isinstance(value, np.generic):
        return plain(value.item())
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, PurePath):
        digest = urdf_digest(value) if value.suffix == ".urdf" else file_digest(value)
        return {"file": digest}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        doc = {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
        return {"__type__": type(value).__name__, **doc}
    if isinstance(value, Mapping):
        return {k if isinstance(k, str) else repr(k): plain(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [plain(v) for v in value]
    if isinstance(value, set | frozenset):
        return sorted((plain(v) for v in value), key=canonical_json)
    raise TypeError(f"cannot put a {type(value).__name__} into a motion cache key")


def canonical_json(value: Any) -> str:
    """The canonical text of :func:`plain` data: sorted keys, no whitespace, ASCII, floats
    as ``float.__repr__`` writes them (the shortest text that reads back exactly)."""
    return json.dumps(plain(value), sort_keys=True, separators=(",", ":"), ensure_ascii=True)


def digest(value: Any) -> str:
    """The sha256 (hex) of :func:`canonical_json`."""
    return hashlib.sha256(canonical_json(value).encode("ascii")).hexdigest()


ORCHESTRATION = ("survey.py", "render.py")
"""The motion modules left out of :func:`code_digest`: they choose which requests to
plan and draw results; how one request is planned depends on neither."""


@lru_cache(maxsize=1)
def code_digest() -> str:
    """The sha256 of every ``tmp/motion/*.py`` but :data:`ORCHESTRATION`, by name, read
    as bytes (once per process: the code that runs is the code that was imported)."""
    h = hashlib.sha256()
    for path in sorted(MOTION_DIR.glob("*.py")):
        if path.name in ORCHESTRATION:
            continue
        data = path.read_bytes()
        h.update(f"{path.name}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


@lru_cache(maxsize=1)
def libraries() -> dict[str, str | None]:
    """The versions of Python and of the libraries whose numbers end up in a result."""
    out: dict[str, str | None] = {
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    for name in LIBRARIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def constants() -> dict[str, Any]:
    """The current values of the planning modules' upper-case constants (``_SNAP``
    included, paths left out: they name files, not behaviour), so that a constant
    changed at run time, not in the source, is another key. A module not yet imported
    is left out (:mod:`tmp.motion.requests` imports them all)."""
    out: dict[str, Any] = {}
    for short in PLANNING_MODULES:
        module = sys.modules.get(f"tmp.motion.{short}")
        if module is None:
            continue
        for name, value in vars(module).items():
            if not name.lstrip("_").isupper() or isinstance(value, PurePath):
                continue
            if callable(value) or isinstance(value, type(sys)):
                continue
            try:
                out[f"{short}.{name}"] = plain(value)
            except TypeError:
                out[f"{short}.{name}"] = f"<{type(value).__name__}>"
    return out


def static_digest(sim: Simulation, geometry: ObjectGeometry) -> str:
    """The digest of what every request of one cell shares: the workcell as loaded (not
    its file path), the robot as the simulation loaded it, the object's geometry."""
    cell: Workcell | None = sim.cell
    assert cell is not None
    robot = {
        "urdf": urdf_digest(sim.urdf),
        "limits": sim.limits,
        "neutral": sim.neutral,
        "world_from_base": sim.world_from_base,
        "gripper": sim.gripper,
        "flange_from_tool": sim.flange_from_tool,
        "mount": sim.mount,
        "self_pairs": sim.self_pairs,
        "links": sim.link_names,
    }
    return digest(
        {
            "scene": dataclasses.replace(cell, source=""),
            "robot": robot,
            "geometry": dataclasses.replace(geometry, path=""),
        }
    )


def sim_state(sim: Simulation) -> dict[str, Any]:
    """What stands where in the simulation now: every body's pose and world box by name,
    the arm's joints, the finger opening, the held parts and their offsets."""
    bodies = {}
    for name in sorted(sim.bodies):
        lo, hi = sim.box(name)
        bodies[name] = {"pose": sim.pose(name), "box": (lo, hi)}
    held = {n: m for n, m in sorted(sim.held.items())}
    return plain({"bodies": bodies, "q": sim.q(), "opening": sim.opening(), "held": held})


def motion_key(static: str, operation: Mapping[str, Any], request: Any, state: Any) -> str:
    """The cache key of one request: the sha256 of the canonical document of the static
    digest, the operation, the request, the simulation's state, the code digest, the
    planning constants and the library versions (see the module docstring)."""
    return digest(
        {
            "schema": SCHEMA,
            "code": code_digest(),
            "constants": constants(),
            "libraries": libraries(),
            "static": static,
            "operation": operation,
            "request": request,
            "state": state,
        }
    )


# --------------------------------------------------------------------------- (de)serialising


class EntryError(ValueError):
    """A cache entry that does not hold what it should (the entry is ignored)."""


def result_to_plain(result: MotionResult) -> dict[str, Any]:
    """One result as JSON data, every field, floats exact (``repr``), tuples as lists."""

    def edge(e: Edge) -> dict[str, Any]:
        return {
            "qa": [float(v) for v in e.qa],
            "qb": [float(v) for v in e.qb],
            "duration": float(e.duration),
            "s": [float(v) for v in e.s],
            "sd": [float(v) for v in e.sd],
        }

    def segment(s: Segment) -> dict[str, Any]:
        return {
            "label": s.label,
            "duration": float(s.duration),
            "edges": [edge(e) for e in s.edges],
            "gripper": None if s.gripper is None else [float(v) for v in s.gripper],
            "clearance": None if s.clearance is None else float(s.clearance),
        }

    k, c, p = result.key, result.checks, result.compute
    return {
        "key": {
            "kind": k.kind,
            "part": k.part,
            "slot": k.slot,
            "spot": k.spot,
            "bay": None if k.bay is None else int(k.bay),
            "turn": int(k.turn),
            "context": list(k.context),
        },
        "status": result.status.value,
        "reason": result.reason,
        "duration": float(result.duration),
        "segments": [segment(s) for s in result.segments],
        "zones": list(result.zones),
        "neutral_time": float(result.neutral_time),
        "grasp": result.grasp,
        "checks": {
            "velocity": float(c.velocity),
            "acceleration": float(c.acceleration),
            "cap": float(c.cap),
            "retimed": int(c.retimed),
            "excess": float(c.excess),
        },
        "compute": {
            "planning": float(p.planning),
            "timing": float(p.timing),
            "certification": float(p.certification),
        },
        "bound": float(result.bound),
    }


def _fields(doc: Any, names: Sequence[str], what: str) -> Mapping[str, Any]:
    if not isinstance(doc, dict) or set(doc) != set(names):
        got = sorted(doc) if isinstance(doc, dict) else type(doc).__name__
        raise EntryError(f"{what}: expected the fields {sorted(names)}, found {got}")
    return doc


def _num(v: Any, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise EntryError(f"{what}: expected a number, found {v!r}")
    return float(v)


def _int(v: Any, what: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise EntryError(f"{what}: expected a whole number, found {v!r}")
    return v


def _str(v: Any, what: str) -> str:
    if not isinstance(v, str):
        raise EntryError(f"{what}: expected a string, found {v!r}")
    return v


def _nums(v: Any, what: str) -> tuple[float, ...]:
    if not isinstance(v, list):
        raise EntryError(f"{what}: expected a list, found {type(v).__name__}")
    return tuple(_num(x, what) for x in v)


def _key_from(doc: Any) -> MotionKey:
    d = _fields(doc, ("kind", "part", "slot", "spot", "bay", "turn", "context"), "key")
    if not isinstance(d["context"], list):
        raise EntryError("key.context: expected a list")
    return MotionKey(
        _str(d["kind"], "key.kind"),
        _str(d["part"], "key.part"),
        None if d["slot"] is None else _str(d["slot"], "key.slot"),
        _str(d["spot"], "key.spot"),
        None if d["bay"] is None else _int(d["bay"], "key.bay"),
        _int(d["turn"], "key.turn"),
        tuple(_str(c, "key.context") for c in d["context"]),
    )


def _segment_from(doc: Any) -> Segment:
    d = _fields(doc, ("label", "duration", "edges", "gripper", "clearance"), "segment")
    if not isinstance(d["edges"], list):
        raise EntryError("segment.edges: expected a list")
    edges = []
    for e in d["edges"]:
        f = _fields(e, ("qa", "qb", "duration", "s", "sd"), "edge")
        edges.append(
            Edge(
                _nums(f["qa"], "edge.qa"),
                _nums(f["qb"], "edge.qb"),
                _num(f["duration"], "edge.duration"),
                _nums(f["s"], "edge.s"),
                _nums(f["sd"], "edge.sd"),
            )
        )
    gripper = None
    if d["gripper"] is not None:
        g = _nums(d["gripper"], "segment.gripper")
        if len(g) != 2:
            raise EntryError("segment.gripper: expected two openings")
        gripper = (g[0], g[1])
    clearance = None if d["clearance"] is None else _num(d["clearance"], "segment.clearance")
    return Segment(
        _str(d["label"], "segment.label"),
        _num(d["duration"], "segment.duration"),
        tuple(edges),
        gripper,
        clearance,
    )


RESULT_FIELDS = (
    *("key", "status", "reason", "duration", "segments", "zones", "neutral_time"),
    *("grasp", "checks", "compute", "bound"),
)


def result_from_plain(doc: Any) -> MotionResult:
    """The result :func:`result_to_plain` wrote, equal to it (``==``): tuples as tuples,
    the status as a :class:`MotionStatus`. Raises :class:`EntryError` on any other data."""
    d = _fields(doc, RESULT_FIELDS, "result")
    c = _fields(d["checks"], ("velocity", "acceleration", "cap", "retimed", "excess"), "checks")
    p = _fields(d["compute"], ("planning", "timing", "certification"), "compute")
    if not isinstance(d["segments"], list) or not isinstance(d["zones"], list):
        raise EntryError("result: segments and zones must be lists")
    try:
        status = MotionStatus(d["status"])
    except ValueError:
        raise EntryError(f"result.status: unknown status {d['status']!r}") from None
    return MotionResult(
        _key_from(d["key"]),
        status,
        _str(d["reason"], "result.reason"),
        _num(d["duration"], "result.duration"),
        tuple(_segment_from(s) for s in d["segments"]),
        tuple(_str(z, "result.zones") for z in d["zones"]),
        _num(d["neutral_time"], "result.neutral_time"),
        _str(d["grasp"], "result.grasp"),
        Checks(
            _num(c["velocity"], "checks.velocity"),
            _num(c["acceleration"], "checks.acceleration"),
            _num(c["cap"], "checks.cap"),
            _int(c["retimed"], "checks.retimed"),
            _num(c["excess"], "checks.excess"),
        ),
        Compute(
            _num(p["planning"], "compute.planning"),
            _num(p["timing"], "compute.timing"),
            _num(p["certification"], "compute.certification"),
        ),
        _num(d["bound"], "result.bound"),
    )


def entry_text(key: str, results: Sequence[MotionResult]) -> str:
    """The text of one entry: the schema, the key, the code digest and the results."""
    doc = {
        "schema": SCHEMA,
        "key": key,
        "code": code_digest(),
        "results": [result_to_plain(r) for r in results],
    }
    return json.dumps(doc, sort_keys=True, separators=(",", ":")) + "\n"


def entry_results(text: str | bytes, key: str) -> tuple[MotionResult, ...]:
    """The results of an entry's text, if it is whole, of this schema, this key and this
    code; else :class:`EntryError` (a stale or corrupt entry)."""
    try:
        doc = json.loads(text)
    except ValueError as exc:  # bad JSON, truncated, not UTF-8
        raise EntryError(f"not JSON: {exc}") from None
    d = _fields(doc, ("schema", "key", "code", "results"), "entry")
    if d["schema"] != SCHEMA:
        raise EntryError(f"schema {d['schema']!r}, not {SCHEMA}")
    if d["key"] != key:
        raise EntryError("the entry holds another key")
    if d["code"] != code_digest():
        raise EntryError("stale: written by other motion code")
    if not isinstance(d["results"], list) or not d["results"]:
        raise EntryError("no results")
    return tuple(result_from_plain(r) for r in d["results"])


# --------------------------------------------------------------------------- the cache


class MotionCache:
    """Motion results on disk under ``root`` (default :func:`cache_root`), one JSON file
    per request. Counts its ``hits``, ``misses``, ``rejected`` entries (corrupt or
    stale, ignored; rejected reads are misses too) and ``stores``."""

    def __init__(self, root: str | os.PathLike[str] | None = None) -> None:
        self.root = Path(root) if root is not None else cache_root()
        self.hits = self.misses = self.rejected = self.stores = 0

    def path(self, key: str) -> Path:
        """Where the entry of ``key`` (64 hex digits) lives."""
        if not _KEY.fullmatch(key):
            raise ValueError(f"not a motion cache key: {key!r}")
        return self.root / key[:2] / f"{key}.json"

    def get(
        self, key: str, expect: Sequence[MotionKey] | None = None
    ) -> tuple[MotionResult, ...] | None:
        """The stored results of ``key``, or None: absent, unreadable, corrupt, stale, or
        (with ``expect``, the keys of the results in order) not the results asked for."""
        try:
            text = self.path(key).read_bytes()
        except FileNotFoundError:
            self.misses += 1
            return None
        except OSError:  # a folder, no permission: ignored, rebuilt if it can be
            text = b""
        try:
            results = entry_results(text, key)
            if expect is not None and tuple(r.key for r in results) != tuple(expect):
                raise EntryError(f"the entry holds {', '.join(r.key.id for r in results)}")
        except (EntryError, TypeError, KeyError, RecursionError):
            self.rejected += 1
            self.misses += 1
            return None
        self.hits += 1
        return results

    def put(self, key: str, results: Sequence[MotionResult]) -> Path | None:
        """Store the results of ``key`` atomically (replacing any entry there) and return
        the file; None, with a warning, when they would not read back equal or the file
        cannot be written (the caller keeps its results either way)."""
        path = self.path(key)
        text = entry_text(key, results)
        if entry_results(text, key) != tuple(results):
            warnings.warn(
                f"{path}: the results would not read back equal; not cached", stacklevel=2
            )
            return None
        try:
            atomic_write(path, text)
        except (OSError, OutputError) as exc:
            warnings.warn(f"motion cache: {path} not written ({exc})", stacklevel=2)
            return None
        self.stores += 1
        return path
