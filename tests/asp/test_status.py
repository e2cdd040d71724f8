"""asp's result statuses are string enums: equal to their values, written as them."""

from __future__ import annotations

import json

from asp.status import DesignStatus, OrderStatus, RecipeStatus


def test_statuses_write_as_their_values():
    doc = {"design": DesignStatus.AMBIGUOUS, "recipes": RecipeStatus.NONE}
    assert json.dumps(doc) == '{"design": "ambiguous", "recipes": "none"}'
    assert f"{OrderStatus.UNKNOWN}" == "unknown"
    assert OrderStatus("found") is OrderStatus.FOUND


def test_only_an_optimal_or_found_search_has_an_order():
    assert {s for s in OrderStatus if s.has_order} == {OrderStatus.OPTIMAL, OrderStatus.FOUND}
