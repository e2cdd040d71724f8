"""The settings of a solve: the effort, the workers, the seed, the mode and the deadline.

One frozen :class:`SolveParams` travels with every call that solves
(:func:`cpsat.solve`, :func:`cpsat.reschedule_window`, :func:`cpsat.retime`,
:func:`cpsat.improve_windows`, the greedy searches), checked once when it is made.

The rule for budgets: the effort decides every result, in units that do not depend on
the machine or its load (CP-SAT's deterministic time, counts of trial schedules); the
deadline, a moment on :func:`time.monotonic` (:func:`deadline_in`), only cuts. A call
the deadline does not reach gives the same result as without it. What the effort means
in each mode is in the module documentation of :mod:`cpsat.solve`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from cpsat.errors import ParameterError

DEFAULT_EFFORT = 10.0
"""float: Default effort of a solve, in seconds."""

DEFAULT_WORKERS = 1
"""int: Default number of CP-SAT workers: one, sequential and reproducible."""

DEFAULT_SEED = 0
"""int: Default random seed of CP-SAT."""


@dataclass(frozen=True, kw_only=True)
class SolveParams:
    """How one call solves.

    Raises
    ------
    ParameterError
        If ``effort`` is not a positive number of seconds, ``deadline`` not a finite
        number, ``workers`` not an integer of at least 1 or ``seed`` not an integer
        in ``[0, 2**31)``: values CP-SAT would misread.
    """

    effort: float = DEFAULT_EFFORT
    """The effort, in seconds. With ``deterministic``, a budget of CP-SAT deterministic
    time worth that many seconds (``DETERMINISTIC_UNITS_PER_SECOND`` units each), so
    where a run stops depends neither on the machine nor on its load; otherwise
    wall-clock seconds."""

    workers: int = DEFAULT_WORKERS
    """CP-SAT workers (``num_workers``). Part of the search: each count is another
    search, reproducible in turn."""

    seed: int = DEFAULT_SEED
    """CP-SAT's ``random_seed``."""

    deterministic: bool = True
    """Reproducible runs: the effort counted in deterministic time and CP-SAT's
    portfolio interleaved in fixed batches. Otherwise the ordinary parallel portfolio
    within ``effort`` wall-clock seconds."""

    deadline: float | None = None
    """The wall-clock cap: the moment on :func:`time.monotonic` at which every search
    stops with what it has (:func:`deadline_in`); None: no cap at all. A call it cuts
    is not reproducible; :func:`cut` says whether it has come."""

    def __post_init__(self) -> None:
        effort, deadline = self.effort, self.deadline
        if not isinstance(effort, int | float) or not math.isfinite(effort) or effort <= 0:
            raise ParameterError(f"effort must be a positive number of seconds, not {effort!r}")
        if deadline is not None and (
            not isinstance(deadline, int | float) or not math.isfinite(deadline)
        ):
            raise ParameterError(f"deadline must be a moment on time.monotonic(), not {deadline!r}")
        workers, seed = self.workers, self.seed
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ParameterError(f"workers must be an integer >= 1, not {workers!r}")
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**31:
            raise ParameterError(f"seed must be an integer in [0, 2**31), not {seed!r}")


DEFAULT_PARAMS = SolveParams()
"""SolveParams: The defaults: DEFAULT_EFFORT seconds of deterministic effort, one
worker, seed 0, no wall-clock cap."""


def deadline_in(seconds: float | None) -> float | None:
    """The deadline ``seconds`` from now (None: no deadline), the one place a
    wall-clock cap becomes a moment."""
    return None if seconds is None else time.monotonic() + seconds


def seconds_left(deadline: float | None) -> float:
    """Wall-clock seconds until ``deadline`` (negative once past; inf for None)."""
    return math.inf if deadline is None else deadline - time.monotonic()


def cut(deadline: float | None) -> bool:
    """Whether ``deadline`` has come: a search that asks stops with what it has."""
    return deadline is not None and time.monotonic() >= deadline


def timeout_of(deadline: float | None) -> float | None:
    """The wall-clock seconds left until ``deadline`` as a timeout for a search that
    takes one (clingo's): None without a deadline, never negative."""
    return None if deadline is None else max(0.0, seconds_left(deadline))
