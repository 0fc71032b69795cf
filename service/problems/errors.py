"""The errors the service raises itself, beside the planner's (``planner.core.errors``).

::

    ServiceError
    ├── UnknownMapError            map_id never registered with the state store
    ├── LimitError                 a configured limit, checked before work starts
    │   ├── TooManyObstaclesError
    │   ├── TooManyVerticesError
    │   ├── BatchTooLargeError
    │   ├── TooManyTracksError
    │   ├── TooManyTrackSamplesError
    │   └── TooManyPublishedZonesError
    ├── TrackError                 a moving obstacle's track (:mod:`service.problems.track_errors`)
    ├── SessionError               a WebSocket message out of order
    │   ├── SessionNotStartedError an observation or position before 'start'
    │   └── SessionStartedError    a second 'start'
    ├── PositionError              a position the map cannot take (named by ``field``)
    │   ├── PositionOutOfRangeError  a lon outside [-180, 180] or a lat outside [-90, 90]
    │   └── PositionOutsideMapError  farther outside the map's extent than the margin
    ├── InvalidZoneError           a published zone that is no polygon (named by ``field``)
    ├── GeoreferenceNeededError    lon/lat output (GeoJSON, missions) of a local map without origin
    ├── NotOnCityMapError          a feature city maps do not have yet (moving obstacles, streams)
    ├── UnauthorizedError          missing or wrong API key
    ├── NotReadyError              the service is still warming up
    ├── OverloadedError            the queue of planning work is full: retry later
    ├── ShuttingDownError          the service is stopping: retry on another replica
    ├── BodyTimeoutError           the request's body did not arrive within body_read_timeout_s
    ├── TooManyRequestsError       one client has too many bodies arriving at once
    ├── StoreUnavailableError      the state store (SQLite file, Redis) cannot be used now
    ├── MapMemoryFullError         the maps open sessions hold leave no room in the map cache
    ├── QuotaError                 a tenant holds as much in the state store as it may
    │   ├── TooManyMapsError       max_maps_per_tenant maps registered
    │   └── TooManyIntentsError    max_intents_per_tenant intents active
    ├── IntentConflictError        an airspace intent meets an accepted one (named if yours)
    ├── DepartureTooFarError       an intent departing later than intent_max_ahead_s from now
    ├── UnknownIntentError         no active intent of that id on the map is yours
    ├── UnknownSuggestionError     no suggestion of that id on the map is yours
    └── (versions, states, volumes: :mod:`service.problems.intent_errors`)

The body errors raised as HTTP exceptions are :mod:`service.problems.http_errors`.
Which status and code each answers with is :data:`service.problems.table.KINDS`, the one table.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from service.schemas.suggestions import IntentSuggestion

__all__ = [
    "BatchTooLargeError",
    "BodyTimeoutError",
    "DepartureTooFarError",
    "GeoreferenceNeededError",
    "IntentConflictError",
    "LimitError",
    "MapMemoryFullError",
    "NotOnCityMapError",
    "NotReadyError",
    "OverloadedError",
    "PositionError",
    "PositionOutOfRangeError",
    "PositionOutsideMapError",
    "QuotaError",
    "ServiceError",
    "SessionError",
    "SessionNotStartedError",
    "SessionStartedError",
    "ShuttingDownError",
    "StoreUnavailableError",
    "TooManyIntentsError",
    "TooManyMapsError",
    "TooManyObstaclesError",
    "TooManyRequestsError",
    "TooManyTrackSamplesError",
    "TooManyTracksError",
    "TooManyVerticesError",
    "UnauthorizedError",
    "UnknownIntentError",
    "UnknownSuggestionError",
    "UnknownMapError",
]


class ServiceError(Exception):
    """Base of the errors the service raises on purpose; ``field`` names the request field."""

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field


class UnknownMapError(ServiceError):
    """The map id was never registered with this service's state store."""

    def __init__(self, map_id: str, *, field: str = "map_id") -> None:
        super().__init__(
            f"map {map_id!r} is not registered; register it with POST /v1/maps "
            "(or send it inline) and use the id that comes back",
            field=field,
        )
        self.map_id = map_id


class LimitError(ServiceError):
    """A configured limit was exceeded; ``limit`` and ``actual`` say by how much."""

    def __init__(self, what: str, actual: int, limit: int, *, field: str) -> None:
        super().__init__(f"{what}: {actual}, more than the limit of {limit}", field=field)
        self.actual = actual
        self.limit = limit


class TooManyObstaclesError(LimitError):
    """The map has more obstacles than ``max_obstacles``."""


class TooManyVerticesError(LimitError):
    """The map's polygons have more vertices than ``max_vertices``."""


class BatchTooLargeError(LimitError):
    """The batch has more pairs than ``max_batch_size``."""


class TooManyTracksError(LimitError):
    """More moving obstacles than ``max_tracks``."""


class TooManyTrackSamplesError(LimitError):
    """A track with more samples than ``max_track_samples``."""


class TooManyPublishedZonesError(LimitError):
    """A stream with more published zones than ``max_published_zones``."""


class InvalidZoneError(ServiceError):
    """A zone published during a flight that is not a valid polygon (or its periods are not)."""


class SessionError(ServiceError):
    """A WebSocket session message that does not fit the session's state."""


