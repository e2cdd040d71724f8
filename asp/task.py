"""The task file: read, validate, and turn into a frozen :class:`Task`.

The format is documented in ``docs/task-format.md``. A task is a bill of materials plus
the rules for how its components connect (thesis §4.1): structural kinds with frames and
attach points, bracket types with their slots, component configurations with
recurrences, screw rules, an optional layout, the part-creation mode and the operation
templates. It is not a list of joints: the design is derived by ``asp.design``.

Every problem found raises :class:`~asp.errors.TaskFileError` naming the file, the
field (a dotted key path) and what is wrong.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from asp.errors import TaskFileError
from asp.templates import DEFAULT_OPERATIONS, OPERATION_KINDS, WHERE, OperationTemplate

SHAPES = ("dowel", "panel")
SLOT_RE = re.compile(r"^(socket|corner|edge)(?: ([a-z][a-z0-9_]*))?$")
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
AGENT_KINDS = ("human", "robot")

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class AttachPoint:
    """A named place on a structural kind, in the kind's frame.

    ``insertion`` is the unit direction, in the kind's frame, along which the component
    moves to enter the bracket slot that takes this attach point.
    """

    name: str
    position: Vec3
    insertion: Vec3


@dataclass(frozen=True)
class ComponentKind:
    """A structural kind (dowel or panel) with its dimensions and attach points."""

    name: str
    shape: str
    dimensions: tuple[float, ...]  # dowel: (length, diameter); panel: (x, y, thickness)
    attach_points: tuple[AttachPoint, ...]

    def attach_point(self, name: str) -> AttachPoint | None:
        """The attach point called ``name``, or None."""
        return next((a for a in self.attach_points if a.name == name), None)


@dataclass(frozen=True)
class Slot:
    """A place on a bracket that takes ``count`` structural components of ``takes``.

    ``takes`` is a shape (``dowel``, ``panel``) or the name of one structural kind.
    """

    name: str  # "socket", "socket up", "corner", "edge", ...
    takes: str
    count: int

    @property
    def kind(self) -> str:
        """The slot's kind: socket, corner or edge."""
        return self.name.split(" ")[0]


@dataclass(frozen=True)
class BracketType:
    """A link component: its bounding box and its slots."""

    name: str
    size: Vec3
    slots: tuple[Slot, ...]

    def slot(self, name: str) -> Slot | None:
        """The slot called ``name``, or None."""
        return next((s for s in self.slots if s.name == name), None)


@dataclass(frozen=True)
class ScrewType:
    """A screw kind of the bill of materials."""

    name: str
    length: float


@dataclass(frozen=True)
class ScrewRule:
    """Each connection at (bracket, slot) takes ``count`` screws of kind ``screw``."""

    bracket: str
    slot: str
    screw: str
    count: int


@dataclass(frozen=True)
class AttachSpec:
    """In a configuration: attach point ``attach_point`` takes ``bracket``'s ``slot``."""

    attach_point: str
    bracket: str
    slot: str
    # The directions along which the component may move to enter the slot, the first
    # the main one: the attach point's unless the configuration overrides it. A slot
    # open in several ways (a straight channel: across its mouth or along its axis)
    # admits several.
    insertions: tuple[Vec3, ...]

    @property
    def insertion(self) -> Vec3:
        """The main insertion direction."""
        return self.insertions[0]


@dataclass(frozen=True)
class Configuration:
    """One way a structural kind connects (thesis Fig. 4.3), used ``recurrence`` times."""

    name: str
    component: str
    recurrence: int
    attach: tuple[AttachSpec, ...]


@dataclass(frozen=True)
class Placement:
    """The pose of one structural component in the assembled object (object frame)."""

    name: str
    component: str
    xyz: Vec3
    rpy: Vec3  # degrees, fixed axes x then y then z
    configuration: str | None = None  # pins the component's configuration when given


@dataclass(frozen=True)
class AllowedPart:
    """Manual part creation: an element of ``component`` hosts the brackets at ``hosts``."""

    component: str
    hosts: tuple[str, ...]


