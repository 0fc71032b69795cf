"""Euclidean shortest paths among polygons: a visibility graph over convex corners, with A*.

The reference for the Hamburg "gap": the shortest path between two points that keeps a given
clearance ``c`` from the buildings is the shortest path around the buildings inflated by ``c``.
Such a path bends only at convex corners of the inflated obstacles, and each of its segments is
tangent to the obstacles at both ends. :func:`shortest_path` searches that graph with A*
(Euclidean heuristic) and builds its edges lazily, only from the corners it expands, keeping a
corner only if it can lie on a path no longer than a known upper bound (the planner's own
path): every such path lies in the ellipse with the start and goal as foci, so the answer is
exact without clipping the map. :func:`extremitypathfinder_length` solves the same problem with
the extremitypathfinder package, as a cross-check.

>>> block = shapely.box(0.0, 0.0, 1.0, 1.0)
>>> path = shortest_path(block, (-1.0, 0.6), (2.0, 0.6), upper_bound_m=10.0)
>>> round(path.length_m, 6), path.points.tolist()[1:-1]
(3.154066, [[0.0, 1.0], [1.0, 1.0]])
>>> shortest_path(block, (-1.0, 0.6), (2.0, 0.6), upper_bound_m=3.0).length_m
inf
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np
import shapely

__all__ = [
    "ShortestPath",
    "convex_corners",
    "ellipse_polygon",
    "extremitypathfinder_length",
    "inflated_obstacles",
    "shortest_path",
]

_SHRINK_M = 1e-6  # visibility is tested against obstacles this much smaller: grazing is free
_ENDPOINT_SLACK_M = 1e-3  # inflated obstacles stay this far inside the clearance: endpoints clear


@dataclass(frozen=True)
class ShortestPath:
    """A shortest path (``inf`` length and no points if none fits the bound) and its work."""

    length_m: float
    points: np.ndarray
    corners: int
    expanded: int


def convex_corners(obstacles: shapely.Geometry) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Convex corners of polygonal obstacles, each with the previous and next ring vertex.

    Rings are oriented so that the obstacle lies on the left (exterior counter-clockwise,
    holes clockwise); a corner is convex where the ring turns left. Corners of holes count:
    a courtyard's corners are where a path inside it bends.

    >>> corners, _, _ = convex_corners(shapely.Polygon([(0, 0), (2, 0), (1, 1), (2, 2), (0, 2)]))
    >>> sorted(corners.tolist())
    [[0.0, 0.0], [0.0, 2.0], [2.0, 0.0], [2.0, 2.0]]
    """
    found: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    for polygon in shapely.get_parts(shapely.orient_polygons(obstacles)):
        if not isinstance(polygon, shapely.Polygon):
            continue
        for ring in [polygon.exterior, *polygon.interiors]:
            here = np.asarray(ring.coords)[:-1]
            before, after = np.roll(here, 1, axis=0), np.roll(here, -1, axis=0)
            incoming, outgoing = here - before, after - here
            turn = incoming[:, 0] * outgoing[:, 1] - incoming[:, 1] * outgoing[:, 0]
            keep = turn > 0
            found.append((here[keep], before[keep], after[keep]))
    if not found:
        empty = np.zeros((0, 2))
        return empty, empty, empty
    corners, before, after = (np.vstack(parts) for parts in zip(*found, strict=True))
    return corners, before, after


@numba.njit(cache=True)
def _side(ax: float, ay: float, bx: float, by: float) -> float:
    return ax * by - ay * bx


@numba.njit(cache=True)
def _candidates(points, before, after, corners, closed, cost, heuristic, node, bound):  # noqa: E501
    """Unclosed nodes that ``node`` could improve within the bound, along bitangent lines.

    A segment of a shortest path that ends at a corner leaves both of the corner's edges on
    one side of its line (it is tangent there), at either end; the start and goal (indices
    ``corners`` and ``corners + 1``) have no edges. Returns the indices and their new costs.
    """
    hx, hy = points[node, 0], points[node, 1]
    found = np.empty(len(points), dtype=np.int64)
    reached = np.empty(len(points))
    count = 0
    for other in range(len(points)):
        if closed[other]:
            continue
        dx, dy = points[other, 0] - hx, points[other, 1] - hy
        value = cost[node] + math.hypot(dx, dy)
        if value + heuristic[other] > bound or value >= cost[other]:
            continue
        if other < corners:
            ox, oy = points[other, 0], points[other, 1]
            first = _side(dx, dy, before[other, 0] - ox, before[other, 1] - oy)
            second = _side(dx, dy, after[other, 0] - ox, after[other, 1] - oy)
            if first * second < 0.0:
                continue
        if node < corners:
            first = _side(dx, dy, before[node, 0] - hx, before[node, 1] - hy)
            second = _side(dx, dy, after[node, 0] - hx, after[node, 1] - hy)
            if first * second < 0.0:
                continue
        found[count], reached[count] = other, value
        count += 1
    return found[:count], reached[:count]


