"""Plan across a city: the coarse route, then the planner's own plan in each window along it.

The windows are planned one after the other, each from where the last one ended, and the
stretches are joined; the metrics are the stretches' exact metrics combined (each window holds
every obstacle near its stretch). A window that holds no path is widened, its band doubling.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy import ndimage

from planner.city.citymap import CityMap
from planner.city.windows import Window, window_around, windows_along
from planner.core.config import PlannerConfig, UAVConfig
from planner.core.deadline import Deadline
from planner.core.errors import GoalUnreachableError, InvalidPointError, PointOutOfBoundsError
from planner.core.types import Bounds, PlanResult, PlanStatus, TimedPath
from planner.geometry.metrics import SearchFacts, measure, turn_angles_deg
from planner.planning import plan_problem
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem

__all__ = ["plan_city", "window_for"]

_STITCH_SEARCH_M = 40.0  # how far from the coarse route a stitch point may move to be free
_CUT_REACH_M = 60.0  # how much farther than the nearest vertex a cut may be made


def plan_city(
    city: CityMap,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    uav: UAVConfig | None = None,
    config: PlannerConfig | None = None,
    deadline: Deadline | None = None,
) -> PlanResult:
    """Plan from ``start`` to ``goal`` on a city map with ``config.algorithm`` (static plans)."""
    started = time.perf_counter()
    uav, config = uav or UAVConfig(), config or PlannerConfig()
    deadline = deadline if deadline is not None else Deadline.after(config.deadline_s)
    ends = [_inside(city, start, "start"), _inside(city, goal, "goal")]
    route = city.coarse.route(ends[0], ends[1], deadline)
    route = np.vstack([ends[0], route, ends[1]])
    settings = city.config
    windows = windows_along(
        route, city.bounds, band_m=settings.band_m, tile_m=settings.tile_m,
        resolution_m=city.resolution_m, max_cells=settings.max_window_cells // 2,
    )  # fmt: skip
    results = _plan_windows(city, windows, _Request(uav, config, deadline))
    return _joined(results, uav, (time.perf_counter() - started) * 1e3)


@dataclass(frozen=True)
class _Request:
    """What every window's plan shares: the vehicle, the tuning and the deadline."""

    uav: UAVConfig
    config: PlannerConfig
    deadline: Deadline


def _inside(city: CityMap, point: Sequence[float], which: str) -> tuple[float, float]:
    if len(point) != 2 or not np.all(np.isfinite(np.asarray(point, dtype=float))):
        raise InvalidPointError(f"{which} must be two finite numbers", which=which, point=(0, 0))
    x, y = float(point[0]), float(point[1])
    if not city.bounds.contains(x, y):
        raise PointOutOfBoundsError(
            f"{which} ({x:g}, {y:g}) is outside the map bounds", which=which, point=(x, y)
        )
    return (x, y)


def _plan_windows(city: CityMap, windows: list[Window], request: _Request) -> list[PlanResult]:
    """Each window's plan looks one window ahead, and keeps its path up to its own stretch's end.

    The plan across windows ``i`` and ``i + 1`` runs to a free point near the end of stretch
    ``i + 1`` (the goal, for the last), and its path is cut at the vertex nearest the end of
    stretch ``i``: the next plan starts there. So each cut is made by a path that saw beyond it.
    """
    results: list[PlanResult] = []
    here = (float(windows[0].route[0][0]), float(windows[0].route[0][1]))
    index = 0
    while True:
        ahead = windows[index + 1] if index + 1 < len(windows) else None
        final = ahead is None or index + 2 == len(windows)
        target = (ahead or windows[index]).route[-1]
        bounds = (
            windows[index].bounds if ahead is None else _union(windows[index].bounds, ahead.bounds)
        )
        route = (
            windows[index].route
            if ahead is None
            else np.vstack([windows[index].route, ahead.route])
        )
        result, submap = _plan_window(city, _Leg(route, bounds, here, target, final), request)
        if final or ahead is None or result.status is not PlanStatus.REACHED:
            results.append(result)  # a window's plan that stops short (apf) ends the flight
            return results
        kept = _cut_near(result, windows[index].route[-1], submap, ahead.bounds, request)
        results.append(kept)
        here = (float(kept.path.points[-1][0]), float(kept.path.points[-1][1]))
        index += 1


