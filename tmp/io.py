"""Atomic output: a file is either absent, the old version, or the complete new one.

Every file the CLI writes goes through :func:`atomic_write`: the bytes go to a
temporary file in the same folder, are flushed to disk, and replace the target with
one ``os.replace``. An interrupted run (Ctrl-C, a crash) leaves at most a temporary
``.*.part`` file that is removed on the way out, never a half-written target.

A run's files are one set (:func:`write_set`): all are written under temporary names
first, then renamed into place with Ctrl-C held back, the manifest last; the files of
an earlier set that the new one does not have are removed, and only those its
manifest lists. No target that is not a regular file (a device, a pipe, a folder, a
link) is ever replaced.
"""

from __future__ import annotations

import json
import os
import signal
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from tmp.errors import TmpError


class OutputError(TmpError):
    """An output path cannot take the file (exit status 2)."""


def atomic_write(path: str | os.PathLike[str], data: bytes | str) -> Path:
    """Write ``data`` to ``path`` atomically and return the path."""
    target = Path(path)
    _check_target(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    tmp_name = _staged(target, payload)
    try:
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


def _check_target(target: Path) -> None:
    """Refuse to replace anything but a regular file."""
    if target.is_symlink() or (target.exists() and not target.is_file()):
        raise OutputError(f"{target}: exists and is not a regular file; not replaced")


def _staged(target: Path, payload: bytes) -> str:
    """``payload`` in a temporary file beside ``target``, on disk; its name."""
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".part")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
            handle.flush()
            os.fsync(handle.fileno())
    except BaseException:
        os.unlink(tmp_name)
        raise
    return tmp_name


def _listed(manifest: Path) -> list[str]:
    """The files an earlier set's manifest lists (none if it cannot be read)."""
    try:
        names = json.loads(manifest.read_text(encoding="utf-8")).get("files", [])
    except (OSError, ValueError, AttributeError):
        return []
    return [n for n in names if isinstance(n, str) and n == Path(n).name and n != manifest.name]


def write_set(folder: str | os.PathLike[str], files: Mapping[str, bytes], manifest: str) -> None:
    """Write a set of files into ``folder``, ``manifest`` (one of them) last.

    Every file is staged first; then all are renamed into place with SIGINT blocked
    (a Ctrl-C arrives once the set is whole), and the earlier set's files that this one
    does not have, as the earlier manifest lists them, are removed. An interrupted run
    leaves the earlier set as it was and no temporary file.
    """
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    targets = {name: out / name for name in files}
    for target in targets.values():
        _check_target(target)
    earlier = [n for n in _listed(out / manifest) if n not in files]
    staged: dict[str, str] = {}
    try:
        for name in (*[n for n in files if n != manifest], manifest):
            staged[name] = _staged(targets[name], files[name])
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            for name, tmp_name in staged.items():
                os.replace(tmp_name, targets[name])
            for name in earlier:
                old = out / name
                if old.is_file() and not old.is_symlink():
                    old.unlink()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
    finally:
        for tmp_name in staged.values():
            if os.path.exists(tmp_name):
                os.unlink(tmp_name)
