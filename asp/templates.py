"""Operation templates: how long each operation kind takes, by whom, and the defaults.

A template gives the agent options of one operation kind, optionally narrowed by
bracket, slot, component or location; the most specific match wins
(``docs/task-format.md``, Operation templates). A task file may add templates to the
defaults below or turn them off (``operations.defaults: false``).

The defaults follow the seed's allocation (thesis §3.2.2, Fig. 3.5): the robot
transfers (pick and place as one activity) and moves; the human snaps, positions and
fastens screws. Human times are estimates, not measurements: they follow the orders of
magnitude of the Boothroyd-Dewhurst manual assembly tables (Boothroyd, Dewhurst and
Knight, *Product Design for Manufacture and Assembly*, 3rd ed., 2011, ch. 3: handling
about 1.5 s for a small easy part, a snap-fit insertion about 2 s, a screw driven with
a screwdriver about 6 s to 8 s for a few turns) and of MTM-1 reach/grasp/position
elements. Work in the growing object is slower than at a build spot (awkward reach, the
object must be steadied), which is the asymmetry that makes recipes differ. The robot
times are nominal placeholders until motion planning measures them.
"""

from __future__ import annotations

from dataclasses import dataclass

OPERATION_KINDS = (
    "transfer",
    "move",
    "hold",
    "retreat",
    "snap",
    "position_screw",
    "fasten_screw",
)
"""tuple[str, ...]: The operation kinds a template may name."""

WHERE = ("build_spot", "object", "any")
"""tuple[str, ...]: Where a template applies: at a build spot, in the object, or both."""


@dataclass(frozen=True)
class OperationTemplate:
    """Durations of one operation kind, optionally narrowed by what and where.

    ``agents`` maps an agent kind or an agent name to seconds. ``joint`` marks
    operations that need all the listed agents at once (for example a hold).
    """

    kind: str
    agents: tuple[tuple[str, float], ...]
    bracket: str | None = None
    slot: str | None = None
    component: str | None = None
    where: str = "any"
    joint: bool = False
    source: str = ""

    def specificity(self) -> int:
        """How many filters the template sets; the most specific match wins."""
        return sum(x is not None for x in (self.bracket, self.slot, self.component)) + (
            self.where != "any"
        )


_BD = "Boothroyd-Dewhurst DFA manual insertion tables (estimate)"
_NOMINAL = "nominal robot time (measured motion does not set it yet)"
_NOMINAL_RETREAT = "nominal robot time: counted in the move's (measured motion does not set it yet)"

DEFAULT_OPERATIONS: tuple[OperationTemplate, ...] = (
    OperationTemplate("transfer", (("robot", 8.0),), source=_NOMINAL),
    OperationTemplate("move", (("robot", 10.0),), source=_NOMINAL),
    OperationTemplate(
        "hold", (("robot", 4.0), ("human", 4.0)), where="object", joint=True, source=_BD
    ),
    # The robot's way out of a held element, back to neutral: nominally within the move's
    # 10 s (0 s here keeps the nominal schedules as they were); measured motion sets it.
    OperationTemplate("retreat", (("robot", 0.0),), where="object", source=_NOMINAL_RETREAT),
    OperationTemplate("snap", (("human", 3.0),), where="build_spot", source=_BD),
    OperationTemplate("snap", (("human", 4.5),), where="object", source=_BD),
    OperationTemplate("position_screw", (("human", 3.0),), where="build_spot", source=_BD),
    OperationTemplate("position_screw", (("human", 4.0),), where="object", source=_BD),
    OperationTemplate("fasten_screw", (("human", 6.0),), where="build_spot", source=_BD),
    OperationTemplate("fasten_screw", (("human", 8.0),), where="object", source=_BD),
)
"""tuple[OperationTemplate, ...]: The templates every task starts from, unless it turns
them off."""