class SessionNotStartedError(SessionError):
    """An observation or position came before the session's ``start`` message."""


class SessionStartedError(SessionError):
    """A second ``start`` message in one session."""


class PositionError(ServiceError):
    """A position of a request the map cannot take; ``field`` names it (``waypoints[3]``)."""


class PositionOutOfRangeError(PositionError):
    """A longitude outside [-180, 180] or a latitude outside [-90, 90] (on a GeoJSON map)."""


class PositionOutsideMapError(PositionError):
    """A position farther outside the map's extent than ``track_extent_margin_m``."""


class GeoreferenceNeededError(ServiceError):
    """An output in lon/lat (GeoJSON, the mission formats) of a local map without ``origin``."""


class NotOnCityMapError(ServiceError):
    """A request for what a city map (one past ``max_cells``) does not do; names it."""

    def __init__(self, feature: str, *, field: str = "map_id") -> None:
        why = f"{feature} are not planned on city maps yet (maps whose grid is over max_cells)"
        super().__init__(
            why + ": register the district they fly in as a map of its own", field=field
        )
        self.feature = feature


class UnauthorizedError(ServiceError):
    """The API key is missing or not one of the configured keys."""


class NotReadyError(ServiceError):
    """The service is still warming up its kernels or registering the demo map."""


class OverloadedError(ServiceError):
    """The queue of planning work is full; the client should retry after ``Retry-After``."""


class ShuttingDownError(ServiceError):
    """The service is stopping and takes no new work (or cancelled this work to stop)."""


class BodyTimeoutError(ServiceError):
    """The request's body did not arrive within ``body_read_timeout_s`` of its headers."""


class TooManyRequestsError(ServiceError):
    """One client has ``max_pending_bodies_per_client`` request bodies arriving already."""


class StoreUnavailableError(ServiceError):
    """The state store cannot be reached, or stayed too contended to commit: retry later."""


class MapMemoryFullError(ServiceError):
    """The maps that open sessions hold leave no room for this one in the map cache's budget.

    ``needed_bytes`` is what the map would hold, ``kept_bytes`` what the held and pinned maps
    hold, ``budget_bytes`` the cache's budget (``cache_bytes``).
    """

    def __init__(self, needed_bytes: int, kept_bytes: int, budget_bytes: int) -> None:
        mib = 1 << 20
        if needed_bytes > budget_bytes:
            why = "more than the whole budget: a smaller map (or resolution) is needed"
        else:
            why = "retry when a session ends"
        super().__init__(
            f"the map needs {needed_bytes / mib:.1f} MiB of the map cache, and the maps of open "
            f"sessions (and the demo map) keep {kept_bytes / mib:.1f} MiB of its "
            f"{budget_bytes / mib:.1f} MiB: {why}",
            field="map",
        )
        self.needed_bytes = needed_bytes
        self.kept_bytes = kept_bytes
        self.budget_bytes = budget_bytes


class QuotaError(ServiceError):
    """A tenant holds as many maps or intents in the state store as the settings allow.

    ``limit`` is the setting's value; the tenant makes room by waiting (intents expire, idle
    maps are removed) or releasing intents.
    """

    def __init__(self, message: str, *, limit: int, field: str | None = None) -> None:
        super().__init__(message, field=field)
        self.limit = limit


class TooManyMapsError(QuotaError):
    """The tenant has ``max_maps_per_tenant`` maps registered already."""


class TooManyIntentsError(QuotaError):
    """The tenant has ``max_intents_per_tenant`` intents active already."""


class IntentConflictError(ServiceError):
    """The intent's volumes meet those of an accepted intent of equal or higher priority.

    ``intent_id`` is the accepted intent's id when it is the caller's own (None when another
    tenant's: its id is not the caller's to know); ``time_s`` is when, in seconds after the
    refused intent's departure (its waypoints' clock), and ``conflict_at`` the same moment in
    UNIX seconds (the clock of ``departure_at``). ``field`` is what was sent: ``waypoints`` or
    ``extents``. ``suggestion`` is the way out (:mod:`service.flows.suggestions`), or None
    with ``suggestion_reason`` saying why there is none (and ``suggestion_url`` where it will be,
    when it was still planning); ``pending`` what that module needs to
    plan it after the check (its ``PendingSuggestion``), None once planned or when none is due.
    """

    def __init__(
        self,
        message: str,
        *,
        intent_id: str | None,
        time_s: float,
        conflict_at: float,
        field: str = "waypoints",
    ) -> None:
        super().__init__(message, field=field)
        self.intent_id = intent_id
        self.time_s = time_s
        self.conflict_at = conflict_at
        self.suggestion: IntentSuggestion | None = None
        self.suggestion_reason: str | None = None
        self.suggestion_url: str | None = None
        self.pending: object | None = None


class DepartureTooFarError(ServiceError):
    """An intent departs later after now than ``intent_max_ahead_s`` allows."""


class UnknownIntentError(ServiceError):
    """No active intent of that id on the map is the caller's.

    It was never accepted, was released, has expired, or is another tenant's.
    """


class UnknownSuggestionError(ServiceError):
    """No suggestion of that id on the map is the caller's (never handed out, or no longer kept)."""
