"""A recipe's robot operations as motion requests, each in its context.

:class:`Cell` holds one simulation with the task's parts in storage. Each request
puts the parts where the operation finds them (its context), builds the
:class:`tmp.motion.plan.Request` and plans it:

- **transfer to a spot**: every part in storage; the body goes onto the spot's cradle
  (turned or not), its own brackets waiting in the bay, in the fullest cell
  (:meth:`Cell.fullest`: every other spot and its bay full, the object complete);
- **transfer of a bracket to a spot's bay**: its host's body on the cradle, the host's
  other brackets in their bay places; the bracket goes to its own place
  (:func:`tmp.motion.layout.bay_index`); in the fullest cell too;
- **transfer of the anchor**: onto the pedestal, the object area empty;
- **transfer of a bracket to the object's bay**: the anchor in place, its other
  brackets in their places;
- **move**: the element (body and hosted brackets) on its spot's cradle, turned or
  not; the context elements in the object; the element enters along the mating
  direction of an assembly it makes with them.

Parts not elsewhere stay in storage. What a part rests on or enters is found, not
listed: the bodies within :data:`SUPPORT_GAP` of it at rest.

With a :class:`tmp.motion.cache.MotionCache`, each request is looked up by its key
(:func:`tmp.motion.cache.motion_key`: the cell, the robot, the object's geometry, the
method and the recipe composition it uses, the request, what stands where) before it is
planned, and what is planned is stored; without one, every request is planned.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import replace

import numpy as np

from asp.recipes import Recipe
from tmp.mating import MATING_TOLERANCE_DEG
from tmp.motion.cache import MotionCache, motion_key, sim_state, static_digest
from tmp.motion.cell import Workcell
from tmp.motion.grasps import Grasp, grasps
from tmp.motion.layout import (
    BuildUnit,
    ObjectGeometry,
    bay_index,
    element_at_spot,
    element_in_object,
)
from tmp.motion.placements import bracket_bay_poses, world_from_spot_component
from tmp.motion.plan import Payload, Request, Rest, impossible, plan_operation
from tmp.motion.results import MotionKey, MotionResult
from tmp.motion.sim import Simulation
from tmp.motion.storage import StorageLayout, layout_storage
from tmp.motion.transforms import Transform, inverse, rot_z, rows

SUPPORT_GAP = 0.001  # m: a body this close to a part at rest supports it or mates with it
FROM_ABOVE = math.cos(math.radians(30))  # a storage grasp's tool points down within 30 deg
DOWN = (0.0, 0.0, -1.0)
TURNS_STOOD_IN = (0, 180)  # deg: an element at another spot stands in at both turns
MOVE_GRASPS = 8  # a move tries at most this many grasps, the most downward first


class Cell:
    """One simulation of the workcell with a task's parts in storage; with ``cache``,
    its requests' results are looked up there first and stored there once planned."""

    def __init__(
        self,
        sim: Simulation,
        geometry: ObjectGeometry,
        recipe: Recipe,
        cache: MotionCache | None = None,
        at_spots: Sequence[str] | None = None,
    ) -> None:
        assert sim.cell is not None
        self.sim, self.geo, self.recipe, self.cache = sim, geometry, recipe, cache
        self.cell: Workcell = sim.cell
        self.storage: StorageLayout = layout_storage(geometry.parts, self.cell.storage)
        sim.add_storage(self.storage)
        self.units = {u.body: u for u in geometry.units(recipe)}
        self.host = dict(recipe.hosts)
        self.unit_of = {c: u.body for u in self.units.values() for c in u.components}
        self.world_from_object = geometry.world_from_object(self.cell.object_area)
        # The bulkiest element that may stand at a spot: what every other spot holds
        # while a part is transferred to one (the fullest cell, :meth:`fullest`).
        movable = [b for b in self.units if at_spots is None or b in at_spots]
        self.bulkiest = max(movable, key=self._volume, default=None)
        # ... and the bulkiest bracket hosted at a spot: what every other spot's bay holds.
        at_spot_brackets = [x for b in movable for x in self.units[b].brackets]
        self.bulkiest_bracket = max(
            at_spot_brackets, key=lambda x: float(np.prod(self.geo.spec(x).size)), default=None
        )
        self._static: str | None = None  # the key's static part, once a cache asks

    # -- where parts are --------------------------------------------------------------

    @contextlib.contextmanager
    def placed(self, poses: Mapping[str, Transform]) -> Iterator[None]:
        """Parts moved to these poses for the duration (storage pose restored after)."""
        with self.sim.saved():
            for name, pose in poses.items():
                self.sim.set_pose(name, pose)
            yield

    def _volume(self, body: str) -> float:
        """The summed box volumes of an element's parts (ties: the first in order)."""
        unit = self.units[body]
        return sum(
            float(np.prod(self.geo.spec(n).size)) for n in (*unit.components, *unit.brackets)
        )

    @contextlib.contextmanager
    def fullest(self, spot: str, body: str | None = None) -> Iterator[tuple[str, ...]]:
        """The fullest cell for a transfer to ``spot``, the most any plan has there:
        storage full (as it is); every other spot holding the bulkiest element that may
        stand at a spot, unturned and turned (its hosted brackets at either end), and
        its bay's every place holding the bulkiest bracket; with ``body`` (a transfer
        onto the cradle), the destination's bay holding that body's own brackets (a
        bracket may come before its host); the complete object in the object area. As
        stand-in bodies (``ghost:...``) taken out on the way out. Yields the context's
        description for the key."""
        with self.sim.scratch():
            told: list[str] = []
            others = [s.name for s in self.cell.build_spots if s.name != spot]
            if self.bulkiest is not None:
                unit = self.units[self.bulkiest]
                for other in others:
                    for turn in TURNS_STOOD_IN:
                        at = element_at_spot(self.geo, unit, self.cell, other, math.radians(turn))
                        for n, spec, m in at:
                            self.sim.add_part(f"ghost:{other}:{turn}:{n}", spec, m)
                    told.append(f"{other}:{self.bulkiest}")
            if self.bulkiest_bracket is not None:
                spec = self.geo.spec(self.bulkiest_bracket)
                for other in others:
                    frame = self.cell.spot(other).pose.matrix
                    for i, m in enumerate(
                        bracket_bay_poses(frame, self.cell.spot_fixture.bracket_bay, spec)
                    ):
                        self.sim.add_part(f"ghost:{other}:bay{i}", spec, m)
                    told.append(f"{other}:bay:{self.bulkiest_bracket}")
            if body is not None and self.units[body].brackets:
                frame = self.cell.spot(spot).pose.matrix
                unit = self.units[body]
                for bracket in unit.brackets:
                    spec = self.geo.spec(bracket)
                    places = bracket_bay_poses(frame, self.cell.spot_fixture.bracket_bay, spec)
                    self.sim.add_part(
                        f"ghost:{spot}:{bracket}", spec, places[bay_index(unit, bracket)]
                    )
                told.append(f"{spot}:bay:{','.join(unit.brackets)}")
            for unit in self.units.values():
                for n, spec, m in element_in_object(self.geo, unit, self.world_from_object):
                    self.sim.add_part(f"ghost:object:{n}", spec, m)
            told.append("object:complete")
            yield tuple(told)

    def touching(self, names: Sequence[str]) -> tuple[str, ...]:
        """Bodies, other than ``names``, within SUPPORT_GAP of one of them."""
        return self.sim.touching(names, SUPPORT_GAP)

    def unit_at_spot(self, unit: BuildUnit, spot: str, turn: int) -> dict[str, Transform]:
        return {
            n: m
            for n, _s, m in element_at_spot(self.geo, unit, self.cell, spot, math.radians(turn))
        }

    def unit_in_object(self, unit: BuildUnit) -> dict[str, Transform]:
        return {n: m for n, _s, m in element_in_object(self.geo, unit, self.world_from_object)}

    def storage_pose(self, part: str, turn: int = 0) -> Transform:
        """``world_from_part`` in storage, turned by ``turn`` degrees about the part's own
        z. A dowel or a panel is the same solid turned by 180° about its z (through its
        centre), so its storage pose can take the turn it has on the spot: the grasp
        that picks it from above in storage is then from above on the cradle too."""
        return self.storage.slot(part).matrix @ rot_z(math.radians(turn))

    def storage_grasps(self, part: str, turn: int = 0) -> tuple[Grasp, ...]:
        """The part's grasps that reach it in storage from above."""
        pose = self.storage_pose(part, turn)
        spec = self.storage.slot(part).part.spec
        return tuple(g for g in grasps(spec) if (pose @ g.matrix)[2, 2] <= -FROM_ABOVE)

    # -- requests ---------------------------------------------------------------------

    def _plan(
        self,
        key: MotionKey,
        payload: Payload,
        pick: Rest,
        place: Mapping[str, Transform],
        direction,
        distance: float,
        speed: float | None,
        label: str,
        grasps_: Sequence[Grasp],
        operation: Mapping[str, object],
        hold: bool = False,
    ) -> tuple[MotionResult, ...]:
        """Find the place's supports, then plan with the payload back at its pick (or
        take the results from the cache; ``operation`` is the method's part of the key)."""
        names = payload.names
        with self.placed(place):
            support = self.touching(names)
        world_from_grip = place[payload.grip]
        rest = Rest(rows(world_from_grip), tuple(direction), distance, support, speed, label)
        request = Request(key, payload, pick, rest, tuple(grasps_), hold)
        if self.cache is None:
            return plan_operation(self.sim, request)
        if self._static is None:
            self._static = static_digest(self.sim, self.geo)
        cache_key = motion_key(self._static, operation, request, sim_state(self.sim))
        expect = (key, replace(key, kind="retreat")) if hold else (key,)
        found = self.cache.get(cache_key, expect=expect)
        if found is not None:
            return found
        results = plan_operation(self.sim, request)
        self.cache.put(cache_key, results)
        return results

    def _storage_pick(self, part: str, turn: int = 0) -> tuple[Payload, Rest]:
        spec = self.storage.slot(part).part.spec
        payload = Payload(part, spec, ((part, spec, rows(np.eye(4))),))
        pose = self.storage_pose(part, turn)
        pick = Rest(rows(pose), DOWN, self.cell.motion.lift, self.touching((part,)))
        return payload, pick

    def transfer_to_spot(self, part: str, spot: str, turn: int = 0) -> MotionResult:
        """A structural body from storage onto a spot's cradle, in the fullest cell
        (:meth:`fullest`)."""
        with self.fullest(spot, part) as context:
            return self._transfer_to_spot(part, spot, turn, context)

    def _transfer_to_spot(
        self, part: str, spot: str, turn: int, context: tuple[str, ...]
    ) -> MotionResult:
        key = MotionKey("transfer", part, part, spot, None, turn, context)
        payload, pick = self._storage_pick(part, turn)
        dest = self.spot_place(part, spot, turn)
        return self._plan(
            key,
            payload,
            pick,
            {part: dest},
            DOWN,
            self.cell.motion.lift,
            None,
            "place",
            self.storage_grasps(part, turn),
            {"method": "transfer_to_spot", "part": part, "spot": spot, "turn": turn},
        )[0]

    def transfer_to_bay(
        self, bracket: str, spot: str, turn: int = 0, standing: Sequence[str] = ()
    ) -> MotionResult:
        """A bracket from storage to its place in a spot's bay, its host and the host's
        other brackets there, in the fullest cell (:meth:`fullest`); or to the
        object's bay, beside its host and the ``standing`` elements in the object (none:
        the optimistic context the survey plans in; the motion-schedule loop replays it
        with what a plan has in place)."""
        if spot == "object":
            return self._transfer_to_bay(bracket, spot, turn, (), standing)
        with self.fullest(spot) as context:
            return self._transfer_to_bay(bracket, spot, turn, context)

    def _transfer_to_bay(
        self,
        bracket: str,
        spot: str,
        turn: int,
        around: tuple[str, ...],
        standing: Sequence[str] = (),
    ) -> MotionResult:
        unit = self.units[self.unit_of[self.host[bracket]]]
        index = bay_index(unit, bracket)
        context, place = self.bay_scene(bracket, spot, turn, standing)
        key = MotionKey(
            "transfer",
            bracket,
            bracket,
            spot,
            index,
            turn,
            tuple(sorted(context)) if spot == "object" else around,
        )
        with self.placed(context):
            payload, pick = self._storage_pick(bracket)
            return self._plan(
                key,
                payload,
                pick,
                {bracket: place},
                DOWN,
                self.cell.motion.lift,
                None,
                "place",
                self.storage_grasps(bracket),
                {
                    "method": "transfer_to_bay",
                    "bracket": bracket,
                    "spot": spot,
                    "turn": turn,
                    "host": unit,
                },
            )[0]

    def bay_scene(
        self, bracket: str, spot: str, turn: int = 0, standing: Sequence[str] = ()
    ) -> tuple[dict[str, Transform], Transform]:
        """Where a bracket goes in a spot's bay (or the object's), and what stands there
        when it does: its host (at the spot, turned, or in the object), the host's
        other brackets in their bay places, and in the object the ``standing`` elements
        other than the host, assembled."""
        unit = self.units[self.unit_of[self.host[bracket]]]
        if spot == "object":
            frame, bay = self.cell.object_area.pose.matrix, self.cell.object_area.bracket_bay
            context = {n: m for n, m in self.unit_in_object(unit).items() if n not in unit.brackets}
        else:
            frame, bay = self.cell.spot(spot).pose.matrix, self.cell.spot_fixture.bracket_bay
            context = {
                n: m
                for n, m in self.unit_at_spot(unit, spot, turn).items()
                if n not in unit.brackets
            }
        for other in standing if spot == "object" else ():
            if self.units[other] is not unit:
                context.update(self.unit_in_object(self.units[other]))
        places = bracket_bay_poses(frame, bay, self.geo.spec(bracket))
        for other in unit.brackets:
            if other != bracket:
                context[other] = places[bay_index(unit, other)]
        return context, places[bay_index(unit, bracket)]

    def spot_place(self, part: str, spot: str, turn: int = 0) -> Transform:
        """Where a structural body rests on a spot's cradle, turned by ``turn`` degrees."""
        spec = self.storage.slot(part).part.spec
        return world_from_spot_component(self.cell, spot, spec) @ rot_z(math.radians(turn))

    def anchor_place(self, body: str) -> Transform:
        """Where the anchor's body rests on the pedestal."""
        return self.world_from_object @ self.geo.object_from(body)

    def transfer_anchor(self, body: str) -> MotionResult:
        """The anchor's body from storage onto the object area's pedestal."""
        key = MotionKey("transfer", body, body, "object")
        payload, pick = self._storage_pick(body)
        dest = self.anchor_place(body)
        return self._plan(
            key,
            payload,
            pick,
            {body: dest},
            DOWN,
            self.cell.motion.lift,
            None,
            "place",
            self.storage_grasps(body),
            {"method": "transfer_anchor", "body": body},
        )[0]

    def move(
        self, body: str, spot: str, turn: int, context: Sequence[str], hold: bool
    ) -> tuple[MotionResult, ...]:
        """An element from its spot's cradle into the object, where ``context`` stands."""
        unit = self.units[body]
        at_spot = self.unit_at_spot(unit, spot, turn)
        in_object = self.unit_in_object(unit)
        standing: dict[str, Transform] = {}
        for other in context:
            standing.update(self.unit_in_object(self.units[other]))
        names = tuple(at_spot)
        key = MotionKey("move", body, None, spot, None, turn, tuple(sorted(standing)))
        direction, why = self.mating_direction(unit, context)
        if direction is None:
            return impossible(key, hold, f"move of {body}: {why}")
        world_from_body = at_spot[body]
        body_from_world = inverse(world_from_body)
        parts = tuple((n, self.geo.spec(n), rows(body_from_world @ at_spot[n])) for n in names)
        payload = Payload(body, self.geo.spec(body), parts)
        with self.placed({**standing, **at_spot}):
            support = self.touching(names)
            pick = Rest(rows(world_from_body), DOWN, self._lift_clear(names, support), support)
            candidates = _all_grasps(self.geo.spec(body), world_from_body, in_object[body])
            world_dir = self.world_from_object[:3, :3] @ np.asarray(direction)
            return self._plan(
                key,
                payload,
                pick,
                in_object,
                world_dir,
                self.cell.motion.insertion,
                self.cell.motion.insertion_speed,
                "insert",
                candidates,
                {
                    "method": "move",
                    "body": body,
                    "spot": spot,
                    "turn": turn,
                    "context": sorted(context),
                    "units": {u: self.units[u] for u in (body, *context)},
                    "hold": hold,
                },
                hold,
            )

    def _lift_clear(self, names: Sequence[str], support: Sequence[str]) -> float:
        """How far an element rises off its cradle: ``lift`` above the support's top for
        its lowest part (a bracket hosted at its end hangs below the body)."""
        bottom = min(float(self.sim.box(n)[0][2]) for n in names)
        top = max((float(self.sim.box(n)[1][2]) for n in support), default=bottom)
        return self.cell.motion.lift + max(0.0, top - bottom)

    def mating_direction(
        self, unit: BuildUnit, context: Sequence[str]
    ) -> tuple[tuple[float, float, float] | None, str]:
        """The object-frame direction the element moves to make its assemblies with
        the context, or None and why."""
        mine = set(unit.components) | set(unit.brackets)
        standing = set()
        for other in context:
            u = self.units[other]
            standing |= set(u.components) | set(u.brackets)
        found = []
        for site in self.geo.sites:
            if site.component in mine and site.bracket in standing:
                found.append(np.asarray(site.insertion))
            elif site.bracket in mine and site.component in standing:
                found.append(-np.asarray(site.insertion))
        if not found:
            return None, f"it makes no assembly with {', '.join(context) or 'an empty object'}"
        first = found[0] / np.linalg.norm(found[0])
        for d in found[1:]:
            if float(first @ (d / np.linalg.norm(d))) < math.cos(
                math.radians(MATING_TOLERANCE_DEG)
            ):
                return None, "its assemblies need more than one approach direction"
        return tuple(float(v) for v in first), ""


def _all_grasps(spec, world_from_part: Transform, world_from_place: Transform) -> tuple[Grasp, ...]:
    """A move's grasps: none from below at the spot; those from above there first (the
    tool's z most downward), then, among equals, those most from above at the place
    (a panel flat on its cradle is held by an edge whatever its grasp, but only the
    edge on top in the object keeps the wrist above it)."""
    pick, place = np.asarray(world_from_part), np.asarray(world_from_place)

    def down(at: np.ndarray, g: Grasp) -> float:
        return round(float((at @ g.matrix)[2, 2]), 3)  # rounded: float noise is no preference

    ok = [g for g in grasps(spec) if down(pick, g) <= 0.0]
    ok.sort(key=lambda g: (down(pick, g), down(place, g)))
    return tuple(ok[:MOVE_GRASPS])
