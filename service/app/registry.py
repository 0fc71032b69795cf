"""Map identity and registration: canonical JSON, content id, the cache and the state store.

A map's canonical JSON is its identity (``map_id`` is the sha256 of it); registering checks the
settings' limits and builds it once per process (:mod:`service.maps.build`) into this app's
cache, and keeps the document in the state store for the tenant (:mod:`service.app.map_uses`)
so that every worker and replica can build it from there. It is the runtime's map service, so
it lives beside the runtime; ``service.maps`` below it knows nothing of settings or the runtime.
"""

from __future__ import annotations

import hashlib
import json
import re
from typing import Any

import numpy as np
import shapely
from pydantic import ConfigDict, TypeAdapter

from planner import DEMO_BOUNDS, Deadline, demo_city
from service.app import map_uses
from service.app.runtime import Runtime
from service.app.settings import Settings
from service.maps.build import build_entry, prepare
from service.maps.cache import MapEntry
from service.maps.city import CityLimits
from service.maps.limits import BuildLimits, MapModel, check_limits
from service.maps.zone_parts import ZoneWeights
from service.problems.errors import UnknownMapError
from service.schemas import (
    DEMO_MAP_ID,
    GeoPoint,
    LocalMap,
    MapIn,
    ObstacleIn,
)

__all__ = [
    "canonical_json",
    "demo_map",
    "lookup_map",
    "map_id_of",
    "register_builtin",
    "register_map",
    "resolve_map",
]

# Only keys are cached while a stored map is parsed: its values' strings (a city's 71,568
# building ids) would stay in pydantic's string cache, and each would hold a block of the model's
# memory, which could then not be given back (service.maps.obstacle_columns).
_MAP_ADAPTER: TypeAdapter[MapModel] = TypeAdapter(MapIn, config=ConfigDict(cache_strings="keys"))
_CONTENT_ID = re.compile(r"[0-9a-f]{64}")


def _ring(coords: Any) -> list[tuple[float, float]]:
    return [(float(x), float(y)) for x, y in np.asarray(coords)[:-1, :2]]


DEMO_ORIGIN = (9.9937, 53.5511)  # lon, lat of the demo's local (0, 0): central Hamburg


def demo_map() -> LocalMap:
    """The built-in demo district (``planner.datasets.demo_city``) as a local map, georeferenced."""
    obstacles = []
    for obstacle in demo_city():
        for part in shapely.get_parts(obstacle.geometry):
            obstacles.append(
                ObstacleIn(
                    id=obstacle.id if shapely.get_num_geometries(obstacle.geometry) == 1 else None,
                    kind=obstacle.kind.value,
                    polygon=_ring(part.exterior.coords),
                    holes=[_ring(hole.coords) for hole in part.interiors],
                )
            )
    origin = GeoPoint(lon=DEMO_ORIGIN[0], lat=DEMO_ORIGIN[1])  # so every output format works
    return LocalMap(bounds=DEMO_BOUNDS, resolution_m=1.0, obstacles=obstacles, origin=origin)


def canonical_json(map_in: MapModel) -> bytes:
    """The map's canonical JSON: defaults filled in, nulls dropped, keys sorted, compact.

    >>> a = LocalMap.model_validate({"bounds": [0, 0, 10, 10]})
    >>> b = LocalMap.model_validate({"bounds": [0, 0, 10.0, 10], "resolution_m": 1})
    >>> canonical_json(a) == canonical_json(b)
    True
    >>> canonical_json(a)
    b'{"bounds":[0.0,0.0,10.0,10.0],"obstacles":[],"resolution_m":1.0}'
    """
    # JSON-mode dump: the same content as parsing model_dump_json's text back, without the
    # text (20,000 small polygons: 0.3 s of CPU instead of 0.6 s; the same bytes).
    content = map_in.model_dump(mode="json", exclude_none=True)
    text = json.dumps(
        content, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )
    return text.encode()


def map_id_of(document: bytes) -> str:
    """The map id: sha256 of the canonical JSON, in hex."""
    return hashlib.sha256(document).hexdigest()


