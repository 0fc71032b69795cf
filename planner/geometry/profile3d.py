"""The clearance of a flown path in 3D: its least distance, mean and danger share, and where.

The path is its waypoints (N x 2) and their heights (N): level stretches and vertical legs (two
waypoints at one position). Every hard obstacle is its footprint extruded from ``base_m`` to
``top_m`` (:mod:`planner.geometry.clearance3d`); soft zones do not count, nor the obstacles a
``holding`` mask leaves out (zones that do not hold for the flight). The least distance is
exact (:func:`~planner.geometry.clearance3d.clearance_3d`). The mean and the share within the
danger distance are weighted by the flown length in 3D (a vertical metre counts as a
horizontal one) over pieces of at most ``spacing_m`` (0.5 m), each at the exact 3D distance
of its middle: to the side walls (each ring edge extruded, searched over the edge index's
buckets) and, where the middle is over or under a footprint, the gap to its roof or underside.

>>> import shapely
>>> from planner.core.types import Obstacle
>>> shed = Obstacle("shed", shapely.box(0, -5, 100, 5), top_m=12.0)
>>> world = World.create([shed], (-10, -50, 110, 50))
>>> points = np.array([[0.0, 0.0], [0.0, 0.0], [100.0, 0.0], [100.0, 0.0]])
>>> found = clearance_figures(world, points, np.array([20.0, 20.0, 20.0, 20.0]), 10.0)
>>> found.min_m, found.mean_m, found.danger_share, found.nearest  # 8 m over the roof throughout
(8.0, 8.0, 1.0, 'below')
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import shapely

from planner.core.types import PlanResult
from planner.geometry.clearance3d import clearance_3d
from planner.geometry.prism_kernel import path_walls, pieces
from planner.geometry.world import World

__all__ = [
    "ClearanceFigures",
    "clearance_figures",
    "ground_track",
    "measured_in_3d",
    "pieces_3d",
    "prism_distances",
]


@dataclass(frozen=True)
class ClearanceFigures:
    """A flown path's 3D clearance: least (m), mean (m), danger share (0..1), where the nearest.

    ``nearest`` is ``beside``, ``below`` or ``above`` (None: no obstacle).
    """

    min_m: float
    mean_m: float
    danger_share: float
    nearest: str | None


def pieces_3d(
    points: np.ndarray, heights: np.ndarray, spacing_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """The middles (M x 3) and 3D lengths (M) of a flown path's pieces of at most ``spacing_m``.

    >>> middles, lengths = pieces_3d(np.array([[0.0, 0.0], [0.0, 0.0]]), np.array([0.0, 1.0]), 0.5)
    >>> middles.tolist(), lengths.tolist()
    ([[0.0, 0.0, 0.25], [0.0, 0.0, 0.75]], [0.5, 0.5])
    """
    flat = np.ascontiguousarray(points, dtype=float)
    return pieces(flat, np.ascontiguousarray(heights, dtype=float), float(spacing_m))


def _extents(world: World, holding: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Each hard obstacle's underside and top (m); one left out has none (+inf, -inf)."""
    count = len(world.obstacles)
    bases, tops = world.bases_m[:count].copy(), world.tops_m[:count].copy()
    if holding is not None:
        out = ~np.asarray(holding[:count], dtype=bool)
        bases[out], tops[out] = np.inf, -np.inf
    return bases, tops


