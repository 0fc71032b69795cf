"""GeoJSON output: an RFC 7946 Feature with per-point times, on a tiny hand-made path."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from service.exports.geojson import geojson_feature
from tests.service.mission_paths import LAT, LON, WAIT_LAT, WAIT_LON, WAIT_TIMES


def test_geojson_feature_exact_structure() -> None:
    coords = np.array([[0, 0], [30, 40], [30, 80]])
    times = np.array([0.0, 12.5, 22.5])
    feature = geojson_feature(coords, times, {"algorithm": "astar_apf", "length_m": 90.0})
    assert feature == {
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": [[0.0, 0.0], [30.0, 40.0], [30.0, 80.0]]},
        "properties": {"algorithm": "astar_apf", "length_m": 90.0, "times": [0.0, 12.5, 22.5]},
    }
    coordinates = feature["geometry"]["coordinates"]
    assert len(coordinates) == len(feature["properties"]["times"])
    assert all(type(value) is float for point in coordinates for value in point)
    assert all(type(value) is float for value in feature["properties"]["times"])


def test_geojson_feature_is_json_and_leaves_properties_alone() -> None:
    properties = {"map_id": "abc"}
    feature = geojson_feature(np.column_stack([LON, LAT]), [0.0, 1.0, 2.0], properties)
    assert properties == {"map_id": "abc"}
    assert json.loads(json.dumps(feature, allow_nan=False)) == feature
    assert feature["geometry"]["coordinates"][1] == [10.0, 53.56]  # lon, lat as RFC 7946


@pytest.mark.parametrize(
    ("coords", "times", "properties", "message"),
    [
        ([[0, 0]], [0.0], {}, "at least 2 points"),
        ([0, 1, 2], [0.0, 1.0, 2.0], {}, "shape"),
        ([[0, 0, 0, 0], [1, 1, 1, 1]], [0.0, 1.0], {}, "shape"),  # 2 or 3 positions
        ([[0, 0], [1, 1]], [0.0], {}, "one time per point"),
        ([[0, 0], [1, math.nan]], [0.0, 1.0], {}, "coords must be finite"),
        ([[0, 0], [1, 1]], [0.0, math.inf], {}, "times_s must be finite"),
        ([[0, 0], [1, 1]], [1.0, 0.5], {}, "non-decreasing"),
        ([[0, 0], [1, 1]], [-1.0, 0.5], {}, "non-negative"),
        ([[0, 0], [1, 1]], [0.0, 1.0], {"times": []}, "'times'"),
        ([["a", "b"], [1, 1]], [0.0, 1.0], {}, "array of numbers"),
    ],
)
def test_geojson_feature_rejects_bad_input(
    coords: object, times: object, properties: dict[str, object], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        geojson_feature(coords, times, properties)  # type: ignore[arg-type]


def test_geojson_keeps_a_wait_as_two_points_with_their_times() -> None:
    feature = geojson_feature(np.column_stack([WAIT_LON, WAIT_LAT]), WAIT_TIMES, {})
    coordinates = feature["geometry"]["coordinates"]
    assert coordinates[1] == coordinates[2] == [10.0, 53.56]
    assert feature["properties"]["times"][1:3] == [5.0, 11.0]