@dataclass(frozen=True)
class Task:
    """A validated task file."""

    name: str
    path: str
    tolerance: float
    components: tuple[ComponentKind, ...]
    brackets: tuple[BracketType, ...]
    screws: tuple[ScrewType, ...]
    screw_rules: tuple[ScrewRule, ...]
    bill_of_materials: tuple[tuple[str, int], ...]
    configurations: tuple[Configuration, ...]
    layout: tuple[Placement, ...] | None
    parts_mode: str
    allowed_parts: tuple[AllowedPart, ...]
    operations: tuple[OperationTemplate, ...]
    warnings: tuple[str, ...] = field(default=(), compare=False)

    def component(self, name: str) -> ComponentKind:
        """The structural kind called ``name`` (it exists: the loader checked)."""
        return next(c for c in self.components if c.name == name)

    def bracket(self, name: str) -> BracketType:
        """The bracket type called ``name`` (it exists: the loader checked)."""
        return next(b for b in self.brackets if b.name == name)

    def stock(self, item: str) -> int:
        """How many of ``item`` the bill of materials lists."""
        return dict(self.bill_of_materials).get(item, 0)

    def needs(self) -> dict[str, int]:
        """What the object uses: structural kinds, brackets and screws, by name.

        Structural counts are the configurations' recurrences; bracket counts follow
        from the connections each slot must hold (the largest over its slots, so that a
        mismatch shows as a design problem, not a shortage); screws from the rules.
        """
        used: Counter[str] = Counter()
        slot_load: Counter[tuple[str, str]] = Counter()
        for cfg in self.configurations:
            used[cfg.component] += cfg.recurrence
            for spec in cfg.attach:
                slot_load[(spec.bracket, spec.slot)] += cfg.recurrence
        for b in self.brackets:
            counts = [math.ceil(slot_load[(b.name, s.name)] / s.count) for s in b.slots]
            if any(counts):
                used[b.name] = max(counts)
        for rule in self.screw_rules:
            used[rule.screw] += slot_load[(rule.bracket, rule.slot)] * rule.count
        return dict(used)

    def slot_load(self) -> dict[tuple[str, str], int]:
        """How many connections the configurations put on each (bracket, slot)."""
        load: Counter[tuple[str, str]] = Counter()
        for cfg in self.configurations:
            for spec in cfg.attach:
                load[(spec.bracket, spec.slot)] += cfg.recurrence
        return dict(load)

    def screws_for(self, bracket: str, slot: str) -> tuple[tuple[str, int], ...]:
        """The screws one connection at (bracket, slot) takes."""
        return tuple(
            (r.screw, r.count) for r in self.screw_rules if r.bracket == bracket and r.slot == slot
        )


# --------------------------------------------------------------------------- parsing


