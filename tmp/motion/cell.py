"""The workcell: the ``workcell:`` section of a scene file, read into frozen dataclasses.

:func:`load_workcell` takes a :class:`tmp.scene.Scene` (it reads ``Scene.raw``, the
parsed document) and returns a :class:`Workcell`: the robot (URDF, base pose, neutral
configuration, joint limits), the tables, the storage configuration, the build spots
with their poses and fixture, the object area, the zones and the collaborative region
where ``collaborative_tcp_speed`` caps the tool's speed. ``docs/scene-format.md``
describes every field.

Units are read from ``workcell.units``: lengths in metres, angles in degrees (or
radians with ``angle: rad``); everything inside the dataclasses is metres and radians.

Examples
--------
>>> cell = load_workcell()
>>> [z.name for z in cell.zones]
['storage', 'spot_1', 'spot_2', 'spot_3', 'object']
>>> cell.robot.limits.velocity[0] == math.pi
True
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from tmp.errors import SceneFileError
from tmp.motion.kinematics import JOINT_NAMES, JointLimits
from tmp.motion.transforms import Transform, from_xyz_rpy, rows, rpy_of, translation
from tmp.scene import DEFAULT_SCENE, Scene, load_scene

REPO = Path(__file__).resolve().parents[2]
SECTION_ORDER = ("bracket", "dowel", "panel")
FIXTURES = ("resting_panel", "any")  # what the object area's pedestal can hold


@dataclass(frozen=True)
class Pose:
    """A rigid pose: position (m) and fixed-axis roll, pitch, yaw (rad), URDF order."""

    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def matrix(self) -> Transform:
        """The pose as a 4x4 transform."""
        return from_xyz_rpy(self.xyz, self.rpy)


@dataclass(frozen=True)
class Block:
    """A box in the world: a table, a rack, a fixture."""

    name: str
    size: tuple[float, float, float]
    world_from_block: tuple[tuple[float, ...], ...]  # 4x4 rows; the box's centre
    color: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)

    @property
    def matrix(self) -> Transform:
        """``world_from_block`` as a 4x4 array."""
        return np.array(self.world_from_block)


def block(
    name: str,
    size: Sequence[float],
    world_from_block: Transform,
    color: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0),
) -> Block:
    """A :class:`Block` from a numpy pose."""
    return Block(
        name, (float(size[0]), float(size[1]), float(size[2])), rows(world_from_block), color
    )


@dataclass(frozen=True)
class Table:
    """A table: a box standing on the floor, axis-aligned in the world."""

    name: str
    center: tuple[float, float]
    size: tuple[float, float]
    height: float

    @property
    def block(self) -> Block:
        """The table as one box."""
        pose = translation(self.center[0], self.center[1], self.height / 2)
        return block(self.name, (*self.size, self.height), pose, (0.82, 0.83, 0.85, 1.0))


@dataclass(frozen=True)
class RobotConfig:
    """The arm: model, URDF, where its DH base frame is, neutral configuration, limits."""

    model: str
    urdf: Path
    base: Pose  # world_from_base
    neutral: tuple[float, ...]  # rad
    limits: JointLimits


@dataclass(frozen=True)
class DowelRack:
    """Dowels lie across two ribs, side by side."""

    pitch: float
    rib_height: float
    rib_width: float
    rib_spacing: float


@dataclass(frozen=True)
class PanelRack:
    """Panels stand on their long edge in slotted bases, one row behind the other."""

    pitch: float
    column_gap: float
    base_height: float
    slot_depth: float


@dataclass(frozen=True)
class BracketTray:
    """Brackets rest mouth up on a tray, in a square grid."""

    pitch: float
    height: float


@dataclass(frozen=True)
class StorageConfig:
    """How the storage area is laid out (the layout itself follows from the bill)."""

    table: str
    area: Pose  # world_from_area: the area's centre on the table top, x along the rows
    size: tuple[float, float]
    order: tuple[str, ...]
    gap: float
    dowel_rack: DowelRack
    panel_rack: PanelRack
    bracket_tray: BracketTray


@dataclass(frozen=True)
class BracketBay:
    """A row of places where brackets are put down, in a spot's or the object area's frame."""

    offset: tuple[float, float]
    pitch: float
    count: int

    def frames(self, world_from_frame: Transform) -> tuple[Transform, ...]:
        """``world_from_place`` of each place, on the surface, centred on the row."""
        start = -(self.count - 1) * self.pitch / 2
        return tuple(
            np.asarray(world_from_frame)
            @ translation(self.offset[0] + start + i * self.pitch, self.offset[1], 0.0)
            for i in range(self.count)
        )


@dataclass(frozen=True)
class SpotFixture:
    """The fixture of every build spot: a cradle rib, the zone's size, the bracket bay."""

    cradle: tuple[float, float, float]
    zone: tuple[float, float, float]
    bracket_bay: BracketBay


