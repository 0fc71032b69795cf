"""The client's exceptions: transport failures apart from the problems the service answers.

Every exception the client raises on purpose derives from :class:`SkyrouteError`::

    SkyrouteError
    ├── TransportError            the request did not complete; the httpx error is __cause__
    │   ├── ConnectError          no connection (after the retries on connection errors)
    │   ├── RequestTimeoutError   connect, read, write or pool timeout (never retried)
    │   └── StreamBrokenError     a stream ended before its ``done`` event (resume it)
    ├── ResponseError             an answer that is not the documented shape (not problem+json)
    └── ProblemError              the service answered application/problem+json (.code, .problem)
        ├── InvalidRequestError   malformed_json, unsupported_media_type, validation_error,
        │                         non_finite_number, session_not_started, session_started,
        │                         invalid_volume
        ├── AuthError             unauthorized
        ├── UnknownResourceError  unknown_map, unknown_intent, unknown_suggestion, not_found,
        │                         method_not_allowed
        ├── PointError            start_/goal_ out_of_bounds, in_obstacle, in_margin; invalid_;
        │                         position_out_of_range, position_outside_map
        ├── LimitError            body_too_large, map_too_large, map_too_complex,
        │                         too_many_obstacles, too_many_vertices, batch_too_large,
        │                         too_many_tracks, too_many_track_samples, track_too_fast,
        │                         departure_too_far, too_many_maps, too_many_intents
        ├── UnplannableError      goal_unreachable, invalid_map, invalid_track, no_safe_plan,
        │                         planning_timeout, planning_failed, format_needs_georeference,
        │                         not_on_city_map,
        │                         intent_conflict, stale_ovn, invalid_state_transition,
        │                         airspace_not_clear,
        │                         track_times_not_increasing,
        │                         track_radius_not_positive, track_not_finite,
        │                         track_outside_map, duplicate_track_id
        └── ServiceUnavailableError  not_ready, overloaded, shutting_down, cancelled,
                                     store_unavailable, internal_error, body_timeout,
                                     too_many_requests, map_memory_full

Each stable problem ``code`` has its own class (``start_in_obstacle`` ->
:class:`StartInObstacleError`), made from the one table :data:`PROBLEM_CODES`; a code the
client does not know yet raises the plain :class:`ProblemError` of its status group
(:func:`clients.problem_lookup.error_for_problem` chooses).

>>> PROBLEM_CODES["start_in_obstacle"] is StartInObstacleError, StartInObstacleError.__mro__[1]
(True, <class 'clients.errors.PointError'>)
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import TypeVar

from clients.results import Problem

__all__ = [
    "PROBLEM_CODES",
    "AirspaceNotClearError",
    "AuthError",
    "BatchTooLargeError",
    "BodyTimeoutError",
    "BodyTooLargeError",
    "CancelledError",
    "ConnectError",
    "DepartureTooFarError",
    "DuplicateTrackIdError",
    "FormatNeedsGeoreferenceError",
    "GoalInMarginError",
    "GoalInObstacleError",
    "GoalNotJoinedError",
    "GoalOutOfBoundsError",
    "GoalUnreachableError",
    "IntentConflictError",
    "InsideZoneError",
    "InternalError",
    "InvalidGoalError",
    "InvalidMapError",
    "InvalidRequestError",
    "InvalidStartError",
    "InvalidStateTransitionError",
    "InvalidTrackError",
    "InvalidVolumeError",
    "InvalidZoneError",
    "LimitError",
    "MalformedJsonError",
    "MapMemoryFullError",
    "MapTooComplexError",
    "MapTooLargeError",
    "MethodNotAllowedError",
    "NoSafePlanError",
    "NonFiniteNumberError",
    "NotFoundError",
    "NotOnCityMapError",
    "NotReadyError",
    "OverloadedError",
    "PlanningFailedError",
    "PlanningTimeoutError",
    "PointError",
    "PositionOutOfRangeError",
    "PositionOutsideMapError",
    "ProblemError",
    "RequestTimeoutError",
    "ResponseError",
    "ServiceUnavailableError",
    "SessionNotStartedError",
    "SessionStartedError",
    "ShuttingDownError",
    "SkyrouteError",
    "StaleOvnError",
    "StartInMarginError",
    "StartInObstacleError",
    "StartNotJoinedError",
    "StartOutOfBoundsError",
    "StoreUnavailableError",
    "StreamBrokenError",
    "TooManyIntentsError",
    "TooManyMapsError",
    "TooManyObstaclesError",
    "TooManyPublishedZonesError",
    "TooManyRequestsError",
    "TooManyTrackSamplesError",
    "TooManyTracksError",
    "TooManyVerticesError",
    "TrackNotFiniteError",
    "TrackOutsideMapError",
    "TrackRadiusNotPositiveError",
    "TrackTimesNotIncreasingError",
    "TrackTooFastError",
    "TransportError",
    "UnauthorizedError",
    "UnknownIntentError",
    "UnknownSuggestionError",
    "UnknownMapError",
    "UnknownResourceError",
    "UnplannableError",
    "UnsupportedMediaTypeError",
    "ValidationError",
]


class SkyrouteError(Exception):
    """Base of every error the client raises on purpose."""


class TransportError(SkyrouteError):
    """The request did not complete: no connection, a timeout, a stream cut short."""


class ConnectError(TransportError):
    """No connection could be made to the service (retried first, see ``retries``)."""


class RequestTimeoutError(TransportError):
    """A connect, read, write or pool timeout (``timeout`` of the client); never retried."""


class StreamBrokenError(TransportError):
    """A stream ended before its ``done`` event; ``last_event_id`` says where to resume."""

    def __init__(self, message: str, last_event_id: str | None) -> None:
        super().__init__(message)
        self.last_event_id = last_event_id


class ResponseError(SkyrouteError):
    """The service answered something the client cannot read (status ``status``)."""

    def __init__(self, message: str, status: int) -> None:
        super().__init__(message)
        self.status = status


class ProblemError(SkyrouteError):
    """The service answered a problem (RFC 9457): ``.code``, ``.status`` and ``.problem``."""

    def __init__(self, problem: Problem) -> None:
        where = f" [{problem.field}]" if problem.field else ""
        super().__init__(f"{problem.code} ({problem.status}): {problem.detail}{where}")
        self.problem = problem

    @property
    def code(self) -> str:
        """The problem's stable code, e.g. ``start_in_obstacle``."""
        return self.problem.code

    @property
    def status(self) -> int:
        """The HTTP status of the answer."""
        return self.problem.status


