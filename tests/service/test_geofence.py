"""The QGroundControl .plan's geoFence: the hard zones that touch the flight, and the map's extent.

Oracles: the zone file's published coordinates (a circle's centre and radius, a polygon's
corners), shapely's own winding test, and the fences' documented keys (QGroundControl's plan
file format, GeoFence section: version 2, items of version 1 with ``inclusion``).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import shapely

from service.exports.geofence import CircleFence, qgc_geofence
from tests.service.conftest import ManualClock, running

HERE = Path(__file__).parent / "zone_files"
ED318 = json.loads((HERE / "ed318_harbour.json").read_text())
ORIGIN = {"lon": 9.99, "lat": 53.55}
START, GOAL = [10, 50], [190, 50]


def _published(identifier: str) -> dict:
    (feature,) = [f for f in ED318["features"] if f["properties"]["identifier"] == identifier]
    return feature["geometry"]


def _zone(name: str, box: tuple[float, float, float, float], **fields) -> dict:
    x0, y0, x1, y1 = box
    polygon = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
    return {"id": name, "kind": "no_fly", "polygon": polygon, **fields}


def _fence(client, body: dict) -> dict:
    response = client.post("/v1/plan", json={**body, "format": "qgc_plan"})
    assert response.status_code == 200, response.text
    document = json.loads(response.content)  # the file still loads as JSON
    return document["geoFence"]


def _rings(fence: dict) -> list[shapely.Polygon]:
    """The exclusion polygons, back in lon/lat."""
    return [
        shapely.Polygon([(lon, lat) for lat, lon in item["polygon"]])
        for item in fence["polygons"]
        if not item["inclusion"]
    ]


@pytest.fixture(scope="module")
def client():
    with running(clock=ManualClock(1_800_000_000.0).clock()) as ready:
        yield ready


def test_the_writer_lays_fences_out_as_qgroundcontrol_documents_them():
    ring_ccw = [(10.0, 53.0), (10.01, 53.0), (10.01, 53.01), (10.0, 53.01), (10.0, 53.0)]
    fence = qgc_geofence([ring_ccw], [CircleFence(10.02, 53.02, 40.0)], inclusion=ring_ccw)
    assert set(fence) == {"version", "circles", "polygons"} and fence["version"] == 2
    inclusion, exclusion = fence["polygons"]
    for item, inside in ((inclusion, True), (exclusion, False)):
        assert set(item) == {"polygon", "inclusion", "version"} and item["version"] == 1
        assert item["inclusion"] is inside
        assert len(item["polygon"]) == 4  # the ring is left open
        assert {tuple(p) for p in item["polygon"]} == {(lat, lon) for lon, lat in ring_ccw}
        ring = shapely.LinearRing([(lon, lat) for lat, lon in item["polygon"]])
        assert not ring.is_ccw  # clockwise, as the format says
    (circle,) = fence["circles"]
    assert circle == {
        "circle": {"center": [53.02, 10.02], "radius": 40.0},
        "inclusion": False,
        "version": 1,
    }


def test_a_zone_near_the_flight_is_fenced_and_a_far_one_is_not(client):
    near = _zone("near", (90, 60, 110, 70))  # 10 m north of the straight line
    far = _zone("far", (90, 300, 110, 320))  # 250 m north
    body = {
        "map": {"bounds": [0, 0, 200, 400], "origin": ORIGIN, "obstacles": [near, far]},
        "start": START,
        "goal": GOAL,
    }
    fence = _fence(client, body)
    assert fence["circles"] == []
    inclusion = [item for item in fence["polygons"] if item["inclusion"]]
    assert len(inclusion) == 1 and len(inclusion[0]["polygon"]) == 4  # the map's extent
    (ring,) = _rings(fence)
    lon, lat = ring.centroid.x, ring.centroid.y  # the near zone's centre, (100, 65) m
    assert lon == pytest.approx(9.99 + 100 / 66_270, abs=2e-5)  # ~66.3 km a degree at 53.55 N
    assert lat == pytest.approx(53.55 + 65 / 111_300, abs=2e-5)
    extent = shapely.Polygon([(lon, lat) for lat, lon in inclusion[0]["polygon"]])
    assert extent.contains(ring)


def test_a_published_circle_is_a_circle_fence_and_a_floor_above_the_level_is_left_out(client):
    body = {
        "map": {
            "bounds": [0, 0, 100, 200],
            "origin": ORIGIN,
            "zone_files": [{"format": "ed318", "document": ED318}],
        },
        "start": [10, 120],
        "goal": [90, 120],
    }
    at = {
        f"{cruise}": {"altitude": {"min_m": cruise, "max_m": cruise, "cruise_m": cruise}}
        for cruise in (40, 80)
    }
    low = _fence(client, {**body, "uav": at["40"]})
    (circle,) = low["circles"]
    published_lon, published_lat = _published("HH-R1")["coordinates"]
    assert circle["circle"]["center"] == pytest.approx([published_lat, published_lon], abs=1e-9)
    assert circle["circle"]["radius"] == 15.0 and circle["inclusion"] is False
    assert _rings(low) == []  # HH-P1 starts at 60 m: 40 m does not reach it
    high = _fence(client, {**body, "uav": at["80"]})
    (ring,) = _rings(high)  # at 80 m it does
    corners = shapely.MultiPoint(_published("HH-P1")["coordinates"][0][:-1])
    assert len(ring.exterior.coords) == 5  # four corners, closed here by shapely
    assert shapely.hausdorff_distance(shapely.MultiPoint(ring.exterior.coords), corners) < 1e-9
    authorised = _fence(client, {**body, "uav": at["40"], "authorizations": ["HH-R1"]})
    assert authorised["circles"] == []  # it does not hold for this flight


def test_zones_with_hours_are_fenced_only_when_they_hold_near_the_flight(client):
    def fence_with(zone: dict) -> dict:
        body = {
            "map": {"bounds": [0, 0, 200, 100], "origin": ORIGIN, "obstacles": [zone]},
            "start": START,
            "goal": GOAL,
        }
        return _fence(client, body)

    beside = (90, 60, 110, 70)
    during = fence_with(_zone("z", beside, active=[{"start": 0, "end": 600}]))
    later = fence_with(_zone("z", beside, active=[{"start": 3000, "end": 3600}]))
    assert len(_rings(during)) == 1 and _rings(later) == []
    # A strip across the path that opens once the flight has crossed it (at about 25 s): the
    # plan crosses it, so a fence (which has no hours) would stop it; it is left out.
    strip = _zone("strip", (100, 0, 110, 100), active=[{"start": 40, "end": 600}])
    assert _rings(fence_with(strip)) == []


def test_the_flight_stays_inside_its_fences(client):
    zones = [
        _zone("a", (60, 30, 80, 45)),
        _zone("b", (120, 52, 140, 70)),
        _zone("c", (95, 0, 105, 48)),
    ]
    body = {
        "map": {"bounds": [0, 0, 200, 100], "origin": ORIGIN, "obstacles": zones},
        "start": START,
        "goal": GOAL,
    }
    response = client.post("/v1/plan", json={**body, "format": "qgc_plan"})
    document = json.loads(response.content)
    assert {"fileType", "version", "groundStation", "mission", "geoFence", "rallyPoints"} <= set(
        document
    )
    fence = document["geoFence"]
    assert len(_rings(fence)) == 3
    items = [i for i in document["mission"]["items"] if i.get("AltitudeMode") is not None]
    flown = shapely.LineString([(i["params"][5], i["params"][4]) for i in items])
    (inclusion,) = [i for i in fence["polygons"] if i["inclusion"]]
    assert shapely.Polygon([(lon, lat) for lat, lon in inclusion["polygon"]]).contains(flown)
    assert not any(ring.intersects(flown) for ring in _rings(fence))