@dataclass(frozen=True)
class BuildSpotPlace:
    """A build spot with its pose (``world_from_spot``, on the table top)."""

    name: str
    pose: Pose


@dataclass(frozen=True)
class ObjectArea:
    """Where the object grows: a pedestal that holds the anchor; maybe built upside down.

    ``fixture`` says which elements the pedestal can hold as the anchor:
    ``resting_panel`` (a panel whose face lies in the plane the object rests on and
    covers the pedestal's top, :mod:`tmp.motion.anchors`) or ``any``.
    """

    pose: Pose  # world_from_area, on the table top at the object's centre
    upside_down: bool
    pedestal: tuple[float, float, float]
    zone: tuple[float, float, float]
    bracket_bay: BracketBay
    fixture: str = "resting_panel"  # one of FIXTURES


@dataclass(frozen=True)
class Zone:
    """An oriented box of space with a name (storage, a build spot, the object area)."""

    name: str
    center: Pose  # world_from_zone, the box's centre
    size: tuple[float, float, float]

    def contains(self, point_world: Sequence[float]) -> bool:
        """Whether a world point is inside the box."""
        p = np.linalg.inv(self.center.matrix) @ np.array([*point_world[:3], 1.0])
        return all(abs(float(p[i])) <= self.size[i] / 2 + 1e-12 for i in range(3))


@dataclass(frozen=True)
class MotionSettings:
    """How robot operations are planned and certified (``workcell.motion``).

    Distances in metres, speeds in m/s. ``approach`` is the pre-grasp and pre-place
    distance along the tool axis, ``lift`` how far a part is raised off its support,
    ``insertion`` the pre-insertion distance along the mating direction;
    ``insertion_speed`` caps the tool on the final approach of an insertion;
    ``min_clearance`` is the least distance between things that may not touch;
    ``support_margin`` is how close to its rest pose a part may touch what it leaves or
    lands on; ``zone_margin`` inflates the swept volume when it is tested against zones;
    ``gripper_speed`` is how fast the fingers close and open.
    """

    approach: float = 0.05
    lift: float = 0.05
    insertion: float = 0.05
    insertion_speed: float = 0.02
    min_clearance: float = 0.002
    support_margin: float = 0.02
    zone_margin: float = 0.02
    gripper_speed: float = 0.038


