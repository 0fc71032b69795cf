"""The path an intent was posted as: its waypoints in local metres, heights and times.

Written and read strictly with the document (:mod:`service.flows.intent_documents`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from service.flows.intent_json import UnreadableIntentError, number_of, numbers_of, points_of
from service.utm import FlownPath

__all__ = ["IntentPath", "path_json", "path_of"]


@dataclass(frozen=True)
class IntentPath:
    """The path an intent was posted as: ``times_s`` after departure at ``points_m``.

    ``points_m`` are local metres, ``heights_m`` metres above the map's ground; the UAV's
    ``radius_m`` and ``safety_distance_m`` set what it keeps clear.
    """

    radius_m: float
    safety_distance_m: float
    times_s: tuple[float, ...]
    points_m: tuple[tuple[float, float], ...]
    heights_m: tuple[float, ...]

    def flown(self, departure_at: float, hold_until_s: float) -> FlownPath:
        """The path flown from ``departure_at`` (UNIX), holding at its end until then."""
        return FlownPath(
            np.asarray(self.points_m, dtype=float),
            np.asarray(self.heights_m, dtype=float),
            departure_at + np.asarray(self.times_s, dtype=float),
            self.radius_m + self.safety_distance_m,
            hold_until_s,
        )


def path_json(path: IntentPath) -> dict[str, Any]:
    """The path as a JSON value."""
    return {
        "radius_m": path.radius_m,
        "safety_distance_m": path.safety_distance_m,
        "times_s": list(path.times_s),
        "points_m": [list(point) for point in path.points_m],
        "heights_m": list(path.heights_m),
    }


def path_of(value: object, heights_default: float | None) -> IntentPath:
    """The path a JSON value holds (``heights_default`` for all when it has none: version 1)."""
    if not isinstance(value, dict):
        raise UnreadableIntentError("'path' is not an object")
    times = numbers_of(value.get("times_s"), "'times_s'")
    points = points_of(value.get("points_m"), "'points_m'")
    if heights_default is None:
        heights = numbers_of(value.get("heights_m"), "'heights_m'")
    else:
        heights = (heights_default,) * len(points)
    if not len(times) == len(points) == len(heights):
        raise UnreadableIntentError("'times_s', 'points_m' and 'heights_m' differ in length")
    steps = zip(times, times[1:], strict=False)
    if times[0] < 0 or any(later < earlier for earlier, later in steps):
        raise UnreadableIntentError("'times_s' go back in time")
    radius = number_of(value.get("radius_m"), "'radius_m'")
    safety = number_of(value.get("safety_distance_m"), "'safety_distance_m'")
    if radius <= 0 or safety < 0:
        raise UnreadableIntentError("the radius is not positive or the safety distance negative")
    return IntentPath(radius, safety, times, points, heights)
