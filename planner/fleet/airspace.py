"""UAV motions on one shared clock, and their conflicts, checked exactly in 3D.

A :class:`Motion` is a UAV's timed path in the shared airspace: waypoints (metres, map frame)
with times in seconds on a clock common to every motion, the UAV's radius and its safety
distance, and the band of heights it occupies (metres above ground; by default every height).
It occupies the airspace over its own time span only (from departure until its arrival plus
the hold at the goal that :func:`motion_of_plan` adds). Two motions *conflict* when their bands
are closer than the vertical separation (:class:`FleetSeparation`; overlapping bands always
are) and, at some instant both occupy the airspace, their centres come closer in plan view than
the sum of their radii plus the larger of their safety distances (or the horizontal
separation, if that is more): the closest approach of the two piecewise-linear motions over
the common span, in closed form (:func:`planner.moving.separation.closest_approach`), never
sampled. A band is held for the whole motion: a flat plan is flown at its cruise height, its
climb and descent at the ends not timed (as its F3548 volumes take it).

>>> a = Motion("a", 0.5, 0.5, TimedPath([[0.0, 0.0], [40.0, 0.0]], [0.0, 10.0]))
>>> b = Motion("b", 0.5, 0.5, TimedPath([[20.0, -20.0], [20.0, 20.0]], [0.0, 10.0]))
>>> conflict_between(a, b)
Conflict(first_id='a', second_id='b', distance_m=0.0, time_s=5.0, required_m=1.5)
>>> conflict_between(a, b.delayed(3.0)) is None
True
>>> high = b.at_band((95.0, 105.0))
>>> conflict_between(a.at_band((35.0, 45.0)), high) is None
True
>>> conflict_between(a.at_band((35.0, 45.0)), high, FleetSeparation(vertical_m=60.0)).distance_m
0.0
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from planner.core.timed_path import TimedPath
from planner.core.types import PlanResult
from planner.moving.separation import closest_approach
from planner.moving.tracks import Track

__all__ = [
    "EVERY_HEIGHT",
    "Conflict",
    "FleetSeparation",
    "Motion",
    "conflict_between",
    "conflicting_pairs",
    "first_conflict",
    "motion_of_plan",
]


EVERY_HEIGHT = (-math.inf, math.inf)
"""The band of a motion whose heights are not known: it is vertically close to every other."""


@dataclass(frozen=True)
class FleetSeparation:
    """How far apart two UAVs keep: in plan view while their height bands are near, metres.

    Two motions are vertically near when the gap between their bands is below ``vertical_m``
    (bands that overlap always are); then their centres keep at least both radii plus the
    larger safety distance apart, and at least ``horizontal_m``. The defaults add nothing to
    the radii and safety distances (``horizontal_m`` 0) and keep 5 m between bands (as far as
    an intent's volume band is widened on each side by default: adjacent cruise levels 15 m
    apart, each +- 5 m, are then clear).
    """

    horizontal_m: float = 0.0
    vertical_m: float = 5.0

    def __post_init__(self) -> None:
        if not (self.horizontal_m >= 0 and self.vertical_m >= 0):
            raise ValueError("separation: horizontal_m and vertical_m must not be negative")

    def vertically_near(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Whether bands ``a`` and ``b`` (low, high) are closer than ``vertical_m``.

        >>> FleetSeparation().vertically_near((25, 35), (40, 50)), EVERY_HEIGHT[0] < 0
        (False, True)
        >>> FleetSeparation().vertically_near((25, 35), (39, 50))
        True
        """
        gap = max(b[0] - a[1], a[0] - b[1])  # negative: they overlap
        return gap < self.vertical_m

    def required_m(self, a: Motion, b: Motion) -> float:
        """The distance in plan view two near motions keep between their centres."""
        apart = a.radius_m + b.radius_m + max(a.safety_distance_m, b.safety_distance_m)
        return max(apart, self.horizontal_m)


