"""Soft zones on local and GeoJSON maps: their weight validated, priced in the plan, measured."""

from __future__ import annotations

import json

import pytest
import shapely

ZONE = [[20, 8], [40, 8], [40, 22], [20, 22]]


def _map(weight: object, **zone: object) -> dict:
    soft = {"id": "park", "kind": "soft", "weight": weight, "polygon": ZONE, **zone}
    return {"bounds": [0, 0, 60, 30], "obstacles": [soft]}


def _plan(client, city: dict):
    return client.post("/v1/plan", json={"map": city, "start": [3, 15], "goal": [57, 15]})


@pytest.mark.parametrize("weight", [-1, "2", None])
def test_a_weight_that_is_no_number_from_zero_is_refused_naming_it(client, weight):
    answer = client.post("/v1/maps", json=_map(weight))
    assert answer.status_code == 422
    assert "weight" in answer.text and "obstacles" in answer.text


def test_a_non_finite_weight_is_refused(client):
    body = json.dumps(_map(1.0)).replace('"weight": 1.0', '"weight": 1e999')  # inf once parsed
    answer = client.post("/v1/maps", content=body, headers={"content-type": "application/json"})
    assert answer.status_code == 422 and "weight" in answer.text


def test_only_a_soft_zone_takes_a_weight(client):
    city = _map(1.0)
    city["obstacles"][0]["kind"] = "no_fly"
    answer = client.post("/v1/maps", json=city)
    assert answer.status_code == 422 and "weight" in answer.text


def test_a_dear_soft_zone_is_flown_round_and_measured(client):
    answer = _plan(client, _map(5.0)).json()
    line = shapely.LineString([(w["x"], w["y"]) for w in answer["waypoints"]])
    inside = line.intersection(shapely.Polygon(ZONE)).length
    assert inside < 1.0
    metrics = answer["metrics"]
    assert metrics["soft_zone_length_m"] == pytest.approx(inside, abs=1e-9)
    assert metrics["weighted_length_m"] == pytest.approx(metrics["length_m"] + 5.0 * inside)


def test_a_geojson_soft_zone_is_read_with_its_weight(client):
    lon0, lat0, step = 9.99, 53.55, 0.0001
    ring = [[lon0, lat0], [lon0 + step, lat0], [lon0 + step, lat0 + step], [lon0, lat0 + step]]
    feature = {
        "type": "Feature",
        "id": "park",
        "properties": {"kind": "soft", "weight": "heavy"},
        "geometry": {"type": "Polygon", "coordinates": [[*ring, ring[0]]]},
    }
    city = {"type": "FeatureCollection", "features": [feature], "margin_m": 20}
    refused = client.post("/v1/maps", json=city)
    assert refused.status_code == 422 and "weight" in refused.json()["detail"]
    feature["properties"]["weight"] = 2.0
    assert client.post("/v1/maps", json=city).status_code in (200, 201)
