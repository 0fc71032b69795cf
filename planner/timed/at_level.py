"""Plans at a level among moving obstacles: the level chosen, flown there time-aware, legs checked.

The level is chosen as without movers (:func:`planner.static.levels.plan_at_levels` on the
static obstacles), one level for the whole flight: among movers a plan does not change level.
At that level the horizontal stretch is planned time-aware on the level's map among the tracks
whose band comes within the vertical clearance of the level; the others are left out (where
none is left, the level's plan is the one made without movers). Its clock starts when the climb
ends: the tracks are moved back by the ground wait and the climb, and the stretch's times on by
as much. The vertical legs (take-off climb, landing descent) and the wait on the ground are
checked exactly against every track while they pass through its band
(:mod:`planner.moving.vertical`). Zones that hold only in periods may be given too
(:class:`~planner.problem.zone_windows.TimedZone`, windows on the flight's clock): those that
reach the level close their cells at it in their windows, moved back by the climb as the tracks
are, so the stretch may wait at a zone's edge until it closes (with such zones and no tracks
the stretch is time-aware all the same). Where one comes too close the UAV waits on the ground
before it takes off (or, starting in the air, hovers there where it can),
``TimeAwareConfig.ground_wait_step_s`` longer each try, at most
``max_ground_waits`` times (the deadline checked every try); else the plan is refused with
:class:`~planner.core.errors.NoSafePlanError`, naming the leg, the track and when. A track that
comes too close while the UAV is still on the ground refuses it at once: every longer wait keeps
the UAV there at that instant too (a refused flight sent again starts where the intent it meets
takes off, as that one takes off).

Why the level is chosen on the static obstacles: the choice compares flight times without
waits, and the level's map and its vertical legs are the movers' own business only at the
level kept; planning every level tried time-aware would make each try a time-aware search (the
slowest stage) to change the choice only where a mover blocks a whole level, which the ground
wait or a refusal answers too. Its cost is that a level a mover blocks is not swapped for one
it does not.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from planner.core.errors import NoSafePlanError
from planner.core.heights import band_reaches
from planner.core.timed_path import TimedPath
from planner.core.types import PlanResult
from planner.core.vehicle import AltitudeConfig
from planner.moving.movers import MoverPack
from planner.moving.separation import min_separation
from planner.moving.tracks import Track
from planner.moving.vertical import (
    FlightHeights,
    HeightMargin,
    margin_in_height,
    separations_in_height,
)
from planner.problem.levels import Endpoint3, level_map, read_endpoint
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.problem.zone_windows import TimedZone
from planner.static.levels import LevelPlanner, LevelRequest, in_3d, plan_at_levels
from planner.static.profile import LevelEnds, at_level

__all__ = ["MoverLevelPlanner", "plan_at_level_among"]

_TOLERANCE_M = 1e-6


@dataclass(frozen=True)
class MoverLevelPlanner:
    """How the level is chosen (``levels``) and how the stretch at it is planned (``horizontal``).

    ``horizontal`` plans one checked problem (the level's map, the endpoints in plan view, the
    tracks at the level on the stretch's clock) and measures it: time-aware where it has tracks.
    """

    levels: LevelPlanner
    horizontal: Callable[[PlanningProblem], PlanResult]


@dataclass(frozen=True)
class _Flight:
    """What every try of one flight shares: the request, the level kept and its map, the tracks.

    ``pack`` holds every track given (each checked only while it meets the flight in height),
    ``at_cruise`` those that meet the level; ``chosen`` the level's plan made without movers;
    ``zones`` the zones with periods that reach the level (windows on the flight's clock).
    """

    request: LevelRequest
    planner: MoverLevelPlanner
    ends: tuple[Endpoint3, Endpoint3]
    level_ends: LevelEnds
    chosen: PlanResult
    city: PlanningMap
    pack: MoverPack
    at_cruise: tuple[Track, ...]
    zones: tuple[TimedZone, ...] = ()

    @property
    def cruise_m(self) -> float:
        """The level kept."""
        assert self.chosen.level is not None  # plan_at_levels flies at a level
        return self.chosen.level.cruise_m

    @property
    def climb_s(self) -> float:
        """The seconds of the first vertical leg, up or down (0 where the start is at the level)."""
        return self.level_ends.altitude.vertical_s(self.level_ends.start_m, self.cruise_m)

    @property
    def may_wait(self) -> bool:
        """Whether it may wait before its first vertical leg: on the ground, or hovering there.

        A start at the level has no leg: the time-aware stretch waits where it must.
        """
        start = self.ends[0]
        return self.climb_s > 0 and (start.z_m == 0 or self.request.uav.can_hover)

    @property
    def clearance_m(self) -> float:
        """The vertical clearance kept from a track's band."""
        return self.level_ends.altitude.vertical_clearance_m


def plan_at_level_among(
    request: LevelRequest,
    tracks: Sequence[Track],
    planner: MoverLevelPlanner,
    zones: Sequence[TimedZone] = (),
) -> PlanResult:
    """The plan at one level among ``tracks`` (module docstring), its separations measured.

    ``zones`` (none of ``request.holding``'s obstacles) are kept out of only in their windows
    where they reach the level. Raises :class:`NoSafePlanError` where no wait on the ground
    within the bound clears a leg.
    """
    flight = _flight(request, tracks, planner, zones)
    timed = request.config.time_aware
    waits = timed.max_ground_waits if flight.may_wait else 0
    made: PlanResult | None = None
    worst, leg = HeightMargin(0.0, -1, 0.0), "take-off climb"
    for step in range(waits + 1):
        request.deadline.check("waiting on the ground")
        wait_s = step * timed.ground_wait_step_s
        worst, leg = _climb_margin(flight, wait_s), "take-off climb"
        if worst.margin_m < -_TOLERANCE_M and worst.time_s <= wait_s and step < waits:
            raise _refusal(flight, worst, leg, wait_s, grounded=True)  # no longer wait helps
        if worst.margin_m < -_TOLERANCE_M:
            continue
        if made is None or flight.at_cruise:  # without tracks at the level, one stretch
            made = _at_level(flight, wait_s)
        flown = _waited(flight, made, wait_s)
        worst, leg = _margin(flight, flown), "landing descent"
        if worst.margin_m >= -_TOLERANCE_M:
            return _measured(flight, flown, wait_s)
    raise _refusal(flight, worst, leg, waits * timed.ground_wait_step_s)


def _flight(
    request: LevelRequest,
    tracks: Sequence[Track],
    planner: MoverLevelPlanner,
    zones: Sequence[TimedZone],
) -> _Flight:
    """The level chosen on the static obstacles (one level), its map, the tracks and zones at it."""
    altitude = request.uav.altitude or AltitudeConfig()
    levels = replace(request.config.levels, change_levels=1)  # one level among movers
    single = replace(request, config=replace(request.config, levels=levels))
    chosen = plan_at_levels(single, planner.levels)
    assert chosen.level is not None
    cruise, clearance = chosen.level.cruise_m, altitude.vertical_clearance_m
    ends = (
        read_endpoint(request.start, "start", altitude),
        read_endpoint(request.goal, "goal", altitude),
    )
    city, _ = level_map(request.city, cruise, clearance, request.deadline, request.holding)
    at_cruise = tuple(
        track
        for track in tracks
        if band_reaches(track.z_min_m, track.z_max_m, cruise, cruise, clearance)
    )
    members = request.city.world.members
    zones_at = tuple(
        zone
        for zone in zones
        if band_reaches(
            members[zone.index].base_m, members[zone.index].top_m, cruise, cruise, clearance
        )
    )
    return _Flight(
        request,
        planner,
        ends,
        LevelEnds(ends[0].z_m, ends[1].z_m, altitude),
        chosen,
        city,
        MoverPack.of(tracks, request.uav.required_clearance_m),
        at_cruise,
        zones_at,
    )


def _climb_margin(flight: _Flight, wait_s: float) -> HeightMargin:
    """The wait on the ground and the climb against every track they meet in height."""
    start = flight.ends[0]
    up_s = flight.climb_s
    path = TimedPath(np.array([start.xy] * 3), np.array([0.0, wait_s, wait_s + up_s]))
    heights = np.array([start.z_m, start.z_m, flight.cruise_m])
    return margin_in_height(FlightHeights(path, heights), flight.pack, flight.clearance_m)


def _margin(flight: _Flight, flown: PlanResult) -> HeightMargin:
    """The whole flight against every track, while it meets each in height."""
    assert flown.level is not None
    heights = FlightHeights(flown.path, flown.level.heights_m)
    return margin_in_height(heights, flight.pack, flight.clearance_m)


def _at_level(flight: _Flight, wait_s: float) -> PlanResult:
    """The stretch at the level (its tracks, zones on a clock from the climb's end), legs added."""
    if not flight.at_cruise and not flight.zones:
        return flight.chosen
    request = flight.request
    offset_s = wait_s + flight.climb_s
    timed = request.config.time_aware
    horizon_s = max(timed.horizon_s - offset_s, 1.0)
    config = replace(request.config, time_aware=replace(timed, horizon_s=horizon_s))
    problem = PlanningProblem.checked(
        flight.city,
        flight.ends[0].xy,
        flight.ends[1].xy,
        replace(request.uav, altitude=None),  # its tracks are chosen here, by the level's band
        config,
        request.deadline,
        tuple(track.shifted(-offset_s) for track in flight.at_cruise),
    )
    zones = tuple(
        replace(zone, windows_s=tuple((a - offset_s, b - offset_s) for a, b in zone.windows_s))
        for zone in flight.zones
    )
    problem = replace(problem, timed_zones=zones)
    return at_level(flight.planner.horizontal(problem), flight.level_ends, flight.cruise_m)


def _waited(flight: _Flight, result: PlanResult, wait_s: float) -> PlanResult:
    """The plan at a level after ``wait_s`` on the ground at the start: its times moved on."""
    if wait_s <= 0:
        return result
    level, path = result.level, result.path
    assert level is not None
    points = np.vstack([path.points[:1], path.points])
    times = np.concatenate([[0.0], path.times_s + wait_s])
    heights = np.concatenate([level.heights_m[:1], level.heights_m])
    flown = TimedPath(points, times)
    metrics = replace(
        result.metrics,
        wait_s=result.metrics.wait_s + wait_s,
        arrival_s=flown.end_s,
        waypoint_count=len(points),
    )
    return replace(result, path=flown, metrics=metrics, level=replace(level, heights_m=heights))


def _measured(flight: _Flight, flown: PlanResult, wait_s: float) -> PlanResult:
    """The flight's separations (only while it meets each track in height) and 3D clearance.

    Without tracks at the level the stretch is the chosen plan's, already measured in 3D (a
    wait on the ground adds no way flown).
    """
    level = flown.level
    assert level is not None
    heights = FlightHeights(flown.path, level.heights_m)
    found = separations_in_height(heights, flight.pack, flight.clearance_m)
    metrics = replace(flown.metrics, separations=found, min_separation_m=min_separation(found))
    flown = replace(flown, metrics=metrics)
    return in_3d(flown, flight.request) if flight.at_cruise else flown


def _refusal(
    flight: _Flight, worst: HeightMargin, leg: str, waited_s: float, grounded: bool = False
) -> NoSafePlanError:
    """The typed refusal: which leg, which track and when, and how long the UAV would wait.

    ``grounded``: the track comes too close while the UAV is still on the ground at its start
    (after ``waited_s`` of waiting at most), so a longer wait, which keeps it there longer,
    cannot keep it.
    """
    track = flight.pack.tracks[worst.index] if worst.index >= 0 else None
    end = flight.ends[0] if leg == "take-off climb" else flight.ends[1]
    if grounded:
        waits = f"while it is still on the ground (a wait of {waited_s:g} s), so no wait keeps it"
    else:
        waits = f"and no wait on the ground of up to {waited_s:g} s before take-off keeps it"
    return NoSafePlanError(
        f"the {leg} at ({end.x:g}, {end.y:g}) comes within the separation of moving obstacle "
        f"{track.id if track else '?'!r} at t = {worst.time_s:.1f} s, {waits} (a plan among "
        "moving obstacles stays at one level)",
        obstacle_id=track.id if track else None,
        time_s=worst.time_s,
    )
