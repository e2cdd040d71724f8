"""Progress on stderr, so that results on stdout stay clean for pipes.

Stages take an optional ``progress`` callable (``Callable[[str], None]``); the CLI
passes :meth:`Progress.say`. Library code never prints.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Timestamped progress lines on a stream (stderr by default); silent when quiet."""

    def __init__(self, quiet: bool = False, stream: TextIO | None = None) -> None:
        self.quiet = quiet
        self.stream = stream if stream is not None else sys.stderr
        self._start = time.monotonic()

    def say(self, message: str) -> None:
        """Report one step of work with the seconds since the run began."""
        if self.quiet:
            return
        elapsed = time.monotonic() - self._start
        print(f"[{elapsed:7.2f}s] {message}", file=self.stream, flush=True)

    def warn(self, message: str) -> None:
        """Report a warning; shown even when quiet, since it concerns the result."""
        print(f"warning: {message}", file=self.stream, flush=True)