def prism_distances(
    world: World,
    at: np.ndarray,
    holding: np.ndarray | None = None,
    track: np.ndarray | None = None,
) -> np.ndarray:
    """The exact 3D distance from each point (M x 3: x, y, z) to the extruded obstacles.

    ``track``, geometries in plan view that hold every point (:func:`ground_track` of the path
    they are pieces of), finds the footprints a point may be over or under (by default the
    ground track through the points).

    >>> import shapely
    >>> from planner.core.types import Obstacle
    >>> shed = Obstacle("shed", shapely.box(0, 0, 10, 10), top_m=12.0)
    >>> world = World.create([shed], (-20, -20, 20, 20))
    >>> prism_distances(world, np.array([[5.0, 5.0, 20.0], [13.0, 5.0, 16.0], [-3.0, 5, 6]]))
    array([8., 5., 3.])
    """
    at = np.ascontiguousarray(np.atleast_2d(at), dtype=float)
    bases, tops = _extents(world, holding)
    if not len(world.obstacles) or not np.any(bases <= tops):
        return np.full(len(at), np.inf)
    index = world.edges
    walls = np.full(len(at), np.inf)
    if len(at):
        path_walls(
            index.edges,
            world.edge_owners,
            bases,
            tops,
            index.starts,
            index.members,
            index.origin,
            index.bucket_m,
            index.rows,
            index.cols,
            at,
            walls,
        )
    parts = ground_track(at) if track is None else track
    met = np.unique(world.tree.query(parts, predicate="intersects")[1])
    met = met[bases[met] <= tops[met]]  # those left out have no heights
    if len(met):  # a point over or under one: the gap to its roof or its underside
        footprints = world.tree.geometries[met]
        box = shapely.bounds(footprints)
        x, y = at[:, 0:1], at[:, 1:2]
        point, which = np.nonzero(
            (x >= box[:, 0]) & (x <= box[:, 2]) & (y >= box[:, 1]) & (y <= box[:, 3])
        )
        inside = shapely.intersects_xy(footprints[which], at[point, 0], at[point, 1])
        point, over = point[inside], met[which[inside]]
        z = at[point, 2]
        gap = np.maximum(np.maximum(bases[over] - z, z - tops[over]), 0.0)
        np.minimum.at(walls, point, gap)
    return walls


def ground_track(points: np.ndarray) -> np.ndarray:
    """A path's vertices (N x 2) and its segments: they meet every footprint that holds a point.

    One query each is short; one long line's box would hold most of a city.
    """
    points = np.asarray(points, dtype=float)[:, :2]
    moving = np.any(points[1:] != points[:-1], axis=1)
    segments = shapely.linestrings(np.stack([points[:-1], points[1:]], axis=1)[moving])
    return np.concatenate([shapely.points(points), segments])


def clearance_figures(
    world: World,
    points: np.ndarray,
    heights: np.ndarray,
    danger_m: float,
    *,
    holding: np.ndarray | None = None,
    spacing_m: float = 0.5,
) -> ClearanceFigures:
    """The 3D clearance figures of a flown path (module docstring); inf and 0 without obstacles."""
    points = np.asarray(points, dtype=float)
    heights = np.asarray(heights, dtype=float)
    middles, lengths = pieces_3d(points, heights, spacing_m)
    if not len(middles):  # a single point: its own distance
        middles, lengths = np.column_stack([points[:1], heights[:1]]), np.ones(1)
    distances = prism_distances(world, middles, holding, ground_track(points))
    flown_m = float(lengths.sum())
    if not np.isfinite(distances).any() or flown_m <= 0:
        lone = float(distances.min()) if len(distances) else math.inf
        return ClearanceFigures(lone, lone, float(lone < danger_m), None)
    exact = clearance_3d(world, points, heights, holding=holding, reach_m=float(distances.min()))
    return ClearanceFigures(
        exact.distance_m,
        float((distances * lengths).sum() / flown_m),
        float(lengths[distances < danger_m].sum() / flown_m),
        exact.nearest,
    )


def measured_in_3d(
    result: PlanResult, world: World, danger_m: float, holding: np.ndarray | None = None
) -> PlanResult:
    """A plan at a level, measured horizontally, with its clearance figures in 3D instead.

    ``min_clearance_m``, ``mean_clearance_m`` and ``danger_share`` become those of the flown
    path in 3D to ``world``'s extruded obstacles (:func:`clearance_figures`); the level keeps
    the horizontal least clearance (to what reaches the level) as ``clearance_horizontal_m``
    and where the nearest obstacle in 3D was as ``nearest``.
    """
    level = result.level
    assert level is not None  # only a plan at a level has heights
    found = clearance_figures(world, result.path.points, level.heights_m, danger_m, holding=holding)
    metrics = replace(
        result.metrics,
        min_clearance_m=found.min_m,
        mean_clearance_m=found.mean_m,
        danger_share=found.danger_share,
    )
    horizontal = result.metrics.min_clearance_m
    level = replace(level, clearance_horizontal_m=horizontal, nearest=found.nearest)
    return replace(result, metrics=metrics, level=level)
