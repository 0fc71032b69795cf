"""A fleet's missions in their zones: authorisations, periods, and a ground delay's timing.

The oracle is the geometry: when a plan's path is inside a zone's box, computed exactly from
its straight timed segments, against the zone's period.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import shapely

from planner import ActivePeriod, Obstacle, ObstacleKind, PlanResult, ZoneTerms, build_map
from planner.fleet.airspace import Motion, first_conflict, motion_of_plan
from planner.fleet.missions import FleetConfig, FleetProblem, Mission, MissionPlan
from planner.fleet.prioritized import plan_fleet
from planner.tests.fleet.zone_spans import inside_span

# north's straight line from (50, 10) crosses it from t = 2.5 s to 3.5 s after its departure
GATE = shapely.box(40, 20, 60, 24)
OPENS_S, CLOSES_S = 4.0, 20.0  # after each flight's departure
TIMED_GATE = Obstacle(
    "gate",
    GATE,
    ObstacleKind.NO_FLY,
    active=(ActivePeriod(OPENS_S, CLOSES_S, after_departure=True),),
)
GATED = build_map([TIMED_GATE], bounds=(0, 0, 100, 100))
NEEDS = Obstacle("r", shapely.box(40, 40, 60, 60), ObstacleKind.NO_FLY, authorization="R1")
GUARDED = build_map([NEEDS], bounds=(0, 0, 100, 100))


def _cross(zones: ZoneTerms | None) -> tuple[Mission, Mission]:
    east = Mission("east", (10.0, 50.0), (90.0, 50.0), zones=zones)
    north = Mission("north", (50.0, 10.0), (50.0, 90.0), zones=zones)
    return east, north


def _later(result: PlanResult, delay_s: float) -> Motion:
    """The motion of ``result`` flown ``delay_s`` later (the fleet's defaults)."""
    later = replace(result, path=result.path.shifted(delay_s))
    return motion_of_plan("north", later, 0.0, 0.5, 0.6, FleetConfig().hold_s)


def test_a_ground_delay_never_takes_a_path_into_a_zone_that_has_opened():
    problem = FleetProblem(GATED, _cross(ZoneTerms()), fleet=FleetConfig(time_aware=False))
    east, north = plan_fleet(problem).outcomes
    assert isinstance(east, MissionPlan) and isinstance(north, MissionPlan)
    # north's solo plan crosses the gate before it opens, and meets east ...
    solo_inside = inside_span(north.solo, GATE)
    assert solo_inside is not None and solo_inside[1] < OPENS_S
    assert first_conflict(_later(north.solo, 0.0), [east.motion]) is not None
    # ... 1 s later it clears east, but would be inside the gate while it holds
    assert first_conflict(_later(north.solo, 1.0), [east.motion]) is None
    assert solo_inside[1] + 1.0 > OPENS_S
    # the delay taken puts its crossing after the gate closes
    assert north.method == "ground_delay" and north.delay_s > 1.0
    crossing = inside_span(north.result, GATE)
    assert crossing is not None and crossing[0] > CLOSES_S
    assert np.array_equal(north.result.waypoints, north.solo.waypoints)


def test_a_mission_holding_the_authorisation_flies_through_the_zone():
    east = Mission("east", (10.0, 50.0), (90.0, 50.0), zones=ZoneTerms())
    allowed = Mission(
        "allowed",
        (10.0, 50.0),
        (90.0, 50.0),
        departure_s=600.0,
        zones=ZoneTerms(authorizations=frozenset({"R1"})),
    )
    held, through = plan_fleet(FleetProblem(GUARDED, (east, allowed))).outcomes
    assert isinstance(held, MissionPlan) and isinstance(through, MissionPlan)
    assert inside_span(held.result, NEEDS.geometry) is None
    assert inside_span(through.result, NEEDS.geometry) is not None
    assert through.result.metrics.length_m == 80.0
