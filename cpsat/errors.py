"""Errors of the ``cpsat`` package: one root for input that cannot be scheduled.

A model that is well formed but has no schedule is not an error: :func:`cpsat.solve`
returns it with status ``infeasible``.
"""

from __future__ import annotations


class CpsatError(Exception):
    """Root of every error raised by ``cpsat``: the input given is wrong (exit status 2)."""


class ModelError(CpsatError, ValueError):
    """The scheduling model refers to unknown names or has impossible values."""


class ParameterError(CpsatError, ValueError):
    """A solve parameter is out of range: the effort, the deadline, the number of workers, the seed."""