def _limits(runtime: Runtime, deadline: Deadline | None = None) -> BuildLimits:
    """The limits the settings put on a map and its build, and the request's deadline."""
    settings = runtime.settings
    city = None
    if settings.max_city_side_m > 0:
        city = CityLimits(
            settings.max_city_side_m,
            settings.max_city_obstacles,
            settings.max_city_vertices,
            runtime.windows,
        )
    return BuildLimits(
        max_obstacles=settings.max_obstacles,
        max_vertices=settings.max_vertices,
        max_cells=settings.max_cells,
        max_edge_cells=settings.max_edge_cells,
        deadline=deadline,
        city=city,
        zone_weights=_zone_weights(settings),
    )


def _zone_weights(settings: Settings) -> ZoneWeights:
    """The soft zones' weights the settings give a zone file's two soft restrictions."""
    return ZoneWeights(settings.zone_conditional_weight, settings.zone_no_restriction_weight)


def _built(
    runtime: Runtime, map_in: MapIn, limits: BuildLimits, stage: Deadline
) -> tuple[MapEntry, bool]:
    document = canonical_json(map_in)
    stage.check("canonical map")
    map_id = map_id_of(document)
    entry, built = runtime.cache.get_or_build(
        map_id, lambda: build_entry(map_in, map_id, document, limits)
    )
    runtime.metrics.cache_lookups.labels(result="miss" if built else "hit").inc()
    return entry, built


def register_map(
    runtime: Runtime, map_in: MapIn, tenant: str, deadline: Deadline | None = None
) -> tuple[MapEntry, bool]:
    """The built map (from the cache, or built now), kept for ``tenant``; whether it was built.

    The settings' limits apply; the build stops at ``deadline``. The map goes to the state
    store within the tenant's bound (:func:`service.app.map_uses.claim`), so that every worker
    and replica can build it from there.
    """
    stage = deadline or Deadline.never()
    check_limits(map_in, _limits(runtime))
    stage.check("map limits")
    entry, built = _built(runtime, map_in, _limits(runtime, deadline), stage)
    map_uses.claim(runtime, entry, tenant)
    return entry, built


def register_builtin(runtime: Runtime, map_in: MapIn) -> MapEntry:
    """A built-in map (the demo): built without the settings' limits, never in the store."""
    limits = BuildLimits(zone_weights=_zone_weights(runtime.settings))
    return _built(runtime, map_in, limits, Deadline.never())[0]


def lookup_map(
    runtime: Runtime, map_id: str, field: str = "map_id", deadline: Deadline | None = None
) -> MapEntry:
    """A registered map by id: this process's cache, else built once from the state store.

    Another worker or replica may have registered it: its canonical JSON is in the store, and
    the grids built from it stay in this process's cache. Unknown everywhere (or expired from
    the store: :func:`service.app.map_uses.still_kept`): 404.
    """
    try:
        entry = runtime.lookup(map_id, field)
    except UnknownMapError:
        if map_id == DEMO_MAP_ID:
            raise
    else:
        if entry.map_id == runtime.demo_map_id or map_uses.still_kept(runtime, entry.map_id):
            return entry
        raise UnknownMapError(map_id, field=field)
    document = runtime.store.get_map(map_id) if _CONTENT_ID.fullmatch(map_id) else None
    if document is None or map_id_of(document) != map_id:
        raise UnknownMapError(map_id, field=field)
    map_in = _MAP_ADAPTER.validate_json(document)
    limits = _limits(runtime, deadline)
    check_limits(map_in, limits)
    prepared = prepare(map_in)
    del map_in  # the model's memory is free before the map's objects are made
    entry, _ = runtime.cache.get_or_build(
        map_id, lambda: build_entry(prepared, map_id, document, limits)
    )
    map_uses.still_kept(runtime, map_id)  # used now
    return entry


def resolve_map(
    runtime: Runtime,
    map_in: MapIn | None,
    map_id: str | None,
    tenant: str,
    deadline: Deadline | None = None,
) -> MapEntry:
    """The map a request refers to: inline (kept for ``tenant``) or by id, by ``deadline``."""
    if map_in is not None:
        return register_map(runtime, map_in, tenant, deadline)[0]
    return lookup_map(runtime, map_id or "", deadline=deadline)