@dataclass(frozen=True)
class Workcell:
    """Everything geometric about the cell."""

    robot: RobotConfig
    tables: tuple[Table, ...]
    storage: StorageConfig
    spot_fixture: SpotFixture
    build_spots: tuple[BuildSpotPlace, ...]
    object_area: ObjectArea
    collaborative_region: Zone
    collaborative_tcp_speed: float  # m/s, the scene's top-level value
    source: str = ""
    motion: MotionSettings = MotionSettings()
    fixtures_hold: bool = False  # the scene's top-level value

    def table(self, name: str) -> Table:
        """The table called ``name``."""
        for t in self.tables:
            if t.name == name:
                return t
        raise KeyError(name)

    def spot(self, name: str) -> BuildSpotPlace:
        """The build spot called ``name``."""
        for s in self.build_spots:
            if s.name == name:
                return s
        raise KeyError(name)

    @property
    def zones(self) -> tuple[Zone, ...]:
        """Storage, each build spot, the object area (the zones of docs/design.md)."""
        st = self.storage
        height = 0.6  # storage zone: from the table top to 0.6 m above it
        storage = Zone(
            "storage", _zone_pose(st.area.matrix, height), (st.size[0], st.size[1], height)
        )
        out = [storage]
        fz = self.spot_fixture.zone
        for s in self.build_spots:
            out.append(Zone(s.name, _zone_pose(s.pose.matrix, fz[2]), fz))
        oz = self.object_area.zone
        out.append(Zone("object", _zone_pose(self.object_area.pose.matrix, oz[2]), oz))
        return tuple(out)

    def zone(self, name: str) -> Zone:
        """The zone called ``name``."""
        for z in self.zones:
            if z.name == name:
                return z
        raise KeyError(name)

    def zones_at(self, point_world: Sequence[float]) -> tuple[str, ...]:
        """The names of the zones that contain a world point."""
        return tuple(z.name for z in self.zones if z.contains(point_world))

    def tcp_speed_cap(self, point_world: Sequence[float]) -> float | None:
        """The tool speed cap (m/s) at a point: inside the collaborative region, else None."""
        return (
            self.collaborative_tcp_speed
            if self.collaborative_region.contains(point_world)
            else None
        )

    def fixtures(self) -> tuple[Block, ...]:
        """The static boxes of the cell: tables, build-spot cradles, the object pedestal."""
        out = [t.block for t in self.tables]
        cx, cy, cz = self.spot_fixture.cradle
        for s in self.build_spots:
            out.append(
                block(
                    f"{s.name}_cradle",
                    (cx, cy, cz),
                    s.pose.matrix @ translation(0, 0, cz / 2),
                    (0.35, 0.35, 0.40, 1.0),
                )
            )
        px, py, pz = self.object_area.pedestal
        out.append(
            block(
                "object_pedestal",
                (px, py, pz),
                self.object_area.pose.matrix @ translation(0, 0, pz / 2),
                (0.30, 0.30, 0.35, 1.0),
            )
        )
        return tuple(out)


def _zone_pose(world_from_surface: Transform, height: float) -> Pose:
    m = np.asarray(world_from_surface) @ translation(0, 0, height / 2)
    return Pose((float(m[0, 3]), float(m[1, 3]), float(m[2, 3])), rpy_of(m))


class _Reader:
    """Field access with errors that name the file and the field's path."""

    def __init__(self, path: str, angle_unit: str = "deg") -> None:
        self.path = path
        self.angle = math.pi / 180 if angle_unit == "deg" else 1.0

    def fail(self, field: str, problem: str) -> SceneFileError:
        return SceneFileError(self.path, field, problem)

    def mapping(self, doc: Any, field: str) -> Mapping[str, Any]:
        if not isinstance(doc, Mapping):
            raise self.fail(field, f"expected a mapping, found {type(doc).__name__}")
        return doc

    def get(self, doc: Mapping[str, Any], key: str, field: str, default: Any = ...) -> Any:
        if key not in doc:
            if default is ...:
                raise self.fail(f"{field}.{key}", "missing required field")
            return default
        return doc[key]

    def number(
        self, value: Any, field: str, *, positive: bool = False, nonneg: bool = False
    ) -> float:
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise self.fail(field, f"expected a number, found {value!r}")
        if positive and value <= 0:
            raise self.fail(field, f"expected a positive number, found {value!r}")
        if nonneg and value < 0:
            raise self.fail(field, f"expected a number >= 0, found {value!r}")
        return float(value)

    def numbers(self, value: Any, field: str, n: int, **kw: bool) -> tuple[float, ...]:
        if not isinstance(value, list | tuple) or len(value) != n:
            raise self.fail(field, f"expected a list of {n} numbers, found {value!r}")
        return tuple(self.number(v, f"{field}[{i}]", **kw) for i, v in enumerate(value))

    def vec2(self, value: Any, field: str, **kw: bool) -> tuple[float, float]:
        a, b = self.numbers(value, field, 2, **kw)
        return (a, b)

    def vec3(self, value: Any, field: str, **kw: bool) -> tuple[float, float, float]:
        a, b, c = self.numbers(value, field, 3, **kw)
        return (a, b, c)

    def pose(self, value: Any, field: str) -> Pose:
        doc = self.mapping(value, field)
        unknown = set(doc) - {"xyz", "rpy"}
        if unknown:
            raise self.fail(
                f"{field}.{sorted(unknown)[0]}", "unknown field (a pose has xyz and rpy)"
            )
        xyz = self.vec3(self.get(doc, "xyz", field), f"{field}.xyz")
        roll, pitch, yaw = self.vec3(doc.get("rpy", [0, 0, 0]), f"{field}.rpy")
        return Pose(xyz, (roll * self.angle, pitch * self.angle, yaw * self.angle))