class InvalidRequestError(ProblemError):
    """The request itself is wrong: not JSON, not JSON content, or a field fails validation."""


class AuthError(ProblemError):
    """The API key is missing or wrong."""


class UnknownResourceError(ProblemError):
    """The map (or path) is not there: register the map again, the same map gets the same id."""


class PointError(ProblemError):
    """The start or the goal cannot be flown from or to (``problem.field`` says which)."""


class LimitError(ProblemError):
    """A limit of the service was exceeded before any work started."""


class UnplannableError(ProblemError):
    """The problem is well formed but has no answer in the asked form."""


class ServiceUnavailableError(ProblemError):
    """The service cannot answer now (warming up, overloaded) or failed; try again later."""


G = TypeVar("G", bound=ProblemError)
_CLASSES: dict[str, type[ProblemError]] = {}


def _problem(code: str, group: type[G]) -> type[G]:
    """A new class for one problem code under its group, registered in :data:`PROBLEM_CODES`."""
    name = "".join(part.capitalize() for part in code.removesuffix("_error").split("_")) + "Error"
    doc = f"The service answered the problem ``{code}`` ({group.__name__} group)."
    cls = type(name, (group,), {"__doc__": doc, "__module__": __name__})
    _CLASSES[code] = cls
    return cls


# The one table: every problem code the service documents, each with its group.
MalformedJsonError = _problem("malformed_json", InvalidRequestError)
UnsupportedMediaTypeError = _problem("unsupported_media_type", InvalidRequestError)
ValidationError = _problem("validation_error", InvalidRequestError)
NonFiniteNumberError = _problem("non_finite_number", InvalidRequestError)
SessionNotStartedError = _problem("session_not_started", InvalidRequestError)
SessionStartedError = _problem("session_started", InvalidRequestError)
UnauthorizedError = _problem("unauthorized", AuthError)
UnknownMapError = _problem("unknown_map", UnknownResourceError)
NotFoundError = _problem("not_found", UnknownResourceError)
UnknownIntentError = _problem("unknown_intent", UnknownResourceError)
UnknownSuggestionError = _problem("unknown_suggestion", UnknownResourceError)
MethodNotAllowedError = _problem("method_not_allowed", UnknownResourceError)
StartOutOfBoundsError = _problem("start_out_of_bounds", PointError)
GoalOutOfBoundsError = _problem("goal_out_of_bounds", PointError)
StartInObstacleError = _problem("start_in_obstacle", PointError)
GoalInObstacleError = _problem("goal_in_obstacle", PointError)
StartInMarginError = _problem("start_in_margin", PointError)
GoalInMarginError = _problem("goal_in_margin", PointError)
StartNotJoinedError = _problem("start_not_joined", PointError)
GoalNotJoinedError = _problem("goal_not_joined", PointError)
InvalidStartError = _problem("invalid_start", PointError)
InvalidGoalError = _problem("invalid_goal", PointError)
PositionOutOfRangeError = _problem("position_out_of_range", PointError)
PositionOutsideMapError = _problem("position_outside_map", PointError)
BodyTooLargeError = _problem("body_too_large", LimitError)
MapTooLargeError = _problem("map_too_large", LimitError)
MapTooComplexError = _problem("map_too_complex", LimitError)
TooManyObstaclesError = _problem("too_many_obstacles", LimitError)
TooManyVerticesError = _problem("too_many_vertices", LimitError)
BatchTooLargeError = _problem("batch_too_large", LimitError)
TooManyTracksError = _problem("too_many_tracks", LimitError)
TooManyTrackSamplesError = _problem("too_many_track_samples", LimitError)
TrackTooFastError = _problem("track_too_fast", LimitError)
DepartureTooFarError = _problem("departure_too_far", LimitError)
InvalidVolumeError = _problem("invalid_volume", InvalidRequestError)
TooManyMapsError = _problem("too_many_maps", LimitError)
TooManyIntentsError = _problem("too_many_intents", LimitError)
TooManyPublishedZonesError = _problem("too_many_published_zones", LimitError)
GoalUnreachableError = _problem("goal_unreachable", UnplannableError)
InvalidMapError = _problem("invalid_map", UnplannableError)
InvalidTrackError = _problem("invalid_track", UnplannableError)
NoSafePlanError = _problem("no_safe_plan", UnplannableError)
PlanningTimeoutError = _problem("planning_timeout", UnplannableError)
PlanningFailedError = _problem("planning_failed", UnplannableError)
FormatNeedsGeoreferenceError = _problem("format_needs_georeference", UnplannableError)
NotOnCityMapError = _problem("not_on_city_map", UnplannableError)
IntentConflictError = _problem("intent_conflict", UnplannableError)
AirspaceNotClearError = _problem("airspace_not_clear", UnplannableError)
StaleOvnError = _problem("stale_ovn", UnplannableError)
InvalidStateTransitionError = _problem("invalid_state_transition", UnplannableError)
TrackTimesNotIncreasingError = _problem("track_times_not_increasing", UnplannableError)
TrackRadiusNotPositiveError = _problem("track_radius_not_positive", UnplannableError)
TrackNotFiniteError = _problem("track_not_finite", UnplannableError)
TrackOutsideMapError = _problem("track_outside_map", UnplannableError)
DuplicateTrackIdError = _problem("duplicate_track_id", UnplannableError)
InvalidZoneError = _problem("invalid_zone", UnplannableError)
InsideZoneError = _problem("inside_zone", UnplannableError)
NotReadyError = _problem("not_ready", ServiceUnavailableError)
OverloadedError = _problem("overloaded", ServiceUnavailableError)
ShuttingDownError = _problem("shutting_down", ServiceUnavailableError)
CancelledError = _problem("cancelled", ServiceUnavailableError)
StoreUnavailableError = _problem("store_unavailable", ServiceUnavailableError)
InternalError = _problem("internal_error", ServiceUnavailableError)
BodyTimeoutError = _problem("body_timeout", ServiceUnavailableError)
TooManyRequestsError = _problem("too_many_requests", ServiceUnavailableError)
MapMemoryFullError = _problem("map_memory_full", ServiceUnavailableError)

PROBLEM_CODES: Mapping[str, type[ProblemError]] = MappingProxyType(_CLASSES)
