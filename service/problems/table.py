"""The one table of problem codes: which error or HTTP condition answers with which status and code.

Every problem+json answer (:mod:`service.problems.bodies`), every handler
(:mod:`service.problems.handlers`) and the OpenAPI description of every error response
(:mod:`service.problems.openapi`) are made from :data:`KINDS`; nothing else lists codes.

How to add a code
-----------------
* A new planner error (a subclass of ``planner.PlanningError`` with its own ``code`` class
  attribute) needs no edit: it answers 422 with its ``code``, its docstring's first line as the
  title, and its ``obstacle_id`` if it has one; it is documented under 422 automatically.
* For another status, a title of its own, a ``field`` or ``Retry-After``, add one
  :class:`ProblemKind` row to :data:`KINDS` naming the class (``error=``). Rows are looked up
  along the error's MRO, so a row for a subclass wins over its base class's.
* A new service error: subclass ``service.problems.errors.ServiceError`` and add its row here.
* A condition that is not an exception (an HTTP status Starlette raises) is a row with
  ``error=None``; :func:`kind_for_status` finds it by status.

>>> kind_for(PlanningCancelledError()).code, kind_for(PlanningCancelledError()).status
('cancelled', 503)
>>> kind_named("invalid_map").status
422
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from planner import (
    GoalUnreachableError,
    InsideZoneError,
    InvalidMapError,
    InvalidPointError,
    InvalidTrackError,
    MapTooComplexError,
    MapTooLargeError,
    NoSafePlanError,
    PlanningCancelledError,
    PlanningError,
    PlanningTimeoutError,
    PointInMarginError,
    PointInObstacleError,
    PointNotJoinedError,
    PointOutOfBoundsError,
)
from service.problems.errors import (
    BatchTooLargeError,
    BodyTimeoutError,
    DepartureTooFarError,
    GeoreferenceNeededError,
    IntentConflictError,
    InvalidZoneError,
    MapMemoryFullError,
    NotOnCityMapError,
    NotReadyError,
    OverloadedError,
    PositionOutOfRangeError,
    PositionOutsideMapError,
    SessionNotStartedError,
    SessionStartedError,
    ShuttingDownError,
    StoreUnavailableError,
    TooManyIntentsError,
    TooManyMapsError,
    TooManyObstaclesError,
    TooManyPublishedZonesError,
    TooManyRequestsError,
    TooManyTrackSamplesError,
    TooManyTracksError,
    TooManyVerticesError,
    UnauthorizedError,
    UnknownIntentError,
    UnknownMapError,
    UnknownSuggestionError,
)
from service.problems.http_errors import BodyTooLargeError
from service.problems.intent_errors import (
    AirspaceNotClearError,
    InvalidStateTransitionError,
    InvalidVolumeError,
    StaleOvnError,
)
from service.problems.track_errors import (
    DuplicateTrackIdError,
    TrackNotFiniteError,
    TrackOutsideMapError,
    TrackRadiusNotPositiveError,
    TrackTimesNotIncreasingError,
    TrackTooFastError,
)

__all__ = [
    "KINDS",
    "PROBLEM_MEDIA_TYPE",
    "TYPE_PREFIX",
    "ProblemKind",
    "documented_kinds",
    "kind_for",
    "kind_for_status",
    "kind_named",
]

PROBLEM_MEDIA_TYPE = "application/problem+json"
TYPE_PREFIX = "urn:skyroute:problem:"
_WHICH = ("start", "goal")


@dataclass(frozen=True)
class ProblemKind:
    """One row: a stable ``code`` (``{which}`` stands for start or goal), status and title.

    ``error`` is the exception class it answers (None: an HTTP condition or a validation
    outcome); ``field`` the request field it names by default (``{which}`` allowed);
    ``retry_after_s`` a ``Retry-After`` header for the client.
    """

    code: str
    status: int
    title: str
    error: type[Exception] | None = None
    field: str | None = None
    retry_after_s: int | None = None

    def codes(self) -> list[str]:
        """The concrete codes of this row (both start_ and goal_ forms of a ``{which}`` row)."""
        if "{which}" not in self.code:
            return [self.code]
        return [self.code.format(which=which) for which in _WHICH]


KINDS: tuple[ProblemKind, ...] = (
    # Request form (no exception class: decided by the handlers).
    ProblemKind("malformed_json", 400, "Malformed JSON"),
    ProblemKind("unsupported_media_type", 415, "Unsupported media type"),
    ProblemKind("validation_error", 422, "Invalid request"),
    ProblemKind("non_finite_number", 422, "Invalid request"),
    ProblemKind("not_found", 404, "Not found"),
    ProblemKind("method_not_allowed", 405, "Method not allowed"),
    ProblemKind("body_too_large", 413, "Request body too large", BodyTooLargeError),
    ProblemKind("internal_error", 500, "Internal error"),
    ProblemKind("unauthorized", 401, "Unauthorized", UnauthorizedError),
    # The planner's errors.
    ProblemKind(
        "{which}_out_of_bounds", 422, "Point outside the map", PointOutOfBoundsError, "{which}"
    ),
    ProblemKind(
        "{which}_in_obstacle", 422, "Point inside an obstacle", PointInObstacleError, "{which}"
    ),
    ProblemKind(
        "{which}_in_margin", 422, "Point too close to an obstacle", PointInMarginError, "{which}"
    ),
    ProblemKind(
        "{which}_not_joined",
        422,
        "Point valid but not joined to the grid",
        PointNotJoinedError,
        "{which}",
    ),
    ProblemKind("invalid_{which}", 422, "Invalid point", InvalidPointError, "{which}"),
    ProblemKind("goal_unreachable", 422, "Goal unreachable", GoalUnreachableError, "goal"),
    ProblemKind("map_too_large", 422, "Map too large", MapTooLargeError, "map"),
    ProblemKind("map_too_complex", 422, "Map too complex", MapTooComplexError, "map"),
    ProblemKind("invalid_map", 422, "Invalid map", InvalidMapError, "map"),
    ProblemKind("invalid_track", 422, "Invalid track", InvalidTrackError, "moving_obstacles"),
    ProblemKind("no_safe_plan", 422, "No safe plan", NoSafePlanError),
    ProblemKind("inside_zone", 422, "Inside a published zone", InsideZoneError),
    ProblemKind("planning_timeout", 422, "Planning deadline exceeded", PlanningTimeoutError),
    ProblemKind("cancelled", 503, "Planning cancelled", PlanningCancelledError, None, 1),
    ProblemKind("planning_failed", 422, "Planning failed", PlanningError),
    # The service's own errors.
    ProblemKind("unknown_map", 404, "Unknown map", UnknownMapError),
    ProblemKind("too_many_obstacles", 422, "Too many obstacles", TooManyObstaclesError),
    ProblemKind("too_many_vertices", 422, "Too many vertices", TooManyVerticesError),
    ProblemKind("batch_too_large", 422, "Batch too large", BatchTooLargeError),
    ProblemKind("format_needs_georeference", 422, "Map not georeferenced", GeoreferenceNeededError),
    ProblemKind("not_on_city_map", 422, "Not on city maps yet", NotOnCityMapError),
    ProblemKind("too_many_tracks", 422, "Too many moving obstacles", TooManyTracksError),
    ProblemKind("too_many_track_samples", 422, "Too many track samples", TooManyTrackSamplesError),
    ProblemKind(
        "too_many_published_zones", 422, "Too many published zones", TooManyPublishedZonesError
    ),
    ProblemKind("invalid_zone", 422, "Invalid published zone", InvalidZoneError),
    ProblemKind(
        "track_times_not_increasing",
        422,
        "Track times not increasing",
        TrackTimesNotIncreasingError,
    ),
    ProblemKind(
        "track_radius_not_positive", 422, "Track radius not positive", TrackRadiusNotPositiveError
    ),
    ProblemKind("track_not_finite", 422, "Track not finite", TrackNotFiniteError),
    ProblemKind("track_too_fast", 422, "Track too fast", TrackTooFastError),
    ProblemKind("track_outside_map", 422, "Track outside the map", TrackOutsideMapError),
    ProblemKind("duplicate_track_id", 422, "Duplicate track id", DuplicateTrackIdError),
    ProblemKind("position_out_of_range", 422, "Position not a lon/lat", PositionOutOfRangeError),
    ProblemKind("position_outside_map", 422, "Position outside the map", PositionOutsideMapError),
    ProblemKind("session_not_started", 409, "Session not started", SessionNotStartedError),
    ProblemKind("session_started", 409, "Session already started", SessionStartedError),
    ProblemKind("not_ready", 503, "Not ready", NotReadyError, None, 1),
    ProblemKind("overloaded", 503, "Overloaded", OverloadedError, None, 1),
    ProblemKind("shutting_down", 503, "Shutting down", ShuttingDownError, None, 5),
    ProblemKind("body_timeout", 408, "Request body too slow", BodyTimeoutError),
    ProblemKind("too_many_requests", 429, "Too many requests", TooManyRequestsError, None, 1),
    ProblemKind(
        "store_unavailable", 503, "State store unavailable", StoreUnavailableError, None, 2
    ),
    ProblemKind("map_memory_full", 503, "Map memory full", MapMemoryFullError, None, 5),
    ProblemKind("too_many_maps", 507, "Too many maps", TooManyMapsError),
    ProblemKind("too_many_intents", 507, "Too many intents", TooManyIntentsError),
    ProblemKind("intent_conflict", 409, "Intent in conflict", IntentConflictError),
    ProblemKind("unknown_intent", 404, "Unknown intent", UnknownIntentError),
    ProblemKind("unknown_suggestion", 404, "Unknown suggestion", UnknownSuggestionError),
    ProblemKind("departure_too_far", 422, "Departure too far ahead", DepartureTooFarError),
    ProblemKind("stale_ovn", 409, "Intent changed meanwhile", StaleOvnError),
    ProblemKind(
        "invalid_state_transition", 409, "State change not allowed", InvalidStateTransitionError
    ),
    ProblemKind("invalid_volume", 422, "Invalid volume", InvalidVolumeError, "extents"),
    ProblemKind("airspace_not_clear", 409, "Airspace not clear", AirspaceNotClearError),
)

_BY_CLASS = {kind.error: kind for kind in KINDS if kind.error is not None}
_BY_CODE = {kind.code: kind for kind in KINDS}


def _generic_kind(cls: type[PlanningError]) -> ProblemKind:
    """The row of a planner error that has its own ``code`` but no row: 422, its docstring."""
    title = (cls.__doc__ or cls.__name__).strip().splitlines()[0].rstrip(".")
    return ProblemKind(cls.code, 422, title[:80], cls)


def kind_for(error: Exception) -> ProblemKind:
    """The row that answers an error: its class's, a base class's, or ``internal_error``."""
    for cls in type(error).__mro__:
        kind = _BY_CLASS.get(cls)
        if kind is not None:
            if cls is PlanningError and isinstance(error, PlanningError):
                if error.code != PlanningError.code:  # a planner error with no row of its own
                    return _generic_kind(type(error))
            return kind
    return _BY_CODE["internal_error"]


def kind_named(code: str) -> ProblemKind:
    """The row of a code (``KeyError`` if there is none: codes are fixed at import)."""
    return _BY_CODE[code]


def kind_for_status(status: int) -> ProblemKind:
    """The row of an HTTP condition by status (``http_<status>`` if the table has none)."""
    for kind in KINDS:  # HTTP conditions come first in the table
        if kind.status == status:
            return kind
    return ProblemKind(f"http_{status}", status, "HTTP error")


def _planner_errors_without_row(cls: type[PlanningError] = PlanningError) -> Iterator[type]:
    for sub in cls.__subclasses__():
        if sub not in _BY_CLASS and sub.code != cls.code:
            yield sub
        yield from _planner_errors_without_row(sub)


def documented_kinds() -> list[ProblemKind]:
    """Every row, and a generic row for each planner error class that has none (at call time)."""
    return [*KINDS, *(_generic_kind(cls) for cls in _planner_errors_without_row())]
