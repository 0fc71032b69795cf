"""The errors of a moving obstacle's track the service does not accept.

::

    ServiceError                   (:mod:`service.problems.errors`)
    └── TrackError                 a moving obstacle's track the service does not accept
        ├── TrackTimesNotIncreasingError
        ├── TrackRadiusNotPositiveError
        ├── TrackNotFiniteError
        ├── TrackTooFastError      faster than max_track_speed_mps
        ├── TrackOutsideMapError   farther outside the map than track_extent_margin_m
        └── DuplicateTrackIdError

Which status and code each answers with is :data:`service.problems.table.KINDS`, the one table.
"""

from __future__ import annotations

from service.problems.errors import ServiceError

__all__ = [
    "DuplicateTrackIdError",
    "TrackError",
    "TrackNotFiniteError",
    "TrackOutsideMapError",
    "TrackRadiusNotPositiveError",
    "TrackTimesNotIncreasingError",
    "TrackTooFastError",
]


class TrackError(ServiceError):
    """A moving obstacle's track the service does not accept; ``obstacle_id`` names it."""

    def __init__(self, message: str, *, obstacle_id: str, field: str) -> None:
        super().__init__(message, field=field)
        self.obstacle_id = obstacle_id


class TrackTimesNotIncreasingError(TrackError):
    """A track's sample times are not strictly increasing."""


class TrackRadiusNotPositiveError(TrackError):
    """A track's radius is zero or negative."""


class TrackNotFiniteError(TrackError):
    """A track holds a NaN or infinite value."""


class TrackTooFastError(TrackError):
    """A track moves faster than ``max_track_speed_mps``."""


class TrackOutsideMapError(TrackError):
    """A track sample lies outside the map by more than ``track_extent_margin_m``."""


class DuplicateTrackIdError(TrackError):
    """Two moving obstacles of one request share an id."""
