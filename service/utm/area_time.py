"""The area x time a set of 4D volumes reserves: the measure of their union in (x, y, t).

Heights are ignored; a dispatcher compares the figure with another planner's (Flight
Blender's padded boxes, BENCHMARKS.md section 12).
"""

import numpy as np
import shapely

from service.utm.volume_types import Volume, primed, shape_of

__all__ = ["reserved_area_time"]


def reserved_area_time(volumes: tuple[Volume, ...]) -> float:
    """The measure (m^2 x s) of the volumes' union in (x, y, t), heights ignored.

    Exact for polygons: between two consecutive time breakpoints the same volumes are active,
    and the union of their outlines is measured once. A circle counts as a fine polygon.

    >>> square = ((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0))
    >>> reserved_area_time((Volume(square, None, 0, 10, 0, 10), Volume(square, None, 0, 10, 5, 20)))
    2000.0
    """
    if not volumes:
        return 0.0
    shapes = np.array([shape_of(v) for v in primed(volumes)], dtype=object)
    starts = np.array([v.start_s for v in volumes])
    ends = np.array([v.end_s for v in volumes])
    breakpoints = np.unique(np.concatenate([starts, ends]))
    begins, finishes = breakpoints[:-1], breakpoints[1:]
    active = (starts[None, :] <= begins[:, None]) & (ends[None, :] >= finishes[:, None])
    counts = active.sum(axis=1)
    total = 0.0
    for count in np.unique(counts[counts > 0]).tolist():
        rows = np.flatnonzero(counts == count)  # the spans with that many volumes active
        members = np.nonzero(active[rows])[1].reshape(len(rows), count)
        union = shapes[members[:, 0]]
        for column in range(1, count):
            union = shapely.union(union, shapes[members[:, column]])
        total += float(np.sum(shapely.area(union) * (finishes[rows] - begins[rows])))
    return total
