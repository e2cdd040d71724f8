"""Which elements the object area's fixture can hold as the anchor.

The anchor is built in place on the object area's pedestal and never moved, so it must
stand there unheld. The scene's ``workcell.object_area.fixture`` says which components
qualify (``docs/scene-format.md``):

- ``resting_panel`` (the default): a panel whose face lies in the **resting plane** and
  covers the pedestal's top. The resting plane is the lowest plane of the object as it
  rests in the object area, placed as :meth:`ObjectGeometry.world_from_object` places it
  (turned over when the area is ``upside_down``): the lowest point of the structural
  components' boxes. The face is the panel's downward face; it lies in the plane when
  its four corners are within :data:`TOLERANCE` of it, and the plane must be the
  pedestal's top. It covers the pedestal when the pedestal's footprint (its x, y size,
  centred on the area's pose) fits within the face, in the area's frame.
- ``any``: every component.

Under either, a member of a flat (``tmp.mating.flat_units``: panels joined at a spot
and placed as one) is never an anchor, as ``tmp.best_schedule.anchors`` has it.

:func:`anchor_report` gives the anchors and, per rejected component, why;
:func:`possible_anchors` only the anchors. Both are pure (numpy, no pybullet);
:mod:`tmp.anchoring` gives them to the operations model and the scheduler, which
choose the anchor among them.

Examples
--------
>>> from tmp.motion.cell import REPO, load_workcell
>>> from tmp.pipeline import load_design
>>> task, design = load_design(REPO / "tasks" / "table.yaml")
>>> possible_anchors(task, design, load_workcell())
('P',)
>>> print(anchor_report(task, design, load_workcell()).rejected[0])
D_1: not a panel
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from tmp.motion.layout import ObjectGeometry, natural_key, object_geometry
from tmp.motion.transforms import inverse

if TYPE_CHECKING:
    from asp.design import Design
    from asp.task import Task
    from tmp.motion.cell import ObjectArea, Workcell

TOLERANCE = 1e-4  # m: a face this close to the resting plane lies in it; covering, the same
TILT = 1e-6  # |cos| short of 1 by more than this: the face is tilted (reported in degrees)


@dataclass(frozen=True)
class Rejected:
    """A component that cannot be the anchor, and why (``D_1: not a panel``)."""

    component: str
    reason: str

    def __str__(self) -> str:
        return f"{self.component}: {self.reason}"


@dataclass(frozen=True)
class AnchorReport:
    """The anchors the fixture can hold, and every other component with its reason.

    ``resting_plane`` and ``pedestal_top`` are heights (m) in the object area's frame
    (z up, on the table top at the area's pose).
    """

    fixture: str
    anchors: tuple[str, ...]  # sorted (natural order: D_2 before D_10)
    rejected: tuple[Rejected, ...]  # sorted likewise
    resting_plane: float
    pedestal_top: float

    def reasons(self) -> tuple[str, ...]:
        """``component: reason`` of each rejected component."""
        return tuple(str(r) for r in self.rejected)

    def to_json(self) -> dict[str, Any]:
        """A plain document: the fixture, the anchors, the rejected with their reasons."""
        return {
            "fixture": self.fixture,
            "anchors": list(self.anchors),
            "rejected": [{"component": r.component, "reason": r.reason} for r in self.rejected],
        }


def possible_anchors(
    task: Task, design: Design, workcell: Workcell, geometry: ObjectGeometry | None = None
) -> tuple[str, ...]:
    """The components the object area's fixture can hold as the anchor, sorted.

    ``geometry`` is ``object_geometry(task, design)``, computed when not given.
    """
    return anchor_report(task, design, workcell, geometry).anchors


def anchor_report(
    task: Task, design: Design, workcell: Workcell, geometry: ObjectGeometry | None = None
) -> AnchorReport:
    """The anchors under ``workcell.object_area.fixture`` and why each other is not one."""
    g = object_geometry(task, design) if geometry is None else geometry
    area = workcell.object_area
    area_from_object = inverse(area.pose.matrix) @ g.world_from_object(area)
    poses = {p.name: area_from_object @ p.matrix for p in g.components}
    plane = min(_lowest(p.spec.size, poses[p.name]) for p in g.components)
    top = float(area.pedestal[2])
    anchors: list[str] = []
    rejected: list[Rejected] = []
    for p in g.components:
        if area.fixture == "any":
            reason = None
        else:
            reason = _resting_panel(p.spec.shape, p.spec.size, poses[p.name], plane, top, area)
        flat = g.flat_of(p.name)
        if reason is None and flat is not None:
            others = ", ".join(m for m in flat[1] if m != p.name)
            reason = f"belongs to a flat (with {others}), placed as one and never the anchor"
        if reason is None:
            anchors.append(p.name)
        else:
            rejected.append(Rejected(p.name, reason))
    return AnchorReport(
        area.fixture,
        tuple(sorted(anchors, key=natural_key)),
        tuple(sorted(rejected, key=lambda r: natural_key(r.component))),
        plane,
        top,
    )


def _lowest(size: tuple[float, ...], area_from_part: np.ndarray) -> float:
    """The lowest point of a part's box."""
    half = np.asarray(size, dtype=float) / 2
    return float(area_from_part[2, 3] - np.abs(area_from_part[:3, :3])[2] @ half)


def _resting_panel(
    shape: str,
    size: tuple[float, ...],
    area_from_panel: np.ndarray,
    plane: float,
    top: float,
    area: ObjectArea,
) -> str | None:
    """Why a component cannot rest on the pedestal (``resting_panel``), or None."""
    if shape != "panel":
        return "not a panel"
    sx, sy, t = (float(v) for v in size[:3])
    m = np.asarray(area_from_panel, dtype=float)
    nz = float(m[2, 2])
    down = -1.0 if nz >= 0 else 1.0  # the local side of the face that points down
    corners = [
        (m @ np.array([x, y, down * t / 2, 1.0]))[2]
        for x in (-sx / 2, sx / 2)
        for y in (-sy / 2, sy / 2)
    ]
    off = max(abs(float(z) - plane) for z in corners)
    if off > TOLERANCE:
        if abs(nz) < 1.0 - TILT:
            tilt = math.degrees(math.acos(min(1.0, abs(nz))))
            return f"its face is not in the resting plane (it is tilted {tilt:.1f} deg)"
        return (
            f"its face is not in the resting plane ({(min(corners) - plane) * 1000:.1f} mm "
            "above it)"
        )
    if abs(plane - top) > TOLERANCE:
        return (
            f"its face is in the resting plane, but that is {(plane - top) * 1000:.1f} mm "
            "above the pedestal's top"
        )
    px, py = float(area.pedestal[0]), float(area.pedestal[1])
    panel_from_area = inverse(m)
    miss = 0.0
    for x in (-px / 2, px / 2):
        for y in (-py / 2, py / 2):
            local = panel_from_area @ np.array([x, y, top, 1.0])
            miss = max(miss, abs(float(local[0])) - sx / 2, abs(float(local[1])) - sy / 2)
    if miss > TOLERANCE:
        return f"its face does not cover the pedestal's top (a corner is {miss * 1000:.1f} mm out)"
    return None
