"""The geometry bridge: from a task and its design to the motion layer's terms.

:func:`object_geometry` takes a task (with a ``layout``) and one of its designs and
returns a frozen :class:`ObjectGeometry`: every structural component and every bracket
instance with its :class:`~tmp.motion.components.ComponentSpec` and its pose in the
assembled object (``object_from_part``), the socket and slot sites of every connection,
the storage parts, the object's resting height and its flats. The functions
:func:`element_parts`, :func:`element_at_spot` and :func:`element_in_object` place an
element (a body with the brackets it hosts, or a flat: a body with member components)
in the world; :func:`bay_index` gives a bracket its place in a bracket bay. Pure numpy.

Names. Every part is named once, in :func:`object_geometry`: a structural component by
its layout name (``P``, ``D_1``), a bracket by its design name (``T1``, ``S90_3``),
which are the names recipes use. The storage parts (:attr:`ObjectGeometry.parts`) carry
the same names, in the bill of materials' order of kinds and, within a kind, in layout
(components) or design (brackets) order, so ``layout_storage(geometry.parts, ...)``
gives each part's slot by that name.

Specs. A structural kind becomes a dowel or a panel spec with the kind's attach points
(``component_from_plain``). A bracket type named as in the model set whose box agrees
with the model set's (within 1 mm) is :data:`~tmp.motion.components.HRC_BRACKETS`'s
spec; any other is a box of the task's size, grasped at its centre.

Component poses. ``object_from_component`` is the layout's ``xyz`` and ``rpy`` (degrees,
fixed axes x, then y, then z: ``Rz Ry Rx``, as ``asp.geometry`` reads it).

Sites. One :class:`Site` per connection: the attach point's position in the object and
the direction(s) in which its component moves to seat it there (the component's
configuration's insertions, the main one first), turned into the object frame.

Bracket poses (``object_from_bracket``), rules in this order; *approximate* where the
model set's geometry is not known:

1. **Position and axis from the primary socket.** A bracket's socket connections are
   those of a ``socket`` slot that hold a dowel; the primary one is the first of
   ``socket``, ``socket down``, ``socket up``, then the others by name. The bracket's
   socket axis lies along the dowel's axis, signed as the dowel's end moves to go in
   (a ``top`` end moves along the dowel's +z), and the dowel's end sits
   :data:`SOCKET_DEPTH` (25.4 mm, the model set's socket depth) inside the socket's
   mouth: at the socket's *seat* (:class:`BracketModel`). Every model-set socket opens
   at the box's -z face and the dowel goes in along +z, except the upper sockets of
   S90, S180, CL and CR (mouth at +z, in along -z) and CB's side socket (mouth at +y,
   in along -y). The socket axes come from the STLs (``HRC_SOCKETS``; CL and CR's
   lower sockets and CB's elbow from hrc_model_set.md §1.3); a bracket known only by
   its box has its sockets on the box's axis. Approximate: the CL/CR upper socket's
   15° tilt and the bracket's own tolerances are not modelled (the upper socket is
   taken as coaxial, 9.677 mm above the lower seat, as on the S90).
2. **Roll about the axis**, the first of these that applies:

   a. a second socket whose dowel makes more than 30° with the axis (CB's elbow): the
      bracket turns so that socket's entry direction points along that dowel's;
   b. the panels in its slots (corner and edge slots): the bracket turns so that its
      *inward* direction (from the socket axis towards where the slotted panels lie:
      ``(1, 1)/√2`` on T, S90, CL, CR, whose L-wall runs along the box's -x and -y
      edges; ``+y`` on T180 and S180, whose straight wall is on the -y edge) points
      opposite the sum of the panels' insertion directions (a corner slides outwards
      into its slot, so the panel lies inwards). The box then lies over the panel's
      corner, the corner attach point inside the box, and its edges along the panel's;
   c. otherwise (a foot): the bracket's x follows the primary dowel's x (the object's x
      or y when that is along the axis).

3. **A bracket with no socket connection** (none ships): the box is centred on the
   mean of its attach points, its z along the mean normal of the panels it holds
   (signs chosen to agree with the first, then turned to point up), or the mean
   insertion direction when it holds no panel, rolled by rule 2b or 2c.

With these rules, on the four shipped tasks, every attach point a bracket joins lies
inside its box (within 2 mm; tests/tmp/motion/test_layout.py).

The element at a spot. An element rests with its body on a build spot's cradle
(:func:`~tmp.motion.placements.world_from_spot_component`), turned by ``turn`` about
the body's own z (a panel about its normal, a dowel rolled about its axis):
``world_from_body = rest_pose @ rot_z(turn)``; every hosted bracket and every member of
a flat keeps its pose relative to the body in the object,
``body_from_x = inverse(object_from_body) @ object_from_x``.

The resting height is the highest point of the structural components' boxes in the
object frame (:func:`~tmp.motion.placements.resting_height`): for the table, the top
panel's upper face. The brackets' boxes can reach above it (a T's top layer covers the
panel's corner by 3.3 mm): :attr:`ObjectGeometry.bracket_height` says how far.

Examples
--------
>>> from tmp.motion.cell import REPO
>>> table = load_geometry(REPO / "tasks" / "table.yaml")
>>> [p.name for p in table.components]
['P', 'D_1', 'D_2', 'D_3', 'D_4']
>>> [round(float(v), 4) for v in table.object_from("T1")[:3, 3]]  # box centre, under P
[0.087, 0.0621, 0.1477]
>>> round(table.resting_height, 4)  # the top panel's upper face
0.1619
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tmp.errors import MotionError
from tmp.motion.components import (
    HRC_BRACKETS,
    HRC_SOCKETS,
    ComponentSpec,
    Part,
    SocketSite,
    bracket,
    component_from_plain,
)
from tmp.motion.errors import ComponentError
from tmp.motion.placements import resting_height as _resting_height
from tmp.motion.placements import world_from_object as _world_from_object
from tmp.motion.placements import world_from_spot_component
from tmp.motion.transforms import Rows, Transform, from_xyz_rpy, inverse, rot_z, rows

if TYPE_CHECKING:
    from asp.design import Design
    from asp.recipes import Element, Recipe
    from asp.task import BracketType, ComponentKind, Task
    from tmp.motion.cell import BracketBay, ObjectArea, Workcell

Vec3 = tuple[float, float, float]

SOCKET_DEPTH = 0.0254  # m: a dowel goes 1" into a model-set socket
S90_UPPER_SEAT = 0.009677  # m: from the lower socket's seat to the upper one's (S90: 35.077 - 25.4)
SIZE_MATCH = 0.001  # m: a task's bracket box within this of the model set's is the model set's
SECOND_SOCKET_ANGLE = math.radians(30.0)  # a second socket further off the axis fixes the roll
PRIMARY_SLOTS = ("socket", "socket down", "socket up")


class LayoutError(MotionError, ValueError):
    """The task or design cannot be turned into poses; names the task file and the part."""


class BayFullError(LayoutError):
    """A host has more brackets than its bracket bay has places."""


# --------------------------------------------------------------------------- records


def _vec(v: Iterable[float]) -> Vec3:
    a, b, c = (float(x) for x in v)
    return (a, b, c)


@dataclass(frozen=True)
class PlacedPart:
    """One part of the object: a structural component or a bracket, with its pose."""

    name: str  # the layout name (components) or the design name (brackets)
    role: str  # "component" or "bracket"
    kind: str  # the structural kind or the bracket type
    spec: ComponentSpec
    object_from_part: Rows  # 4x4 rows

    @property
    def matrix(self) -> Transform:
        """``object_from_part`` as a 4x4 array."""
        return np.array(self.object_from_part)

    @property
    def part(self) -> Part:
        """The physical piece, as storage knows it."""
        return Part(self.name, self.spec)


@dataclass(frozen=True)
class Site:
    """A connection's place in the object: ``bracket``'s ``slot`` holds an attach point.

    ``position`` is the attach point in the object frame; ``insertions`` the directions,
    in the object frame, in which the component moves to seat it (the main one first).
    """

    bracket: str
    bracket_type: str
    slot: str
    component: str
    attach_point: str
    position: Vec3
    insertions: tuple[Vec3, ...]

    @property
    def insertion(self) -> Vec3:
        """The main insertion direction (object frame)."""
        return self.insertions[0]


@dataclass(frozen=True)
class SocketSeat:
    """A socket in the bracket frame: where the dowel's end sits once in, and the
    direction in which the dowel moves to go in."""

    seat: Vec3
    entry: Vec3


@dataclass(frozen=True)
class BracketModel:
    """What the pose rules use of a bracket type: its sockets and its inward direction.

    ``inward`` (bracket frame, normal to z) points from the socket axis towards where the
    panels held in its slots lie; None for a bracket without plywood slots.
    """

    kind: str
    sockets: tuple[tuple[str, SocketSeat], ...]
    inward: Vec3 | None

    def socket(self, slot: str) -> SocketSeat | None:
        """The socket of slot ``slot``, or None."""
        return next((s for name, s in self.sockets if name == slot), None)


@dataclass(frozen=True)
class BuildUnit:
    """What is built at one spot and moved as one: a body, the other members of its flat
    (none for a single element), and the brackets they host, in bay order."""

    body: str
    members: tuple[str, ...]
    brackets: tuple[str, ...]

    @property
    def components(self) -> tuple[str, ...]:
        """The body, then the other members."""
        return (self.body, *self.members)

    @classmethod
    def of(cls, element: Element | BuildUnit) -> BuildUnit:
        """The unit of a recipe's element (its body and hosted brackets)."""
        if isinstance(element, BuildUnit):
            return element
        return cls(element.body, (), tuple(sorted(element.brackets, key=natural_key)))


