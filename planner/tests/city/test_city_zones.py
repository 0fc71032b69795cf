"""Zone terms on a city map: authorised or closed zones left out, the coarse level without them."""

from __future__ import annotations

import math

import pytest
import shapely

from planner import ActivePeriod, GoalUnreachableError, Obstacle, ObstacleKind, ZoneTerms
from planner.city.citymap import build_city
from planner.city.config import CityConfig
from planner.city.plan import plan_city

BOUNDS = (0.0, 0.0, 600.0, 400.0)
START, GOAL = (50.0, 200.0), (550.0, 200.0)
# a zone across the whole city from south to north: no way round it
GATE = Obstacle("gate", shapely.box(280, 0, 320, 400), ObstacleKind.NO_FLY, authorization="G1")
# a second one that holds only on New Year's morning of 2090
LATER = Obstacle(
    "later",
    shapely.box(380, 0, 420, 400),
    ObstacleKind.NO_FLY,
    active=(ActivePeriod(3_786_825_600.0, 3_786_832_800.0),),
)
SMALL_WINDOWS = CityConfig(tile_m=50.0, band_m=40.0, max_window_cells=40_000)


@pytest.fixture(scope="module")
def city():
    return build_city([GATE, LATER], bounds=BOUNDS, config=SMALL_WINDOWS)


def test_without_the_terms_the_zones_close_the_city(city):
    with pytest.raises(GoalUnreachableError):
        plan_city(city, START, GOAL)  # closed by the fine level: the coarse cells at the edge


def test_the_authorised_and_the_closed_zone_are_flown_through(city):
    terms = ZoneTerms(departure_unix_s=1_900_000_000.0, authorizations=frozenset({"G1"}))
    result = plan_city(city, START, GOAL, zones=terms)
    assert result.reached
    assert result.metrics.length_m == pytest.approx(math.dist(START, GOAL), rel=0.01)
    assert len(city.coarse_sets) == 1  # the coarse level without both, kept for the next


def test_a_zone_that_holds_during_the_flight_still_closes_it(city):
    opening = ZoneTerms(departure_unix_s=3_786_825_000.0, authorizations=frozenset({"G1"}))
    with pytest.raises(GoalUnreachableError):
        plan_city(city, START, GOAL, zones=opening)