@dataclass(frozen=True)
class _Leg:
    """One plan of a city plan: the coarse route it follows, its window, where it runs."""

    route: np.ndarray
    bounds: Bounds
    start: tuple[float, float]
    target: np.ndarray
    final: bool


def _union(a: Bounds, b: Bounds) -> Bounds:
    return Bounds(min(a.min_x, b.min_x), min(a.min_y, b.min_y),
                  max(a.max_x, b.max_x), max(a.max_y, b.max_y))  # fmt: skip


def _plan_window(city: CityMap, leg: _Leg, request: _Request) -> tuple[PlanResult, PlanningMap]:
    """The plan across one leg's window, widened while it holds no path and the cache holds it.

    Raises :class:`GoalUnreachableError`: as a proof where the start's free region is closed
    within the window (it meets none of the window's edges inside the city), else saying how
    wide the search went.
    """
    band = city.config.band_m
    widest = band
    for widening in range(city.config.widenings + 1):
        bounds = leg.bounds
        if widening:
            wide = window_around(leg.route, city.bounds, band_m=band * 2**widening,
                                 tile_m=city.config.tile_m)  # fmt: skip
            bounds = _union(bounds, wide)
            if not city.windows.holds(bounds, city.resolution_m):
                break
            widest = band * 2**widening
        submap = city.submap(bounds, request.deadline)
        goal = leg.target if leg.final else _region_node_near(submap, leg, city.bounds, request)
        if goal is None:
            continue  # the start's free region does not reach the target in this window
        problem = PlanningProblem.checked(
            submap, leg.start, tuple(goal), request.uav, request.config, request.deadline
        )
        try:
            return plan_problem(problem), submap
        except GoalUnreachableError:
            continue
    raise GoalUnreachableError(
        f"no path found within {widest:g} m of the coarse route beyond "
        f"({leg.start[0]:g}, {leg.start[1]:g}); the coarse level does not rule one out"
    )


def _region_node_near(
    submap: PlanningMap, leg: _Leg, city: Bounds, request: _Request
) -> tuple[float, float] | None:
    """The node nearest the leg's target (within ``_STITCH_SEARCH_M``) of the start's region.

    Regions are the move grid's nodes joined 8-connected (a little more than the search
    joins); None when the start's region has no node near the target. A region that meets
    none of the window's edges inside the city is all the start can reach: then no path.
    """
    nodes = submap.node_mask(request.uav.required_clearance_m)
    regions, _ = ndimage.label(nodes, structure=np.ones((3, 3), dtype=bool))
    own = _nearest_cell(submap, regions > 0, np.asarray(leg.start))
    if own is None:
        return None
    mine = regions == regions[own]
    found = _nearest_cell(submap, mine, leg.target)
    if found is None:
        if not _meets_open_edge(mine, submap.world.bounds, city):
            raise GoalUnreachableError(
                f"the free region round ({leg.start[0]:g}, {leg.start[1]:g}) is closed: "
                "no path leaves it"
            )
        return None
    centre = submap.grid.center_of(*found)
    return (float(centre[0]), float(centre[1]))


def _meets_open_edge(region: np.ndarray, window: Bounds, city: Bounds) -> bool:
    """Whether the region has a cell on an edge of the window that is not the city's edge."""
    edges = (
        (window.min_y > city.min_y, region[0, :]),
        (window.max_y < city.max_y, region[-1, :]),
        (window.min_x > city.min_x, region[:, 0]),
        (window.max_x < city.max_x, region[:, -1]),
    )
    return any(open_edge and bool(cells.any()) for open_edge, cells in edges)


def _nearest_cell(
    submap: PlanningMap, mask: np.ndarray, point: np.ndarray, within_m: float = _STITCH_SEARCH_M
) -> tuple[int, int] | None:
    """The cell of ``mask`` whose centre is nearest ``point`` (within ``within_m``), or None."""
    grid = submap.grid
    reach = min(within_m, 4 * max(grid.rows, grid.cols) * grid.resolution_m)
    rows, cols = grid.window((point[0], point[1], point[0], point[1]), reach)
    cells = np.argwhere(mask[rows, cols]) + (rows.start, cols.start)
    if len(cells) == 0:
        return None
    distance = np.hypot(*(grid.centers_of(cells) - point).T)
    row, col = cells[int(np.argmin(distance))]
    return (int(row), int(col))


