"""The settings of a solve: the effort, the workers, the seed, the mode and a wall-clock cap.

One frozen :class:`SolveParams` travels with every call that solves
(:func:`cpsat.solve`, :func:`cpsat.reschedule_window`, :func:`cpsat.retime`,
:func:`cpsat.improve_windows`), checked once when it is made. What the effort means
in each mode is in the module documentation of :mod:`cpsat.solve`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cpsat.errors import ParameterError

DEFAULT_TIME_LIMIT = 10.0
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
        If ``time_limit`` or ``wall_limit`` is not a positive number of seconds,
        ``workers`` is not an integer of at least 1 or ``seed`` is not an integer in
        ``[0, 2**31)``: values CP-SAT would misread.
    """

    time_limit: float = DEFAULT_TIME_LIMIT
    """The effort, in seconds. With ``deterministic``, a budget of CP-SAT deterministic
    time worth that many seconds (``DETERMINISTIC_UNITS_PER_SECOND`` units each), so
    where a run stops depends neither on the machine nor on its load; otherwise
    wall-clock seconds. It decides what a run finds; it is not the cap on the call's
    clock, which is ``wall_limit``."""

    workers: int = DEFAULT_WORKERS
    """CP-SAT workers (``num_workers``). Part of the search: each count is another
    search, reproducible in turn."""

    seed: int = DEFAULT_SEED
    """CP-SAT's ``random_seed``."""

    deterministic: bool = True
    """Reproducible runs: the effort counted in deterministic time and CP-SAT's
    portfolio interleaved in fixed batches. Otherwise the ordinary parallel portfolio
    within ``time_limit`` wall-clock seconds."""

    wall_limit: float | None = None
    """A cap on the wall-clock seconds of the whole call, building the CP-SAT model
    included, whatever the mode; None: only the backstop that follows from the effort.
    Kept apart from ``time_limit``: the effort decides the result, the cap only cuts a
    run short (and a deterministic run it cuts is not reproducible)."""

    def __post_init__(self) -> None:
        for name, value in (("time_limit", self.time_limit), ("wall_limit", self.wall_limit)):
            if value is None and name == "wall_limit":
                continue
            if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
                raise ParameterError(f"{name} must be a positive number of seconds, not {value!r}")
        workers, seed = self.workers, self.seed
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ParameterError(f"workers must be an integer >= 1, not {workers!r}")
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**31:
            raise ParameterError(f"seed must be an integer in [0, 2**31), not {seed!r}")


DEFAULT_PARAMS = SolveParams()
"""SolveParams: The defaults: DEFAULT_TIME_LIMIT seconds of deterministic effort, one
worker, seed 0, no wall-clock cap."""
