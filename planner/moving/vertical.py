"""Separation of a flight with heights from tracks with bands: only while they meet in height.

A track flies between ``z_min_m`` and ``z_max_m``; a UAV at height ``z`` meets it in height
while ``z_min_m - clearance < z < z_max_m + clearance`` (the rule of
:func:`planner.core.heights.band_reaches`, with the envelope's vertical clearance). On a timed
segment whose height changes linearly (a vertical leg: one position, the height from ``za`` to
``zb``; a level stretch: one height) that is one interval of time, found in closed form; over
it the horizontal closest approach is exact too (:func:`planner.moving.movers.segment_margin`,
on :func:`planner.geometry.primitives.closest_approach`, cut at the track's samples). Where the
UAV is over or under a track's band, the track is not near it, however close in plan view.

>>> climb = FlightHeights(TimedPath([[0.0, 0.0], [0.0, 0.0]], [0.0, 10.0]), np.array([0.0, 30.0]))
>>> heli = Track.from_samples("heli", 1.0, [(0.0, (0.0, 0.0))], z_min_m=20.0, z_max_m=40.0)
>>> meeting_span(climb, 0, heli, 5.0)  # from 15 m up: 5 s to 10 s
(5.0, 10.0)
>>> separations_in_height(climb, MoverPack.of([heli], 1.1), 5.0)
(Separation(obstacle_id='heli', distance_m=0.0, time_s=5.0),)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL, INLINE
from planner.core.timed_path import TimedPath
from planner.core.types import Separation
from planner.moving.movers import MoverPack, segment_margin
from planner.moving.tracks import Track

__all__ = [
    "FlightHeights",
    "HeightMargin",
    "margin_in_height",
    "meeting_span",
    "separations_in_height",
]


@dataclass(frozen=True, eq=False)
class FlightHeights:
    """A timed path in plan view and the height of each of its waypoints (m above ground).

    Between waypoints the height changes linearly in time, as the position does.
    """

    path: TimedPath
    heights_m: np.ndarray


@dataclass(frozen=True)
class HeightMargin:
    """The least ``distance - required`` to track ``index`` while it meets the flight in height.

    ``time_s`` is when; ``margin_m`` is ``inf`` (``index`` -1) where no track ever meets it.
    """

    margin_m: float
    index: int
    time_s: float


def meeting_span(
    flight: FlightHeights, segment: int, track: Track, clearance_m: float
) -> tuple[float, float] | None:
    """The times of waypoints ``segment`` to ``segment + 1`` that meet ``track`` in height.

    None where none does (or only the band's edge, at one instant).
    """
    times = np.ascontiguousarray(flight.path.times_s, dtype=float)
    heights = np.ascontiguousarray(flight.heights_m, dtype=float)
    low, high = track.z_min_m - clearance_m, track.z_max_m + clearance_m
    met, begin, end = _meeting(times, heights, segment, low, high)
    return (float(begin), float(end)) if met else None


def _height_margins(flight: FlightHeights, pack: MoverPack, clearance_m: float) -> np.ndarray:
    """Each track's least margin over the instants it meets the flight, and when: ``(count, 2)``.

    ``inf`` and ``nan`` for a track that never meets it.
    """
    low = np.array([t.z_min_m - clearance_m for t in pack.tracks], dtype=float)
    high = np.array([t.z_max_m + clearance_m for t in pack.tracks], dtype=float)
    path = flight.path
    points = np.ascontiguousarray(path.points, dtype=float)
    times = np.ascontiguousarray(path.times_s, dtype=float)
    heights = np.ascontiguousarray(flight.heights_m, dtype=float)
    return _margins_kernel(*pack.arrays(), low, high, times, points, heights)


@numba.njit(**IEEE_KERNEL)
def _margins_kernel(times, positions, offsets, velocities, required, low, high, path_t, path_xy,
                    heights):  # fmt: skip
    out = np.empty((low.size, 2))
    for k in range(low.size):
        best, best_t = np.inf, np.nan
        for segment in range(path_t.size - 1):
            met, begin, end = _meeting(path_t, heights, segment, low[k], high[k])
            if not met:
                continue
            ax, ay = _at(path_t, path_xy, begin)
            bx, by = _at(path_t, path_xy, end)
            margin, when = segment_margin(
                times, positions, offsets, velocities, required, k, ax, ay, begin, bx, by, end
            )
            if margin < best:
                best, best_t = margin, when
        out[k, 0], out[k, 1] = best, best_t
    return out


@numba.njit(**INLINE)
def _meeting(path_t, heights, segment, low, high):
    """:func:`meeting_span` on arrays: whether the segment meets the band, and when."""
    ta, tb = path_t[segment], path_t[segment + 1]
    za, zb = heights[segment], heights[segment + 1]
    if tb <= ta or za == zb:
        return low < za < high, ta, tb
    rate = (zb - za) / (tb - ta)
    first, second = ta + (low - za) / rate, ta + (high - za) / rate
    begin, end = max(min(first, second), ta), min(max(first, second), tb)
    return begin < end, begin, end


@numba.njit(**INLINE)
def _at(path_t, path_xy, t):
    """:meth:`TimedPath.position_at` in a kernel: ``np.interp``'s value on each axis."""
    return _interp(path_t, path_xy[:, 0], t), _interp(path_t, path_xy[:, 1], t)


@numba.njit(**INLINE)
def _interp(xp, fp, x):
    """``np.interp(x, xp, fp)`` for one ``x``, to the bit: numpy's cases in numpy's order."""
    last = xp.size - 1
    if x > xp[last]:
        return fp[last]
    if x < xp[0]:
        return fp[0]
    j = np.searchsorted(xp, x, side="right") - 1
    if j == last or xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    value = slope * (x - xp[j]) + fp[j]
    if np.isnan(value):
        value = slope * (x - xp[j + 1]) + fp[j + 1]
        if np.isnan(value) and fp[j] == fp[j + 1]:
            value = fp[j]
    return value


def margin_in_height(flight: FlightHeights, pack: MoverPack, clearance_m: float) -> HeightMargin:
    """The least margin over every track of ``pack`` while it meets the flight in height.

    A flight of one waypoint has no segment: no track meets it (``inf``).
    """
    if pack.count == 0:
        return HeightMargin(math.inf, -1, math.nan)
    margins = _height_margins(flight, pack, clearance_m)
    k = int(np.argmin(margins[:, 0]))  # the first of the least, as a loop keeping the less
    if not margins[k, 0] < math.inf:
        return HeightMargin(math.inf, -1, math.nan)
    return HeightMargin(float(margins[k, 0]), k, float(margins[k, 1]))


def separations_in_height(
    flight: FlightHeights, pack: MoverPack, clearance_m: float
) -> tuple[Separation, ...]:
    """The closest approach to each track that meets the flight in height, in the pack's order.

    A track it never meets in height is left out (it is never near the UAV).
    """
    if pack.count == 0:
        return ()
    margins = _height_margins(flight, pack, clearance_m)
    found = []
    for k, track in enumerate(pack.tracks):
        margin, when = float(margins[k, 0]), float(margins[k, 1])
        if math.isfinite(margin):
            distance = max(margin + float(pack.required_m[k]), 0.0)
            found.append(Separation(track.id, distance, when))
    return tuple(found)