class _Reader:
    """Typed access to a parsed YAML document with key paths in every error."""

    def __init__(self, path: str) -> None:
        self.path = path

    def fail(self, where: str, problem: str) -> TaskFileError:
        return TaskFileError(self.path, where, problem)

    def mapping(self, value: Any, where: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected a mapping, found {_type_name(value)}")
        for k in value:
            if not isinstance(k, str):
                raise self.fail(where, f"keys must be strings, found {k!r}")
        return value

    def seq(self, value: Any, where: str) -> list[Any]:
        if not isinstance(value, list):
            raise self.fail(where, f"expected a list, found {_type_name(value)}")
        return value

    def req(self, doc: dict[str, Any], key: str, where: str) -> Any:
        if key not in doc:
            raise self.fail(_join(where, key), "missing required field")
        return doc[key]

    def known(self, doc: dict[str, Any], keys: tuple[str, ...], where: str) -> None:
        for k in doc:
            if k not in keys:
                raise self.fail(
                    _join(where, k), f"unknown field (expected one of {', '.join(keys)})"
                )

    def name(self, value: Any, where: str) -> str:
        if not isinstance(value, str) or not NAME_RE.match(value):
            raise self.fail(where, f"expected a name (letters, digits, _), found {value!r}")
        return value

    def number(self, value: Any, where: str, positive: bool = False) -> float:
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise self.fail(where, f"expected a number, found {_type_name(value)} {value!r}")
        if positive and value <= 0:
            raise self.fail(where, f"expected a positive number, found {value!r}")
        return float(value)

    def count(self, value: Any, where: str, minimum: int = 0) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(where, f"expected a whole number, found {_type_name(value)} {value!r}")
        if value < minimum:
            word = "negative" if value < 0 else "too small"
            raise self.fail(where, f"{word} count {value} (at least {minimum})")
        return value

    def directions(self, value: Any, where: str) -> tuple[Vec3, ...]:
        """One unit direction ``[x, y, z]`` or a non-empty list of them."""
        items = self.seq(value, where)
        if items and all(isinstance(x, list) for x in items):
            return tuple(self.vec3(x, f"{where}[{i}]", unit=True) for i, x in enumerate(items))
        return (self.vec3(value, where, unit=True),)

    def vec3(self, value: Any, where: str, unit: bool = False) -> Vec3:
        items = self.seq(value, where)
        if len(items) != 3:
            raise self.fail(where, f"expected 3 numbers, found {len(items)}")
        v = tuple(self.number(x, f"{where}[{i}]") for i, x in enumerate(items))
        if unit:
            norm = math.sqrt(sum(x * x for x in v))
            if norm < 1e-9:
                raise self.fail(where, "a direction cannot be the zero vector")
            if abs(norm - 1) > 1e-9:
                v = tuple(x / norm for x in v)
        return (v[0], v[1], v[2])


def _type_name(value: Any) -> str:
    return {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean"}.get(
        type(value), "nothing" if value is None else type(value).__name__
    )


def _join(where: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{where}[{key}]"
    return f"{where}.{key}" if where else key


def default_attach_points(shape: str, dims: tuple[float, ...]) -> tuple[AttachPoint, ...]:
    """The documented attach points of a shape, in its frame.

    A dowel (origin at its centre, z along its axis) has ``bottom`` and ``top`` at its
    ends; it enters a socket moving along its axis, end first. A panel (origin at its
    centre, x along its long side, z along its normal) has four corners named by
    compass (``corner_ne`` at +x,+y); it slides into a corner slot corner first, along
    the diagonal.
    """
    if shape == "dowel":
        half = dims[0] / 2
        return (
            AttachPoint("bottom", (0.0, 0.0, -half), (0.0, 0.0, -1.0)),
            AttachPoint("top", (0.0, 0.0, half), (0.0, 0.0, 1.0)),
        )
    hx, hy = dims[0] / 2, dims[1] / 2
    d = 1 / math.sqrt(2)
    return (
        AttachPoint("corner_ne", (hx, hy, 0.0), (d, d, 0.0)),
        AttachPoint("corner_nw", (-hx, hy, 0.0), (-d, d, 0.0)),
        AttachPoint("corner_sw", (-hx, -hy, 0.0), (-d, -d, 0.0)),
        AttachPoint("corner_se", (hx, -hy, 0.0), (d, -d, 0.0)),
    )


TOP_KEYS = (
    "task",
    "description",
    "tolerance",
    "components",
    "brackets",
    "screws",
    "screw_rules",
    "bill_of_materials",
    "configurations",
    "layout",
    "parts",
    "operations",
)


def load_task(path: str | Path) -> Task:
    """Read and validate a task file.

    Raises
    ------
    TaskFileError
        When the file is missing or unreadable, is not YAML, or any field is missing,
        of the wrong type, names something unknown, or the bill of materials is short.
    """
    p = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TaskFileError(p, "", "no such file") from None
    except IsADirectoryError:
        raise TaskFileError(p, "", "is a folder, not a task file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TaskFileError(p, "", f"cannot read: {exc}") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "syntax error"
        raise TaskFileError(p, where, f"not valid YAML ({problem})") from None
    return parse_task(doc, p)


def parse_task(doc: Any, path: str = "<task>") -> Task:
    """Validate an already parsed task document (see :func:`load_task`)."""
    r = _Reader(path)
    if doc is None:
        raise r.fail("", "the file is empty")
    doc = r.mapping(doc, "")
    r.known(doc, TOP_KEYS, "")
    name = r.name(r.req(doc, "task", ""), "task")
    tolerance = r.number(doc.get("tolerance", 0.015), "tolerance", positive=True)

    components = _components(r, r.mapping(r.req(doc, "components", ""), "components"))
    kinds = {c.name: c for c in components}
    brackets = _brackets(r, r.mapping(r.req(doc, "brackets", ""), "brackets"), kinds)
    btypes = {b.name: b for b in brackets}
    screws = _screws(r, r.mapping(doc.get("screws", {}) or {}, "screws"))
    snames = {s.name for s in screws}
    for nm in kinds.keys() & btypes.keys() | kinds.keys() & snames | btypes.keys() & snames:
        raise r.fail("", f"{nm!r} names two different things (component, bracket or screw)")
    screw_rules = _screw_rules(
        r, r.seq(doc.get("screw_rules", []) or [], "screw_rules"), btypes, snames
    )
    configurations = _configurations(
        r, r.seq(r.req(doc, "configurations", ""), "configurations"), kinds, btypes
    )
    layout = _layout(r, doc.get("layout"), kinds, configurations)
    parts_mode, allowed = _parts(r, doc.get("parts"), kinds)
    operations = _operations(r, doc.get("operations"), kinds, btypes)

    bom_doc = r.mapping(r.req(doc, "bill_of_materials", ""), "bill_of_materials")
    bom: list[tuple[str, int]] = []
    for item, n in bom_doc.items():
        where = f"bill_of_materials.{item}"
        if item not in kinds and item not in btypes and item not in snames:
            raise r.fail(
                where, f"unknown item {item!r} (not a component, bracket or screw of this file)"
            )
        bom.append((item, r.count(n, where)))

    task = Task(
        name=name,
        path=path,
        tolerance=tolerance,
        components=components,
        brackets=brackets,
        screws=screws,
        screw_rules=screw_rules,
        bill_of_materials=tuple(bom),
        configurations=configurations,
        layout=layout,
        parts_mode=parts_mode,
        allowed_parts=allowed,
        operations=operations,
    )
    warnings = _check_stock(r, task)
    if layout is not None:
        _check_layout_counts(r, task)
    return Task(**{**task.__dict__, "warnings": tuple(warnings)})


def _components(r: _Reader, doc: dict[str, Any]) -> tuple[ComponentKind, ...]:
    out = []
    if not doc:
        raise r.fail("components", "at least one structural kind is needed")
    for cname, cdoc in doc.items():
        where = f"components.{cname}"
        r.name(cname, where)
        cdoc = r.mapping(cdoc, where)
        r.known(
            cdoc, ("shape", "length", "diameter", "size", "attach_points", "description"), where
        )
        shape = r.req(cdoc, "shape", where)
        if shape not in SHAPES:
            raise r.fail(
                f"{where}.shape", f"unknown shape {shape!r} (expected one of {', '.join(SHAPES)})"
            )
        if shape == "dowel":
            dims: tuple[float, ...] = (
                r.number(r.req(cdoc, "length", where), f"{where}.length", positive=True),
                r.number(r.req(cdoc, "diameter", where), f"{where}.diameter", positive=True),
            )
        else:
            size = r.vec3(r.req(cdoc, "size", where), f"{where}.size")
            for i, v in enumerate(size):
                if v <= 0:
                    raise r.fail(f"{where}.size[{i}]", f"expected a positive length, found {v}")
            if size[0] < size[1]:
                raise r.fail(
                    f"{where}.size", "x runs along the long side: give the longer length first"
                )
            dims = size
        points = list(default_attach_points(shape, dims))
        extra = r.mapping(cdoc.get("attach_points", {}) or {}, f"{where}.attach_points")
        for aname, adoc in extra.items():
            aw = f"{where}.attach_points.{aname}"
            r.name(aname, aw)
            adoc = r.mapping(adoc, aw)
            r.known(adoc, ("position", "insertion"), aw)
            ap = AttachPoint(
                aname,
                r.vec3(r.req(adoc, "position", aw), f"{aw}.position"),
                r.vec3(r.req(adoc, "insertion", aw), f"{aw}.insertion", unit=True),
            )
            points = [x for x in points if x.name != aname] + [ap]
        out.append(ComponentKind(cname, shape, dims, tuple(points)))
    return tuple(out)


def _brackets(
    r: _Reader, doc: dict[str, Any], kinds: dict[str, ComponentKind]
) -> tuple[BracketType, ...]:
    out = []
    for bname, bdoc in doc.items():
        where = f"brackets.{bname}"
        r.name(bname, where)
        bdoc = r.mapping(bdoc, where)
        r.known(bdoc, ("size", "slots", "description"), where)
        size = r.vec3(bdoc.get("size", [0.04, 0.04, 0.035]), f"{where}.size")
        slots_doc = r.mapping(r.req(bdoc, "slots", where), f"{where}.slots")
        if not slots_doc:
            raise r.fail(f"{where}.slots", "a bracket needs at least one slot")
        slots = []
        for sname, sdoc in slots_doc.items():
            sw = f"{where}.slots.{sname}"
            if not SLOT_RE.match(sname):
                raise r.fail(
                    sw,
                    f"unknown slot name {sname!r}: a slot is socket, corner or edge, "
                    "optionally followed by a word (socket up, socket down)",
                )
            sdoc = r.mapping(sdoc, sw)
            r.known(sdoc, ("takes", "count"), sw)
            takes = r.req(sdoc, "takes", sw)
            if takes not in SHAPES and takes not in kinds:
                raise r.fail(f"{sw}.takes", f"unknown component kind {takes!r}")
            slots.append(Slot(sname, takes, r.count(sdoc.get("count", 1), f"{sw}.count", 1)))
        out.append(BracketType(bname, size, tuple(slots)))
    return tuple(out)


def _screws(r: _Reader, doc: dict[str, Any]) -> tuple[ScrewType, ...]:
    out = []
    for sname, sdoc in doc.items():
        where = f"screws.{sname}"
        r.name(sname, where)
        sdoc = r.mapping(sdoc, where)
        r.known(sdoc, ("length", "description"), where)
        out.append(
            ScrewType(sname, r.number(r.req(sdoc, "length", where), f"{where}.length", True))
        )
    return tuple(out)


def _screw_rules(
    r: _Reader, items: list[Any], btypes: dict[str, BracketType], snames: set[str]
) -> tuple[ScrewRule, ...]:
    out = []
    seen: set[tuple[str, str, str]] = set()
    for i, rdoc in enumerate(items):
        where = f"screw_rules[{i}]"
        rdoc = r.mapping(rdoc, where)
        r.known(rdoc, ("bracket", "slot", "screw", "count"), where)
        b = r.req(rdoc, "bracket", where)
        if b not in btypes:
            raise r.fail(f"{where}.bracket", f"unknown bracket {b!r}")
        s = r.req(rdoc, "slot", where)
        if btypes[b].slot(s) is None:
            raise r.fail(f"{where}.slot", f"bracket {b} has no slot {s!r}")
        sc = r.req(rdoc, "screw", where)
        if sc not in snames:
            raise r.fail(f"{where}.screw", f"unknown screw {sc!r}")
        if (b, s, sc) in seen:
            raise r.fail(where, f"a second rule for {b} {s} and {sc}")
        seen.add((b, s, sc))
        out.append(ScrewRule(b, s, sc, r.count(r.req(rdoc, "count", where), f"{where}.count")))
    return tuple(out)


def _takes(slot: Slot, kind: ComponentKind) -> bool:
    return slot.takes in (kind.shape, kind.name)


def _configurations(
    r: _Reader, items: list[Any], kinds: dict[str, ComponentKind], btypes: dict[str, BracketType]
) -> tuple[Configuration, ...]:
    out: list[Configuration] = []
    if not items:
        raise r.fail("configurations", "at least one configuration is needed")
    for i, cdoc in enumerate(items):
        where = f"configurations[{i}]"
        cdoc = r.mapping(cdoc, where)
        r.known(cdoc, ("name", "component", "recurrence", "attach"), where)
        cname = r.name(cdoc.get("name", f"config_{i + 1}"), f"{where}.name")
        if any(c.name == cname for c in out):
            raise r.fail(f"{where}.name", f"duplicate configuration name {cname!r}")
        comp = r.req(cdoc, "component", where)
        if comp not in kinds:
            raise r.fail(f"{where}.component", f"unknown component kind {comp!r}")
        kind = kinds[comp]
        rec = r.count(cdoc.get("recurrence", 1), f"{where}.recurrence", 1)
        attach_doc = r.mapping(r.req(cdoc, "attach", where), f"{where}.attach")
        specs = []
        for aname, adoc in attach_doc.items():
            aw = f"{where}.attach.{aname}"
            ap = kind.attach_point(aname)
            if ap is None:
                names = ", ".join(a.name for a in kind.attach_points)
                raise r.fail(aw, f"{comp} has no attach point {aname!r} (it has {names})")
            adoc = r.mapping(adoc, aw)
            r.known(adoc, ("bracket", "slot", "insertion"), aw)
            b = r.req(adoc, "bracket", aw)
            if b not in btypes:
                raise r.fail(f"{aw}.bracket", f"unknown bracket {b!r}")
            s = r.req(adoc, "slot", aw)
            slot = btypes[b].slot(s) if isinstance(s, str) else None
            if slot is None:
                names = ", ".join(x.name for x in btypes[b].slots)
                raise r.fail(f"{aw}.slot", f"bracket {b} has no slot {s!r} (it has {names})")
            if not _takes(slot, kind):
                raise r.fail(
                    f"{aw}.slot", f"slot {b} {s} takes a {slot.takes}, not a {kind.shape} ({comp})"
                )
            ins = (
                r.directions(adoc["insertion"], f"{aw}.insertion")
                if "insertion" in adoc
                else (ap.insertion,)
            )
            specs.append(AttachSpec(aname, b, s, ins))
        if not specs:
            raise r.fail(f"{where}.attach", "a configuration attaches at least one bracket")
        out.append(Configuration(cname, comp, rec, tuple(specs)))
    return tuple(out)


def _layout(
    r: _Reader, doc: Any, kinds: dict[str, ComponentKind], configurations: tuple[Configuration, ...]
) -> tuple[Placement, ...] | None:
    if doc is None:
        return None
    doc = r.mapping(doc, "layout")
    out = []
    for pname, pdoc in doc.items():
        where = f"layout.{pname}"
        r.name(pname, where)
        pdoc = r.mapping(pdoc, where)
        r.known(pdoc, ("component", "xyz", "rpy", "configuration"), where)
        comp = r.req(pdoc, "component", where)
        if comp not in kinds:
            raise r.fail(f"{where}.component", f"unknown component kind {comp!r}")
        cfg = pdoc.get("configuration")
        if cfg is not None and not any(
            c.name == cfg and c.component == comp for c in configurations
        ):
            raise r.fail(f"{where}.configuration", f"no configuration {cfg!r} of {comp}")
        out.append(
            Placement(
                pname,
                comp,
                r.vec3(r.req(pdoc, "xyz", where), f"{where}.xyz"),
                r.vec3(pdoc.get("rpy", [0, 0, 0]), f"{where}.rpy"),
                cfg,
            )
        )
    return tuple(out)


def _parts(
    r: _Reader, doc: Any, kinds: dict[str, ComponentKind]
) -> tuple[str, tuple[AllowedPart, ...]]:
    if doc is None:
        return "automatic", ()
    doc = r.mapping(doc, "parts")
    r.known(doc, ("mode", "allowed"), "parts")
    mode = doc.get("mode", "automatic")
    if mode not in ("automatic", "manual"):
        raise r.fail("parts.mode", f"expected automatic or manual, found {mode!r}")
    if mode == "automatic":
        if doc.get("allowed"):
            raise r.fail("parts.allowed", "allowed parts are given only in manual mode")
        return mode, ()
    items = r.seq(r.req(doc, "allowed", "parts"), "parts.allowed")
    out = []
    for i, adoc in enumerate(items):
        where = f"parts.allowed[{i}]"
        adoc = r.mapping(adoc, where)
        r.known(adoc, ("component", "hosts"), where)
        comp = r.req(adoc, "component", where)
        if comp not in kinds:
            raise r.fail(f"{where}.component", f"unknown component kind {comp!r}")
        hosts = r.seq(adoc.get("hosts", []) or [], f"{where}.hosts")
        for j, h in enumerate(hosts):
            if kinds[comp].attach_point(h) is None:
                raise r.fail(f"{where}.hosts[{j}]", f"{comp} has no attach point {h!r}")
        out.append(AllowedPart(comp, tuple(sorted(set(hosts)))))
    if not out:
        raise r.fail("parts.allowed", "manual mode needs at least one allowed part")
    return mode, tuple(out)


def _operations(
    r: _Reader, doc: Any, kinds: dict[str, ComponentKind], btypes: dict[str, BracketType]
) -> tuple[OperationTemplate, ...]:
    if doc is None:
        return DEFAULT_OPERATIONS
    doc = r.mapping(doc, "operations")
    r.known(doc, ("defaults", "templates"), "operations")
    use_defaults = doc.get("defaults", True)
    if not isinstance(use_defaults, bool):
        raise r.fail("operations.defaults", "expected true or false")
    out = list(DEFAULT_OPERATIONS) if use_defaults else []
    for i, tdoc in enumerate(r.seq(doc.get("templates", []) or [], "operations.templates")):
        where = f"operations.templates[{i}]"
        tdoc = r.mapping(tdoc, where)
        r.known(
            tdoc,
            ("kind", "agents", "bracket", "slot", "component", "where", "joint", "source"),
            where,
        )
        kind = r.req(tdoc, "kind", where)
        if kind not in OPERATION_KINDS:
            raise r.fail(
                f"{where}.kind",
                f"unknown operation kind {kind!r} (expected one of {', '.join(OPERATION_KINDS)})",
            )
        b = tdoc.get("bracket")
        if b is not None and b not in btypes:
            raise r.fail(f"{where}.bracket", f"unknown bracket {b!r}")
        s = tdoc.get("slot")
        if s is not None and (b is None or btypes[b].slot(s) is None):
            raise r.fail(f"{where}.slot", f"no slot {s!r} on bracket {b!r}")
        c = tdoc.get("component")
        if c is not None and c not in kinds:
            raise r.fail(f"{where}.component", f"unknown component kind {c!r}")
        w = tdoc.get("where", "any")
        if w not in WHERE:
            raise r.fail(f"{where}.where", f"expected one of {', '.join(WHERE)}, found {w!r}")
        agents_doc = r.mapping(r.req(tdoc, "agents", where), f"{where}.agents")
        if not agents_doc:
            raise r.fail(f"{where}.agents", "at least one agent option is needed")
        # A retreat may take no time of its own (the nominal one is counted in the move).
        agents = tuple(
            (r.name(a, f"{where}.agents.{a}"), _seconds(r, t, f"{where}.agents.{a}", kind))
            for a, t in agents_doc.items()
        )
        joint = tdoc.get("joint", False)
        if not isinstance(joint, bool):
            raise r.fail(f"{where}.joint", "expected true or false")
        if joint and len(agents) < 2:
            raise r.fail(f"{where}.joint", "a joint operation lists at least two agents")
        out.append(OperationTemplate(kind, agents, b, s, c, w, joint, str(tdoc.get("source", ""))))
    return tuple(out)


def _seconds(r: _Reader, value: Any, where: str, kind: str) -> float:
    """A template's seconds: positive, or zero for a retreat."""
    seconds = r.number(value, where, positive=kind != "retreat")
    if seconds < 0:
        raise r.fail(where, f"expected a number >= 0, found {value!r}")
    return seconds


def _check_stock(r: _Reader, task: Task) -> list[str]:
    """A shortage is an error; a surplus is a warning (spare and distractor parts)."""
    needs = task.needs()
    warnings = []
    for item, n in sorted(needs.items()):
        have = task.stock(item)
        if have < n:
            raise r.fail(
                f"bill_of_materials.{item}",
                f"shortage: the configurations need {n} {item}, the bill of materials has {have}",
            )
    for item, have in task.bill_of_materials:
        n = needs.get(item, 0)
        if have > n:
            warnings.append(
                f"{task.path}: bill_of_materials.{item}: {have - n} surplus (uses {n} of {have})"
            )
    return warnings


def _check_layout_counts(r: _Reader, task: Task) -> None:
    """The layout places exactly the structural components the configurations use."""
    assert task.layout is not None
    placed = Counter(p.component for p in task.layout)
    needs = task.needs()
    for kind in task.components:
        if placed[kind.name] != needs.get(kind.name, 0):
            raise r.fail(
                "layout",
                f"places {placed[kind.name]} {kind.name}, the configurations use {needs.get(kind.name, 0)}",
            )


def to_document(task: Task) -> dict[str, Any]:
    """A task document that :func:`parse_task` reads back into an equal task.

    Attach points are written out in full, and the operation templates with the
    defaults switched off, so nothing depends on the defaults of this version.
    """
    doc: dict[str, Any] = {"task": task.name, "tolerance": task.tolerance}
    comps: dict[str, Any] = {}
    for c in task.components:
        entry: dict[str, Any] = {"shape": c.shape}
        if c.shape == "dowel":
            entry.update(length=c.dimensions[0], diameter=c.dimensions[1])
        else:
            entry["size"] = list(c.dimensions)
        entry["attach_points"] = {
            a.name: {"position": list(a.position), "insertion": list(a.insertion)}
            for a in c.attach_points
        }
        comps[c.name] = entry
    doc["components"] = comps
    doc["brackets"] = {
        b.name: {
            "size": list(b.size),
            "slots": {s.name: {"takes": s.takes, "count": s.count} for s in b.slots},
        }
        for b in task.brackets
    }
    doc["screws"] = {s.name: {"length": s.length} for s in task.screws}
    doc["screw_rules"] = [
        {"bracket": r.bracket, "slot": r.slot, "screw": r.screw, "count": r.count}
        for r in task.screw_rules
    ]
    doc["bill_of_materials"] = dict(task.bill_of_materials)
    doc["configurations"] = [
        {
            "name": c.name,
            "component": c.component,
            "recurrence": c.recurrence,
            "attach": {
                s.attach_point: {
                    "bracket": s.bracket,
                    "slot": s.slot,
                    "insertion": (
                        list(s.insertion)
                        if len(s.insertions) == 1
                        else [list(d) for d in s.insertions]
                    ),
                }
                for s in c.attach
            },
        }
        for c in task.configurations
    ]
    if task.layout is not None:
        doc["layout"] = {
            p.name: {
                "component": p.component,
                "xyz": list(p.xyz),
                "rpy": list(p.rpy),
                **({"configuration": p.configuration} if p.configuration else {}),
            }
            for p in task.layout
        }
    if task.parts_mode == "manual":
        doc["parts"] = {
            "mode": "manual",
            "allowed": [
                {"component": a.component, "hosts": list(a.hosts)} for a in task.allowed_parts
            ],
        }
    doc["operations"] = {
        "defaults": False,
        "templates": [
            {
                "kind": t.kind,
                "agents": dict(t.agents),
                **({"bracket": t.bracket} if t.bracket else {}),
                **({"slot": t.slot} if t.slot else {}),
                **({"component": t.component} if t.component else {}),
                "where": t.where,
                "joint": t.joint,
                "source": t.source,
            }
            for t in task.operations
        ],
    }
    return doc
