"""Heights: OpenStreetMap's tags read into tops and undersides, and heights checked on the map."""

from __future__ import annotations

import math

import pytest
import shapely

from planner import HeightRule, InvalidMapError, Obstacle, ObstacleKind, build_map
from planner.geometry.geo import obstacles_from_geojson
from planner.geometry.heights import feature_heights

BUILDING, ZONE = ObstacleKind.BUILDING, ObstacleKind.NO_FLY


@pytest.mark.parametrize(
    ("properties", "expected"),
    [
        ({"building:levels": "5"}, (0.0, 15.0)),
        ({"building:levels": 2, "height": "7.5"}, (0.0, 7.5)),  # height first
        ({"height": "12 m", "min_height": "3"}, (3.0, 12.0)),
        ({"building:levels": "4", "building:min_level": "2"}, (6.0, 12.0)),
        ({"building:levels": "0"}, (0.0, math.inf)),  # a roof or underground: no height known
        ({"height": "0", "building:levels": "3"}, (0.0, 9.0)),
        ({"building": "yes"}, (0.0, math.inf)),
    ],
)
def test_building_tags_give_the_top_and_the_underside(properties, expected):
    assert feature_heights(properties, BUILDING, HeightRule(), "b") == expected


def test_the_level_height_and_the_default_height_are_the_rule():
    rule = HeightRule(level_height_m=4.0, default_height_m=12.0)
    assert feature_heights({"building:levels": "3"}, BUILDING, rule, "b") == (0.0, 12.0)
    assert feature_heights({"building:levels": "5"}, BUILDING, rule, "b") == (0.0, 20.0)
    assert feature_heights({}, BUILDING, rule, "b") == (0.0, 12.0)


def test_a_zone_holds_from_its_floor_to_its_ceiling():
    assert feature_heights({"floor_m": 60, "ceiling_m": 150}, ZONE, HeightRule(), "z") == (60, 150)
    assert feature_heights({"height": "9"}, ZONE, HeightRule(), "z") == (0.0, math.inf)


@pytest.mark.parametrize("value", ["tall", "-3", "1e999", True, [3]])
def test_a_tag_that_is_no_number_of_metres_is_refused_naming_the_feature(value):
    with pytest.raises(InvalidMapError, match="'way/7'.*'height'") as raised:
        feature_heights({"height": value}, BUILDING, HeightRule(), "way/7")
    assert raised.value.obstacle_id == "way/7"


def test_geojson_features_take_their_heights_only_when_asked():
    square = [[[9.99, 53.55], [9.9901, 53.55], [9.9901, 53.5501], [9.99, 53.5501], [9.99, 53.55]]]
    feature = {
        "type": "Feature",
        "id": "shed",
        "properties": {"building": "yes", "building:levels": "2"},
        "geometry": {"type": "Polygon", "coordinates": square},
    }
    collection = {"type": "FeatureCollection", "features": [feature]}
    walls, _ = obstacles_from_geojson(collection)
    raised, _ = obstacles_from_geojson(collection, heights=HeightRule())
    assert (walls[0].base_m, walls[0].top_m) == (0.0, math.inf)
    assert (raised[0].base_m, raised[0].top_m) == (0.0, 6.0)


@pytest.mark.parametrize(
    ("base_m", "top_m", "message"),
    [
        (5.0, 4.0, "underside \\(5 m\\) must be below its top"),
        (0.0, math.nan, "must be numbers"),
        (-1.0, 4.0, "must be numbers"),
        (math.inf, math.inf, "must be numbers"),
    ],
)
def test_a_map_refuses_heights_that_are_no_extent_naming_the_obstacle(base_m, top_m, message):
    shed = Obstacle("shed", shapely.box(1, 1, 3, 3), base_m=base_m, top_m=top_m)
    with pytest.raises(InvalidMapError, match=message) as raised:
        build_map([shed], bounds=(0, 0, 10, 10))
    assert raised.value.obstacle_id == "shed"


def test_heights_survive_validation_and_cutting_to_the_map():
    long_shed = Obstacle("shed", shapely.box(-50, 1, 50, 3), base_m=2.0, top_m=6.0)
    city = build_map([long_shed], bounds=(0, 0, 10, 10))
    (kept,) = city.world.obstacles
    assert kept.geometry.bounds[0] > -50  # cut to the map
    assert (kept.base_m, kept.top_m) == (2.0, 6.0) and city.world.has_heights
    assert not build_map([shapely.box(1, 1, 3, 3)], bounds=(0, 0, 10, 10)).world.has_heights