@dataclass(frozen=True, eq=False)
class Motion:
    """A UAV's timed path on the shared clock (times increasing, metres in the map frame).

    ``radius_m`` is the UAV's radius and ``safety_distance_m`` the extra distance it keeps;
    ``band_m`` the heights it occupies throughout (low, high; default: every height).
    """

    id: str
    radius_m: float
    safety_distance_m: float
    path: TimedPath
    band_m: tuple[float, float] = EVERY_HEIGHT

    @property
    def start_s(self) -> float:
        """When it enters the airspace (departure)."""
        return self.path.start_s

    @property
    def end_s(self) -> float:
        """When it leaves the airspace (arrival plus any hold at the goal)."""
        return self.path.end_s

    def delayed(self, dt_s: float) -> Motion:
        """The same path flown ``dt_s`` seconds later."""
        return replace(self, path=self.path.shifted(dt_s))

    def at_band(self, band_m: tuple[float, float]) -> Motion:
        """The same path flown in another band of heights."""
        return replace(self, band_m=(float(band_m[0]), float(band_m[1])))

    @functools.cached_property
    def track(self) -> Track:
        """The motion as a track of its own radius, holding its ends (made once)."""
        return Track.from_samples(
            self.id, self.radius_m, _samples(self), velocity_after_mps=(0.0, 0.0)
        )

    def box_between(self, start_s: float, end_s: float) -> tuple[np.ndarray, np.ndarray]:
        """A box (low and high corners) holding every position from ``start_s`` to ``end_s``.

        The samples of the stretches that span them: the motion moves linearly between.
        """
        times, points = self.path.times_s, self.path.points
        first = max(int(np.searchsorted(times, start_s, side="right")) - 1, 0)
        last = min(int(np.searchsorted(times, end_s, side="left")), len(times) - 1)
        span = points[first : last + 1]
        return span.min(axis=0), span.max(axis=0)

    def track_for(
        self, departure_s: float, safety_distance_m: float, least_apart_m: float = 0.0
    ) -> Track:
        """The motion as a moving obstacle for a UAV departing at ``departure_s``.

        Times are re-based on that departure; the radius grows by what this motion's safety
        distance exceeds the planning UAV's, and to at least ``least_apart_m`` (the horizontal
        separation less the planning UAV's radius and safety distance), so the planner's
        separation (both radii plus its own safety distance) is the one
        :func:`conflict_between` asks for. Before its span the track holds its first point and
        after it its last one (the planner is told more than the airspace holds, never less).
        """
        radius = self.radius_for(safety_distance_m, least_apart_m)
        held = Track.from_samples(self.id, radius, _samples(self), velocity_after_mps=(0.0, 0.0))
        return held.shifted(-departure_s)

    def radius_for(self, safety_distance_m: float, least_apart_m: float = 0.0) -> float:
        """The radius of :meth:`track_for`'s track (without making it)."""
        radius = self.radius_m + max(0.0, self.safety_distance_m - safety_distance_m)
        return max(radius, least_apart_m)


@dataclass(frozen=True)
class Conflict:
    """Two motions closer than allowed: ``distance_m`` < ``required_m`` at ``time_s``."""

    first_id: str
    second_id: str
    distance_m: float
    time_s: float
    required_m: float


def motion_of_plan(
    id: str,
    result: PlanResult,
    departure_s: float,
    radius_m: float,
    safety_distance_m: float,
    hold_s: float,
) -> Motion:
    """A plan flown from ``departure_s``, holding at its goal for ``hold_s`` after arrival.

    >>> from planner import build_map, plan
    >>> result = plan(build_map([], bounds=(0, 0, 10, 10)), (1, 1), (9, 1))
    >>> motion = motion_of_plan("u", result, 100.0, 0.5, 0.6, hold_s=30.0)
    >>> motion.start_s, motion.end_s, motion.path.points[-1].tolist()
    (100.0, 132.0, [9.0, 1.0])
    """
    flown = result.path.shifted(departure_s)
    if hold_s > 0:
        flown = flown.held_until(flown.times_s[-1] + hold_s)
    return Motion(str(id), float(radius_m), float(safety_distance_m), flown)


def conflict_between(
    a: Motion, b: Motion, separation: FleetSeparation = FleetSeparation()
) -> Conflict | None:
    """The closest approach in plan view of two vertically near motions, if it is too close.

    Motions whose bands are at least ``separation.vertical_m`` apart never conflict, nor those
    whose boxes over their common span are at least the required distance apart (the closest
    approach is never nearer than the boxes).
    """
    if not separation.vertically_near(a.band_m, b.band_m):
        return None
    start, end = max(a.start_s, b.start_s), min(a.end_s, b.end_s)
    if start > end:
        return None
    required = separation.required_m(a, b)
    (a_low, a_high), (b_low, b_high) = a.box_between(start, end), b.box_between(start, end)
    gap = np.maximum(np.maximum(b_low - a_high, a_low - b_high), 0.0)
    if math.hypot(gap[0], gap[1]) >= required:
        return None
    distance, when = closest_approach(a.path.between(start, end), b.track)
    if distance < required:
        return Conflict(a.id, b.id, distance, when, required)
    return None


def first_conflict(
    candidate: Motion, others: Iterable[Motion], separation: FleetSeparation = FleetSeparation()
) -> Conflict | None:
    """The first of ``others`` (in their order) that ``candidate`` conflicts with, if any."""
    for other in others:
        found = conflict_between(candidate, other, separation)
        if found is not None:
            return found
    return None


def conflicting_pairs(
    motions: Sequence[Motion], separation: FleetSeparation = FleetSeparation()
) -> list[Conflict]:
    """Every pair of ``motions`` in conflict (each pair once, in order)."""
    found = []
    for i, first in enumerate(motions):
        for second in motions[i + 1 :]:
            conflict = conflict_between(first, second, separation)
            if conflict is not None:
                found.append(conflict)
    return found


def _samples(motion: Motion) -> list[tuple[float, tuple[float, float]]]:
    times, points = motion.path.times_s, motion.path.points
    keep = np.concatenate([[True], np.diff(times) > 0])
    return [
        (float(t), (float(x), float(y)))
        for t, (x, y) in zip(times[keep], points[keep], strict=True)
    ]