def load_workcell(scene: Scene | str | Path | None = None) -> Workcell:
    """Read the ``workcell:`` section of a scene (default: ``scenes/default.yaml``).

    Raises
    ------
    SceneFileError
        When the section, or one of its fields, is missing or wrong; the message names
        the file and the field's path (``workcell.storage.area.size[1]``).
    """
    if scene is None:
        scene = load_scene(DEFAULT_SCENE)
    elif not isinstance(scene, Scene):
        scene = load_scene(scene)
    return workcell_from_document(
        scene.raw, scene.path, scene.collaborative_tcp_speed, scene.fixtures_hold
    )


def workcell_from_document(
    doc: Mapping[str, Any],
    path: str = "<scene>",
    collaborative_tcp_speed: float | None = None,
    fixtures_hold: bool = False,
) -> Workcell:
    """A :class:`Workcell` from a parsed scene document (see :func:`load_workcell`)."""
    r = _Reader(path)
    top = r.mapping(doc, "")
    w = r.mapping(r.get(top, "workcell", ""), "workcell")
    units = r.mapping(w.get("units", {"length": "m", "angle": "deg"}), "workcell.units")
    if units.get("length", "m") != "m":
        raise r.fail(
            "workcell.units.length", f"only metres are supported, found {units.get('length')!r}"
        )
    if units.get("angle", "deg") not in ("deg", "rad"):
        raise r.fail("workcell.units.angle", f"expected deg or rad, found {units.get('angle')!r}")
    r = _Reader(path, units.get("angle", "deg"))
    robot = _robot(r, r.mapping(r.get(w, "robot", "workcell"), "workcell.robot"))
    tables = _tables(r, r.get(w, "tables", "workcell"))
    names = [t.name for t in tables]
    storage = _storage(r, r.mapping(r.get(w, "storage", "workcell"), "workcell.storage"), names)
    fixture = _spot_fixture(r, r.mapping(r.get(w, "build_spot", "workcell"), "workcell.build_spot"))
    spots = _spots(r, top)
    area = _object_area(r, r.mapping(r.get(w, "object_area", "workcell"), "workcell.object_area"))
    region = _collaborative(
        r,
        r.mapping(r.get(w, "collaborative_region", "workcell"), "workcell.collaborative_region"),
        tables,
    )
    speed = collaborative_tcp_speed
    if speed is None:
        speed = r.number(
            top.get("collaborative_tcp_speed", 0.25), "collaborative_tcp_speed", positive=True
        )
    motion = _motion(r, r.mapping(w.get("motion", {}), "workcell.motion"))
    return Workcell(
        robot,
        tables,
        storage,
        fixture,
        spots,
        area,
        region,
        float(speed),
        path,
        motion,
        bool(fixtures_hold),
    )


