"""Seconds to ticks: one conversion, rounding up, without float noise."""

from __future__ import annotations

import math
from decimal import Decimal

import pytest
from hypothesis import given
from hypothesis import strategies as st

from cpsat import TICKS_PER_SECOND, ModelError, to_seconds, to_ticks


@pytest.mark.parametrize(
    ("seconds", "ticks"),
    [
        (0, 0),
        (1, TICKS_PER_SECOND),
        (1.1, 110),  # 1.1 * 100 is 110.00000000000001 in binary floats
        (0.29, 29),  # 0.29 * 100 is 28.999999999999996
        (0.001, 1),  # less than a tick rounds up to one
        (3.417, 342),
        (2.0000001, 201),
    ],
)
def test_to_ticks_rounds_up_the_printed_decimal(seconds: float, ticks: int) -> None:
    assert to_ticks(seconds) == ticks


@pytest.mark.parametrize("seconds", [-0.01, math.inf, math.nan])
def test_to_ticks_rejects_impossible_durations(seconds: float) -> None:
    with pytest.raises(ModelError, match="finite and >= 0"):
        to_ticks(seconds)


@given(st.floats(min_value=0, max_value=1e6, allow_nan=False))
def test_ticks_last_at_least_the_duration_and_less_than_a_tick_more(seconds: float) -> None:
    # Exact arithmetic on the decimal the float prints as, the documented reading.
    exact = Decimal(repr(seconds)) * TICKS_PER_SECOND
    ticks = to_ticks(seconds)
    assert ticks - 1 < exact <= ticks


@given(st.integers(min_value=0, max_value=10**9))
def test_ticks_survive_a_round_trip_through_seconds(ticks: int) -> None:
    assert to_ticks(to_seconds(ticks)) == ticks
