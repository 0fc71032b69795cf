"""The exact least distance in 3D from a flown path to the map's extruded obstacles, and where.

An obstacle is its footprint extruded from ``base_m`` to ``top_m`` (a no-fly zone: its floor
to its ceiling; soft zones are priced, not kept clear of, and do not count). A stretch of the
path at one height, or a leg straight up or down, is at ``hypot(horizontal, vertical)`` from
such a prism: the distance from its ground track to the footprint and the gap between its
heights and the prism's, which are independent of each other. A segment that climbs while it
moves is taken at every height it spans (so its distance is a lower bound). The nearest
obstacle is ``beside`` the UAV (it spans the UAV's height there), ``below`` it (the UAV is over
its top) or ``above`` it (the UAV is under its underside).

>>> import shapely
>>> from planner.core.types import Obstacle
>>> shed = Obstacle("shed", shapely.box(10, -5, 20, 5), top_m=12.0)
>>> tower = Obstacle("tower", shapely.box(10, 30, 20, 40))
>>> world = World.create([shed, tower], (0, -50, 50, 50))
>>> points = np.array([[0.0, 0.0], [30.0, 0.0]])
>>> clearance_3d(world, points, np.array([20.0, 20.0]))  # 8 m over the shed's roof
Clearance3D(distance_m=8.0, nearest='below')
>>> clearance_3d(world, points, np.array([11.0, 11.0]))  # at 11 m: through the shed
Clearance3D(distance_m=0.0, nearest='beside')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from planner.geometry.world import World

__all__ = ["Clearance3D", "clearance_3d"]

_FIRST_REACH_M = 16.0  # the first horizontal reach searched, doubled while nothing is nearer


@dataclass(frozen=True)
class Clearance3D:
    """The least 3D distance (m) and where the nearest obstacle was (None: no obstacle)."""

    distance_m: float
    nearest: str | None


def clearance_3d(
    world: World,
    points: npt.NDArray[np.float64],
    heights: npt.NDArray[np.float64],
    *,
    holding: npt.NDArray[np.bool_] | None = None,
    reach_m: float | None = None,
) -> Clearance3D:
    """The least distance in 3D from the path (points N x 2, heights N) to the obstacles.

    ``holding`` (a mask over the world's members) leaves the others out (zones that do not
    hold for the flight); ``reach_m``, the distance of some point of the path, where known,
    is the first horizontal reach searched (one search instead of a few).
    """
    count = len(world.obstacles)  # the soft zones come after them in bases_m and tops_m
    if not count or not len(points):
        return Clearance3D(math.inf, None)
    tracks, lows, highs = _segments(np.asarray(points, float), np.asarray(heights, float))
    footprints = world.tree.geometries  # in the obstacles' order
    bases, tops = world.bases_m[:count], world.tops_m[:count]
    if holding is not None:  # one left out has no heights: infinitely far in height
        out = ~np.asarray(holding[:count], dtype=bool)
        bases, tops = np.where(out, np.inf, bases), np.where(out, -np.inf, tops)
    b = world.bounds
    widest_m = math.hypot(b.max_x - b.min_x, b.max_y - b.min_y)
    first = _FIRST_REACH_M if reach_m is None or not math.isfinite(reach_m) else reach_m
    reach_m = max(first * (1.0 + 1e-9) + 1e-9, 1e-6)  # room for rounding
    while True:  # an obstacle past the reach is farther than one within it at most that far
        seg, obs = world.tree.query(tracks, predicate="dwithin", distance=reach_m)
        if len(seg):
            across = shapely.distance(tracks[seg], footprints[obs])
            gap = np.maximum(np.maximum(bases[obs] - highs[seg], lows[seg] - tops[obs]), 0.0)
            distance = np.hypot(across, gap)
            best = int(np.argmin(distance))
            if not math.isfinite(distance[best]) and reach_m > widest_m:
                return Clearance3D(math.inf, None)
            if distance[best] <= reach_m or reach_m > widest_m:
                where = _where(lows[seg[best]], tops[obs[best]], gap[best])
                return Clearance3D(float(distance[best]), where)
        if reach_m > widest_m:
            return Clearance3D(math.inf, None)
        reach_m *= 2


def _segments(
    points: npt.NDArray[np.float64], heights: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.object_], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Each segment's ground track (a point where it is vertical) and its lowest, highest height."""
    if len(points) == 1:
        return np.array([shapely.Point(points[0])], dtype=object), heights[:1], heights[:1]
    starts, ends = points[:-1], points[1:]
    tracks = shapely.linestrings(np.stack([starts, ends], axis=1))
    still = np.all(starts == ends, axis=1)
    tracks[still] = shapely.points(starts[still])
    pairs = np.stack([heights[:-1], heights[1:]])
    return tracks, pairs.min(axis=0), pairs.max(axis=0)


def _where(low_m: float, top_m: float, gap_m: float) -> str:
    if gap_m <= 0:
        return "beside"
    return "below" if low_m > top_m else "above"
