"""A bounded, thread-safe LRU cache of built maps, sized in (estimated) bytes, keyed by map id.

The map id is the content hash of the canonical map, so the cache is only an optimisation: any
replica rebuilds the same entry from the same map. Builds of one id run once at a time
(concurrent requests for a map being built wait for it instead of building it again).

A holder that keeps a map for long (a live session) takes a hold on its entry
(:meth:`MapCache.hold`): a held entry stays in the cache and counts in its budget until it is
released, and a hold that does not fit beside the pinned and held entries is refused
(:class:`~service.problems.errors.MapMemoryFullError`), so the maps that sessions keep never
grow past the budget.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from planner import Bounds, CityMap, Deadline, LocalFrame, PlanningMap, window_for
from service.maps.zone_parts import FileZone, Ignored
from service.problems.errors import MapMemoryFullError, NotOnCityMapError

__all__ = ["MapCache", "MapEntry", "estimate_bytes"]

_BYTES_PER_VERTEX = 64  # coordinates, GEOS overhead and the spatial index, roughly


def estimate_bytes(city: PlanningMap | CityMap, vertex_count: int, document_bytes: int) -> int:
    """Memory a cached map can hold: every array at its bound, geometry and the document.

    Counts the clearance field, the edge index and the derived fields at their budget (so a
    map's size never grows past what the cache charged for it when later plans derive cost
    fields), the polygons, and the canonical document kept for ``GET``.

    >>> from planner import build_map
    >>> city = build_map([[(4, 4), (6, 4), (6, 6), (4, 6)]], bounds=(0, 0, 10, 10))
    >>> estimate_bytes(city, 4, 100) == city.max_nbytes + 4 * _BYTES_PER_VERTEX + 100
    True
    """
    arrays = city.coarse.nbytes if isinstance(city, CityMap) else city.max_nbytes
    return int(arrays + vertex_count * _BYTES_PER_VERTEX + document_bytes)


@dataclass(frozen=True, eq=False)
class MapEntry:
    """A built map and what the service needs to answer in the request's frame.

    ``frame`` is the map's georeference (the local frame's lon/lat centre) when it has one;
    ``geographic`` says whether requests on this map speak lon/lat (GeoJSON maps).
    ``document`` is the canonical JSON of the map as registered. ``city`` is a
    :class:`planner.CityMap` for a map past ``max_cells`` (its windows are counted in their own
    budget), else the grid map. ``ignored`` names what of its zone files was left out, and
    ``file_zones`` are the zones read from them (with their heights also on a city map).
    ``ground_altitude_w84_m`` is its ground's altitude above the WGS84 ellipsoid (F3548's W84
    altitudes are heights above ground plus it).
    """

    map_id: str
    city: PlanningMap | CityMap
    frame: LocalFrame | None
    geographic: bool
    document: bytes
    obstacle_count: int
    vertex_count: int
    ignored: tuple[Ignored, ...] = ()
    ground_altitude_w84_m: float = 0.0
    file_zones: tuple[FileZone, ...] = ()

    @property
    def bounds(self) -> Bounds:
        """The map's extent in its local frame (metres)."""
        return self.city.bounds if isinstance(self.city, CityMap) else self.city.world.bounds

    @property
    def has_heights(self) -> bool:
        """Whether a plan on it is at a level: an obstacle has a top or an underside."""
        if isinstance(self.city, CityMap):
            return self.city.has_heights
        return self.city.world.has_heights

    @property
    def is_city(self) -> bool:
        """Whether the map is a city map (fine windows along routes, no grid of the whole)."""
        return isinstance(self.city, CityMap)

    def grid_map(
        self,
        feature: str,
        ends: Sequence[tuple[Sequence[float], Sequence[float]]] = (),
        deadline: Deadline | None = None,
    ) -> PlanningMap | None:
        """The grid map for ``feature`` (plural) from ``ends`` (local start, goal pairs).

        On a city map, the one fine window round the pairs' coarse routes
        (:func:`planner.window_for`), or None when they reach farther than a window (the
        caller plans across the city); :class:`NotOnCityMapError` when there are no pairs.
        """
        if not isinstance(self.city, CityMap):
            return self.city
        if not ends:
            raise NotOnCityMapError(feature)
        return window_for(self.city, ends, deadline or Deadline.never())

    @property
    def nbytes(self) -> int:
        """Estimated memory held by this entry."""
        return estimate_bytes(self.city, self.vertex_count, len(self.document))


