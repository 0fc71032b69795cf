"""The map cache's holds: a held entry stays counted and cached, a hold past the budget fails."""

from __future__ import annotations

import pytest

from planner import build_map
from service.maps.cache import MapCache, MapEntry
from service.problems.errors import MapMemoryFullError

_CITY = build_map([], bounds=(0, 0, 40, 40))


def _entry(name: str) -> MapEntry:
    return MapEntry(name, _CITY, None, False, b"{}", 0, 0)


SIZE = _entry("x").nbytes


def test_a_held_entry_is_never_evicted_and_a_hold_past_the_budget_is_refused():
    cache = MapCache(max_bytes=2 * SIZE)
    held = cache.hold(_entry("a"))
    cache.put(_entry("b"))
    cache.put(_entry("c"))  # evicts b, the least recently used one not held
    assert cache.keys() == ["a", "c"] and held is cache.get("a")
    assert cache.hold(_entry("c")) is cache.get("c")  # the cached entry, not the one given
    with pytest.raises(MapMemoryFullError) as full:
        cache.hold(_entry("d"))
    assert (full.value.needed_bytes, full.value.kept_bytes) == (SIZE, 2 * SIZE)
    assert cache.keys() == ["a", "c"] and cache.held_bytes == 2 * SIZE
    cache.release("a")
    assert cache.hold(_entry("d")).map_id == "d"  # a is evictable again: it made room
    assert cache.keys() == ["c", "d"] and cache.current_bytes == cache.held_bytes == 2 * SIZE


def test_holds_are_counted_and_a_release_of_nothing_changes_nothing():
    cache = MapCache(max_bytes=2 * SIZE)
    cache.hold(_entry("a"))
    cache.hold(_entry("a"))
    cache.release("a")
    cache.release("never held")
    cache.put(_entry("b"))
    cache.put(_entry("c"))
    assert cache.keys() == ["a", "c"]  # still held once
    cache.release("a")
    cache.put(_entry("d"))
    assert cache.keys() == ["c", "d"] and cache.held_bytes == 0
