"""The tests' own closest approach of two timed paths: an oracle that shares no planner code.

A timeline is a path's points (n x 2, metres) and their times (n, seconds), flown straight at
constant speed between them. Two UAVs' positions are interpolated on the union of both
timelines' times while both are in the air (exact for straight timed legs); between two such
times their gap moves straight, and its least length is found in closed form. Shared by the
fleet tests of the planner (:mod:`planner.tests.city.test_city_fleet`) and of the service over
HTTP (:mod:`tests.e2e.test_city_fleet_over_http`).

>>> import numpy as np
>>> east = (np.array([[0.0, 0.0], [10.0, 0.0]]), np.array([0.0, 10.0]))
>>> north = (np.array([[5.0, -5.0], [5.0, 5.0]]), np.array([0.0, 10.0]))
>>> closest_approach_m(east, north)  # both at (5, 0) at t = 5
0.0
>>> closest_approach_m(east, (east[0] + [0.0, 3.0], east[1]))  # side by side, 3 m apart
3.0
>>> round(closest_approach_m(east, (north[0] + [0.0, 3.0], north[1])), 6)  # at t = 3.5
2.12132
>>> closest_approach_m(east, (north[0], north[1] + 20.0))  # never both in the air
inf
>>> held(*east, 30.0)[1].tolist()
[0.0, 10.0, 40.0]
"""

from __future__ import annotations

import itertools
import math

import numpy as np

__all__ = ["Timeline", "closest_approach_m", "held"]

Timeline = tuple[np.ndarray, np.ndarray]


def held(points: np.ndarray, times_s: np.ndarray, hold_s: float) -> Timeline:
    """The timeline of a path held at its last point for ``hold_s`` more seconds."""
    return np.vstack([points, points[-1]]), np.append(times_s, times_s[-1] + hold_s)


def _at(timeline: Timeline, times_s: np.ndarray) -> np.ndarray:
    points, times = timeline
    return np.column_stack([np.interp(times_s, times, points[:, k]) for k in range(2)])


def closest_approach_m(a: Timeline, b: Timeline) -> float:
    """The least distance of the two centres while both are in the air (inf if never both)."""
    (_, ta), (_, tb) = a, b
    low, high = max(ta[0], tb[0]), min(ta[-1], tb[-1])
    if low > high:
        return math.inf
    cuts = np.unique(np.concatenate([[low, high], ta, tb]))
    cuts = cuts[(cuts >= low) & (cuts <= high)]
    gap = _at(a, cuts) - _at(b, cuts)  # straight between two cuts
    least = float(np.hypot(*gap.T).min())
    for g0, g1 in itertools.pairwise(gap):
        step = g1 - g0
        if step @ step > 0:
            s = float(np.clip(-(g0 @ step) / (step @ step), 0.0, 1.0))
            least = min(least, float(np.hypot(*(g0 + s * step))))
    return least