@dataclass(frozen=True)
class ObjectGeometry:
    """The assembled object in the motion layer's terms (see the module docstring)."""

    task: str  # the task's name
    path: str  # the task file
    components: tuple[PlacedPart, ...]  # structural, in layout order
    brackets: tuple[PlacedPart, ...]  # in design order
    sites: tuple[Site, ...]  # one per connection, in design order
    resting_height: float  # m, object frame: the structural components' highest point
    bracket_height: float  # m, object frame: the highest point of any part's box
    flats: tuple[tuple[str, tuple[str, ...]], ...]  # (base, every member), sorted
    parts: tuple[Part, ...]  # the storage parts, named as above

    def fail(self, what: str) -> LayoutError:
        """A :class:`LayoutError` naming the task file."""
        return LayoutError(f"{self.path}: {what}")

    def placed(self, name: str) -> PlacedPart:
        """The component or bracket called ``name``."""
        for p in self.components + self.brackets:
            if p.name == name:
                return p
        raise self.fail(f"no component or bracket called {name!r}")

    def object_from(self, name: str) -> Transform:
        """``object_from_part`` of the component or bracket called ``name``."""
        return self.placed(name).matrix

    def spec(self, name: str) -> ComponentSpec:
        """The spec of the component or bracket called ``name``."""
        return self.placed(name).spec

    def sites_of(self, name: str) -> tuple[Site, ...]:
        """The sites of a bracket, or of a structural component."""
        self.placed(name)
        return tuple(s for s in self.sites if name in (s.bracket, s.component))

    def body_from(self, body: str, name: str) -> Transform:
        """``body_from_x``: part ``name``'s pose relative to ``body``, as in the object."""
        return inverse(self.object_from(body)) @ self.object_from(name)

    def top_down(self) -> tuple[PlacedPart, ...]:
        """The structural components from the highest centre down (ties in layout order):
        the order in which an object built upside down goes together layer by layer."""
        return tuple(sorted(self.components, key=lambda p: -round(p.object_from_part[2][3], 9)))

    def flat_of(self, component: str) -> tuple[str, tuple[str, ...]] | None:
        """The flat ``(base, members)`` that ``component`` belongs to, or None."""
        return next((f for f in self.flats if component in f[1]), None)

    def unit(self, recipe: Recipe, body: str) -> BuildUnit:
        """The unit built around ``body`` under a recipe: its element, or its whole flat
        (the base as the body, the other members, every bracket any of them hosts)."""
        self.placed(body)
        flat = self.flat_of(body)
        comps = [body] if flat is None else [flat[0], *(m for m in flat[1] if m != flat[0])]
        hosted = tuple(sorted((b for b, h in recipe.hosts if h in comps), key=natural_key))
        return BuildUnit(comps[0], tuple(comps[1:]), hosted)

    def units(self, recipe: Recipe) -> tuple[BuildUnit, ...]:
        """Every unit of a recipe: one per element, a flat's members merged into one."""
        out: list[BuildUnit] = []
        seen: set[str] = set()
        for c in self.components:
            if c.name in seen:
                continue
            u = self.unit(recipe, c.name)
            seen.update(u.components)
            out.append(u)
        return tuple(out)

    def world_from_object(self, area: ObjectArea) -> Transform:
        """Where the object stands in an object area, resting on :attr:`resting_height`."""
        return _world_from_object(area, self.resting_height)


