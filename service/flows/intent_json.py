"""Strict readers of a stored intent document's parts: finite numbers, points, 4D volumes.

Each reader takes a decoded JSON value and returns it typed, or raises
:class:`UnreadableIntentError` naming what is wrong; writers of volumes are here too, so a
volume is written and read in one place.

>>> volume = Volume(((0.0, 0.0), (4.0, 0.0), (0.0, 3.0)), None, 0.0, 35.0, 10.0, 20.0)
>>> volumes_of(volumes_json((volume,)), "'volumes'") == (volume,)
True
>>> volumes_of([{"circle": [0, 0, -1], "lower_m": 0, "upper_m": 1, "start_s": 0, "end_s": 1}], "v")
Traceback (most recent call last):
...
service.flows.intent_json.UnreadableIntentError: v has a circle whose radius is not positive
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from service.utm import Circle, Volume

__all__ = [
    "UnreadableIntentError",
    "number_of",
    "numbers_of",
    "points_of",
    "volumes_json",
    "volumes_of",
]


class UnreadableIntentError(ValueError):
    """A stored intent document this version cannot read (the reason is the message)."""


def number_of(value: object, what: str) -> float:
    """A finite number (int or float, not bool)."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        try:
            number = float(value)
        except OverflowError:  # an integer beyond any float
            number = math.inf
        if math.isfinite(number):
            return number
    raise UnreadableIntentError(f"{what} is not a finite number")


def numbers_of(values: object, what: str) -> tuple[float, ...]:
    """A non-empty list of finite numbers."""
    if not isinstance(values, list) or not values:
        raise UnreadableIntentError(f"{what} is not a list of numbers")
    return tuple(number_of(value, what) for value in values)


def points_of(values: object, what: str) -> tuple[tuple[float, float], ...]:
    """A non-empty list of ``[x, y]``."""
    if not isinstance(values, list) or not values:
        raise UnreadableIntentError(f"{what} is not a list of [x, y]")
    points = []
    for value in values:
        xy = numbers_of(value, what)
        if len(xy) != 2:
            raise UnreadableIntentError(f"{what} is not a list of [x, y]")
        points.append((xy[0], xy[1]))
    return tuple(points)


def _volume_json(volume: Volume) -> dict[str, Any]:
    shape: dict[str, Any]
    if volume.circle is not None:
        shape = {"circle": [volume.circle.x, volume.circle.y, volume.circle.radius_m]}
    else:
        shape = {"outline": [list(point) for point in volume.outline]}
    return {
        **shape,
        "lower_m": volume.lower_m,
        "upper_m": volume.upper_m,
        "start_s": volume.start_s,
        "end_s": volume.end_s,
    }


def volumes_json(volumes: Sequence[Volume]) -> list[dict[str, Any]]:
    """The volumes as JSON values (local metres, heights above ground, UNIX seconds)."""
    return [_volume_json(volume) for volume in volumes]


def _shape_of(
    item: dict[str, Any], what: str
) -> tuple[tuple[tuple[float, float], ...], Circle | None]:
    if ("circle" in item) == ("outline" in item):
        raise UnreadableIntentError(f"{what} has not exactly one of a circle and an outline")
    if "circle" in item:
        x, y, radius = (*numbers_of(item["circle"], what), math.nan, math.nan)[:3]
        if len(item["circle"]) != 3 or not radius > 0:
            raise UnreadableIntentError(f"{what} has a circle whose radius is not positive")
        return (), Circle(x, y, radius)
    outline = points_of(item["outline"], what)
    if len(outline) < 3:
        raise UnreadableIntentError(f"{what} has an outline of fewer than 3 vertices")
    return outline, None


def volumes_of(values: object, what: str) -> tuple[Volume, ...]:
    """A list of volumes, each with its band and window in order (may be empty)."""
    if not isinstance(values, list):
        raise UnreadableIntentError(f"{what} is not a list of volumes")
    volumes = []
    for item in values:
        if not isinstance(item, dict):
            raise UnreadableIntentError(f"{what} is not a list of volumes")
        outline, circle = _shape_of(item, what)
        lower, upper, start, end = (
            number_of(item.get(key), what) for key in ("lower_m", "upper_m", "start_s", "end_s")
        )
        if lower > upper or start > end:
            raise UnreadableIntentError(f"{what} has a band or a window out of order")
        volumes.append(Volume(outline, circle, lower, upper, start, end))
    return tuple(volumes)
