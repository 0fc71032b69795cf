"""Zones published during a flight: requests into planner zones, their maps held in the map cache.

:func:`zone_in` turns a stream's or session's zone into a :class:`planner.Obstacle` of kind
no_fly in the map's local metres, every coordinate checked as every position of a request is
(:func:`service.flows.positions.local_positions`: finite, on a GeoJSON map a lon/lat, within the
map's extent plus ``track_extent_margin_m``), its periods read by the planner's one rule.
:class:`HeldZoneMaps` is the planner's maker of the maps with such a zone
(:class:`planner.ZoneRules`) for one stream or session: each map is held in the service's map
cache (:meth:`service.maps.cache.MapCache.hold`) as its own entry, counted in the cache's
budget, refused with ``map_memory_full`` when it does not fit; a later zone's map replaces the
earlier one, and :meth:`HeldZoneMaps.release` gives back and drops what the flight held.
"""

from __future__ import annotations

import threading
import uuid
from collections.abc import Callable, Sequence

import numpy as np
import shapely

from planner import (
    Deadline,
    InvalidMapError,
    Obstacle,
    ObstacleKind,
    PlanningCancelledError,
    PlanningMap,
    PublishedZone,
    map_with_zone,
    read_periods,
)
from service.app.settings import Settings
from service.flows.positions import local_positions
from service.maps.cache import MapCache, MapEntry
from service.problems.errors import InvalidZoneError, TooManyPublishedZonesError
from service.schemas.streaming import PublishedZoneIn, ZoneIn

__all__ = ["HeldZoneMaps", "published_in", "zone_in"]


def _ring(entry: MapEntry, ring: Sequence[Sequence[float]], margin_m: float, field: str) -> list:
    """One ring in local metres, each point checked (``field[i]`` names point ``i``)."""
    named: Callable[[int], str] = lambda index: f"{field}[{index}]"  # noqa: E731
    return local_positions(entry, np.array(ring, dtype=float), margin_m, named).tolist()


def zone_in(entry: MapEntry, zone: ZoneIn, margin_m: float, field: str) -> Obstacle:
    """The planner's no-fly zone of a request's ``zone`` (``field`` names it in the request).

    Raises :class:`~service.problems.errors.PositionError` for a coordinate the map cannot
    take and :class:`InvalidZoneError` for a ring that makes no polygon or a bad period.
    """
    shell = _ring(entry, zone.polygon, margin_m, f"{field}.polygon")
    holes = [
        _ring(entry, hole, margin_m, f"{field}.holes[{index}]")
        for index, hole in enumerate(zone.holes)
    ]
    try:
        polygon = shapely.Polygon(shell, holes)
    except (ValueError, shapely.errors.GEOSException) as error:
        raise InvalidZoneError(
            f"zone {zone.id!r} is not a valid polygon", field=f"{field}.polygon"
        ) from error
    try:
        active = read_periods([p.model_dump() for p in zone.active], zone.id) if zone.active else ()
    except InvalidMapError as error:
        raise InvalidZoneError(str(error), field=f"{field}.active") from error
    return Obstacle(
        zone.id,
        polygon,
        ObstacleKind.NO_FLY,
        base_m=zone.floor_m or 0.0,
        top_m=zone.ceiling_m if zone.ceiling_m is not None else float("inf"),
        active=active,
    )


def published_in(
    entry: MapEntry,
    items: Sequence[PublishedZoneIn],
    settings: Settings,
    field: str = "published_zones",
) -> tuple[PublishedZone, ...]:
    """A stream's published zones, each checked (:func:`zone_in`), within the settings' count."""
    if len(items) > settings.max_published_zones:
        raise TooManyPublishedZonesError(
            "published zones", len(items), settings.max_published_zones, field=field
        )
    margin = settings.track_extent_margin_m
    return tuple(
        PublishedZone(item.at_s, zone_in(entry, item.zone, margin, f"{field}[{index}].zone"))
        for index, item in enumerate(items)
    )


class HeldZoneMaps:
    """Builds one flight's maps with published zones, each held in ``cache`` while in use.

    An entry's id is the flight's own (the base map's id and a random suffix): it is never
    shared, so it is dropped from the cache once released. Thread-safe; a map made after
    :meth:`release` (a step still running when its flight ended) is given back at once.
    """

    def __init__(self, cache: MapCache, entry: MapEntry) -> None:
        self._cache = cache
        self._entry = entry
        self._held: list[str] = []
        self._vertices = entry.vertex_count  # the base map's and every zone's so far
        self._closed = False
        self._lock = threading.Lock()

    def __call__(self, city: PlanningMap, zone: Obstacle, deadline: Deadline) -> PlanningMap:
        """The map of ``city`` and ``zone``, held in the cache (``map_memory_full`` if no room)."""
        built = map_with_zone(city, zone, deadline)
        with self._lock:
            self._vertices += len(shapely.get_coordinates(zone.geometry))
            vertices = self._vertices
        derived = MapEntry(
            f"{self._entry.map_id}~zones-{uuid.uuid4().hex[:16]}",
            built,
            self._entry.frame,
            self._entry.geographic,
            b"",
            len(built.world.members),
            vertices,
        )
        held = self._cache.hold(derived)
        with self._lock:
            closed = self._closed
            earlier, self._held = (self._held, [held.map_id]) if not closed else ([], [])
        self._give_back([held.map_id] if closed else earlier)
        if closed:
            raise PlanningCancelledError("the flight has ended")
        assert isinstance(held.city, PlanningMap)
        return held.city

    @property
    def held(self) -> tuple[str, ...]:
        """The ids of the entries held now."""
        with self._lock:
            return tuple(self._held)

    def release(self) -> None:
        """Give back every map held (the flight ended, or the session closed)."""
        with self._lock:
            earlier, self._held, self._closed = self._held, [], True
        self._give_back(earlier)

    def _give_back(self, map_ids: Sequence[str]) -> None:
        for map_id in map_ids:
            self._cache.release(map_id)
            self._cache.discard(map_id)
