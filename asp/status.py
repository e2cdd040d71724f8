"""The statuses of asp's results: what a search found, as string enums.

They compare equal to their values (``DesignStatus.NONE == "none"``) and write as them
in JSON. This module imports nothing heavy, so the CLI can test a status without
loading clingo.
"""

from __future__ import annotations

import enum


class DesignStatus(enum.StrEnum):
    """How many designs the rules admit, up to isomorphism."""

    UNIQUE = "unique"
    AMBIGUOUS = "ambiguous"
    NONE = "none"


class RecipeStatus(enum.StrEnum):
    """Whether the rules admit a recipe."""

    OK = "ok"
    NONE = "none"  # no recipe under the rules; the result's reason names the cause
    UNKNOWN = "unknown"  # the wall-clock cap came before the search found one or proved none


class OrderStatus(enum.StrEnum):
    """The outcome of a placement-order search."""

    OPTIMAL = "optimal"  # the least cost among all orders
    FOUND = "found"  # the best found before the limit
    NONE = "none"  # proven: no order exists
    UNKNOWN = "unknown"  # no order found within the limit

    @property
    def has_order(self) -> bool:
        """Whether the search gave an order."""
        return self in (OrderStatus.OPTIMAL, OrderStatus.FOUND)
