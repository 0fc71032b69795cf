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

from service.utm.volume_types import Volume, primed

__all__ = [
    "PRECISION_M",
    "Extent",
    "Spans",
    "VolumeConflict",
    "extent_of",
    "first_conflict",
    "spans_meet",
    "spans_of",
    "spans_of_limits",
    "volumes_meet",
]

PRECISION_M = 0.01
"""Outlines closer than this (metres) meet."""

MANY_VOLUMES = 64
"""Past this many volumes on either side, candidate pairs come from an STRtree."""

Extent = tuple[float, float, float, float, float, float]
"""(min_x, min_y, max_x, max_y, start_s, end_s) of a set of volumes."""


Spans = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]
"""Each volume's lows (x, y, start, lower) and highs (x, y, end, upper), x and y widened by
half of PRECISION_M, so two volumes can meet only if every low is below the other's high."""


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
        gap = polygon.shape.distance(shapely.Point(circle.x, circle.y))
        return bool(gap - circle.radius_m < PRECISION_M)
    return bool(a.shape.distance(b.shape) < PRECISION_M)


def first_conflict(
    mine: Sequence[Volume], theirs: Sequence[Volume], my_spans: Spans | None = None
) -> VolumeConflict | None:
    """The first pair (lowest index in ``mine``, then in ``theirs``) of volumes that meet.

    Boxes (widened by :data:`PRECISION_M`), windows and bands sift the pairs first, all at
    once; an STRtree finds the overlapping boxes when either side has more than
    :data:`MANY_VOLUMES`; only the pairs left are checked exactly, in order. ``my_spans`` is
    ``spans_of(mine)`` where the caller has it already (one candidate, many neighbours).
    """
    if not mine or not theirs:
        return None
    ours = spans_of(mine) if my_spans is None else my_spans
    pairs = _candidate_pairs(ours, spans_of(theirs))
    if pairs:  # the shapes they need, made in one call each side (a read intent has none yet)
        primed([mine[i] for i in dict.fromkeys(i for i, _ in pairs)])
        primed([theirs[j] for j in dict.fromkeys(j for _, j in pairs)])
    for i, j in pairs:
        a, b = mine[i], theirs[j]
        if _outlines_meet(a, b):
            return VolumeConflict(
                i, j, float(max(a.start_s, b.start_s)), float(min(a.end_s, b.end_s))
            )
    return None


def extent_of(volumes: Sequence[Volume]) -> Extent:
    """The box (local metres) and window (UNIX seconds) that hold every volume."""
    if not volumes:
        raise ValueError("no volumes, no extent")
    boxes = np.array([v.box for v in volumes])
    low, high = boxes.min(axis=0), boxes.max(axis=0)
    start, end = min(v.start_s for v in volumes), max(v.end_s for v in volumes)
    return (float(low[0]), float(low[1]), float(high[2]), float(high[3]), start, end)


def spans_of(volumes: Sequence[Volume]) -> Spans:
    """The volumes' spans (their boxes, windows and bands) for sifting pairs."""
    limits = [(*v.box, v.start_s, v.end_s, v.lower_m, v.upper_m) for v in volumes]
    return spans_of_limits(np.array(limits, dtype=float).reshape(-1, 8))


def spans_of_limits(limits: npt.NDArray[np.float64]) -> Spans:
    """The spans of volumes given as rows of (min_x, min_y, max_x, max_y, start, end, low, up)."""
    return limits[:, _LOWS] - _WIDENED, limits[:, _HIGHS] + _WIDENED


_LOWS, _HIGHS = [0, 1, 4, 6], [2, 3, 5, 7]  # the columns of the limits in a span's lows, highs
_WIDENED = np.array([PRECISION_M / 2, PRECISION_M / 2, 0.0, 0.0])


def spans_meet(ours: Spans, others: Spans) -> bool:
    """Whether any pair of the two sets' spans overlaps (so their volumes may meet)."""
    if not len(ours[0]) or not len(others[0]):
        return False
    if max(len(ours[0]), len(others[0])) > MANY_VOLUMES:
        return bool(_candidate_pairs(ours, others))
    (our_lows, our_highs), (their_lows, their_highs) = ours, others
    meet = (our_lows[:, None] < their_highs[None]) & (their_lows[None] < our_highs[:, None])
    return bool(meet.all(axis=2).any())


def _candidate_pairs(ours: Spans, others: Spans) -> list[tuple[int, int]]:
    """The pairs, in order, whose boxes come within PRECISION_M, windows and bands overlap."""
    (our_lows, our_highs), (their_lows, their_highs) = ours, others
    if max(len(our_lows), len(their_lows)) > MANY_VOLUMES:
        tree = shapely.STRtree(shapely.box(*their_lows[:, :2].T, *their_highs[:, :2].T))
        i, j = tree.query(shapely.box(*our_lows[:, :2].T, *our_highs[:, :2].T), "intersects")
        meet = np.all((our_lows[i] < their_highs[j]) & (their_lows[j] < our_highs[i]), axis=1)
        i, j = i[meet], j[meet]
        order = np.lexsort((j, i))
        i, j = i[order], j[order]
    else:
        meet = np.all(
            (our_lows[:, None] < their_highs[None]) & (their_lows[None] < our_highs[:, None]),
            axis=2,
        )
        i, j = np.nonzero(meet)  # row-major: in order already
    return [(int(a), int(b)) for a, b in zip(i, j, strict=True)]
