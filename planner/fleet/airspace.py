"""UAV motions on one shared clock, and their conflicts, checked exactly.

A :class:`Motion` is a UAV's timed path in the shared airspace: waypoints (metres, map frame)
with times in seconds on a clock common to every motion, the UAV's radius and its safety
distance. It occupies the airspace over its own time span only (from departure until its
arrival plus the hold at the goal that :func:`motion_of_plan` adds). Two motions *conflict*
when, at some instant both occupy the airspace, their centres come closer than the sum of their
radii plus the larger of their safety distances: the closest approach of the two
piecewise-linear motions over the common span, in closed form
(:func:`planner.moving.separation.closest_approach`), never sampled.

>>> a = Motion("a", 0.5, 0.5, TimedPath([[0.0, 0.0], [40.0, 0.0]], [0.0, 10.0]))
>>> b = Motion("b", 0.5, 0.5, TimedPath([[20.0, -20.0], [20.0, 20.0]], [0.0, 10.0]))
>>> conflict_between(a, b)
Conflict(first_id='a', second_id='b', distance_m=0.0, time_s=5.0, required_m=1.5)
>>> conflict_between(a, b.delayed(3.0)) is None
True
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from planner.core.types import PlanResult, TimedPath
from planner.moving.separation import closest_approach
from planner.moving.tracks import Track

__all__ = [
    "Conflict",
    "Motion",
    "conflict_between",
    "conflicting_pairs",
    "first_conflict",
    "motion_of_plan",
]


@dataclass(frozen=True, eq=False)
class Motion:
    """A UAV's timed path on the shared clock (times increasing, metres in the map frame).

    ``radius_m`` is the UAV's radius and ``safety_distance_m`` the extra distance it keeps.
    """

    id: str
    radius_m: float
    safety_distance_m: float
    path: TimedPath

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

    def track_for(self, departure_s: float, safety_distance_m: float) -> Track:
        """The motion as a moving obstacle for a UAV departing at ``departure_s``.

        Times are re-based on that departure; the radius grows by what this motion's safety
        distance exceeds the planning UAV's, so the planner's separation (both radii plus its
        own safety distance) is the one :func:`conflict_between` asks for. Before its span the
        track holds its first point and after it its last one (the planner is told more than
        the airspace holds, never less).
        """
        radius = self.radius_m + max(0.0, self.safety_distance_m - safety_distance_m)
        held = Track.from_samples(self.id, radius, _samples(self), velocity_after_mps=(0.0, 0.0))
        return held.shifted(-departure_s)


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


def conflict_between(a: Motion, b: Motion) -> Conflict | None:
    """The closest approach of two motions over their common span, if it is too close."""
    start, end = max(a.start_s, b.start_s), min(a.end_s, b.end_s)
    if start > end:
        return None
    common = a.path.between(start, end)
    other = Track.from_samples(b.id, b.radius_m, _samples(b), velocity_after_mps=(0.0, 0.0))
    distance, when = closest_approach(common, other)
    required = a.radius_m + b.radius_m + max(a.safety_distance_m, b.safety_distance_m)
    if distance < required:
        return Conflict(a.id, b.id, distance, when, required)
    return None


def first_conflict(candidate: Motion, others: Iterable[Motion]) -> Conflict | None:
    """The first of ``others`` (in their order) that ``candidate`` conflicts with, if any."""
    for other in others:
        found = conflict_between(candidate, other)
        if found is not None:
            return found
    return None


def conflicting_pairs(motions: Sequence[Motion]) -> list[Conflict]:
    """Every pair of ``motions`` in conflict (each pair once, in order)."""
    found = []
    for i, first in enumerate(motions):
        for second in motions[i + 1 :]:
            conflict = conflict_between(first, second)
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
