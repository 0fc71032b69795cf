"""Moving obstacles from requests into :class:`planner.Track`, within the settings' limits.

The conversion layer for tracks (beside :mod:`service.flows.convert` for maps and plans): positions
in the map's frame become local metres (lon/lat projected with the map's frame), and every
limit of the settings is checked before any planning starts. The planner's own track checks
(strictly increasing times, finite values, a positive radius) are reused, not repeated: its
:class:`~planner.core.errors.InvalidTrackError` becomes the service's error of its reason, naming
the field (a reason without one stays the planner's ``invalid_track``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from planner import Deadline, InvalidTrackError, Track
from service.app.settings import Settings
from service.flows.positions import outside_extent
from service.maps.cache import MapEntry
from service.problems.callers_terms import map_extent_text
from service.problems.errors import TooManyTrackSamplesError, TooManyTracksError
from service.problems.track_errors import (
    DuplicateTrackIdError,
    TrackError,
    TrackNotFiniteError,
    TrackOutsideMapError,
    TrackRadiusNotPositiveError,
    TrackTimesNotIncreasingError,
    TrackTooFastError,
)
from service.schemas.tracks import MovingObstacleIn

__all__ = ["tracks_in"]


# The planner's InvalidTrackError reasons: the service's error and the field it names.
_PLANNER_REASONS: dict[str, tuple[type[TrackError], str]] = {
    "times_not_increasing": (TrackTimesNotIncreasingError, ".samples"),
    "radius_not_positive": (TrackRadiusNotPositiveError, ".radius_m"),
    "not_finite": (TrackNotFiniteError, ""),
}


def _local_points(entry: MapEntry, points: np.ndarray) -> np.ndarray:
    """Points (N x 2) in the map's frame as local metres (vectorised projection)."""
    if not entry.geographic:
        return points
    assert entry.frame is not None
    x, y = entry.frame.to_local(points[:, 0], points[:, 1])
    return np.column_stack([x, y])


def _build(obstacle: MovingObstacleIn, entry: MapEntry) -> Track:
    """The planner's track of one request obstacle (raises the planner's track errors)."""
    low = obstacle.z_min_m or 0.0
    high = obstacle.z_max_m if obstacle.z_max_m is not None else math.inf
    if obstacle.samples is not None:
        times = [sample.t for sample in obstacle.samples]
        raw = np.array([sample.position for sample in obstacle.samples], dtype=float)
        positions = _local_points(entry, raw)
        samples = list(zip(times, positions.tolist(), strict=True))
        return Track.from_samples(
            obstacle.id, obstacle.radius_m, samples, z_min_m=low, z_max_m=high
        )
    assert obstacle.position is not None and obstacle.velocity is not None
    position = _local_points(entry, np.array([obstacle.position], dtype=float))[0]
    return Track.constant_velocity(
        obstacle.id,
        obstacle.radius_m,
        obstacle.t or 0.0,
        tuple(position),
        obstacle.velocity,
        z_min_m=low,
        z_max_m=high,
    )


def _check_extent(track: Track, entry: MapEntry, margin_m: float, field: str) -> None:
    outside = outside_extent(entry, track.positions_m, margin_m)
    if outside.any():
        index = int(np.flatnonzero(outside)[0])
        where = f"{field}.samples[{index}].position" if len(outside) > 1 else f"{field}.position"
        raise TrackOutsideMapError(
            f"track {track.id!r} is more than {margin_m:g} m outside the map's extent "
            f"{map_extent_text(entry)}",
            obstacle_id=track.id,
            field=where,
        )


def _check_speed(track: Track, limit_mps: float, field: str) -> None:
    speed = track.max_speed_mps
    if speed > limit_mps:
        raise TrackTooFastError(
            f"track {track.id!r} moves at {speed:.1f} m/s, faster than the limit of "
            f"{limit_mps:g} m/s",
            obstacle_id=track.id,
            field=field,
        )


def tracks_in(
    entry: MapEntry,
    obstacles: Sequence[MovingObstacleIn],
    settings: Settings,
    deadline: Deadline | None = None,
    *,
    field: str = "moving_obstacles",
) -> tuple[Track, ...]:
    """The request's moving obstacles as planner tracks in local metres, every limit checked.

    ``deadline`` (the request's) is checked before each track: many long tracks take a while.

    Raises :class:`TooManyTracksError`, :class:`TooManyTrackSamplesError` or a
    :class:`TrackError` (its ``field`` points into the request, e.g.
    ``moving_obstacles[2].samples[5].position``).
    """
    if len(obstacles) > settings.max_tracks:
        raise TooManyTracksError(
            "moving obstacles", len(obstacles), settings.max_tracks, field=field
        )
    deadline = deadline or Deadline.never()
    seen: set[str] = set()
    tracks = []
    for index, obstacle in enumerate(obstacles):
        deadline.check("reading the moving obstacles")
        where = f"{field}[{index}]"
        if obstacle.id in seen:
            raise DuplicateTrackIdError(
                f"two moving obstacles are named {obstacle.id!r}",
                obstacle_id=obstacle.id,
                field=f"{where}.id",
            )
        seen.add(obstacle.id)
        count = len(obstacle.samples or ())
        if count > settings.max_track_samples:
            raise TooManyTrackSamplesError(
                f"samples in track {obstacle.id!r}",
                count,
                settings.max_track_samples,
                field=f"{where}.samples",
            )
        try:
            track = _build(obstacle, entry)
        except InvalidTrackError as error:
            if error.reason not in _PLANNER_REASONS:
                raise
            kind, member = _PLANNER_REASONS[error.reason]
            raise kind(str(error), obstacle_id=obstacle.id, field=where + member) from error
        _check_extent(track, entry, settings.track_extent_margin_m, where)
        _check_speed(track, settings.max_track_speed_mps, where)
        tracks.append(track)
    return tuple(tracks)
