"""A bounded memo keyed by the identity of objects that cannot be hashed.

Tasks, designs and scenes are frozen but hold dicts, so they cannot key a dict; a
result computed from them (the fixture's anchors, a recipe's measured robot times) is
kept per identity instead. Each entry holds its objects, so no other object can take
their ids while it is kept; the oldest entry goes first when the memo is full.

Examples
--------
>>> memo = ObjectMemo(2)
>>> a, b = [1], [2]
>>> memo.get((a,), "x", lambda: "made")
'made'
>>> memo.get((a,), "x", lambda: "again")
'made'
>>> memo.get((b,), "x", lambda: "other")
'other'
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any, Generic, TypeVar

V = TypeVar("V")


class ObjectMemo(Generic[V]):
    """At most ``size`` values, each kept per (objects by identity, a hashable extra)."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._entries: dict[tuple[tuple[int, ...], Hashable], tuple[tuple[Any, ...], V]] = {}

    def get(self, objects: tuple[Any, ...], extra: Hashable, make: Callable[[], V]) -> V:
        """The value kept for these objects and ``extra``, else ``make()``'s, kept."""
        key = (tuple(id(o) for o in objects), extra)
        hit = self._entries.get(key)
        if hit is not None and all(x is o for x, o in zip(hit[0], objects, strict=True)):
            return hit[1]
        value = make()
        if len(self._entries) >= self.size:
            self._entries.pop(next(iter(self._entries)))
        self._entries[key] = (objects, value)
        return value