def natural_key(name: str) -> tuple:
    """Sort key reading digit runs as numbers: ``T2`` before ``T10``."""
    return tuple(int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name))


# --------------------------------------------------------------------------- bracket models


def _unit(v: Sequence[float]) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    return a / np.linalg.norm(a)


def _coaxial(
    size: Vec3, axis_xy: tuple[float, float], upper: float | None
) -> tuple[tuple[str, SocketSeat], ...]:
    """A lower socket (mouth at -z) and, if ``upper`` is given, an upper one."""
    lower_z = -size[2] / 2 + SOCKET_DEPTH
    lower = SocketSeat((axis_xy[0], axis_xy[1], lower_z), (0.0, 0.0, 1.0))
    if upper is None:
        return (("socket", lower),)
    up = SocketSeat((axis_xy[0], axis_xy[1], upper), (0.0, 0.0, -1.0))
    return (("socket down", lower), ("socket up", up))


def _model_set() -> dict[str, BracketModel]:
    corner = _vec(_unit((1.0, 1.0, 0.0)))
    edge = (0.0, 1.0, 0.0)
    out: dict[str, BracketModel] = {}
    for kind in ("F", "T", "T180"):
        spec = HRC_BRACKETS[kind]
        socks = _coaxial(spec.size, HRC_SOCKETS[kind].axis_xy, None)
        out[kind] = BracketModel(kind, socks, {"F": None, "T": corner, "T180": edge}[kind])
    for kind in ("S90", "S180"):
        spec = HRC_BRACKETS[kind]
        upper = spec.size[2] / 2 - SOCKET_DEPTH
        socks = _coaxial(spec.size, HRC_SOCKETS[kind].axis_xy, upper)
        out[kind] = BracketModel(kind, socks, corner if kind == "S90" else edge)
    # CL and CR: the lower socket from hrc_model_set.md §1.3, in the box's frame (the
    # STL's x, -z from the box centre); the upper socket taken as coaxial (no tilt).
    chair_axes = {
        "CR": ((10.34 - 41.168 / 2) / 1000, -(30.49 - 46.445 / 2) / 1000),
        "CL": ((16.99 - 47.820 / 2) / 1000, -(30.48 - 41.168 / 2) / 1000),
    }
    for kind, axis in chair_axes.items():
        spec = HRC_BRACKETS[kind]
        upper = -spec.size[2] / 2 + SOCKET_DEPTH + S90_UPPER_SEAT
        out[kind] = BracketModel(kind, _coaxial(spec.size, axis, upper), corner)
    # CB: an elbow. Socket A (STL +y at x, z = 9.525, 40.0) is our +z at y = -15.6 mm;
    # socket B (STL +z at x, y = 9.525, 40.0) enters along our -y at z = +15.6 mm.
    h = HRC_BRACKETS["CB"].size[2] / 2
    c = 0.040 - h
    out["CB"] = BracketModel(
        "CB",
        (
            ("socket down", SocketSeat((0.0, -c, -h + SOCKET_DEPTH), (0.0, 0.0, 1.0))),
            ("socket side", SocketSeat((0.0, h - SOCKET_DEPTH, c), (0.0, -1.0, 0.0))),
        ),
        edge,  # the panel lies towards +y (and -z): its projection normal to z
    )
    return out