def _motion(r: _Reader, d: Mapping[str, Any]) -> MotionSettings:
    f = "workcell.motion"
    known = {fl.name: fl.default for fl in fields(MotionSettings)}
    unknown = sorted(set(d) - set(known))
    if unknown:
        raise r.fail(f"{f}.{unknown[0]}", f"unknown field (known: {', '.join(known)})")
    values = {k: r.number(d.get(k, v), f"{f}.{k}", positive=True) for k, v in known.items()}
    return MotionSettings(**values)


def _robot(r: _Reader, d: Mapping[str, Any]) -> RobotConfig:
    f = "workcell.robot"
    model = r.get(d, "model", f)
    if model != "ur5e":
        raise r.fail(f"{f}.model", f"only ur5e is modelled, found {model!r}")
    urdf_value = r.get(d, "urdf", f)
    if not isinstance(urdf_value, str):
        raise r.fail(f"{f}.urdf", "expected a path relative to the repository")
    urdf = (REPO / urdf_value).resolve()
    base = r.pose(r.get(d, "base", f), f"{f}.base")
    neutral = tuple(v * r.angle for v in r.numbers(r.get(d, "neutral", f), f"{f}.neutral", 6))
    lim = r.mapping(r.get(d, "limits", f), f"{f}.limits")

    def per_joint(key: str) -> tuple[float, ...]:
        value = r.get(lim, key, f"{f}.limits")
        if isinstance(value, list):
            values = r.numbers(value, f"{f}.limits.{key}", 6, positive=True)
        else:
            values = (r.number(value, f"{f}.limits.{key}", positive=True),) * 6
        return tuple(v * r.angle for v in values)

    position, velocity, acceleration = (
        per_joint("position"),
        per_joint("velocity"),
        per_joint("acceleration"),
    )
    limits = JointLimits(tuple(-v for v in position), position, velocity, acceleration, JOINT_NAMES)
    if not limits.within(neutral):
        raise r.fail(f"{f}.neutral", "outside the position limits")
    return RobotConfig("ur5e", urdf, base, neutral, limits)


def _tables(r: _Reader, value: Any) -> tuple[Table, ...]:
    if not isinstance(value, list) or not value:
        raise r.fail("workcell.tables", "expected a non-empty list")
    out: list[Table] = []
    for i, t in enumerate(value):
        f = f"workcell.tables[{i}]"
        d = r.mapping(t, f)
        name = r.get(d, "name", f)
        if not isinstance(name, str) or not name or any(x.name == name for x in out):
            raise r.fail(f"{f}.name", f"expected a new non-empty name, found {name!r}")
        center = r.vec2(r.get(d, "center", f), f"{f}.center")
        size = r.vec2(r.get(d, "size", f), f"{f}.size", positive=True)
        height = r.number(r.get(d, "height", f), f"{f}.height", positive=True)
        out.append(Table(name, center, size, height))
    return tuple(out)


def _storage(r: _Reader, d: Mapping[str, Any], tables: Sequence[str]) -> StorageConfig:
    f = "workcell.storage"
    table = r.get(d, "table", f)
    if table not in tables:
        raise r.fail(f"{f}.table", f"unknown table {table!r} (tables: {', '.join(tables)})")
    area_doc = r.mapping(r.get(d, "area", f), f"{f}.area")
    area = r.pose(r.get(area_doc, "pose", f"{f}.area"), f"{f}.area.pose")
    size = r.vec2(r.get(area_doc, "size", f"{f}.area"), f"{f}.area.size", positive=True)
    order = d.get("order", list(SECTION_ORDER))
    if not isinstance(order, list) or sorted(order) != sorted(SECTION_ORDER):
        raise r.fail(
            f"{f}.order", f"expected each of {', '.join(SECTION_ORDER)} once, found {order!r}"
        )
    gap = r.number(d.get("gap", 0.02), f"{f}.gap", nonneg=True)

    def section(key: str, fields: Sequence[str]) -> dict[str, float]:
        doc = r.mapping(r.get(d, key, f), f"{f}.{key}")
        return {
            k: r.number(r.get(doc, k, f"{f}.{key}"), f"{f}.{key}.{k}", positive=True)
            for k in fields
        }

    dowels = DowelRack(**section("dowel_rack", ("pitch", "rib_height", "rib_width", "rib_spacing")))
    panels = PanelRack(
        **section("panel_rack", ("pitch", "column_gap", "base_height", "slot_depth"))
    )
    trays = BracketTray(**section("bracket_tray", ("pitch", "height")))
    return StorageConfig(str(table), area, size, tuple(order), gap, dowels, panels, trays)


