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
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from service.utm import Circle, Volume, prime_boxes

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
    return tuple(map(tuple, _points_array(values, what).tolist()))


def _points_array(values: object, what: str) -> np.ndarray:
    """A non-empty list of ``[x, y]`` as an N x 2 array (the checks run in C: ``map``)."""
    if (
        not isinstance(values, list)
        or not values
        or set(map(type, values)) != {list}
        or set(map(len, values)) != {2}
    ):
        raise UnreadableIntentError(f"{what} is not a list of [x, y]")
    return _finite(values, itertools.chain.from_iterable(values), what)


def _finite(values: list[Any], flat: Iterable[Any], what: str) -> np.ndarray:
    """``values`` (a list, or a list of equal lists, whose items are ``flat``) as one array.

    Every item must be a finite int or float.
    """
    if not set(map(type, flat)) <= _NUMBER_TYPES:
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


def _outlines_of(items: list[dict[str, Any]], what: str) -> tuple[list[int], np.ndarray]:
    """Every item's outline length (0 for a circle) and the vertices of all, read at once."""
    raw = [item.get("outline", []) for item in items]
    if not set(map(type, raw)) <= {list}:
        raise UnreadableIntentError(f"{what} is not a list of [x, y]")
    counts = list(map(len, raw))
    if any(n < 3 for n, item in zip(counts, items, strict=True) if "outline" in item):
        raise UnreadableIntentError(f"{what} has an outline of fewer than 3 vertices")
    flat = list(itertools.chain.from_iterable(raw))
    vertices = _points_array(flat, what) if flat else np.zeros((0, 2))
    return counts, vertices


def volumes_of(values: object, what: str) -> tuple[Volume, ...]:
    """A list of volumes, each with its band and window in order (may be empty)."""
    if not isinstance(values, list) or not all(isinstance(item, dict) for item in values):
        raise UnreadableIntentError(f"{what} is not a list of volumes")
    if not values:
        return ()
    circles = [_shape_of(item, what) for item in values]
    counts, vertices = _outlines_of(values, what)
    points = list(map(tuple, vertices.tolist()))
    ends = list(itertools.accumulate(counts))
    limits = [[item.get(key) for key in _LIMITS] for item in values]
    bands = _finite(limits, itertools.chain.from_iterable(limits), what).tolist()
    volumes = []
    for circle, count, end, (lower, upper, start, finish) in zip(
        circles, counts, ends, bands, strict=True
    ):
        if lower > upper or start > finish:
            raise UnreadableIntentError(f"{what} has a band or a window out of order")
        outline = tuple(points[end - count : end])
        volumes.append(Volume(outline, circle, lower, upper, start, finish))
    polygons = [v for v in volumes if v.circle is None]
    if polygons:  # their boxes from the vertices read, in one call; shapes when needed
        owners = np.repeat(np.arange(len(polygons)), [len(v.outline) for v in polygons])
        prime_boxes(polygons, vertices, owners)
    return tuple(volumes)
