"""Named efforts: how hard ``solve`` and ``schedule`` search, in units that do not
depend on the clock (``docs/outputs.md``, Effort and time limit).

An effort decides every result: CP-SAT's deterministic time per solve (enumerate) or
per plan (choose, shared by its searches as counts: clingo's conflicts, trial
schedules, deterministic seconds; :mod:`tmp.budget`), and how many recipes the
enumerate method schedules at most. The same input, seed and effort give the same
bytes on a quiet or a busy machine. A wall-clock ``--time-limit`` is separate: it only
cuts (:attr:`cpsat.SolveParams.deadline`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tmp.errors import EffortError


@dataclass(frozen=True)
class Effort:
    """One effort: its name and what it buys."""

    name: str
    """The name, or the number of seconds as given (``--effort 4``)."""
    solve_seconds: float
    """Deterministic seconds per CP-SAT solve of a recipe (the enumerate method)."""
    plan_seconds: float
    """Deterministic seconds per plan (the choose method), shared by its searches."""
    max_recipes: int
    """Recipes the enumerate method schedules at most."""

    def to_dict(self) -> dict[str, object]:
        """The effort as plans.json's ``settings`` records it."""
        return {
            "effort": self.name,
            "solve_seconds": self.solve_seconds,
            "plan_seconds": self.plan_seconds,
        }


EFFORTS: dict[str, Effort] = {
    "quick": Effort("quick", 3.0, 20.0, 10),
    "default": Effort("default", 30.0, 60.0, 30),
    "thorough": Effort("thorough", 120.0, 300.0, 100),
}
"""The named efforts (BENCHMARKS.md has what each gives on the shipped tasks)."""

DEFAULT = "default"
"""str: The effort without ``--effort``."""


def effort_from_text(text: str) -> Effort:
    """The effort ``--effort`` names: a name of EFFORTS, or a number of seconds, both
    per solve and per plan, with the default effort's recipe limit.

    Raises
    ------
    EffortError
        When ``text`` is neither.
    """
    if text in EFFORTS:
        return EFFORTS[text]
    try:
        seconds = float(text)
    except ValueError:
        seconds = math.nan
    if not math.isfinite(seconds) or seconds <= 0:
        names = ", ".join(EFFORTS)
        raise EffortError(
            f"--effort: expected {names} or a positive number of seconds, not {text!r}"
        )
    return Effort(text, seconds, seconds, EFFORTS[DEFAULT].max_recipes)
