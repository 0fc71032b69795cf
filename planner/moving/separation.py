"""Exact separation between a timed path and moving obstacles: closest approach in closed form.

A :class:`~planner.core.timed_path.TimedPath` moves linearly between its waypoints (a wait is two
waypoints at one position) and holds its first and last points outside its time span. A
:class:`~planner.moving.tracks.Track` is piecewise linear too, so on every interval between
consecutive breakpoints of either motion the relative position
``r(s) = r0 + s v`` (``s`` in [0, 1]) is linear and its smallest norm is at
``s* = clamp(-r0.v / v.v, 0, 1)``: no sampling, every instant of the path's time span.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from planner.core.timed_path import TimedPath
from planner.core.types import Separation
from planner.moving.tracks import Track

__all__ = ["closest_approach", "first_loss", "min_separation", "separations"]


def _pieces(path: TimedPath, track: Track) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Breakpoints (K,) of both motions over the path's span and the relative positions there."""
    times, points = path.times_s, path.points
    if np.any(np.diff(times) < 0):
        raise ValueError("path times must be non-decreasing")
    inner = track.times_s[(track.times_s > times[0]) & (track.times_s < times[-1])]
    breaks = np.union1d(times, inner)
    # np.interp picks one side at a repeated time; a timed path has no jumps, so both agree.
    path_x = np.interp(breaks, times, points[:, 0])
    path_y = np.interp(breaks, times, points[:, 1])
    relative = np.column_stack([path_x, path_y]) - track.position_at(breaks)
    return breaks, relative[:-1], relative[1:]


def closest_approach(path: TimedPath, track: Track) -> tuple[float, float]:
    """The smallest centre-to-centre distance (m) between path and track, and when (s).

    Head-on along the x axis at 2 m/s each, passing 1 m apart at t = 5:

    >>> heading = Track.constant_velocity("b", 0.5, 0.0, (20.0, 1.0), (-2.0, 0.0))
    >>> closest_approach(TimedPath([[0.0, 0.0], [20.0, 0.0]], [0.0, 10.0]), heading)
    (1.0, 5.0)
    """
    breaks, r0, r1 = _pieces(path, track)
    if len(breaks) == 1:
        start = np.hypot(*(path.points[0] - track.position_at(breaks[0])))
        return float(start), float(breaks[0])
    v = r1 - r0
    vv = np.einsum("ij,ij->i", v, v)
    safe = np.where(vv > 0, vv, 1.0)
    s = np.where(vv > 0, np.clip(-np.einsum("ij,ij->i", r0, v) / safe, 0.0, 1.0), 0.0)
    distance = np.hypot(*(r0 + s[:, None] * v).T)
    k = int(np.argmin(distance))
    when = breaks[k] + s[k] * (breaks[k + 1] - breaks[k])
    return float(distance[k]), float(when)


def first_loss(path: TimedPath, track: Track, required_m: float) -> float | None:
    """The first time (s) the distance drops below ``required_m``, or ``None`` if it never does.

    Solves ``|r0 + s v|^2 = required^2`` on each interval (the smaller root).

    >>> heading = Track.constant_velocity("b", 0.5, 0.0, (20.0, 0.0), (-2.0, 0.0))
    >>> first_loss(TimedPath([[0.0, 0.0], [20.0, 0.0]], [0.0, 10.0]), heading, 4.0)
    4.0
    >>> first_loss(TimedPath([[0.0, 0.0], [2.0, 0.0]], [0.0, 1.0]), heading, 4.0) is None
    True
    """
    breaks, r0, r1 = _pieces(path, track)
    if len(breaks) == 1:
        distance, when = closest_approach(path, track)
        return when if distance < required_m else None
    v = r1 - r0
    a = np.einsum("ij,ij->i", v, v)
    b = 2.0 * np.einsum("ij,ij->i", r0, v)
    c = np.einsum("ij,ij->i", r0, r0) - required_m**2
    inside_at_start = c < 0
    disc = b * b - 4 * a * c
    with np.errstate(invalid="ignore", divide="ignore"):
        root = (-b - np.sqrt(np.maximum(disc, 0.0))) / (2 * a)
    # a tangent (disc == 0) only touches the circle: not a loss
    enters = (a > 0) & (disc > 0) & (root >= 0) & (root <= 1)
    s = np.where(inside_at_start, 0.0, np.where(enters, root, np.nan))
    hits = np.flatnonzero(inside_at_start | enters)
    if len(hits) == 0:
        return None
    k = int(hits[0])
    return float(breaks[k] + s[k] * (breaks[k + 1] - breaks[k]))


def separations(path: TimedPath, tracks: Sequence[Track]) -> tuple[Separation, ...]:
    """The closest approach to each track, in the order given.

    >>> still = Track.from_samples("pole", 1.0, [(0.0, (5.0, 3.0))])
    >>> separations(TimedPath([[0.0, 0.0], [10.0, 0.0]], [0.0, 5.0]), [still])
    (Separation(obstacle_id='pole', distance_m=3.0, time_s=2.5),)
    """
    result = []
    for track in tracks:
        distance, when = closest_approach(path, track)
        result.append(Separation(track.id, distance, when))
    return tuple(result)


def min_separation(found: Sequence[Separation]) -> float:
    """The smallest distance of a summary (``inf`` when there are no movers)."""
    return min((s.distance_m for s in found), default=math.inf)
