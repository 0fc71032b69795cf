"""The obstacles of the profile gap: each piece of wall inflated by what a path kept from it.

The plain gap compares a path with the shortest path that keeps its minimum clearance
everywhere: a path that keeps 6 m in the open streets and 2 m in one passage is compared with
one that may hug every wall at 2 m, and called long for the margin it keeps. The profile gap's
reference keeps from each piece of wall (cut into pieces of at most ``piece_m``) what the path
kept from it, capped at the danger distance: ``min(distance(path, piece), cap_m)``. The path
itself keeps that, so the reference is never longer than it, and a path that is as short as
its own clearance profile allows has a gap of 0.

The floors are rounded down to ``step_m`` (runs of pieces of one edge with the same floor are
inflated as one segment) and, as in :func:`bench.references.visibility.inflated_obstacles`,
taken ``tolerance_m`` + 1 mm lower and simplified by ``tolerance_m``: the obstacles lie inside
the true ones, the reference is never longer than the true one and the gap never understated.

>>> block = shapely.box(0.0, 0.0, 10.0, 2.0)
>>> path = np.array([[-5.0, 3.0], [0.0, 6.0], [10.0, 6.0], [15.0, 3.0]])
>>> inflated = profile_obstacles([block], path, 6.0, bounds=(-20.0, -20.0, 30.0, 30.0))
>>> bool(inflated.contains(shapely.Point(5.0, 5.5))), bool(inflated.contains(shapely.Point(5, 6.1)))
(True, False)
>>> bare = profile_obstacles([], path, 6.0, bounds=(-20.0, -20.0, 30.0, 30.0))
>>> bare.contains(shapely.Point(5, 5))
False
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely

__all__ = ["profile_obstacles", "wall_pieces"]

_ENDPOINT_SLACK_M = 1e-3  # as the plain gap's: the path's own points stay outside


def wall_pieces(
    geometries: Sequence[shapely.Geometry], piece_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """The ring edges of ``geometries`` cut into pieces of at most ``piece_m``, and their edges.

    Returns the pieces (M x 4: ax, ay, bx, by) and the index of the edge each is cut from.

    >>> pieces, edge = wall_pieces([shapely.box(0, 0, 2, 1)], 1.0)
    >>> len(pieces), edge.tolist()
    (6, [0, 1, 1, 2, 3, 3])
    """
    rings = shapely.get_rings(shapely.get_parts(np.asarray(geometries, dtype=object)))
    coords, ring_of = shapely.get_coordinates(rings, return_index=True)
    same = ring_of[:-1] == ring_of[1:]
    a, b = coords[:-1][same], coords[1:][same]
    counts = np.maximum(1, np.ceil(np.hypot(*(b - a).T) / piece_m)).astype(int)
    edge = np.repeat(np.arange(len(a)), counts)
    k = np.arange(len(edge)) - np.repeat(np.cumsum(counts) - counts, counts)
    t0, t1 = (k / counts[edge])[:, None], ((k + 1) / counts[edge])[:, None]
    span = b[edge] - a[edge]
    return np.hstack([a[edge] + t0 * span, a[edge] + t1 * span]), edge


def _runs(pieces: np.ndarray, edge: np.ndarray, floors: np.ndarray) -> tuple[np.ndarray, ...]:
    """Consecutive pieces of one edge with one floor, joined: (segments M' x 4, floors)."""
    starts = np.ones(len(pieces), dtype=bool)
    starts[1:] = (edge[1:] != edge[:-1]) | (floors[1:] != floors[:-1])
    first = np.flatnonzero(starts)
    last = np.append(first[1:], len(pieces)) - 1
    return np.hstack([pieces[first, :2], pieces[last, 2:]]), floors[first]


def profile_obstacles(
    footprints: Sequence[shapely.Geometry],
    path: np.ndarray,
    cap_m: float,
    *,
    bounds: tuple[float, float, float, float],
    piece_m: float = 1.0,
    step_m: float = 0.05,
    tolerance_m: float = 0.02,
    quad_segs: int = 8,
) -> shapely.Geometry:
    """The footprints with each piece of wall inflated by (nearly) what ``path`` kept from it.

    What it kept is capped at ``cap_m``; a wall around ``bounds`` keeps paths inside the map.
    """
    area = shapely.box(*bounds)
    wall = shapely.difference(shapely.buffer(area, 10.0, join_style="mitre"), area)
    if not len(footprints):  # nothing near the path but the map's edge
        return wall
    pieces, edge = wall_pieces(footprints, piece_m)
    lines = shapely.linestrings(pieces.reshape(-1, 2, 2))
    kept = np.minimum(shapely.distance(lines, shapely.LineString(path)), cap_m)
    floors = np.floor((kept - tolerance_m - _ENDPOINT_SLACK_M) / step_m) * step_m
    segments, run_floors = _runs(pieces, edge, floors)
    wide = run_floors > 0
    buffers = shapely.buffer(
        shapely.linestrings(segments[wide].reshape(-1, 2, 2)), run_floors[wide], quad_segs=quad_segs
    )
    merged = shapely.union_all(np.concatenate([np.asarray(footprints, dtype=object), buffers]))
    inflated = shapely.simplify(merged, tolerance_m) if tolerance_m > 0 else merged
    return shapely.union(inflated, wall)
