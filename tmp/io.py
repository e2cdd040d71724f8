"""Atomic output: a file is either absent, the old version, or the complete new one.

Every file the CLI writes goes through :func:`atomic_write`: the bytes go to a
temporary file in the same folder, are flushed to disk, and replace the target with
one ``os.replace``. An interrupted run (Ctrl-C, a crash) leaves at most a temporary
``.*.part`` file that is removed on the way out, never a half-written target.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any


def atomic_write(path: str | os.PathLike[str], data: bytes | str) -> Path:
    """Write ``data`` to ``path`` atomically and return the path."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".part")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, target)
    except BaseException:
        # KeyboardInterrupt included: the target keeps its old content.
        if os.path.exists(tmp_name):
            os.unlink(tmp_name)
        raise
    return target


def dumps_json(document: Any) -> str:
    """The one JSON style of every output: sorted keys, two-space indent, final newline."""
    return json.dumps(document, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def atomic_write_json(path: str | os.PathLike[str], document: Any) -> Path:
    """Write a JSON document atomically in the project's one JSON style."""
    return atomic_write(path, dumps_json(document))
