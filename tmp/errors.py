"""Errors of the ``tmp`` package: one root; bad input kept apart from outcomes."""

from __future__ import annotations


class TmpError(Exception):
    """Root of every error raised by ``tmp``: the input is wrong (exit status 2)."""


class SceneFileError(TmpError, ValueError):
    """A scene file is malformed: it names the file, the field and what is wrong."""

    def __init__(self, path: str, field: str, problem: str) -> None:
        self.path = path
        self.field = field
        self.problem = problem
        where = f"{path}: {field}" if field else path
        super().__init__(f"{where}: {problem}")


class MotionError(TmpError):
    """A motion query was malformed (an unknown body, a pose of the wrong shape)."""


class EffortError(TmpError, ValueError):
    """An effort that is neither a named effort nor a positive number of seconds."""
