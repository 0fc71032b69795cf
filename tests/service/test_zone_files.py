"""Zone files (EUROCAE ED-318, ED-269) on maps: zones, limits, periods, authorisations, refusals.

The two documents in ``zone_files/`` are written by hand after the standards' fields over the
test map (origin 9.99 E, 53.55 N; local boxes x 40..60, y 20..80 and 120..180, a circle of
15 m round (50, 150)); each is first shown to parse with the ``uas-standards`` types.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
import shapely
from implicitdict import ImplicitDict
from uas_standards import eurocae_ed269 as ed269
from uas_standards import eurocae_ed318 as ed318

from tests.service.conftest import ManualClock, running

HERE = Path(__file__).parent / "zone_files"
ED318 = json.loads((HERE / "ed318_harbour.json").read_text())
ED269 = json.loads((HERE / "ed269_harbour.json").read_text())
ORIGIN = {"lon": 9.99, "lat": 53.55}
NOW = 1_800_000_000.0  # 2027-01-15T08:00:00Z, the app's clock here
SOUTH = shapely.box(40, 20, 60, 80)  # HH-P1 / HHP1, from 60 m to 120 m
NORTH_CIRCLE = shapely.Point(50, 150).buffer(15)  # HH-R1 / HHR1
ROW_A, ROW_B = ([10, 50], [90, 50]), ([10, 150], [90, 150])


def _map(*files: tuple[str, dict], **extra) -> dict:
    zone_files = [{"format": name, "document": document} for name, document in files]
    return {"bounds": [0, 0, 100, 200], "origin": ORIGIN, "zone_files": zone_files, **extra}


@pytest.fixture(scope="module")
def app():
    with running(clock=ManualClock(NOW).clock()) as client:
        yield client


def _register(app, body: dict) -> dict:
    response = app.post("/v1/maps", json=body)
    assert response.status_code in (200, 201), response.text
    return response.json()


def _plan(app, map_id: str, row, **fields) -> dict:
    body = {"map_id": map_id, "start": row[0], "goal": row[1], **fields}
    response = app.post("/v1/plan", json=body)
    assert response.status_code == 200, response.text
    return response.json()


def _line(answer: dict) -> shapely.LineString:
    return shapely.LineString([(w["x"], w["y"]) for w in answer["waypoints"]])


def _at(cruise_m: float, low_m: float | None = None) -> dict:
    return {
        "altitude": {
            "min_m": cruise_m if low_m is None else low_m,
            "max_m": cruise_m,
            "cruise_m": cruise_m,
        }
    }


def test_the_documents_parse_with_the_standards_types():
    zones = [ImplicitDict.parse(f["properties"], ed318.UASZone) for f in ED318["features"]]
    assert [z.type.value for z in zones] == [
        "PROHIBITED",
        "REQ_AUTHORIZATION",
        "CONDITIONAL",
        "PROHIBITED",
        "PROHIBITED",
    ]
    kinds = {"Polygon": ed318.Polygon, "Point": ed318.Point, "LineString": ed318.LineString}
    for feature in ED318["features"]:
        ImplicitDict.parse(feature["geometry"], kinds[feature["geometry"]["type"]])
    ImplicitDict.parse(ED318["metadata"], ed318.DatasetMetadata)
    document = ed269.ED269Schema.from_dict(ED269)
    assert [z.restriction.value for z in document.features] == [
        "PROHIBITED",
        "REQ_AUTHORISATION",
        "NO_RESTRICTION",
        "PROHIBITED",
    ]


def test_every_element_left_out_is_named_with_its_reason(app):
    summary = _register(app, _map(("ed318", ED318), ("ed269", ED269)))
    named = {(i["file"], i["identifier"]): i["reason"] for i in summary["ignored"]}
    assert set(named) == {
        (0, "HH-T1"),
        (0, "HH-L1"),
        (1, "HHR1"),
        (1, "HHN1"),
        (1, "HHX1"),
    }
    assert "AMSL and the map gives no ground_amsl_m" in named[0, "HH-T1"]
    assert "LineString" in named[0, "HH-L1"]
    assert "daily schedule is not read" in named[1, "HHR1"]  # read, but not its schedule
    assert "AMSL and the map gives no ground_amsl_m" in named[1, "HHN1"]
    assert summary["obstacle_count"] == 5  # HH-P1, HH-R1, HH-C1 (soft), HHP1, HHR1
    grounded = _register(app, _map(("ed318", ED318), ("ed269", ED269), ground_amsl_m=8.0))
    assert {(i["file"], i["identifier"]) for i in grounded["ignored"]} == {
        (0, "HH-L1"),
        (1, "HHR1"),
    }
    assert grounded["obstacle_count"] == 8
    assert app.get(f"/v1/maps/{summary['map_id']}").json()["ignored"] == summary["ignored"]


def test_conditional_and_no_restriction_are_soft_zones_named_with_their_weights(app):
    grounded = _register(app, _map(("ed318", ED318), ("ed269", ED269), ground_amsl_m=8.0))
    zones = {zone["id"]: zone for zone in grounded["file_zones"]}
    assert (zones["HH-C1"]["restriction"], zones["HH-C1"]["weight"]) == ("CONDITIONAL", 1.0)
    assert (zones["HHN1"]["restriction"], zones["HHN1"]["weight"]) == ("NO_RESTRICTION", 0.0)
    assert zones["HH-P1"]["weight"] is None  # a no-fly zone has none


def test_the_soft_weights_are_the_settings(monkeypatch):
    monkeypatch.setenv("SKYROUTE_ZONE_CONDITIONAL_WEIGHT", "4.5")
    monkeypatch.setenv("SKYROUTE_ZONE_NO_RESTRICTION_WEIGHT", "0.25")
    with running(clock=ManualClock(NOW).clock()) as client:
        grounded = _register(client, _map(("ed318", ED318), ("ed269", ED269), ground_amsl_m=8.0))
    zones = {zone["id"]: zone for zone in grounded["file_zones"]}
    assert zones["HH-C1"]["weight"] == 4.5 and zones["HHN1"]["weight"] == 0.25


def test_a_conditional_zone_costs_its_weight():
    north = shapely.box(40, 120, 60, 180)  # HH-C1 and HHN1, from the ground up
    row = ([10, 165], [90, 165])  # past HH-R1's circle (y 135..165), through the box
    body = _map(("ed318", ED318), ground_amsl_m=8.0)
    body["zone_files"][0]["document"] = copy.deepcopy(ED318)
    body["zone_files"][0]["document"]["features"] = [
        f for f in ED318["features"] if f["properties"]["identifier"] == "HH-C1"
    ]
    for weight, crosses in ((0.0, True), (50.0, False)):
        with running(clock=ManualClock(NOW).clock(), zone_conditional_weight=weight) as client:
            map_id = _register(client, body)["map_id"]
            answer = _plan(client, map_id, row)
        inside = _line(answer).intersection(north).length  # the box as written, to about 1 cm
        assert answer["metrics"]["soft_zone_length_m"] == pytest.approx(inside, abs=0.01)
        assert (inside > 19.0) is crosses
        assert answer["metrics"]["weighted_length_m"] == pytest.approx(
            answer["metrics"]["length_m"] + weight * answer["metrics"]["soft_zone_length_m"]
        )


@pytest.mark.parametrize("files", [[("ed318", ED318)], [("ed269", ED269)]])
def test_a_floor_of_60_m_is_flown_under_at_40_m_and_round_at_80_m(app, files):
    map_id = _register(app, _map(*files))["map_id"]
    under = _plan(app, map_id, ROW_A, uav=_at(40))
    assert under["metrics"]["length_m"] == pytest.approx(80.0, abs=1e-3)
    assert _line(under).intersects(SOUTH) and under["metrics"]["cruise_m"] == 40
    around = _plan(app, map_id, ROW_A, uav=_at(80))
    assert not _line(around).intersects(SOUTH) and around["metrics"]["length_m"] > 90
    descends = _plan(app, map_id, ROW_A, uav=_at(80, low_m=20))  # may go lower: under it
    assert descends["metrics"]["cruise_m"] <= 55 and _line(descends).intersects(SOUTH)


@pytest.mark.parametrize(
    ("files", "zone"), [([("ed318", ED318)], "HH-R1"), ([("ed269", ED269)], "HHR1")]
)
def test_a_zone_requiring_authorisation_holds_unless_the_plan_names_it(app, files, zone):
    map_id = _register(app, _map(*files))["map_id"]
    held = _plan(app, map_id, ROW_B)
    assert _line(held).distance(NORTH_CIRCLE) >= 1.1 - 1e-6
    authorised = _plan(app, map_id, ROW_B, authorizations=[zone])
    assert authorised["metrics"]["length_m"] == pytest.approx(80.0, abs=1e-3)
    other = _plan(app, map_id, ROW_B, authorizations=["HH-P1"])
    assert other["waypoints"] == held["waypoints"]  # the grids of each set of zones kept apart
    again = _plan(app, map_id, ROW_B)
    assert again["waypoints"] == held["waypoints"]


@pytest.mark.parametrize(
    ("departs_s", "avoided"),
    [(0.0, False), (25.0, True), (60.0, True), (85.0, False)],
)
def test_a_zone_active_from_30_s_to_90_s_is_avoided_only_then(app, departs_s, avoided):
    # HH-T1 holds from 08:00:30 to 08:01:30 (UTC): 30 s to 90 s after NOW; the UAV at 4 m/s is
    # near it from 7 s to 13 s after its departure
    map_id = _register(app, _map(("ed318", ED318), ground_amsl_m=8.0))["map_id"]
    answer = _plan(app, map_id, ROW_B, authorizations=["HH-R1"], departure_at=NOW + departs_s)
    crosses = _line(answer).intersects(shapely.box(40, 120, 60, 180))
    assert crosses is not avoided
    assert (answer["metrics"]["length_m"] == pytest.approx(80.0, abs=1e-3)) is not avoided


def geojson_shed_map(document: dict) -> dict:
    """A GeoJSON map of one shed by the harbour, with ``document`` as its ED-318 zone file."""
    ring = [[9.9895, 53.5495], [9.9897, 53.5495], [9.9897, 53.5497], [9.9895, 53.5497]]
    shed = {
        "type": "Feature",
        "properties": {"building": "yes"},
        "geometry": {"type": "Polygon", "coordinates": [[*ring, ring[0]]]},
    }
    return {
        "type": "FeatureCollection",
        "features": [shed],
        "bbox": [9.9895, 53.5495, 9.9925, 53.5525],
        "zone_files": [{"format": "ed318", "document": document}],
    }


def test_zone_files_on_a_geojson_map(app):
    summary = _register(app, geojson_shed_map(ED318))
    assert summary["obstacle_count"] == 4  # the shed, HH-P1, HH-R1 and HH-C1 (soft)
    assert {i["identifier"] for i in summary["ignored"]} == {"HH-T1", "HH-L1"}


def test_a_string_feature_id_and_a_feature_the_standard_refuses(app):
    document = copy.deepcopy(ED318)
    document["features"][0]["id"] = "p1"  # GeoJSON allows it; uas-standards' Feature does not
    del document["features"][1]["properties"]["variant"]  # required by ED-318
    summary = _register(app, _map(("ed318", document)))
    reasons = {i["identifier"]: i["reason"] for i in summary["ignored"]}
    assert "HH-P1" not in reasons
    assert reasons["HH-R1"].startswith("not an ED-318 UAS zone") and "variant" in reasons["HH-R1"]


@pytest.mark.parametrize(
    ("body", "says"),
    [
        ({**_map(("ed318", ED318)), "origin": None}, "zone_files need the map's georeference"),
        (_map(("ed318", {"features": []})), "zone_files[0] is not an ED318 document"),
        (_map(("ed269", {"zones": []})), "zone_files[0] is not an ED269 document"),
    ],
)
def test_a_zone_file_that_cannot_be_read_at_all_is_refused(app, body, says):
    problem = app.post("/v1/maps", json=body).json()
    assert problem["code"] == "invalid_map" and says in problem["detail"]


def test_zone_files_count_against_the_map_limits(make_client):
    with make_client(max_obstacles=3) as small:
        problem = small.post("/v1/maps", json=_map(("ed318", ED318))).json()
        assert problem["code"] == "too_many_obstacles"  # five zones in the file
