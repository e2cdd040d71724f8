"""Errors of the motion layer, under :class:`tmp.errors.MotionError` (root ``TmpError``).

Bad input raises; an unreachable pose does not: it comes back as an ``IKResult`` or a
``ReachResult`` with ``ok = False`` and a reason.
"""

from __future__ import annotations

from tmp.errors import MotionError


class ComponentError(MotionError, ValueError):
    """A component kind is malformed (unknown shape, a missing or bad dimension)."""


class StorageLayoutError(MotionError, ValueError):
    """The storage area cannot hold the bill of materials; names the field to change."""


class UnknownBodyError(MotionError, KeyError):
    """A simulation query named a body that is not in the simulation."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class SimulationClosedError(MotionError, RuntimeError):
    """A simulation was used outside its ``with`` block."""
