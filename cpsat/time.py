"""Integer time for CP-SAT: seconds become ticks here, and only here.

CP-SAT works on integers, while durations arrive as float seconds (TOPP-RA, human time
estimates). :func:`to_ticks` is the one float-to-integer conversion of the package. It
rounds *up*, so a scheduled operation is never shorter than its duration and a
schedule that holds in ticks holds in seconds. The resolution is
``1 / TICKS_PER_SECOND`` seconds (10 ms): an operation may be reported up to one tick
longer than asked.

Examples
--------
>>> to_ticks(1.1)
110
>>> to_ticks(0.001)
1
>>> to_seconds(110)
1.1
"""

from __future__ import annotations

import math
from decimal import Decimal

from cpsat.errors import ModelError

TICKS_PER_SECOND = 100
"""int: Ticks in one second; one tick (10 ms) is the resolution of every schedule."""

HORIZON_MAX_TICKS = 10**9
"""int: Largest horizon accepted (about 116 days), so sums of end times fit in 64 bits."""


def to_ticks(seconds: float) -> int:
    """Convert seconds to ticks, rounding up.

    The value is read as the decimal number it prints as (``1.1`` is 1.1, not
    1.100000000000000088...), so binary floating-point noise never adds a tick.

    Parameters
    ----------
    seconds
        A finite, non-negative duration in seconds.

    Returns
    -------
    int
        The smallest number of ticks that lasts at least ``seconds``.

    Raises
    ------
    ModelError
        If ``seconds`` is negative, infinite or not a number.
    """
    if not math.isfinite(seconds) or seconds < 0:
        raise ModelError(f"a duration must be finite and >= 0 seconds, not {seconds!r}")
    return math.ceil(Decimal(repr(float(seconds))) * TICKS_PER_SECOND)


def to_seconds(ticks: int) -> float:
    """Convert ticks back to seconds (exact up to float printing: ``110`` gives ``1.1``)."""
    return ticks / TICKS_PER_SECOND
