"""The area x time a set of 4D volumes reserves: the measure of their union in (x, y, t).

Heights are ignored; a dispatcher compares the figure with another planner's (Flight
Blender's padded boxes, BENCHMARKS.md section 12).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from service.utm.volume_types import Volume, primed, shape_of

__all__ = ["reserved_area_time"]

_MAX_TERMS_PER_VOLUME = 8
"""Inclusion-exclusion terms allowed per volume before the sweep is used instead."""
_MAX_PAIRS = 200_000
"""Pairs of a meeting set and a volume tried at one order, at most (else the sweep)."""


@dataclass(frozen=True)
class _Prisms:
    """The volumes as prisms in (x, y, t): outline shapes, their boxes, windows."""

    shapes: np.ndarray  # of shapely geometries
    boxes: np.ndarray  # (n, 4) min x, min y, max x, max y
    starts: np.ndarray
    ends: np.ndarray


def reserved_area_time(volumes: tuple[Volume, ...]) -> float:
    """The measure (m^2 x s) of the volumes' union in (x, y, t), heights ignored.

    Exact for polygons (a circle counts as a fine polygon). A volume is a prism, and prisms
    meet in a prism (the outlines' intersection over the windows' overlap), so the union's
    measure is the inclusion-exclusion sum over the sets of volumes that meet; a path's
    volumes meet their neighbours only, so the sum is short. Where it would not be (many
    volumes over one another), the union is measured span by span between time breakpoints.

    >>> square = ((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0))
    >>> reserved_area_time((Volume(square, None, 0, 10, 0, 10), Volume(square, None, 0, 10, 5, 20)))
    2000.0
    """
    if not volumes:
        return 0.0
    prisms = _prisms(volumes)
    found = _inclusion_exclusion(prisms, _MAX_TERMS_PER_VOLUME * len(volumes))
    return _sweep(prisms) if found is None else found


def _prisms(volumes: tuple[Volume, ...]) -> _Prisms:
    shapes = np.array([shape_of(v) for v in primed(volumes)], dtype=object)
    starts = np.array([v.start_s for v in volumes])
    return _Prisms(shapes, shapely.bounds(shapes), starts, np.array([v.end_s for v in volumes]))


def _inclusion_exclusion(prisms: _Prisms, max_terms: int) -> float | None:
    """The union's measure by inclusion-exclusion, or None past ``max_terms`` meeting sets."""
    total = float(np.sum(shapely.area(prisms.shapes) * (prisms.ends - prisms.starts)))
    count = len(prisms.shapes)
    # each meeting set: its members' last index, its intersection, box and window
    last = np.arange(count)
    shapes, boxes, starts, ends = prisms.shapes, prisms.boxes, prisms.starts, prisms.ends
    sign, terms = -1.0, 0
    while len(last):
        if int(np.sum(count - 1 - last)) > _MAX_PAIRS:
            return None
        sets, others = _next_members(last, count)
        box = np.column_stack(
            [
                np.maximum(boxes[sets, :2], prisms.boxes[others, :2]),
                np.minimum(boxes[sets, 2:], prisms.boxes[others, 2:]),
            ]
        )
        start = np.maximum(starts[sets], prisms.starts[others])
        end = np.minimum(ends[sets], prisms.ends[others])
        meets = (end > start) & (box[:, 2] >= box[:, 0]) & (box[:, 3] >= box[:, 1])
        sets, others, box, start, end = (
            sets[meets],
            others[meets],
            box[meets],
            start[meets],
            end[meets],
        )
        terms += len(sets)
        if terms > max_terms:
            return None
        shapes = shapely.intersection(shapes[sets], prisms.shapes[others])
        areas = shapely.area(shapes)
        kept = areas > 0.0
        total += sign * float(np.sum(areas[kept] * (end[kept] - start[kept])))
        last, shapes, starts, ends = others[kept], shapes[kept], start[kept], end[kept]
        boxes = shapely.bounds(shapes)
        sign = -sign
    return total


def _next_members(last: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Each set (a row) paired with every volume after its last member: rows, volumes."""
    widths = count - 1 - last
    rows = np.repeat(np.arange(len(last)), widths)
    within = np.arange(len(rows)) - np.repeat(np.cumsum(widths) - widths, widths)
    return rows, np.repeat(last + 1, widths) + within


def _sweep(prisms: _Prisms) -> float:
    """The union's measure span by span: between two time breakpoints the same volumes hold."""
    starts, ends = prisms.starts, prisms.ends
    breakpoints = np.unique(np.concatenate([starts, ends]))
    begins, finishes = breakpoints[:-1], breakpoints[1:]
    active = (starts[None, :] <= begins[:, None]) & (ends[None, :] >= finishes[:, None])
    counts = active.sum(axis=1)
    total = 0.0
    for count in np.unique(counts[counts > 0]).tolist():
        rows = np.flatnonzero(counts == count)  # the spans with that many volumes active
        members = np.nonzero(active[rows])[1].reshape(len(rows), count)
        union = prisms.shapes[members[:, 0]]
        for column in range(1, count):
            union = shapely.union(union, prisms.shapes[members[:, column]])
        total += float(np.sum(shapely.area(union) * (finishes[rows] - begins[rows])))
    return total