MODEL_SET_BRACKETS: dict[str, BracketModel] = _model_set()


def _is_model_set(btype: BracketType) -> bool:
    known = HRC_BRACKETS.get(btype.name)
    return known is not None and all(
        abs(a - b) <= SIZE_MATCH for a, b in zip(known.size, btype.size, strict=True)
    )


def bracket_spec(btype: BracketType) -> ComponentSpec:
    """A bracket type's spec: the model set's when it is one, else its box."""
    if _is_model_set(btype):
        return HRC_BRACKETS[btype.name]
    x, y, z = btype.size
    return bracket(btype.name, (x, y, z), SocketSite((0.0, 0.0), -1, min(x, y)))


def bracket_model(btype: BracketType) -> BracketModel:
    """The sockets and inward direction the pose rules use (see the module docstring)."""
    if _is_model_set(btype):
        model = MODEL_SET_BRACKETS[btype.name]
        return BracketModel(
            btype.name,
            tuple((n, s) for n, s in model.sockets if btype.slot(n) is not None),
            model.inward,
        )
    x, y, z = btype.size
    depth = min(SOCKET_DEPTH, z)
    socks = []
    for s in btype.slots:
        if s.kind != "socket":
            continue
        if s.name == "socket up":
            socks.append((s.name, SocketSeat((0.0, 0.0, z / 2 - depth), (0.0, 0.0, -1.0))))
        else:
            socks.append((s.name, SocketSeat((0.0, 0.0, -z / 2 + depth), (0.0, 0.0, 1.0))))
    kinds = {s.kind for s in btype.slots}
    inward = (
        _vec(_unit((1.0, 1.0, 0.0)))
        if "corner" in kinds
        else (0.0, 1.0, 0.0)
        if "edge" in kinds
        else None
    )
    return BracketModel(btype.name, tuple(socks), inward)


