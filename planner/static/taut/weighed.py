"""The taut pass on a map with soft zones: stretch by stretch, a pull kept where it costs no more.

The taut pass (:mod:`planner.static.taut.tautening`) only shortens, and so may pull a path
into a soft zone that the search went round. Here the path is cut at every vertex where it
passes from segments that touch a soft zone (of weight above 0) to segments that do not, those
vertices stay where they are, and each stretch between them is tautened alone: its tautened
form is kept only where its weighted length (length plus each zone's weight times the length
inside it, measured exactly on the polygons: :func:`planner.geometry.soft_zones.soft_lengths`)
is no more than the stretch's before, else the stretch stays as the shortcuts left it. On a
map without soft zones this is :func:`~planner.static.taut.tautening.tauten` itself.
"""

from __future__ import annotations

import numpy as np
import shapely

from planner.core.config import TautConfig
from planner.core.deadline import Deadline
from planner.geometry.metrics import path_length
from planner.geometry.soft_zones import soft_lengths
from planner.problem.maps import PlanningMap
from planner.static.taut.tautening import tauten

__all__ = ["tauten_weighed"]

_WEIGHTED_TOLERANCE_M = 1e-9  # a stretch this much dearer than before is as dear


def tauten_weighed(
    city: PlanningMap,
    points: np.ndarray,
    floors_m: np.ndarray,
    config: TautConfig,
    deadline: Deadline,
) -> np.ndarray:
    """The taut path over ``city`` (segment ``i`` keeping ``floors_m[i]``), soft zones priced.

    >>> from planner.core.types import Obstacle, ObstacleKind
    >>> from planner.problem.map_build import build_map
    >>> park = Obstacle("park", shapely.box(4, 0, 6, 5), ObstacleKind.SOFT, weight=9.0)
    >>> city = build_map([park], bounds=(0, 0, 10, 10))
    >>> bent = np.array([[1.0, 2.0], [5.0, 6.0], [9.0, 2.0]])
    >>> tauten_weighed(city, bent, np.ones(2), TautConfig(), Deadline.never()).tolist()
    [[1.0, 2.0], [5.0, 6.0], [9.0, 2.0]]
    """
    zones = tuple(zone for zone in city.world.soft_zones if zone.weight > 0)
    edges = city.world.edges
    if not zones:
        return tauten(edges, points, floors_m, config, deadline=deadline).points
    cuts = _cuts(zones, points)
    stretches: list[np.ndarray] = []
    for first, last in zip(cuts[:-1], cuts[1:], strict=True):
        part, floors = points[first : last + 1], floors_m[first:last]
        pulled = tauten(edges, part, floors, config, deadline=deadline).points
        if _weighted(zones, pulled) > _weighted(zones, part) + _WEIGHTED_TOLERANCE_M:
            pulled = part
        stretches.append(pulled if not stretches else pulled[1:])
    return np.vstack(stretches)


def _cuts(zones: tuple, points: np.ndarray) -> list[int]:
    """The vertices where the path passes between touching soft zones and not, with its ends."""
    segments = shapely.linestrings(np.stack([points[:-1], points[1:]], axis=1))
    touching = shapely.intersects(segments, shapely.union_all([zone.geometry for zone in zones]))
    inner = np.flatnonzero(touching[1:] != touching[:-1]) + 1
    return [0, *inner.tolist(), len(points) - 1]


def _weighted(zones: tuple, points: np.ndarray) -> float:
    """The weighted length of a polyline, exactly."""
    return path_length(points) + soft_lengths(zones, points)[1]
