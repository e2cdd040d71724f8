"""The default operation templates, after the seed's allocation (thesis §3.2.2, Fig. 3.5).

The robot transfers (pick and place as one activity) and moves; the human snaps,
positions and fastens screws. A task file may add templates, narrowed by bracket, slot,
component or location, or turn these off (``operations.defaults: false``).

Human times are estimates, not measurements: they follow the orders of magnitude of
the Boothroyd-Dewhurst manual assembly tables (Boothroyd, Dewhurst and Knight, *Product
Design for Manufacture and Assembly*, 3rd ed., 2011, ch. 3: handling about 1.5 s for a
small easy part, a snap-fit insertion about 2 s, a screw driven with a screwdriver
about 6 s to 8 s for a few turns) and of MTM-1 reach/grasp/position elements. Work in
the growing object is slower than at a build spot (awkward reach, the object must be
steadied), which is the asymmetry that makes recipes differ. The robot times are
nominal placeholders until motion planning measures them.
"""

from __future__ import annotations

from asp.task import OperationTemplate

_BD = "Boothroyd-Dewhurst DFA manual insertion tables (estimate)"
_NOMINAL = "nominal robot time, replaced by measured motion"

DEFAULT_OPERATIONS: tuple[OperationTemplate, ...] = (
    OperationTemplate("transfer", (("robot", 8.0),), source=_NOMINAL),
    OperationTemplate("move", (("robot", 10.0),), source=_NOMINAL),
    OperationTemplate(
        "hold", (("robot", 4.0), ("human", 4.0)), where="object", joint=True, source=_BD
    ),
    OperationTemplate("snap", (("human", 3.0),), where="build_spot", source=_BD),
    OperationTemplate("snap", (("human", 4.5),), where="object", source=_BD),
    OperationTemplate("position_screw", (("human", 3.0),), where="build_spot", source=_BD),
    OperationTemplate("position_screw", (("human", 4.0),), where="object", source=_BD),
    OperationTemplate("fasten_screw", (("human", 6.0),), where="build_spot", source=_BD),
    OperationTemplate("fasten_screw", (("human", 8.0),), where="object", source=_BD),
)