# --------------------------------------------------------------------------- building


def _component_spec(task: Task, kind: ComponentKind) -> ComponentSpec:
    points = {
        a.name: {"position": list(a.position), "insertion": list(a.insertion)}
        for a in kind.attach_points
    }
    if kind.shape == "dowel":
        dims = {"length": kind.dimensions[0], "diameter": kind.dimensions[1]}
    else:
        dims = {"size": list(kind.dimensions)}
    try:
        return component_from_plain(kind.name, kind.shape, {**dims, "attach_points": points})
    except ComponentError as exc:
        raise LayoutError(f"{task.path}: component kind {kind.name}: {exc}") from None


def _check_names(task: Task, design: Design) -> None:
    """The one place names are checked: layout names for components, design names for
    brackets, all distinct, the design's components exactly the layout's."""
    if task.layout is None:
        raise LayoutError(
            f"{task.path}: the task has no layout: the motion layer needs each component's "
            "pose in the object (docs/task-format.md, Layout)"
        )
    placed = [p.name for p in task.layout]
    comps = [n for n, _k, _c in design.components]
    missing = [c for c in comps if c not in placed]
    if missing:
        raise LayoutError(
            f"{task.path}: component {missing[0]} of the design has no pose in the layout"
        )
    extra = [p for p in placed if p not in comps]
    if extra:
        raise LayoutError(f"{task.path}: layout component {extra[0]} is not in the design")
    seen: set[str] = set()
    for name in comps + [b for b, _t in design.brackets]:
        if name in seen:
            raise LayoutError(f"{task.path}: two parts are called {name!r}")
        seen.add(name)
    types = {b.name for b in task.brackets}
    for b, t in design.brackets:
        if t not in types:
            raise LayoutError(f"{task.path}: bracket {b} has type {t!r}, which the task lacks")


