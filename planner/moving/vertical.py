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

import numpy as np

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
    times, heights = flight.path.times_s, flight.heights_m
    ta, tb = float(times[segment]), float(times[segment + 1])
    za, zb = float(heights[segment]), float(heights[segment + 1])
    low, high = track.z_min_m - clearance_m, track.z_max_m + clearance_m
    if tb <= ta or za == zb:
        return (ta, tb) if low < za < high else None
    rate = (zb - za) / (tb - ta)
    crossings = sorted((ta + (low - za) / rate, ta + (high - za) / rate))
    begin, end = max(crossings[0], ta), min(crossings[1], tb)
    return (begin, end) if begin < end else None


def _track_margin(
    flight: FlightHeights, pack: MoverPack, k: int, clearance_m: float
) -> tuple[float, float]:
    """The least margin to track ``k`` over the instants it meets the flight, and when."""
    path, best, best_t = flight.path, math.inf, math.nan
    for segment in range(max(len(path.times_s) - 1, 0)):
        span = meeting_span(flight, segment, pack.tracks[k], clearance_m)
        if span is None:
            continue
        a, b = path.position_at(span[0]), path.position_at(span[1])
        margin, when = segment_margin(*pack.arrays(), k, a[0], a[1], span[0], b[0], b[1], span[1])
        if margin < best:
            best, best_t = float(margin), float(when)
    return best, best_t


def margin_in_height(flight: FlightHeights, pack: MoverPack, clearance_m: float) -> HeightMargin:
    """The least margin over every track of ``pack`` while it meets the flight in height.

    A flight of one waypoint has no segment: no track meets it (``inf``).
    """
    worst = HeightMargin(math.inf, -1, math.nan)
    for k in range(pack.count):
        margin, when = _track_margin(flight, pack, k, clearance_m)
        if margin < worst.margin_m:
            worst = HeightMargin(margin, k, when)
    return worst


def separations_in_height(
    flight: FlightHeights, pack: MoverPack, clearance_m: float
) -> tuple[Separation, ...]:
    """The closest approach to each track that meets the flight in height, in the pack's order.

    A track it never meets in height is left out (it is never near the UAV).
    """
    found = []
    for k, track in enumerate(pack.tracks):
        margin, when = _track_margin(flight, pack, k, clearance_m)
        if math.isfinite(margin):
            distance = max(margin + float(pack.required_m[k]), 0.0)
            found.append(Separation(track.id, distance, when))
    return tuple(found)
