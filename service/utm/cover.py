"""Discs whose union contains a volume's outline, for planning around an intent without a path.

A polygon is cut across the long axis of its minimum rotated rectangle into slabs about as
long as the rectangle is wide; each slab's part of the polygon gets the smallest disc around it.

>>> stretch = ((0.0, -3.0), (100.0, -3.0), (100.0, 3.0), (0.0, 3.0))
>>> discs = discs_covering(Volume(stretch, None, 0, 50, 0, 10))
>>> len(discs), round(discs[0].radius_m, 3)
(16, 4.332)
"""

import math

import numpy as np
import shapely

from service.utm.volume_types import Circle, Volume, shape_of

__all__ = ["discs_covering"]

SLACK_M = 1e-6
"""Added to each disc's radius, so rounding never leaves a vertex outside it."""


def discs_covering(volume: Volume, max_discs: int = 16) -> tuple[Circle, ...]:
    """At most ``max_discs`` discs whose union contains the volume's outline, as tight as practical.

    A circle volume is its own disc. A polygon is cut into ``n`` equal slabs across the long
    axis of its minimum rotated rectangle, ``n`` its length over its width (rounded up, at most
    ``max_discs``); each slab's part of the polygon is held by the disc of least radius around
    it (its vertices all within the radius, so the part, and the polygon, are covered).
    """
    if max_discs < 1:
        raise ValueError("max_discs is at least 1")
    if volume.circle is not None:
        return (volume.circle,)
    polygon = shape_of(volume)
    rectangle = shapely.minimum_rotated_rectangle(polygon)
    if not isinstance(rectangle, shapely.Polygon):  # a degenerate outline: one disc holds it
        return (_disc_around(polygon),)
    corners = np.asarray(rectangle.exterior.coords)[:4]
    if math.dist(corners[1], corners[2]) > math.dist(corners[0], corners[1]):
        corners = np.roll(corners, -1, axis=0)  # the long side first
    length, width = math.dist(corners[0], corners[1]), math.dist(corners[0], corners[3])
    count = int(min(max_discs, max(1, math.ceil(length / max(width, 1e-9) - 1e-9))))
    origin, along, across = corners[0], (corners[1] - corners[0]) / count, corners[3] - corners[0]
    discs = []
    for k in range(count):
        slab_start = origin + k * along
        slab = shapely.Polygon(
            [slab_start, slab_start + along, slab_start + along + across, slab_start + across]
        )
        part = polygon.intersection(slab.buffer(1e-9))
        if not part.is_empty:
            discs.append(_disc_around(part))
    return tuple(discs)


def _disc_around(part: shapely.Geometry) -> Circle:
    centre = shapely.minimum_bounding_circle(part).centroid
    vertices = shapely.get_coordinates(part)
    radius = float(np.max(np.hypot(vertices[:, 0] - centre.x, vertices[:, 1] - centre.y)))
    return Circle(float(centre.x), float(centre.y), radius + SLACK_M)
