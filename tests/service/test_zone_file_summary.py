"""A map's summary names the zones its zone files brought: shape, restriction, heights, periods.

The documents are tests/service/zone_files' (see test_zone_files.py for where their zones lie):
``file_zones`` in ``POST /v1/maps`` and ``GET /v1/maps/{id}`` gives each zone read, in the map's
frame (metres on a local map, lon/lat on a GeoJSON map), as the zone files' own figures say.
"""

from __future__ import annotations

import copy
import threading
from concurrent.futures import ThreadPoolExecutor

import pytest
import shapely

from tests.service.conftest import running
from tests.service.test_zone_files import (
    ED269,
    ED318,
    SOUTH,
    _map,
    _register,
    geojson_shed_map,
)

FEET_M = 0.3048


@pytest.fixture(scope="module")
def app():
    with running() as client:
        yield client


def _by_id(summary: dict) -> dict[str, dict]:
    return {zone["id"]: zone for zone in summary["file_zones"]}


def _outline(zone: dict) -> shapely.Geometry:
    return shapely.MultiPolygon([(rings[0], rings[1:]) for rings in zone["polygons"]])


def test_a_local_maps_zones_in_its_metres_with_their_terms(app):
    summary = _register(app, _map(("ed318", ED318), ("ed269", ED269), ground_amsl_m=8.0))
    zones = _by_id(summary)
    read = ["HH-P1", "HH-R1", "HH-C1", "HH-T1", "HHP1", "HHR1", "HHN1", "HHX1"]
    assert list(zones) == read  # as read, the soft zones (CONDITIONAL, NO_RESTRICTION) too
    assert len(zones) == summary["obstacle_count"]  # the map has no zones of its own
    south, north = zones["HH-P1"], zones["HH-R1"]
    assert south["restriction"] == "PROHIBITED" and south["name"] == "Quay crane area"
    assert (south["floor_m"], south["ceiling_m"], south["file"]) == (60, 120, 0)
    assert south["active"] is None and south["circle"] is None
    assert _outline(south).bounds == pytest.approx(SOUTH.bounds, abs=0.05)
    assert north["restriction"] == "REQ_AUTHORIZATION" and north["name"] is None
    assert (north["floor_m"], north["ceiling_m"]) == (0, pytest.approx(400 * FEET_M))
    assert north["circle"]["center"] == pytest.approx([50, 150], abs=0.05)
    assert north["circle"]["radius_m"] == 15
    assert north["polygons"] is None  # planned round as the polygon that contains the circle
    hours = zones["HH-T1"]  # 0 to 158 m AMSL over a ground at 8 m
    assert (hours["floor_m"], hours["ceiling_m"]) == (0, 150)
    assert hours["active"] == [{"start": "2027-01-15T08:00:30Z", "end": "2027-01-15T08:01:30Z"}]
    spelled = zones["HHR1"]  # ED-269's REQ_AUTHORISATION, in file 1
    assert (spelled["restriction"], spelled["file"]) == ("REQ_AUTHORIZATION", 1)
    assert spelled["active"] == [{"start": "2027-01-15T07:00:00Z", "end": "2027-01-15T18:00:00Z"}]
    assert zones["HHP1"]["active"] is None  # permanent
    assert app.get(f"/v1/maps/{summary['map_id']}").json()["file_zones"] == summary["file_zones"]


def test_a_geojson_maps_zones_in_lon_lat_as_published(app):
    document = copy.deepcopy(ED318)
    published = document["features"][0]["geometry"]["coordinates"][0]  # HH-P1's ring
    zones = _by_id(_register(app, geojson_shed_map(document)))
    ((outline,),) = zones["HH-P1"]["polygons"]
    assert [pytest.approx(p, abs=1e-9) for p in published] == outline
    assert zones["HH-R1"]["circle"] == {
        "center": pytest.approx([9.9907544, 53.5513477], abs=1e-9),
        "radius_m": 15,
    }


def test_an_open_period_and_a_zone_without_limits_are_said_as_such(app):
    document = copy.deepcopy(ED318)
    south = document["features"][0]
    del south["geometry"]["layer"]  # no limits published: from the ground up, without end
    south["properties"]["limitedApplicability"] = [{"startDateTime": "2027-01-15T09:00:00Z"}]
    zone = _by_id(_register(app, _map(("ed318", document))))["HH-P1"]
    assert (zone["floor_m"], zone["ceiling_m"]) == (0, None)
    assert zone["active"] == [{"start": "2027-01-15T09:00:00Z", "end": None}]


def test_a_city_maps_summary_keeps_its_zones_heights(tmp_path):
    # planned flat on a city (every obstacle a wall), but the zones read keep what they said
    with running(max_cells=10_000, state_dir=tmp_path) as app:
        summary = _register(app, _map(("ed318", ED318)))
    assert summary["kind"] == "city"
    assert (_by_id(summary)["HH-P1"]["floor_m"], _by_id(summary)["HH-P1"]["ceiling_m"]) == (60, 120)
    # a city map does not plan soft zones yet: the CONDITIONAL zone is left out, and named
    assert "HH-C1" not in _by_id(summary)
    [left_out] = [i for i in summary["ignored"] if i["identifier"] == "HH-C1"]
    assert left_out["reason"].startswith("CONDITIONAL: a soft zone, and a city map does not plan")


def test_a_map_without_zone_files_has_none(app):
    assert app.get("/v1/maps/demo").json()["file_zones"] == []


@pytest.mark.parametrize("method", ["POST", "GET"])
def test_the_summary_is_made_off_the_event_loop(make_client, monkeypatch, method):
    # megabytes of zones' positions: while one summary is being made, the loop still answers
    from service.flows import map_summary as summaries

    made, answered = threading.Event(), threading.Event()
    answered_while_made = []
    real = summaries.map_summary

    def held(*args):
        made.set()
        answered_while_made.append(answered.wait(20))  # False: the loop was held too
        return real(*args)

    body = _map(("ed318", ED318))
    with make_client() as client:
        map_id = _register(client, body)["map_id"]
        monkeypatch.setattr(summaries, "map_summary", held)
        call = {"POST": lambda: client.post("/v1/maps", json=body)}
        call["GET"] = lambda: client.get(f"/v1/maps/{map_id}")
        with ThreadPoolExecutor(1) as pool:
            answer = pool.submit(call[method])
            assert made.wait(20)
            assert client.get("/livez").status_code == 200
            answered.set()
            assert answer.result(60).json()["file_zones"]
    assert answered_while_made == [True]