def shortest_path(
    obstacles: shapely.Geometry,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    upper_bound_m: float,
) -> ShortestPath:
    """The shortest path from ``start`` to ``goal`` outside ``obstacles``, if <= the bound.

    ``upper_bound_m`` must be at least the length of some collision-free path (for the gap, the
    planner's path); a path of length ``inf`` means none was found within it.
    """
    begin, end = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    bound = upper_bound_m * (1 + 1e-12) + 1e-9
    corners, before, after = convex_corners(obstacles)
    to_goal = np.hypot(*(corners - end).T)
    inside = np.hypot(*(corners - begin).T) + to_goal <= bound
    corners, before, after = corners[inside], before[inside], after[inside]
    count = len(corners)
    source, target = count, count + 1
    points = np.vstack([corners, begin, end])
    heuristic = np.concatenate([to_goal[inside], [float(np.hypot(*(end - begin))), 0.0]])
    walls = shapely.buffer(obstacles, -_SHRINK_M)
    shapely.prepare(walls)
    cost = np.full(count + 2, np.inf)
    parent = np.full(count + 2, -1)
    closed = np.zeros(count + 2, dtype=bool)
    cost[source] = 0.0
    frontier = [(heuristic[source], source)]
    expanded = 0
    while frontier:
        _, node = heapq.heappop(frontier)
        if closed[node]:
            continue
        closed[node] = True
        expanded += 1
        if node == target:
            break
        here = points[node]
        candidates, reached = _candidates(
            points, before, after, count, closed, cost, heuristic, node, bound
        )
        if not len(candidates):
            continue
        sight = np.stack([np.broadcast_to(here, (len(candidates), 2)), points[candidates]], axis=1)
        visible = ~shapely.intersects(walls, shapely.linestrings(sight))
        for neighbour, value in zip(candidates[visible], reached[visible], strict=True):
            cost[neighbour], parent[neighbour] = value, node
            heapq.heappush(frontier, (value + heuristic[neighbour], int(neighbour)))
    if not closed[target]:
        return ShortestPath(math.inf, np.zeros((0, 2)), count, expanded)
    chain = [target]
    while chain[-1] != source:
        chain.append(int(parent[chain[-1]]))
    return ShortestPath(float(cost[target]), points[chain[::-1]], count, expanded)


def inflated_obstacles(
    footprints: Sequence[shapely.Geometry],
    clearance_m: float,
    *,
    bounds: tuple[float, float, float, float],
    tolerance_m: float = 0.02,
    quad_segs: int = 16,
) -> shapely.Geometry:
    """The footprints inflated by (nearly) ``clearance_m``, merged, plus a wall around bounds.

    The buffer is taken at ``clearance_m - tolerance_m - 1 mm`` and simplified with
    ``tolerance_m``; its round corners are chords inside the true arcs. So the result lies
    inside the true ``clearance_m`` buffer (and outside the one of ``clearance_m - 2 *
    tolerance_m - 1 mm`` less the chord sagitta): a path that keeps ``clearance_m`` is always
    free, endpoints at that clearance stay outside, and the shortest path found is never
    longer than the true one, so a gap measured against it is never understated.
    Holes (courtyards) are kept. The wall keeps paths within the map bounds, as the planner's.
    """
    distance = clearance_m - tolerance_m - _ENDPOINT_SLACK_M
    merged = shapely.union_all(
        shapely.buffer(np.asarray(footprints), distance, quad_segs=quad_segs)
    )
    inflated = shapely.simplify(merged, tolerance_m) if tolerance_m > 0 else merged
    area = shapely.box(*bounds)
    wall = shapely.difference(shapely.buffer(area, 10.0, join_style="mitre"), area)
    return shapely.union(inflated, wall)


def ellipse_polygon(
    start: Sequence[float], goal: Sequence[float], length_m: float, sides: int = 32
) -> shapely.Polygon:
    """A polygon that contains every point ``p`` with ``|start p| + |p goal| <= length_m``.

    >>> ellipse = ellipse_polygon((0, 0), (4, 0), 5.0)
    >>> ellipse.contains(shapely.Point(2.0, 1.49)), ellipse.contains(shapely.Point(2.0, 1.7))
    (True, False)
    """
    a, b = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    focal = float(np.hypot(*(b - a))) / 2
    major = max(length_m / 2, focal) + 1e-6
    minor = math.sqrt(major**2 - focal**2) + 1e-6
    heading = math.atan2(*(b - a)[::-1])
    angles = np.linspace(0.0, 2 * math.pi, sides, endpoint=False)
    scale = 1.0 / math.cos(math.pi / sides)  # vertices outside, so that edges stay outside
    u, v = major * scale * np.cos(angles), minor * scale * np.sin(angles)
    cos_h, sin_h = math.cos(heading), math.sin(heading)
    centre = (a + b) / 2
    xy = np.column_stack([u * cos_h - v * sin_h, u * sin_h + v * cos_h]) + centre
    return shapely.Polygon(xy)


def extremitypathfinder_length(
    obstacles: shapely.Geometry,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    upper_bound_m: float,
) -> float:
    """The same shortest length by extremitypathfinder, over the free part of the ellipse.

    The free space is the ellipse polygon of ``upper_bound_m`` less the obstacles; its part
    that holds the start is stored as the boundary (counter-clockwise) with its holes
    (clockwise). ``inf`` when it finds no path.
    """
    from extremitypathfinder import PolygonEnvironment

    region = shapely.difference(ellipse_polygon(start, goal, upper_bound_m), obstacles)
    here = shapely.Point(start)
    parts = [p for p in shapely.get_parts(region) if isinstance(p, shapely.Polygon)]
    holding = [p for p in parts if p.covers(here)]
    if not holding:
        return math.inf
    free = shapely.orient_polygons(holding[0])
    environment = PolygonEnvironment()
    environment.store(
        np.asarray(free.exterior.coords)[:-1],
        [np.asarray(ring.coords)[:-1] for ring in free.interiors],
        validate=False,
    )
    path, length = environment.find_shortest_path(tuple(start), tuple(goal), verify=False)
    return math.inf if length is None or not path else float(length)