def _sites(
    task: Task, design: Design, poses: dict[str, Transform], specs: dict[str, ComponentSpec]
) -> tuple[Site, ...]:
    out = []
    for conn in design.connections:
        cfg = next(c for c in task.configurations if c.name == design.config_of(conn.component))
        attach = next((a for a in cfg.attach if a.attach_point == conn.attach_point), None)
        if attach is None:
            raise LayoutError(
                f"{task.path}: bracket {conn.bracket} holds {conn.component}.{conn.attach_point}, "
                f"which configuration {cfg.name} does not attach"
            )
        try:
            ap = specs[conn.component].attach_point(conn.attach_point)
        except ComponentError as exc:
            raise LayoutError(f"{task.path}: bracket {conn.bracket}: {exc}") from None
        m = poses[conn.component]
        position = m[:3, :3] @ np.asarray(ap.position) + m[:3, 3]
        dirs = tuple(_vec(_unit(m[:3, :3] @ np.asarray(v))) for v in attach.insertions)
        out.append(
            Site(
                conn.bracket,
                design.type_of(conn.bracket),
                conn.slot,
                conn.component,
                conn.attach_point,
                _vec(position),
                dirs,
            )
        )
    return tuple(out)


def _slot_order(slot: str) -> tuple[int, str]:
    return (PRIMARY_SLOTS.index(slot) if slot in PRIMARY_SLOTS else len(PRIMARY_SLOTS), slot)


def _perp(v: np.ndarray, z: np.ndarray) -> np.ndarray:
    return v - z * float(v @ z)