class MapCache:
    """LRU by bytes: inserting past ``max_bytes`` evicts the least recently used entries.

    Pinned entries (the demo map) and held ones (:meth:`hold`) are never evicted. An entry
    larger than the room they leave is returned to its caller but not kept.

    >>> from planner import build_map
    >>> city = build_map([], bounds=(0, 0, 10, 10))
    >>> size = MapEntry("a", city, None, False, b"{}", 0, 0).nbytes
    >>> cache = MapCache(max_bytes=2 * size)
    >>> for name in "abc":
    ...     _ = cache.get_or_build(name, lambda: MapEntry(name, city, None, False, b"{}", 0, 0))
    >>> cache.keys(), cache.get("a") is None
    (['b', 'c'], True)
    """

    def __init__(self, max_bytes: int) -> None:
        self.max_bytes = max_bytes
        self._entries: OrderedDict[str, MapEntry] = OrderedDict()
        self._sizes: dict[str, int] = {}
        self._pinned: set[str] = set()
        self._holds: dict[str, int] = {}
        self._building: dict[str, threading.Lock] = {}
        self._lock = threading.Lock()
        self.current_bytes = 0

    def __len__(self) -> int:
        with self._lock:
            return len(self._entries)

    def keys(self) -> list[str]:
        """Ids from least to most recently used."""
        with self._lock:
            return list(self._entries)

    def get(self, map_id: str) -> MapEntry | None:
        """The entry, marked as most recently used, or None."""
        with self._lock:
            return self._touch(map_id)

    def put(self, entry: MapEntry, *, pinned: bool = False) -> None:
        """Insert (or replace) an entry, evicting others to stay within budget."""
        with self._lock:
            self._insert(entry, pinned)

    def get_or_build(self, map_id: str, build: Callable[[], MapEntry]) -> tuple[MapEntry, bool]:
        """The cached entry, or the one ``build`` makes; the flag says whether it was built."""
        with self._lock:
            entry = self._touch(map_id)
            if entry is not None:
                return entry, False
            key_lock = self._building.setdefault(map_id, threading.Lock())
        with key_lock:
            with self._lock:
                entry = self._touch(map_id)
            if entry is not None:
                return entry, False
            try:
                entry = build()
                with self._lock:
                    self._insert(entry, False)
            finally:
                with self._lock:
                    self._building.pop(map_id, None)
            return entry, True

    def hold(self, entry: MapEntry) -> MapEntry:
        """Keep ``entry`` cached and counted until :meth:`release`; returns the cached entry.

        The cached entry of the same id is the one to use (it may not be ``entry`` when the
        map was built twice). Raises :class:`MapMemoryFullError` when the entry does not fit
        beside the pinned and held entries (nothing else is evicted then).
        """
        with self._lock:
            cached = self._touch(entry.map_id)
            if cached is None:
                kept = sum(self._sizes[k] for k in self._entries if self._unevictable(k))
                size = entry.nbytes
                if kept + size > self.max_bytes:
                    raise MapMemoryFullError(size, kept, self.max_bytes)
                self._insert(entry, False)
                cached = entry
            self._holds[cached.map_id] = self._holds.get(cached.map_id, 0) + 1
            return cached

    def release(self, map_id: str) -> None:
        """Give back one hold of ``map_id``; the entry stays cached, evictable once unheld."""
        with self._lock:
            left = self._holds.pop(map_id, 0) - 1
            if left > 0:
                self._holds[map_id] = left

    def discard(self, map_id: str) -> None:
        """Drop an entry (its map is gone from the store) unless it is pinned or held."""
        with self._lock:
            if not self._unevictable(map_id):
                self._remove(map_id)

    @property
    def held_bytes(self) -> int:
        """Bytes of the entries that holders keep (:meth:`hold`)."""
        with self._lock:
            return sum(self._sizes[k] for k in self._holds)

    def _unevictable(self, map_id: str) -> bool:
        return map_id in self._pinned or map_id in self._holds

    def _touch(self, map_id: str) -> MapEntry | None:
        entry = self._entries.get(map_id)
        if entry is not None:
            self._entries.move_to_end(map_id)
        return entry

    def _insert(self, entry: MapEntry, pinned: bool) -> None:
        size = entry.nbytes
        if not pinned and size > self.max_bytes:
            return
        self._remove(entry.map_id)
        self._entries[entry.map_id] = entry
        self._sizes[entry.map_id] = size
        self.current_bytes += size
        if pinned:
            self._pinned.add(entry.map_id)
        for victim in [k for k in self._entries if not self._unevictable(k)]:
            if self.current_bytes <= self.max_bytes:
                break
            self._remove(victim)

    def _remove(self, map_id: str) -> None:
        if map_id in self._entries:
            del self._entries[map_id]
            self.current_bytes -= self._sizes.pop(map_id)
            self._pinned.discard(map_id)
