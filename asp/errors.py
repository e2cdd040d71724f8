"""Errors of the ``asp`` package: one root, bad input kept apart from outcomes.

Bad input (a task file or a rule file that a check can reject) raises a subclass of
:class:`AspError`. A well-formed problem without a solution (no design, no recipe
under the rules) is not an error: the solver functions return it as a status with a
reason, and the CLI turns that into exit status 1.
"""

from __future__ import annotations


class AspError(Exception):
    """Root of every error raised by ``asp``: the input is wrong (exit status 2)."""


class TaskFileError(AspError, ValueError):
    """A task file is malformed: it names the file, the field and what is wrong."""

    def __init__(self, path: str, field: str, problem: str) -> None:
        self.path = path
        self.field = field
        self.problem = problem
        where = f"{path}: {field}" if field else path
        super().__init__(f"{where}: {problem}")


class RuleFileError(AspError, ValueError):
    """A user rule file does not parse or ground: it names the file and the line."""

    def __init__(self, path: str, line: int | None, problem: str) -> None:
        self.path = path
        self.line = line
        self.problem = problem
        where = f"{path}:{line}" if line is not None else path
        super().__init__(f"{where}: {problem}")
