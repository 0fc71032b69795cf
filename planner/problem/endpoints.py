"""Endpoints: whether a start or goal is valid (exactly), and the straight leg that joins it.

A point is valid when it is a pair of finite numbers inside the map bounds whose exact distance
to every obstacle is at least the required clearance; how the grid happens to cover it does
not matter. A grid search runs between cell centres, so each endpoint is joined to one by a
straight leg: to the centre of its own cell when that cell is free, else to the nearest free
cell centre within a bounded radius whose leg keeps the required clearance (exact distance to
the polygons' edges). Where no such leg exists the point is valid but not reachable at this
resolution: :class:`~planner.core.errors.PointNotJoinedError` says so, with the distances.

Both checks first ask the clearance field, a proven lower bound on the distance: where it
already keeps the required clearance (nearly always), the exact answer is the same and is not
computed; elsewhere it is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np

from planner.core.errors import (
    InvalidPointError,
    PointInMarginError,
    PointInObstacleError,
    PointNotJoinedError,
    PointOutOfBoundsError,
)
from planner.core.jit import KERNEL
from planner.geometry.sampling import guaranteed_clearance, segment_keeps
from planner.problem.maps import PlanningMap

__all__ = ["check_endpoint", "join_cell", "joining_cells", "not_joined_error"]

_MAX_CANDIDATES = 64  # legs checked exactly per endpoint, nearest first (a 9 x 9 block is 81)


def check_endpoint(
    city: PlanningMap, point: Sequence[float], which: str, required_m: float
) -> tuple[float, float]:
    """Return the point as floats, or raise the typed error that says why it cannot be used.

    Validity is exact (shapely's distance to the polygons), never the grid's view of it.

    >>> from planner.problem.map_build import build_map
    >>> city = build_map([[(0, 0), (10, 0), (10, 3), (0, 3)]], bounds=(0, 0, 10, 10))
    >>> check_endpoint(city, (5, 4.15), "start", 1.1)  # its cell (centre 3.5 m up) is not free
    (5.0, 4.15)
    >>> check_endpoint(city, (5, 4.05), "goal", 1.1)
    Traceback (most recent call last):
    ...
    planner.core.errors.PointInMarginError: goal (5, 4.05) is 1.05 m from the nearest obstacle; ...
    """
    if len(point) != 2 or not all(math.isfinite(float(v)) for v in point):
        raise InvalidPointError(f"{which} must be two finite numbers", which=which, point=(0, 0))
    x, y = float(point[0]), float(point[1])
    if not city.world.bounds.contains(x, y):
        raise PointOutOfBoundsError(
            f"{which} ({x:g}, {y:g}) is outside the map bounds", which=which, point=(x, y)
        )
    if _field_keeps(city, x, y, required_m):  # then no obstacle is within required_m of it
        return (x, y)
    inside = city.world.obstacle_containing(x, y)
    if inside is not None:
        raise PointInObstacleError(
            f"{which} ({x:g}, {y:g}) is inside obstacle {inside.id!r}",
            which=which,
            point=(x, y),
            obstacle_id=inside.id,
        )
    clearance = float(city.world.distances(np.array([[x, y]]))[0])
    if clearance < required_m:
        raise PointInMarginError(
            f"{which} ({x:g}, {y:g}) is {clearance:.2f} m from the nearest obstacle; "
            f"the UAV needs {required_m:g} m",
            which=which,
            point=(x, y),
            clearance_m=clearance,
            required_m=required_m,
        )
    return (x, y)


def _field_keeps(city: PlanningMap, x: float, y: float, required_m: float) -> bool:
    """Whether the field's lower bound at the point keeps ``required_m``."""
    grid = city.grid
    bound = guaranteed_clearance(city.clearance_m, *grid.frame, float(x), float(y))
    return bool(bound >= required_m)


@numba.njit(**KERNEL)
def _nearest_free(free, min_x, min_y, res, row, col, px, py, radius_cells):
    """The free cell whose centre is nearest within the radius, ``(-1, -1)`` if none or a tie."""
    rows, cols = free.shape
    reach = int(math.ceil(radius_cells))
    best, second = np.inf, np.inf
    best_row, best_col = -1, -1
    for r in range(max(row - reach, 0), min(row + reach, rows - 1) + 1):
        for c in range(max(col - reach, 0), min(col + reach, cols - 1) + 1):
            if not free[r, c]:
                continue
            d = math.hypot(min_x + (c + 0.5) * res - px, min_y + (r + 0.5) * res - py)
            if d > radius_cells * res:
                continue
            if d < best:
                best, second, best_row, best_col = d, best, r, c
            else:
                second = min(second, d)
    if second - best < 1e-9:  # a tie: the exact search orders them
        return -1, -1
    return best_row, best_col


def _nearest_leg_by_field(
    city: PlanningMap,
    point: tuple[float, float],
    free: np.ndarray,
    required_m: float,
    radius_cells: float,
) -> tuple[int, int] | None:
    """The nearest free cell when the field proves its leg keeps ``required_m``, else None.

    It is the first candidate of :func:`_candidates`, and a leg the field proves clear is
    clear exactly: :func:`join_cell`'s answer.
    """
    grid = city.grid
    row, col = grid.cell_of(*point)
    x, y = float(point[0]), float(point[1])
    nearest = _nearest_free(free, *grid.frame, row, col, x, y, float(radius_cells))
    if nearest[0] < 0:
        return None
    cx, cy = grid.center_of(*nearest)
    keeps = segment_keeps(*city.clearance_arrays, x, y, cx, cy, float(required_m))
    return (int(nearest[0]), int(nearest[1])) if keeps else None


def _candidates(
    city: PlanningMap, point: tuple[float, float], free: np.ndarray, radius_cells: float
) -> tuple[np.ndarray, np.ndarray]:
    """Free cells within ``radius_cells`` of the point and their centres, nearest first."""
    grid = city.grid
    row, col = grid.cell_of(*point)
    reach = math.ceil(radius_cells)
    rows = np.arange(max(row - reach, 0), min(row + reach, grid.rows - 1) + 1)
    cols = np.arange(max(col - reach, 0), min(col + reach, grid.cols - 1) + 1)
    block_r, block_c = (a.ravel() for a in np.meshgrid(rows, cols, indexing="ij"))
    keep = free[block_r, block_c]
    cells = np.column_stack([block_r[keep], block_c[keep]])
    centres = grid.centers_of(cells) if len(cells) else np.zeros((0, 2))
    distance = np.hypot(centres[:, 0] - point[0], centres[:, 1] - point[1])
    near = distance <= radius_cells * grid.resolution_m
    order = np.argsort(distance[near], kind="stable")[:_MAX_CANDIDATES]
    return cells[near][order], centres[near][order]


def _leg_clear(city: PlanningMap, point: tuple[float, float], centre: np.ndarray, need: float):
    """Whether the straight leg from the point to a centre keeps ``need`` (exact)."""
    return city.world.edges.polyline_distance(np.array([point, centre])) >= need


def joining_cells(
    city: PlanningMap,
    point: tuple[float, float],
    free: np.ndarray,
    required_m: float,
    radius_cells: float,
) -> np.ndarray:
    """Free cells (K x 2 ``(row, col)``, nearest centre first) that a straight leg reaches.

    Each leg is checked exactly against the polygons' edges, nearest first, at most a bounded
    number of them, all within ``radius_cells`` cells of the point.

    >>> from planner.problem.map_build import build_map
    >>> city = build_map([[(0, 0), (10, 0), (10, 3), (0, 3)]], bounds=(0, 0, 10, 10))
    >>> joining_cells(city, (5.2, 4.15), city.free_mask(1.1), 1.1, 2.0).tolist()
    [[5, 5], [5, 4], [5, 6]]
    """
    cells, centres = _candidates(city, point, free, radius_cells)
    clear = [_leg_clear(city, point, centre, required_m) for centre in centres]
    return cells[np.asarray(clear, dtype=bool)] if len(cells) else cells


def join_cell(
    city: PlanningMap,
    point: tuple[float, float],
    which: str,
    free: np.ndarray,
    required_m: float,
    radius_cells: float,
) -> tuple[int, int]:
    """The free cell a valid endpoint joins: the nearest whose straight leg keeps the clearance.

    ``free`` is the search's free mask (its nodes). Raises
    :class:`~planner.core.errors.PointNotJoinedError` when no leg within ``radius_cells`` keeps
    the clearance.

    >>> from planner.problem.map_build import build_map
    >>> city = build_map([[(0, 0), (10, 0), (10, 3), (0, 3)]], bounds=(0, 0, 10, 10))
    >>> join_cell(city, (5.2, 4.15), "start", city.free_mask(1.1), 1.1, 3.0)  # not (4, 5)
    (5, 5)
    >>> join_cell(city, (5.2, 6.7), "goal", city.free_mask(1.1), 1.1, 3.0)
    (6, 5)
    """
    proven = _nearest_leg_by_field(city, point, free, required_m, radius_cells)
    if proven is not None:
        return proven
    cells, centres = _candidates(city, point, free, radius_cells)
    for cell, centre in zip(cells, centres, strict=True):
        if _leg_clear(city, point, centre, required_m):
            return (int(cell[0]), int(cell[1]))
    raise not_joined_error(city, point, which, required_m, radius_cells)


def not_joined_error(
    city: PlanningMap,
    point: tuple[float, float],
    which: str,
    required_m: float,
    radius_cells: float,
) -> PointNotJoinedError:
    """The error of a valid endpoint no leg joins to the grid, with its distances."""
    clearance = float(city.world.distances(np.array([point]))[0])
    resolution = city.grid.resolution_m
    radius_m = radius_cells * resolution
    return PointNotJoinedError(
        f"{which} ({point[0]:g}, {point[1]:g}) keeps {clearance:.2f} m from every obstacle "
        f"({required_m:g} m needed), but no straight leg that keeps {required_m:g} m reaches a "
        f"free cell centre within {radius_m:g} m on the {resolution:g} m grid: a finer "
        "resolution would join it",
        which=which,
        point=point,
        clearance_m=clearance,
        required_m=required_m,
        radius_m=radius_m,
        resolution_m=resolution,
    )
