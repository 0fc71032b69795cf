"""Whether 4D volumes meet, exactly: outlines within 1 cm, bands and windows overlapping.

Time windows and height bands are open intervals: two volumes whose windows only touch (one
ends when the other starts), or whose bands only touch, do not meet. Outlines meet when they
come closer than :data:`PRECISION_M` (shapely's exact distance between polygons; a circle by
the distance from its centre; two circles by their centres).

>>> square = ((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0))
>>> beside = tuple((x + 10.005, y) for x, y in square)
>>> a, b = Volume(square, None, 0, 50, 0, 60), Volume(beside, None, 20, 80, 30, 90)
>>> volumes_meet(a, b), first_conflict([a], [b])
(True, VolumeConflict(mine=0, theirs=0, start_s=30.0, end_s=60.0))
>>> volumes_meet(a, Volume(beside, None, 50, 80, 0, 60))  # the bands touch at 50 m
False
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from service.utm.volumes import Volume

__all__ = ["PRECISION_M", "Extent", "VolumeConflict", "extent_of", "first_conflict", "volumes_meet"]

PRECISION_M = 0.01
"""Outlines closer than this (metres) meet."""

MANY_VOLUMES = 64
"""Past this many volumes on either side, candidate pairs come from an STRtree."""

Extent = tuple[float, float, float, float, float, float]
"""(min_x, min_y, max_x, max_y, start_s, end_s) of a set of volumes."""


@dataclass(frozen=True)
class VolumeConflict:
    """Volume ``mine`` of the first set meets volume ``theirs`` of the second during a window."""

    mine: int
    theirs: int
    start_s: float
    end_s: float


def volumes_meet(a: Volume, b: Volume) -> bool:
    """Whether two volumes meet: windows and bands overlap as open intervals, outlines within 1 cm.

    Touching windows (one ends when the other starts) and touching bands do not conflict.
    """
    if not (a.start_s < b.end_s and b.start_s < a.end_s):
        return False
    if not (a.lower_m < b.upper_m and b.lower_m < a.upper_m):
        return False
    return _outlines_meet(a, b)


def _outlines_meet(a: Volume, b: Volume) -> bool:
    if a.circle is not None and b.circle is not None:
        gap = np.hypot(a.circle.x - b.circle.x, a.circle.y - b.circle.y)
        return bool(gap - a.circle.radius_m - b.circle.radius_m < PRECISION_M)
    if a.circle is not None or b.circle is not None:
        circle, polygon = (a.circle, b) if a.circle is not None else (b.circle, a)
        assert circle is not None
        centre = shapely.Point(circle.x, circle.y)
        gap = shapely.Polygon(polygon.outline).distance(centre)
        return bool(gap - circle.radius_m < PRECISION_M)
    return bool(shapely.Polygon(a.outline).distance(shapely.Polygon(b.outline)) < PRECISION_M)


def first_conflict(mine: Sequence[Volume], theirs: Sequence[Volume]) -> VolumeConflict | None:
    """The first pair (lowest index in ``mine``, then in ``theirs``) of volumes that meet.

    Boxes (widened by :data:`PRECISION_M`), windows and bands sift the pairs first, all at
    once; an STRtree finds the overlapping boxes when either side has more than
    :data:`MANY_VOLUMES`; only the pairs left are checked exactly, in order.
    """
    if not mine or not theirs:
        return None
    ours, others = _boxes(mine), _boxes(theirs)
    for i, j in _candidate_pairs(ours, others):
        a, b = mine[i], theirs[j]
        if volumes_meet(a, b):
            return VolumeConflict(
                i, j, float(max(a.start_s, b.start_s)), float(min(a.end_s, b.end_s))
            )
    return None


def extent_of(volumes: Sequence[Volume]) -> Extent:
    """The box (local metres) and window (UNIX seconds) that hold every volume."""
    if not volumes:
        raise ValueError("no volumes, no extent")
    boxes = _boxes(volumes)
    return (
        float(boxes[:, 0].min()),
        float(boxes[:, 1].min()),
        float(boxes[:, 2].max()),
        float(boxes[:, 3].max()),
        float(boxes[:, 4].min()),
        float(boxes[:, 5].max()),
    )


def _boxes(volumes: Sequence[Volume]) -> npt.NDArray[np.float64]:
    """One row per volume: min_x, min_y, max_x, max_y, start_s, end_s, lower_m, upper_m."""
    rows = np.empty((len(volumes), 8))
    for k, volume in enumerate(volumes):
        if volume.circle is not None:
            c = volume.circle
            rows[k, :4] = (c.x - c.radius_m, c.y - c.radius_m, c.x + c.radius_m, c.y + c.radius_m)
        else:
            outline = np.asarray(volume.outline)
            rows[k, :2], rows[k, 2:4] = outline.min(axis=0), outline.max(axis=0)
        rows[k, 4:] = (volume.start_s, volume.end_s, volume.lower_m, volume.upper_m)
    return rows


def _candidate_pairs(
    ours: npt.NDArray[np.float64], others: npt.NDArray[np.float64]
) -> list[tuple[int, int]]:
    """The pairs whose boxes come within PRECISION_M and whose windows and bands overlap."""
    if max(len(ours), len(others)) > MANY_VOLUMES:
        tree = shapely.STRtree(_box_polygons(others, PRECISION_M))
        i, j = tree.query(_box_polygons(ours, 0.0), predicate="intersects")
    else:
        near = (ours[:, None, 0] - PRECISION_M <= others[None, :, 2]) & (
            others[None, :, 0] - PRECISION_M <= ours[:, None, 2]
        )
        near &= (ours[:, None, 1] - PRECISION_M <= others[None, :, 3]) & (
            others[None, :, 1] - PRECISION_M <= ours[:, None, 3]
        )
        i, j = np.nonzero(near)
    overlap = (ours[i, 4] < others[j, 5]) & (others[j, 4] < ours[i, 5])
    overlap &= (ours[i, 6] < others[j, 7]) & (others[j, 6] < ours[i, 7])
    i, j = i[overlap], j[overlap]
    order = np.lexsort((j, i))
    return [(int(a), int(b)) for a, b in zip(i[order], j[order], strict=True)]


def _box_polygons(boxes: npt.NDArray[np.float64], grow_m: float) -> npt.NDArray[np.object_]:
    return shapely.box(
        boxes[:, 0] - grow_m, boxes[:, 1] - grow_m, boxes[:, 2] + grow_m, boxes[:, 3] + grow_m
    )