def _frame(z: np.ndarray, local: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The rotation with this z whose ``local`` (normal to z) points along ``target``."""
    t = _unit(_perp(target, z))
    u = np.array([local[0], local[1]]) / math.hypot(local[0], local[1])
    x = u[0] * t - u[1] * np.cross(z, t)
    return np.column_stack([x, np.cross(z, x), z])


def _fallback_x(z: np.ndarray, hint: np.ndarray) -> np.ndarray:
    for v in (hint, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
        if np.linalg.norm(_perp(v, z)) > 1e-6:
            return v
    raise AssertionError("unreachable: x and y cannot both be along z")


def _dowel_entry(
    site: Site, poses: dict[str, Transform], specs: dict[str, ComponentSpec]
) -> np.ndarray:
    """The direction (object frame) in which a dowel's end moves into its socket: along
    the dowel's axis, signed as the attach point's insertion (or its end) along it."""
    ap = specs[site.component].attach_point(site.attach_point)
    sign = float(np.sign(ap.insertion[2]) or np.sign(ap.position[2]) or 1.0)
    return sign * poses[site.component][:3, 2]


def _roll(
    z: np.ndarray,
    model: BracketModel,
    others: Sequence[tuple[SocketSeat, np.ndarray]],
    inward: np.ndarray | None,
    hint: np.ndarray,
) -> np.ndarray:
    """The bracket's rotation about ``z`` by rule 2 (module docstring)."""
    off = math.sin(SECOND_SOCKET_ANGLE)
    for seat, entry in others:  # 2a: a second socket well off the axis
        local = np.asarray(seat.entry)
        if math.hypot(local[0], local[1]) > off and np.linalg.norm(_perp(entry, z)) > off:
            return _frame(z, local, entry)
    if (  # 2b: the panels in its slots
        model.inward is not None and inward is not None and np.linalg.norm(_perp(inward, z)) > 1e-6
    ):
        return _frame(z, np.asarray(model.inward), inward)
    return _frame(z, np.array([1.0, 0.0, 0.0]), _fallback_x(z, hint))  # 2c


def _bracket_pose(
    task: Task,
    name: str,
    model: BracketModel,
    sites: Sequence[Site],
    poses: dict[str, Transform],
    specs: dict[str, ComponentSpec],
) -> Transform:
    """``object_from_bracket`` by the rules of the module docstring."""
    sockets = sorted(
        (
            s
            for s in sites
            if s.slot.split(" ")[0] == "socket"
            and specs[s.component].shape == "dowel"
            and model.socket(s.slot) is not None
        ),
        key=lambda s: _slot_order(s.slot),
    )
    slotted = [s for s in sites if s not in sockets]
    inward = -np.sum([np.asarray(s.insertion) for s in slotted], axis=0) if slotted else None
    out = np.eye(4)
    if sockets:  # rule 1: the primary socket
        primary = sockets[0]
        seat = model.socket(primary.slot)
        assert seat is not None
        if abs(seat.entry[2]) < 0.5:
            raise LayoutError(
                f"{task.path}: bracket {name}: its primary socket {primary.slot!r} "
                "does not run along the box's z"
            )
        z = _dowel_entry(primary, poses, specs) * float(np.sign(seat.entry[2]))
        others = []
        for s in sockets[1:]:
            other = model.socket(s.slot)
            assert other is not None
            others.append((other, _dowel_entry(s, poses, specs)))
        rot = _roll(z, model, others, inward, poses[primary.component][:3, 0])
        out[:3, :3] = rot
        out[:3, 3] = np.asarray(primary.position) - rot @ np.asarray(seat.seat)
        return out
    # rule 3: no socket
    normals = [poses[s.component][:3, 2] for s in sites if specs[s.component].shape == "panel"]
    if normals:
        z = np.sum([n if n @ normals[0] >= 0 else -n for n in normals], axis=0)
    else:
        z = np.sum([np.asarray(s.insertion) for s in sites], axis=0)
    z = _unit(z) if np.linalg.norm(z) > 1e-9 else np.array([0.0, 0.0, 1.0])
    if z[2] < 0:
        z = -z
    out[:3, :3] = _roll(z, model, (), inward, poses[sites[0].component][:3, 0])
    out[:3, 3] = np.mean([s.position for s in sites], axis=0)
    return out


def _box_top(spec: ComponentSpec, m: Transform) -> float:
    half = np.asarray(spec.size) / 2
    return float(m[2, 3] + np.abs(m[:3, :3])[2] @ half)


def object_geometry(task: Task, design: Design) -> ObjectGeometry:
    """The object of a task and one of its designs, in the motion layer's terms.

    Raises
    ------
    LayoutError
        When the task has no layout, the design names a component the layout does not
        place (or the other way round), two parts share a name, a bracket's type is
        unknown, or a kind cannot be modelled; the message names the task file and the
        component or bracket.
    """
    _check_names(task, design)
    assert task.layout is not None
    kinds = {k.name: _component_spec(task, k) for k in task.components}
    poses: dict[str, Transform] = {}
    specs: dict[str, ComponentSpec] = {}
    comps = []
    for pl in task.layout:
        m = from_xyz_rpy(pl.xyz, tuple(math.radians(a) for a in pl.rpy))
        poses[pl.name], specs[pl.name] = m, kinds[pl.component]
        comps.append(PlacedPart(pl.name, "component", pl.component, kinds[pl.component], rows(m)))
    sites = _sites(task, design, poses, specs)
    brackets = []
    for name, btype_name in design.brackets:
        btype = task.bracket(btype_name)
        spec = bracket_spec(btype)
        mine = [s for s in sites if s.bracket == name]
        m = _bracket_pose(task, name, bracket_model(btype), mine, poses, specs)
        brackets.append(PlacedPart(name, "bracket", btype_name, spec, rows(m)))
    rest = _resting_height((p.spec, p.matrix) for p in comps)
    top = max([rest, *(_box_top(p.spec, p.matrix) for p in brackets)])
    from tmp.mating import flat_units  # lazily: it loads the scheduler's model

    groups: dict[str, list[str]] = {}
    for member, base in flat_units(design).items():
        groups.setdefault(base, []).append(member)
    flats = tuple(sorted((b, tuple(sorted(ms, key=natural_key))) for b, ms in groups.items()))
    bill = [item for item, _n in task.bill_of_materials]
    placed = comps + brackets
    order = sorted(
        range(len(placed)),
        key=lambda i: (bill.index(placed[i].kind) if placed[i].kind in bill else len(bill), i),
    )
    parts = tuple(placed[i].part for i in order)
    return ObjectGeometry(
        task.name,
        task.path,
        tuple(comps),
        tuple(brackets),
        sites,
        rest,
        top,
        flats,
        parts,
    )


def load_geometry(path: str | Path, design: int | None = None) -> ObjectGeometry:
    """:func:`object_geometry` of a task file's design (``tmp.pipeline.load_design``)."""
    from tmp.pipeline import load_design

    task, d = load_design(path, design)
    return object_geometry(task, d)


# --------------------------------------------------------------------------- elements


Posed = tuple[str, ComponentSpec, Transform]


def _check_unit(geometry: ObjectGeometry, unit: BuildUnit) -> None:
    for name in unit.components:
        if geometry.placed(name).role != "component":
            raise geometry.fail(f"{name} is a bracket, not a structural component")
    for name in unit.brackets:
        if geometry.placed(name).role != "bracket":
            raise geometry.fail(f"{name} is a structural component, not a bracket")


def element_parts(
    geometry: ObjectGeometry, element: Element | BuildUnit, world_from_body: Transform
) -> tuple[Posed, ...]:
    """The element's parts ``(name, spec, world_from_part)`` with its body at
    ``world_from_body``: the body, the flat's other members, then the hosted brackets,
    each keeping its pose relative to the body in the object."""
    unit = BuildUnit.of(element)
    _check_unit(geometry, unit)
    body_from_object = inverse(geometry.object_from(unit.body))
    world = np.asarray(world_from_body, dtype=float)
    out = []
    for name in (*unit.components, *unit.brackets):
        p = geometry.placed(name)
        out.append((name, p.spec, world @ body_from_object @ p.matrix))
    return tuple(out)


def element_at_spot(
    geometry: ObjectGeometry,
    element: Element | BuildUnit,
    cell: Workcell,
    spot: str,
    turn: float = 0.0,
) -> tuple[Posed, ...]:
    """The element as built on a spot's cradle, its body turned by ``turn`` (rad) about
    its own z: ``world_from_body = world_from_spot_component(...) @ rot_z(turn)``."""
    unit = BuildUnit.of(element)
    _check_unit(geometry, unit)
    body = geometry.placed(unit.body)
    try:
        rest = world_from_spot_component(cell, spot, body.spec)
    except KeyError:
        raise geometry.fail(f"no build spot called {spot!r}") from None
    return element_parts(geometry, unit, rest @ rot_z(turn))


def element_in_object(
    geometry: ObjectGeometry, element: Element | BuildUnit, world_from_object: Transform
) -> tuple[Posed, ...]:
    """The element's parts at their places in the object standing at ``world_from_object``."""
    unit = BuildUnit.of(element)
    _check_unit(geometry, unit)
    world = np.asarray(world_from_object, dtype=float)
    return tuple(
        (name, geometry.spec(name), world @ geometry.object_from(name))
        for name in (*unit.components, *unit.brackets)
    )


def bay_index(
    host: Recipe | Element | BuildUnit, bracket: str, bay: BracketBay | None = None
) -> int:
    """The place of ``bracket`` in its host's bracket bay: its index among the host's
    brackets in natural name order (``T2`` before ``T10``), whatever order they are
    listed in. A recipe stands for the bracket's host element; for a flat, whose members'
    brackets share one bay, pass its :class:`BuildUnit` (``ObjectGeometry.unit``).

    Raises
    ------
    LayoutError
        When the host does not host ``bracket``.
    BayFullError
        When ``bay`` is given and the host has more brackets than it has places.
    """
    hosts = getattr(host, "hosts", None)  # a Recipe: (bracket, host) pairs
    if hosts is not None:
        host_of = dict(hosts)
        if bracket not in host_of:
            raise LayoutError(f"recipe {getattr(host, 'id', '?')}: no bracket {bracket!r}")
        name = host_of[bracket]
        brackets: Sequence[str] = [b for b, h in host_of.items() if h == name]
    else:
        unit = BuildUnit.of(host)  # type: ignore[arg-type]
        name, brackets = unit.body, unit.brackets
    order = sorted(brackets, key=natural_key)
    if bracket not in order:
        raise LayoutError(
            f"{name} does not host bracket {bracket!r} (it hosts {', '.join(order) or 'none'})"
        )
    if bay is not None and len(order) > bay.count:
        raise BayFullError(
            f"{name} hosts {len(order)} brackets ({', '.join(order)}) but a bracket bay has "
            f"{bay.count} places"
        )
    return order.index(bracket)
