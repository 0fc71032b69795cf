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

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from service.utm import Circle, Volume, primed

__all__ = [
    "UnreadableIntentError",
    "number_of",
    "numbers_of",
    "points_of",
    "volumes_json",
    "volumes_of",
]


_LIMITS = ("lower_m", "upper_m", "start_s", "end_s")
_NUMBER_TYPES = {int, float}  # JSON's numbers (a bool is an int's subclass, not its type)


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
    """A non-empty list of finite numbers (ints or floats, not bools), read all at once."""
    if not isinstance(values, list) or not values:
        raise UnreadableIntentError(f"{what} is not a list of numbers")
    return tuple(_finite(values, values, what).tolist())


def points_of(values: object, what: str) -> tuple[tuple[float, float], ...]:
    """A non-empty list of ``[x, y]``, read all at once."""
    if (
        not isinstance(values, list)
        or not values
        or not all(isinstance(value, list) and len(value) == 2 for value in values)
    ):
        raise UnreadableIntentError(f"{what} is not a list of [x, y]")
    flat = [number for value in values for number in value]
    return tuple((x, y) for x, y in _finite(values, flat, what).tolist())


def _finite(values: list[Any], flat: list[Any], what: str) -> np.ndarray:
    """``values`` (a list, or a list of equal lists, whose items are ``flat``) as one array.

    Every item must be a finite int or float.
    """
    if not {type(number) for number in flat} <= _NUMBER_TYPES:
        raise UnreadableIntentError(f"{what} is not a finite number")
    try:
        numbers = np.array(values, dtype=float)
    except OverflowError:  # an integer beyond any float
        raise UnreadableIntentError(f"{what} is not a finite number") from None
    if not np.isfinite(numbers).all():
        raise UnreadableIntentError(f"{what} is not a finite number")
    return numbers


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


def _shape_of(item: dict[str, Any], what: str) -> Circle | None:
    """The item's circle, or None when it has an outline (read with the others')."""
    if ("circle" in item) == ("outline" in item):
        raise UnreadableIntentError(f"{what} has not exactly one of a circle and an outline")
    if "circle" not in item:
        return None
    x, y, radius = (*numbers_of(item["circle"], what), math.nan, math.nan)[:3]
    if len(item["circle"]) != 3 or not radius > 0:
        raise UnreadableIntentError(f"{what} has a circle whose radius is not positive")
    return Circle(x, y, radius)


def _outlines_of(items: list[dict[str, Any]], what: str) -> list[tuple[tuple[float, float], ...]]:
    """Every item's outline (``()`` for a circle), the vertices of all read at once."""
    raw = [item.get("outline", []) for item in items]
    if not all(isinstance(outline, list) for outline in raw):
        raise UnreadableIntentError(f"{what} is not a list of [x, y]")
    if any(len(outline) < 3 for outline, item in zip(raw, items, strict=True) if "outline" in item):
        raise UnreadableIntentError(f"{what} has an outline of fewer than 3 vertices")
    flat = [vertex for outline in raw for vertex in outline]
    vertices = points_of(flat, what) if flat else ()
    ends = itertools.accumulate(len(outline) for outline in raw)
    return [vertices[end - len(outline) : end] for outline, end in zip(raw, ends, strict=True)]


def volumes_of(values: object, what: str) -> tuple[Volume, ...]:
    """A list of volumes, each with its band and window in order (may be empty)."""
    if not isinstance(values, list) or not all(isinstance(item, dict) for item in values):
        raise UnreadableIntentError(f"{what} is not a list of volumes")
    if not values:
        return ()
    circles = [_shape_of(item, what) for item in values]
    outlines = _outlines_of(values, what)
    limits = [[item.get(key) for key in _LIMITS] for item in values]
    volumes = []
    for outline, circle, (lower, upper, start, end) in zip(
        outlines,
        circles,
        _finite(limits, [n for row in limits for n in row], what).tolist(),
        strict=True,
    ):
        if lower > upper or start > end:
            raise UnreadableIntentError(f"{what} has a band or a window out of order")
        volumes.append(Volume(outline, circle, lower, upper, start, end))
    return tuple(primed(volumes))