def _cut_near(
    result: PlanResult,
    point: np.ndarray,
    submap: PlanningMap,
    next_window: Bounds,
    request: _Request,
) -> PlanResult:
    """The plan up to an interior vertex near ``point`` in the next window: the widest margin.

    The candidates are the vertices within ``_CUT_REACH_M`` of the nearest; the next plan
    starts at the chosen one, so the wider its margin the freer that start. Without one in the
    next window the whole plan is kept (it ends there).
    """
    points = result.path.points
    inner = np.arange(1, len(points) - 1)
    inner = inner[[next_window.contains(float(x), float(y)) for x, y in points[inner]]]
    if len(inner) == 0:
        return result
    distance = np.hypot(*(points[inner] - point).T)
    near = inner[distance <= distance.min() + _CUT_REACH_M]
    index = int(near[int(np.argmax(submap.world.distances(points[near])))])
    kept = points[: index + 1]
    done = result.metrics
    facts = SearchFacts(done.planning_ms, done.expanded_nodes,
                        (done.detours_tried, done.detours_kept), done.length_rule)  # fmt: skip
    metrics = measure(submap.world, kept, request.uav.speed_mps, facts,
                      danger_m=request.config.apf.danger_distance_m)  # fmt: skip
    return replace(result, path=TimedPath.flown(kept, request.uav.speed_mps), metrics=metrics)


def _joined(results: list[PlanResult], uav: UAVConfig, planning_ms: float) -> PlanResult:
    """One plan from the windows' plans: the stretches end to end, their metrics combined."""
    points = np.vstack([results[0].path.points] + [r.path.points[1:] for r in results[1:]])
    lengths = np.array([r.metrics.length_m for r in results])
    total = float(lengths.sum())
    weights = lengths / total if total > 0 else np.full(len(results), 1 / len(results))
    parts = [r.metrics for r in results]
    turns = turn_angles_deg(points)
    metrics = replace(
        parts[0],
        length_m=total,
        min_clearance_m=min(m.min_clearance_m for m in parts),
        mean_clearance_m=float(
            sum(w * m.mean_clearance_m for w, m in zip(weights, parts, strict=True))
        ),
        danger_share=float(sum(w * m.danger_share for w, m in zip(weights, parts, strict=True))),
        waypoint_count=len(points),
        max_turn_deg=float(turns.max()) if len(turns) else 0.0,
        flight_time_s=total / uav.speed_mps,
        arrival_s=total / uav.speed_mps,
        planning_ms=planning_ms,
        expanded_nodes=sum(m.expanded_nodes for m in parts),
        detours_tried=sum(m.detours_tried for m in parts),
        detours_kept=sum(m.detours_kept for m in parts),
    )
    path = TimedPath.flown(points, uav.speed_mps)
    return PlanResult(path, metrics, results[-1].status, results[-1].algorithm)


def window_for(
    city: CityMap, ends: Sequence[tuple[Sequence[float], Sequence[float]]], deadline: Deadline
) -> PlanningMap | None:
    """One fine window round the coarse routes of every (start, goal) pair, if one fits.

    For what plans on a single map (time-aware plans, streams, sessions, fleets): the window
    holds each pair's coarse route widened by the band, within ``max_window_cells``; None when
    the routes reach farther. Raises :class:`GoalUnreachableError` for a pair the coarse level
    proves unjoined.
    """
    checked = [(_inside(city, s, "start"), _inside(city, g, "goal")) for s, g in ends]
    routes = [np.vstack([s, city.coarse.route(s, g, deadline), g]) for s, g in checked]
    settings = city.config
    bounds = window_around(np.vstack(routes), city.bounds, band_m=settings.band_m,
                           tile_m=settings.tile_m)  # fmt: skip
    cells = (bounds.width_m / city.resolution_m) * (bounds.height_m / city.resolution_m)
    if cells > settings.max_window_cells:
        return None
    return city.submap(bounds, deadline)