def _bay(r: _Reader, value: Any, f: str) -> BracketBay:
    d = r.mapping(value, f)
    offset = r.vec2(r.get(d, "offset", f), f"{f}.offset")
    pitch = r.number(r.get(d, "pitch", f), f"{f}.pitch", positive=True)
    count = r.get(d, "count", f)
    if isinstance(count, bool) or not isinstance(count, int) or count < 0:
        raise r.fail(f"{f}.count", f"expected a whole number >= 0, found {count!r}")
    return BracketBay(offset, pitch, count)


def _spot_fixture(r: _Reader, d: Mapping[str, Any]) -> SpotFixture:
    f = "workcell.build_spot"
    cradle = r.vec3(r.get(d, "cradle", f), f"{f}.cradle", positive=True)
    zone = r.vec3(r.get(d, "zone", f), f"{f}.zone", positive=True)
    return SpotFixture(cradle, zone, _bay(r, r.get(d, "bracket_bay", f), f"{f}.bracket_bay"))


def _spots(r: _Reader, top: Mapping[str, Any]) -> tuple[BuildSpotPlace, ...]:
    spots = top.get("build_spots", [])
    if not isinstance(spots, list):
        raise r.fail("build_spots", "expected a list")
    out = []
    for i, s in enumerate(spots):
        d = r.mapping(s, f"build_spots[{i}]")
        out.append(
            BuildSpotPlace(
                str(r.get(d, "name", f"build_spots[{i}]")),
                r.pose(r.get(d, "pose", f"build_spots[{i}]"), f"build_spots[{i}].pose"),
            )
        )
    return tuple(out)


def _object_area(r: _Reader, d: Mapping[str, Any]) -> ObjectArea:
    f = "workcell.object_area"
    pose = r.pose(r.get(d, "pose", f), f"{f}.pose")
    upside = d.get("upside_down", False)
    if not isinstance(upside, bool):
        raise r.fail(f"{f}.upside_down", "expected true or false")
    pedestal = r.vec3(r.get(d, "pedestal", f), f"{f}.pedestal", positive=True)
    zone = r.vec3(r.get(d, "zone", f), f"{f}.zone", positive=True)
    bay = _bay(r, r.get(d, "bracket_bay", f), f"{f}.bracket_bay")
    fixture = d.get("fixture", FIXTURES[0])
    if fixture not in FIXTURES:
        raise r.fail(f"{f}.fixture", f"expected {' or '.join(FIXTURES)}, found {fixture!r}")
    return ObjectArea(pose, upside, pedestal, zone, bay, str(fixture))


def _collaborative(r: _Reader, d: Mapping[str, Any], tables: Sequence[Table]) -> Zone:
    f = "workcell.collaborative_region"
    name = r.get(d, "table", f)
    table = next((t for t in tables if t.name == name), None)
    if table is None:
        raise r.fail(f"{f}.table", f"unknown table {name!r}")
    height = r.number(r.get(d, "height", f), f"{f}.height", positive=True)
    center = Pose((table.center[0], table.center[1], table.height + height / 2))
    return Zone("collaborative", center, (table.size[0], table.size[1], height))
