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

import numba
import numpy as np
import shapely

from planner.core.jit import IEEE_KERNEL
from planner.core.types import PlanResult
from planner.geometry.clearance3d import clearance_3d
from planner.geometry.edges import first_visit
from planner.geometry.primitives import box_gap, cell_index, point_segment_distance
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


@numba.njit(**IEEE_KERNEL)
def _pieces(points, heights, spacing):
    """The middles (x, y, z) and 3D lengths of the path's pieces of at most ``spacing``."""
    n = points.shape[0] - 1
    counts = np.empty(n, dtype=np.int64)
    for i in range(n):
        dx, dy = points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1]
        step = math.sqrt(dx * dx + dy * dy + (heights[i + 1] - heights[i]) ** 2)
        counts[i] = max(1, int(math.ceil(step / spacing)))
    total = counts.sum()
    middles, lengths = np.empty((total, 3)), np.empty(total)
    m = 0
    for i in range(n):
        dx, dy = points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1]
        dz = heights[i + 1] - heights[i]
        piece = math.sqrt(dx * dx + dy * dy + dz * dz) / counts[i]
        for k in range(counts[i]):
            fraction = (k + 0.5) / counts[i]
            middles[m, 0] = points[i, 0] + fraction * dx
            middles[m, 1] = points[i, 1] + fraction * dy
            middles[m, 2] = heights[i] + fraction * dz
            lengths[m] = piece
            m += 1
    return middles, lengths


@numba.njit(**IEEE_KERNEL)
def _wall_distances(edges, owners, bases, tops, starts, members, origin, bucket, rows, cols, at):
    """The least 3D distance from each point (x, y, z) to the extruded ring edges.

    Rings of buckets outwards from the point's, until no bucket left can hold an edge nearer
    in plan view (a lower bound of the distance in 3D) than the best found.
    """
    out = np.full(at.shape[0], np.inf)
    for i in range(at.shape[0]):
        px, py, pz = at[i, 0], at[i, 1], at[i, 2]
        u, v = (px - origin[0]) / bucket, (py - origin[1]) / bucket
        col = min(max(int(math.floor(u)), 0), cols - 1)
        row = min(max(int(math.floor(v)), 0), rows - 1)
        outside = max(0.0, col - u, u - col - 1.0, row - v, v - row - 1.0) * bucket
        best = np.inf
        for ring in range(max(rows, cols) + 1):
            if best <= ring * bucket - bucket - outside:
                break
            for r in range(max(row - ring, 0), min(row + ring, rows - 1) + 1):
                step = 1 if r in (row - ring, row + ring) else 2 * ring
                for c in range(col - ring, col + ring + 1, max(step, 1)):
                    if c < 0 or c >= cols:
                        continue
                    b = r * cols + c
                    for k in range(starts[b], starts[b + 1]):
                        e = members[k]
                        o = owners[e]
                        gap = max(bases[o] - pz, pz - tops[o], 0.0)
                        if gap >= best:
                            continue
                        ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                        across = point_segment_distance(px, py, ax, ay, bx, by)
                        best = min(best, math.sqrt(across * across + gap * gap))
        out[i] = best
    return out


_WINDOW_POINTS = 8  # points of a path that share one gathering of nearby edges


@numba.njit(**IEEE_KERNEL)
def _path_walls(edges, owners, bases, tops, starts, members, origin, bucket, rows, cols, at, out):
    """As :func:`_wall_distances`, the same values, for points in order along a path.

    The first point is searched ring by ring; each later window of points takes the edges
    whose box is within its radius of the window's box: the previous point's distance plus the
    farthest way (in 3D) from it to a point of the window, which bounds each one's distance (a
    distance is 1-Lipschitz) and so holds its nearest edge (in plan view no nearer than in 3D).
    """
    n = at.shape[0]
    out[:1] = _wall_distances(
        edges, owners, bases, tops, starts, members, origin, bucket, rows, cols, at[:1]
    )
    stamp = np.zeros(edges.shape[0], dtype=np.int64)
    cands = np.empty(edges.shape[0], dtype=np.int64)
    i, mark = 1, 0
    while i < n:
        rx, ry, rz, ref = at[i - 1, 0], at[i - 1, 1], at[i - 1, 2], out[i - 1]
        j = min(n, i + _WINDOW_POINTS)
        x0, y0, x1, y1, far = np.inf, np.inf, -np.inf, -np.inf, 0.0
        for k in range(i, j):
            x, y = at[k, 0], at[k, 1]
            x0, y0, x1, y1 = min(x0, x), min(y0, y), max(x1, x), max(y1, y)
            far = max(far, math.sqrt((x - rx) ** 2 + (y - ry) ** 2 + (at[k, 2] - rz) ** 2))
        radius = (ref + far) * (1.0 + 1e-9) + 1e-9
        c0, c1 = (
            cell_index(x0 - radius, origin[0], bucket, cols),
            cell_index(x1 + radius, origin[0], bucket, cols),
        )
        r0, r1 = (
            cell_index(y0 - radius, origin[1], bucket, rows),
            cell_index(y1 + radius, origin[1], bucket, rows),
        )
        mark += 1
        count = 0
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                b = r * cols + c
                for q in range(starts[b], starts[b + 1]):
                    e = members[q]
                    if not first_visit(stamp, e, mark):
                        continue
                    ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                    if box_gap(ax, ay, bx, by, x0, y0, x1, y1) <= radius:
                        cands[count] = e
                        count += 1
        for k in range(i, j):
            px, py, pz = at[k, 0], at[k, 1], at[k, 2]
            step = math.sqrt(
                (px - at[k - 1, 0]) ** 2 + (py - at[k - 1, 1]) ** 2 + (pz - at[k - 1, 2]) ** 2
            )
            bound = (out[k - 1] + step) * (1.0 + 1e-9) + 1e-9
            best = np.inf
            for q in range(count):
                e = cands[q]
                o = owners[e]
                gap = max(bases[o] - pz, pz - tops[o], 0.0)
                ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                dx = max(min(ax, bx) - px, px - max(ax, bx), 0.0)
                dy = max(min(ay, by) - py, py - max(ay, by), 0.0)
                if dx * dx + dy * dy + gap * gap > bound * bound:
                    continue
                across = point_segment_distance(px, py, ax, ay, bx, by)
                best = min(best, math.sqrt(across * across + gap * gap))
                bound = min(bound, best * (1.0 + 1e-9) + 1e-9)
            out[k] = best
        i = j


def pieces_3d(
    points: np.ndarray, heights: np.ndarray, spacing_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """The middles (M x 3) and 3D lengths (M) of a flown path's pieces of at most ``spacing_m``.

    >>> middles, lengths = pieces_3d(np.array([[0.0, 0.0], [0.0, 0.0]]), np.array([0.0, 1.0]), 0.5)
    >>> middles.tolist(), lengths.tolist()
    ([[0.0, 0.0, 0.25], [0.0, 0.0, 0.75]], [0.5, 0.5])
    """
    flat = np.ascontiguousarray(points, dtype=float)
    return _pieces(flat, np.ascontiguousarray(heights, dtype=float), float(spacing_m))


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
        _path_walls(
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
