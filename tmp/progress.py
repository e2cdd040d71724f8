"""Progress on stderr, so that results on stdout stay clean for pipes.

Stages take an optional ``progress`` callable (``Callable[[str], None]``); the CLI
passes :meth:`Progress.say`. Library code never prints. While a stage is silent for
HEARTBEAT seconds (a long CP-SAT solve, say), the last line is repeated with how long
it has been, so that a long run shows it is alive at least that often.
"""

from __future__ import annotations

import sys
import threading
import time
from types import TracebackType
from typing import TextIO

HEARTBEAT = 5.0
"""float: Seconds of silence after which the last progress line is repeated."""


class Progress:
    """Timestamped progress lines on a stream (stderr by default); silent when quiet.

    As a context manager it also repeats the last line every ``heartbeat`` seconds of
    silence, from a daemon thread that stops when the block ends.
    """

    def __init__(
        self, quiet: bool = False, stream: TextIO | None = None, heartbeat: float = HEARTBEAT
    ) -> None:
        self.quiet = quiet
        self.stream = stream if stream is not None else sys.stderr
        self.heartbeat = heartbeat
        self._start = time.monotonic()
        self._lock = threading.Lock()
        self._last = ""  # the last line said
        self._said = self._start  # when it was said
        self._spoke = self._start  # when anything was printed
        self._stop = threading.Event()

    def __enter__(self) -> Progress:
        if not self.quiet:
            threading.Thread(target=self._beat, name="progress", daemon=True).start()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._stop.set()

    def say(self, message: str) -> None:
        """Report one step of work with the seconds since the run began."""
        if self.quiet:
            return
        with self._lock:
            now = time.monotonic()
            self._print(now, message)
            self._last, self._said = message, now

    def warn(self, message: str) -> None:
        """Report a warning; shown even when quiet, since it concerns the result."""
        with self._lock:
            print(f"warning: {message}", file=self.stream, flush=True)
            self._spoke = time.monotonic()

    def _print(self, now: float, message: str) -> None:
        print(f"[{now - self._start:7.2f}s] {message}", file=self.stream, flush=True)
        self._spoke = now

    def _beat(self) -> None:
        """Repeat the last line after each ``heartbeat`` seconds of silence."""
        while not self._stop.wait(min(0.5, self.heartbeat)):
            with self._lock:
                now = time.monotonic()
                if self._last and now - self._spoke >= self.heartbeat:
                    self._print(now, f"... still: {self._last} ({now - self._said:.0f} s)")
