"""A flight planned among zones with periods: held where it meets them, or waited out.

A plan first leaves out the zones that hold only in some periods; if its path comes within the
required clearance of one of them while it holds (:func:`planner.problem.zone_times.zones_met`),
that zone is put back and the plan made again, until no zone left out is met: the path flies
through a zone before it opens or after it closes, else goes round it (or over or under it, at
a level). At most one more plan per such zone. Where a zone would be put back and a time-aware
plan can take zones in their windows (:class:`ZonePlans`), that plan is made too (it may wait
at a zone's edge until it closes) and the earlier arrival answers; among movers the zones go in
their windows from the first plan.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import shapely

from planner.core.errors import NoSafePlanError
from planner.core.timed_path import TimedPath
from planner.core.types import Obstacle, PlanResult
from planner.core.zones import ZoneTerms
from planner.geometry.world import World
from planner.problem.zone_times import ZoneClearance, timed_mask, zones_met
from planner.problem.zone_windows import near_area

__all__ = ["ZonePlans", "plan_in_zone_times", "zone_wait_s"]


@dataclass(frozen=True)
class ZonePlans:
    """How one flight is planned on some of the map's obstacles (boolean masks over them).

    ``held(mask)`` plans on the obstacles ``mask`` keeps; ``timed(mask, zones)``, where a
    time-aware plan can take zones with periods, plans on them with ``zones`` (indices) kept
    out of only in their windows; ``moving`` says the plans are time-aware already (movers):
    then the zones go in their windows from the first plan.
    """

    held: Callable[[np.ndarray], PlanResult]
    timed: Callable[[np.ndarray, np.ndarray], PlanResult] | None = None
    moving: bool = False


def plan_in_zone_times(
    world: World,
    holding: np.ndarray,
    terms: ZoneTerms,
    clearance: ZoneClearance,
    plans: ZonePlans,
) -> PlanResult:
    """The plan with only the zones it meets while they hold (module doc), else one that waits.

    ``holding`` is the mask of the obstacles that hold for the flight at all; those among them
    with periods are left out first. Where the static plan meets one and ``plans.timed`` is
    given, the time-aware plan with those zones in their windows is made too, and the one that
    arrives earlier answers (the static one on a tie); a plan with zones in their windows has
    ``metrics.zone_wait_s``.
    """
    timed = timed_mask(world, holding)
    trial = holding & ~timed
    context = _Context(world, terms, clearance, timed)
    if plans.moving and plans.timed is not None:
        return context.in_windows(trial, plans.timed)
    first = plans.held(trial.copy())
    met = zones_met(world, first, np.flatnonzero(timed & ~trial), terms, clearance)
    if not met:
        return first
    trial_held = trial.copy()
    trial_held[met] = True
    static = context.settled(trial_held, lambda mask, _: plans.held(mask))
    if plans.timed is None:
        return static
    try:
        waiting = context.in_windows(trial, plans.timed)
    except NoSafePlanError:  # no time-aware plan within the horizon: the static one stands
        return static
    return waiting if waiting.metrics.arrival_s < static.metrics.arrival_s else static


@dataclass(frozen=True)
class _Context:
    """One flight's zones: the world, its terms and clearance, and its zones with periods."""

    world: World
    terms: ZoneTerms
    clearance: ZoneClearance
    timed: np.ndarray

    def settled(
        self, trial: np.ndarray, plan: Callable[[np.ndarray, np.ndarray], PlanResult]
    ) -> PlanResult:
        """Plan on ``trial`` with the zones left out in their windows, holding those it meets.

        A plan with zones in their windows may still meet one (a window shorter than a grid
        step's flight): that zone is then held throughout, as a static plan's is.
        """
        trial = trial.copy()
        while True:
            left_out = np.flatnonzero(self.timed & ~trial)
            result = plan(trial.copy(), left_out)
            met = zones_met(self.world, result, left_out, self.terms, self.clearance)
            if not met:
                return result
            trial[met] = True

    def in_windows(
        self, trial: np.ndarray, plan: Callable[[np.ndarray, np.ndarray], PlanResult]
    ) -> PlanResult:
        """:meth:`settled` by a time-aware ``plan``, with ``metrics.zone_wait_s``."""
        result = self.settled(trial, plan)
        zones = [self.world.obstacles[int(index)] for index in np.flatnonzero(self.timed)]
        heights = result.level.heights_m if result.level is not None else None
        wait = zone_wait_s(zones, result.path, self.terms, self.clearance.horizontal_m, heights)
        return replace(result, metrics=replace(result.metrics, zone_wait_s=wait))


def zone_wait_s(
    zones: Sequence[Obstacle],
    path: TimedPath,
    terms: ZoneTerms,
    clearance_m: float,
    heights_m: np.ndarray | None = None,
) -> float:
    """The time ``path`` waits while a zone it comes near later holds (s).

    A wait (two waypoints at one place, and at one height where ``heights_m`` gives the
    waypoints' heights: a vertical leg is no wait) counts for as long as it overlaps a window
    of one of ``zones`` whose near area (the zone widened by ``clearance_m``) the rest of the
    path enters.
    """
    points, times = path.points, path.times_s
    waits = [
        i
        for i in range(len(points) - 1)
        if times[i + 1] > times[i]
        and np.array_equal(points[i], points[i + 1])
        and (heights_m is None or heights_m[i] == heights_m[i + 1])
    ]
    near = [near_area(zone.geometry, clearance_m) for zone in zones] if waits else []
    total = 0.0
    for i in waits:
        rest = points[i + 1 :]
        ahead = shapely.LineString(rest) if len(rest) > 1 else shapely.Point(rest[0])
        windows = [
            terms.window_s(period)
            for zone, area in zip(zones, near, strict=True)
            if area.intersects(ahead)
            for period in zone.active
        ]
        total += _overlap_s((float(times[i]), float(times[i + 1])), windows)
    return total


def _overlap_s(span: tuple[float, float], windows: Sequence[tuple[float, float]]) -> float:
    """How long ``span`` overlaps the union of ``windows``."""
    covered, reached = 0.0, span[0]
    for start, end in sorted(windows):
        start, end = max(start, reached), min(end, span[1])
        if end > start:
            covered += end - start
            reached = end
    return covered
