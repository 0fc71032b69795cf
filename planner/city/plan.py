"""Plan across a city: the coarse route, then the planner's own plan in each window along it.

The windows are planned one after the other, each from where the last one ended, and the
stretches are joined; the metrics are the stretches' exact metrics combined (each window holds
every obstacle near its stretch). A window that holds no path is widened, its band doubling.
With moving obstacles each window's plan is time-aware, from when the flight gets there
(:mod:`planner.city.timed_legs`).
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

import numpy as np

from planner.city.citymap import CityMap
from planner.city.reach import LevelCut
from planner.city.stitching import (
    Leg,
    Request,
    Unmeasured,
    cut_near,
    joined,
    region_node_near,
)
from planner.city.timed_legs import leg_problem, plan_leg, timed_cut, timed_joined
from planner.city.windows import Window, window_around, windows_along
from planner.city.zone_sets import coarse_without, left_out
from planner.core.config import PlannerConfig
from planner.core.deadline import Deadline
from planner.core.errors import GoalUnreachableError, InvalidPointError, PointOutOfBoundsError
from planner.core.types import Bounds, PlanResult, PlanStatus
from planner.core.vehicle import UAVConfig
from planner.core.zones import ZoneTerms
from planner.moving.tracks import Track
from planner.planning import plan, static_polyline
from planner.problem.maps import PlanningMap

__all__ = ["inside_city", "plan_city", "window_for"]


def plan_city(
    city: CityMap,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    uav: UAVConfig | None = None,
    config: PlannerConfig | None = None,
    deadline: Deadline | None = None,
    zones: ZoneTerms | None = None,
    moving_obstacles: Sequence[Track] = (),
    level: LevelCut | None = None,
) -> PlanResult:
    """Plan from ``start`` to ``goal`` on a city map with ``config.algorithm``.

    ``level`` (:func:`planner.city.reach.level_cut`, static plans only) plans round the
    obstacles that reach a flight level alone: the coarse route and every window of those.

    ``zones`` (the departure and the authorisations) leave out the zones that cannot meet the
    flight within ``config.time_aware.horizon_s``; one that can is kept out of throughout
    (:mod:`planner.city.zone_sets`). Without them every zone holds at every time.

    With ``moving_obstacles`` (on a clock where the UAV departs at t = 0) the plan is
    time-aware: where one window (:func:`window_for`) holds the flight, :func:`planner.plan`
    on it (zones with periods kept out of only while they hold); else window by window, each
    leg among the tracks from when the flight reaches it (zones as above).
    """
    started = time.perf_counter()
    uav, config = uav or UAVConfig(), config or PlannerConfig()
    deadline = deadline if deadline is not None else Deadline.after(config.deadline_s)
    ends = [inside_city(city, start, "start"), inside_city(city, goal, "goal")]
    tracks = tuple(moving_obstacles)
    if tracks and level is not None:
        raise ValueError("a city plan round a level's obstacles takes no moving obstacles")
    # where the window round the ends alone is past one window, so is the route's: no need
    # to route twice
    if tracks and _fits_one(city, _window_round(city, np.array(ends))):
        window = window_for(city, [(ends[0], ends[1])], deadline)
        if window is not None:
            timed = Request(uav, config, deadline, tracks=tracks)
            return _plan_in_one(window, ends[0], ends[1], timed, zones)
    left = left_out(city, zones, config.time_aware.horizon_s)
    route = coarse_without(city, left, deadline, level).route(ends[0], ends[1], deadline)
    route = np.vstack([ends[0], route, ends[1]])
    settings = city.config
    windows = windows_along(
        route,
        city.bounds,
        band_m=settings.band_m,
        tile_m=city.tile_m,
        resolution_m=city.resolution_m,
        max_cells=settings.max_window_cells // 2,
    )
    request = Request(uav, config, deadline, left, tracks, level)
    results = _plan_windows(city, windows, request)
    planning_ms = (time.perf_counter() - started) * 1e3
    if tracks:
        return timed_joined(results, request, planning_ms)
    return joined(results, uav, planning_ms)


def _plan_in_one(
    window: PlanningMap,
    start: tuple[float, float],
    goal: tuple[float, float],
    request: Request,
    zones: ZoneTerms | None,
) -> PlanResult:
    """The time-aware plan on the one window that holds the flight (as on a map of its own)."""
    config = request.config
    return plan(
        window,
        start,
        goal,
        algorithm=config.algorithm,
        uav=request.uav,
        config=config,
        deadline=request.deadline,
        moving_obstacles=request.tracks,
        zones=zones,
    )


def _window_round(city: CityMap, points: np.ndarray) -> Bounds:
    """The window round ``points``: widened by the band, on the tile lattice."""
    return window_around(points, city.bounds, band_m=city.config.band_m, tile_m=city.tile_m)


def _fits_one(city: CityMap, bounds: Bounds) -> bool:
    """Whether one window may cover ``bounds`` (the window round the ends is a cheap bound)."""
    cells = (bounds.width_m / city.resolution_m) * (bounds.height_m / city.resolution_m)
    return cells <= city.config.max_window_cells


def inside_city(city: CityMap, point: Sequence[float], which: str) -> tuple[float, float]:
    """``point`` as floats, or the typed error of a point not two finite numbers in the city."""
    if len(point) != 2 or not np.all(np.isfinite(np.asarray(point, dtype=float))):
        raise InvalidPointError(f"{which} must be two finite numbers", which=which, point=(0, 0))
    x, y = float(point[0]), float(point[1])
    if not city.bounds.contains(x, y):
        raise PointOutOfBoundsError(
            f"{which} ({x:g}, {y:g}) is outside the map bounds", which=which, point=(x, y)
        )
    return (x, y)


def _plan_windows(city: CityMap, windows: list[Window], request: Request) -> list[PlanResult]:
    """Each window's plan looks one window ahead, and keeps its path up to its own stretch's end.

    The plan across windows ``i`` and ``i + 1`` runs to a free point near the end of stretch
    ``i + 1`` (the goal, for the last), and its path is cut at the vertex nearest the end of
    stretch ``i``: the next plan starts there. So each cut is made by a path that saw beyond it.
    """
    results: list[PlanResult] = []
    here = (float(windows[0].route[0][0]), float(windows[0].route[0][1]))
    depart_s, index = 0.0, 0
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
        leg = Leg(route, bounds, here, target, final, depart_s)
        with _planned_window(city, leg, request) as planned:
            result, submap = planned
            if final or ahead is None or result.status is not PlanStatus.REACHED:
                # a window's plan that stops short (apf) ends the flight
                results.append(result.whole() if isinstance(result, Unmeasured) else result)
                return results
            end = windows[index].route[-1]
            if isinstance(result, Unmeasured):
                kept = cut_near(result, end, submap, ahead.bounds)
            else:
                kept = timed_cut(result, end, submap, ahead.bounds, request)
        results.append(kept)
        here = (float(kept.path.points[-1][0]), float(kept.path.points[-1][1]))
        depart_s = kept.path.end_s if request.tracks else 0.0
        index += 1


def _union(a: Bounds, b: Bounds) -> Bounds:
    return Bounds(
        min(a.min_x, b.min_x), min(a.min_y, b.min_y), max(a.max_x, b.max_x), max(a.max_y, b.max_y)
    )


@contextmanager
def _planned_window(
    city: CityMap, leg: Leg, request: Request
) -> Iterator[tuple[PlanResult | Unmeasured, PlanningMap]]:
    """The plan across one leg's window and the window, widened while it holds no path.

    The window is leased from the city's cache while the block runs (each wider one after the
    narrower is given back). Raises :class:`GoalUnreachableError`: as a proof where the
    start's free region is closed within the window (it meets none of the window's edges
    inside the city), else saying how wide the search went.
    """
    band = city.config.band_m
    widest = band
    for widening in range(city.config.widenings + 1):
        bounds = leg.bounds
        if widening:
            wide = window_around(
                leg.route, city.bounds, band_m=band * 2**widening, tile_m=city.tile_m
            )
            bounds = _union(bounds, wide)
            if not city.windows.holds(bounds, city.resolution_m):
                break
            widest = band * 2**widening
        leased = city.leased_submap(bounds, request.deadline, request.left_out, request.level)
        with leased as submap:
            result = _plan_on(submap, city, leg, request)
            if result is not None:
                yield result, submap
                return
    raise GoalUnreachableError(
        f"no path found within {widest:g} m of the coarse route beyond "
        f"({leg.start[0]:g}, {leg.start[1]:g}); the coarse level does not rule one out"
    )


def _plan_on(
    submap: PlanningMap, city: CityMap, leg: Leg, request: Request
) -> PlanResult | Unmeasured | None:
    """The leg's plan on one window, or None when the window holds no path for it.

    A static leg that looks ahead is not measured yet (:class:`Unmeasured`): only the part its
    cut keeps will be.
    """
    goal = leg.target if leg.final else region_node_near(submap, leg, city.bounds, request)
    if goal is None:
        return None  # the start's free region does not reach the target in this window
    problem = leg_problem(submap, leg, (float(goal[0]), float(goal[1])), request)
    started = time.perf_counter()
    try:
        if request.tracks or leg.final:
            return plan_leg(problem, leg)
        return Unmeasured(static_polyline(problem), problem, started)
    except GoalUnreachableError:
        return None


def window_for(
    city: CityMap, ends: Sequence[tuple[Sequence[float], Sequence[float]]], deadline: Deadline
) -> PlanningMap | None:
    """One fine window round the coarse routes of every (start, goal) pair, if one fits.

    For what plans on a single map (time-aware plans, streams, sessions, fleets): the window
    holds each pair's coarse route widened by the band, within ``max_window_cells``; None when
    the routes reach farther. Raises :class:`GoalUnreachableError` for a pair the coarse level
    proves unjoined.
    """
    checked = [(inside_city(city, s, "start"), inside_city(city, g, "goal")) for s, g in ends]
    routes = [np.vstack([s, city.coarse.route(s, g, deadline), g]) for s, g in checked]
    bounds = _window_round(city, np.vstack(routes))
    if not _fits_one(city, bounds):
        return None
    return city.submap(bounds, deadline)
