"""F3548 volumes <-> a map's local volumes: frames, W84 altitudes, RFC 3339, and every refusal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from planner import LocalFrame, build_map
from service.flows.utm_wire import (
    ExtentLimits,
    area_of_interest,
    time_json,
    volumes_from_wire,
    wire_volumes,
)
from service.maps.cache import MapEntry
from service.problems.errors import (
    DepartureTooFarError,
    GeoreferenceNeededError,
    PositionOutsideMapError,
    TooManyVerticesError,
)
from service.problems.intent_errors import InvalidVolumeError
from service.schemas.utm import Volume4D
from service.utm import Circle, Volume

LON0, LAT0 = 9.9937, 53.5511
GROUND_W84_M = 40.0
NOW = 1_800_000_000.0  # 2027-01-15T08:00:00Z
M_PER_DEG_LAT = 111_320.0  # the oracle: a degree of latitude is about this many metres
_GRID = build_map([], bounds=(0, 0, 200, 200))
ENTRY = MapEntry(
    "m", _GRID, LocalFrame(LON0, LAT0), False, b"", 0, 0, ground_altitude_w84_m=GROUND_W84_M
)
LIMITS = ExtentLimits(margin_m=50.0, now_s=NOW, max_ahead_s=3_600.0)


def _lonlat(x_m: float, y_m: float) -> dict[str, float]:
    """A point x east, y north of the origin, by the flat-earth oracle (good to 0.3 % here)."""
    lat = LAT0 + y_m / M_PER_DEG_LAT
    lon = LON0 + x_m / (M_PER_DEG_LAT * math.cos(math.radians(LAT0)))
    return {"lng": lon, "lat": lat}


def _volume(outline=None, circle=None, lower=50.0, upper=80.0, start="08:01:00", end="08:02:00"):
    shape = {}
    if outline is not None:
        shape["outline_polygon"] = {"vertices": [_lonlat(x, y) for x, y in outline]}
    if circle is not None:
        x, y, r = circle
        shape["outline_circle"] = {"center": _lonlat(x, y), "radius": {"value": r, "units": "M"}}
    if lower is not None:
        shape["altitude_lower"] = {"value": lower, "reference": "W84", "units": "M"}
    if upper is not None:
        shape["altitude_upper"] = {"value": upper, "reference": "W84", "units": "M"}
    body = {"volume": shape}
    if start is not None:
        body["time_start"] = {"value": f"2027-01-15T{start}Z", "format": "RFC3339"}
    if end is not None:
        body["time_end"] = {"value": f"2027-01-15T{end}Z", "format": "RFC3339"}
    return Volume4D.model_validate(body)


SQUARE = [(10, 10), (110, 10), (110, 110), (10, 110)]
POLYGON = "extents[0].volume.outline_polygon"


def test_a_polygon_comes_in_local_metres_heights_above_ground_and_unix_seconds():
    (volume,) = volumes_from_wire(ENTRY, [_volume(SQUARE)], LIMITS)
    assert np.allclose(volume.outline, SQUARE, atol=0.5)
    assert volume.circle is None
    assert (volume.lower_m, volume.upper_m) == (10.0, 40.0)  # W84 minus the ground's 40 m
    assert (volume.start_s, volume.end_s) == (NOW + 60, NOW + 120)


def test_a_circle_keeps_its_radius_in_metres():
    (volume,) = volumes_from_wire(ENTRY, [_volume(circle=(100, 100, 25))], LIMITS)
    assert volume.outline == ()
    assert volume.circle is not None and volume.circle.radius_m == 25.0
    assert (volume.circle.x, volume.circle.y) == pytest.approx((100, 100), abs=0.5)


def test_volumes_go_out_as_they_came_in():
    sent = [_volume(SQUARE), _volume(circle=(100, 100, 25), start="08:01:30.5")]
    volumes = volumes_from_wire(ENTRY, sent, LIMITS)
    back = volumes_from_wire(ENTRY, wire_volumes(ENTRY, volumes), LIMITS)
    for before, after in zip(volumes, back, strict=True):
        assert np.allclose(before.outline, after.outline, atol=1e-6) or before.circle
        assert (after.lower_m, after.upper_m, after.start_s, after.end_s) == pytest.approx(
            (before.lower_m, before.upper_m, before.start_s, before.end_s), abs=1e-6
        )
    altitude = wire_volumes(ENTRY, volumes)[0].volume.altitude_lower
    assert altitude.value == 50.0 and altitude.reference == "W84"


def test_rfc3339_is_utc_with_a_z():
    assert time_json(NOW)["value"] == "2027-01-15T08:00:00.000000Z"
    with pytest.raises(ValidationError):
        _volume(SQUARE, start="08:01:00+01:00")  # not 'Z'


@pytest.mark.parametrize(
    ("volume", "field"),
    [
        (_volume(SQUARE, lower=80.0, upper=50.0), "extents[0].volume.altitude_lower"),
        (_volume(SQUARE, upper=None), "extents[0].volume.altitude_upper"),
        (_volume(SQUARE, start="08:03:00"), "extents[0].time_start"),
        (_volume(SQUARE, end=None), "extents[0].time_end"),
        (_volume([(10, 10), (110, 110), (110, 10), (10, 110)]), POLYGON),
        (_volume([(10, 10), (110, 10), (110, 10), (10, 110)]), POLYGON),
        (_volume([(10, 10), (60, 10), (110, 10)]), POLYGON),
        (_volume(circle=(100, 100, 500)), "extents[0].volume.outline_circle.radius"),
        (_volume(SQUARE, start="07:58:00", end="07:59:00"), "extents[0].time_end"),
    ],
    ids=[
        "altitudes",
        "no-ceiling",
        "times",
        "no-end",
        "crossing",
        "repeated",
        "flat",
        "wide",
        "ended",
    ],
)
def test_a_bad_volume_is_refused_naming_its_field(volume, field):
    with pytest.raises(InvalidVolumeError) as refused:
        volumes_from_wire(ENTRY, [volume], LIMITS)
    assert refused.value.field == field


def test_a_volume_off_the_map_is_refused():
    with pytest.raises(PositionOutsideMapError) as refused:
        volumes_from_wire(
            ENTRY, [_volume(SQUARE), _volume([(10, 10), (400, 10), (10, 90)])], LIMITS
        )
    assert refused.value.field == "extents[1].volume.outline_polygon.vertices[1]"


def test_too_many_vertices_in_all_and_too_far_ahead_are_refused():
    ring = [
        (100 + 80 * math.cos(a), 100 + 80 * math.sin(a)) for a in np.linspace(0, 6.28, 5_001)[:-1]
    ]
    with pytest.raises(TooManyVerticesError):
        volumes_from_wire(ENTRY, [_volume(ring), _volume(ring), _volume(SQUARE)], LIMITS)
    assert len(volumes_from_wire(ENTRY, [_volume(ring), _volume(ring)], LIMITS)) == 2
    with pytest.raises(DepartureTooFarError) as refused:
        volumes_from_wire(ENTRY, [_volume(SQUARE, start="09:00:01", end="09:05:00")], LIMITS)
    assert refused.value.field == "extents[0].time_start"


def test_a_local_map_without_origin_cannot_speak_wgs84():
    plain = MapEntry("p", ENTRY.city, None, False, b"", 0, 0)
    with pytest.raises(GeoreferenceNeededError) as refused:
        volumes_from_wire(plain, [_volume(SQUARE)], LIMITS)
    assert refused.value.field == "extents"
    assert wire_volumes(plain, [Volume((), Circle(0, 0, 1), 0, 1, 0, 1)]) is None


def test_an_area_of_interest_without_altitudes_or_times_is_unbounded_there():
    area = area_of_interest(
        ENTRY, _volume(SQUARE, lower=None, upper=None, start=None, end=None), 50
    )
    assert (area.lower_m, area.upper_m, area.start_s, area.end_s) == (
        -math.inf,
        math.inf,
        -math.inf,
        math.inf,
    )
