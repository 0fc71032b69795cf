"""A small bounded cache of the maps made from a map: its obstacles at one level, kept by key.

A map with heights plans each level on the obstacles that reach it (:mod:`planner.problem.levels`):
a map of its own, built once per set of obstacles and kept here, at most :data:`MAX_SUB_MAPS`
of them, the least recently used going first. Thread-safe; two threads that make the same map
at once both get a right one and one is kept.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Protocol, TypeVar

__all__ = ["MAX_SUB_MAPS", "SubMapCache"]

MAX_SUB_MAPS = 4


class _Sized(Protocol):
    @property
    def nbytes(self) -> int: ...


SubMap = TypeVar("SubMap", bound=_Sized)


class SubMapCache:
    """At most ``capacity`` maps by key, least recently used first out.

    >>> class Map:
    ...     nbytes = 10
    >>> cache = SubMapCache(capacity=2)
    >>> for key in (b"a", b"b", b"a", b"c"):
    ...     _ = cache.get_or_make(key, Map)
    >>> cache.keys(), cache.nbytes
    ([b'a', b'c'], 20)
    """

    def __init__(self, capacity: int = MAX_SUB_MAPS) -> None:
        self.capacity = capacity
        self._maps: OrderedDict[bytes, _Sized] = OrderedDict()
        self._lock = threading.Lock()

    @property
    def nbytes(self) -> int:
        """Memory the kept maps hold now."""
        with self._lock:
            return sum(item.nbytes for item in self._maps.values())

    def keys(self) -> list[bytes]:
        """Keys from least to most recently used."""
        with self._lock:
            return list(self._maps)

    def get_or_make(self, key: bytes, make: Callable[[], SubMap]) -> SubMap:
        """The map kept under ``key``, else the one ``make`` makes (then kept)."""
        with self._lock:
            found = self._maps.get(key)
            if found is not None:
                self._maps.move_to_end(key)
                return found  # type: ignore[return-value]
        made = make()  # outside the lock: a build takes a while
        with self._lock:
            self._maps[key] = made
            self._maps.move_to_end(key)
            while len(self._maps) > self.capacity:
                self._maps.popitem(last=False)
        return made
