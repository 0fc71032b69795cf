"""Length-weighted clearance of a path: its mean, and the share of its length inside a distance.

The planner's own ``metrics.mean_clearance_m`` averages points about a metre apart (vertices
included), which weighs short stretches near corners as much as long straight ones. Here the path
is cut into pieces at most ``piece_m`` long; each piece counts by its length, with the exact
distance (shapely, to the polygons) at its midpoint: a midpoint rule, within ``piece_m / 2`` of
the exact integral's clearance anywhere along the path.

>>> from planner.world import World
>>> world = World.create([[(0, 0), (10, 0), (10, 1), (0, 1)]], (-5, -5, 15, 15))
>>> profile = clearance_profile(world, np.array([[0.0, 3.0], [10.0, 3.0]]), within_m=6.0)
>>> round(profile.mean_clearance_m, 6), profile.share_within
(2.0, 1.0)
>>> clearance_profile(world, np.array([[0.0, 3.0], [0.0, 13.0]]), within_m=6.0).share_within
0.4
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.world import World

__all__ = ["ClearanceProfile", "clearance_profile"]


@dataclass(frozen=True)
class ClearanceProfile:
    """Mean clearance (m) weighted by length, and the share (0 to 1) of length within a distance."""

    mean_clearance_m: float
    share_within: float


def _pieces(points: np.ndarray, piece_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Midpoints and lengths of pieces at most ``piece_m`` long along a polyline."""
    mids, lengths = [], []
    for a, b in zip(points[:-1], points[1:], strict=True):
        length = float(np.hypot(*(b - a)))
        if length <= 0:
            continue
        count = max(1, math.ceil(length / piece_m))
        t = (np.arange(count) + 0.5)[:, None] / count
        mids.append(a + t * (b - a))
        lengths.append(np.full(count, length / count))
    if not mids:
        return np.zeros((0, 2)), np.zeros(0)
    return np.vstack(mids), np.concatenate(lengths)


def clearance_profile(
    world: World, points: np.ndarray, *, within_m: float, piece_m: float = 0.25
) -> ClearanceProfile:
    """The length-weighted clearance profile of a polyline (NaN for a path of no length)."""
    mids, lengths = _pieces(np.asarray(points, dtype=float), piece_m)
    total = float(lengths.sum())
    if total <= 0:
        return ClearanceProfile(math.nan, math.nan)
    distances = world.distances(mids)
    return ClearanceProfile(
        mean_clearance_m=float((distances * lengths).sum() / total),
        share_within=float(lengths[distances < within_m].sum() / total),
    )
