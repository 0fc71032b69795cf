"""Issue 22, defect 4: bounded departures, one reading of the airspace, a tenant per API key.

Each API key is a tenant that owns the intents it creates: only it sees their ids and may
delete them; another tenant sees that the airspace is taken (path and times, no id, owner or
version) and plans around it. A departure is at most ``intent_max_ahead_s`` ahead, and a
deconflicted plan and a fleet plan read the same intents: those that can meet them within the
planner's horizon. Both state stores run these tests.
"""

from __future__ import annotations

import json
import logging
import time
import uuid

import pytest
from prometheus_client.parser import text_string_to_metric_families

from service.schemas.intent_answers import IntentList
from service.store import IntentRecord

EAST = [(5, 20, 0), (95, 20, 22.5)]  # 4 m/s along y = 20
NORTH = [(20, 5, 0), (20, 95, 22.5)]  # crosses EAST at (20, 20)
FIRST, SECOND = {"X-API-Key": "key1"}, {"X-API-Key": "key2"}


@pytest.fixture(params=["sqlite", "redis"])
def store_settings(request, tmp_path):
    if request.param == "sqlite":
        return {"state_dir": tmp_path}
    return {"state_dir": tmp_path, "redis_url": request.getfixturevalue("redis_url")}


def _map():
    """100 m square, a tower in the middle, an obstacle id of its own (a fresh map id)."""
    tower = [[40, 40], [60, 40], [60, 60], [40, 60]]
    return {"bounds": [0, 0, 100, 100], "obstacles": [{"id": uuid.uuid4().hex, "polygon": tower}]}


def _intent(path, departure_at):
    points = [{"x": x, "y": y, "t": t} for x, y, t in path]
    return {"waypoints": points, "departure_at": departure_at}


def _metrics(client):
    return client.get("/metrics").text


def _intents_counted(metrics_text):
    """``skyroute_intents_total`` as {(tenant, outcome): count}."""
    counts = {}
    for family in text_string_to_metric_families(metrics_text):
        for sample in family.samples:
            if sample.name == "skyroute_intents_total":
                counts[sample.labels["tenant"], sample.labels["outcome"]] = sample.value
    return counts


def test_each_key_owns_its_intents_and_others_see_only_the_airspace(make_client, store_settings):
    with make_client(api_keys="key1,key2", intent_margin_s=5.0, **store_settings) as client:
        map_id = client.post("/v1/maps", json=_map(), headers=FIRST).json()["map_id"]
        url = f"/v1/airspace/{map_id}/intents"
        departure = time.time() + 120
        mine = client.post(url, json=_intent(NORTH, departure), headers=FIRST).json()
        secret = mine["intent_id"]
        # the other tenant sees the airspace and nothing else; the owner sees it in full
        seen = client.get(url, headers=SECOND)
        assert secret not in seen.text and "key-1" not in seen.text and "key1" not in seen.text
        assert mine["ovn"] not in seen.text and '"version"' not in seen.text
        assert client.get(url, headers=FIRST).json() == {
            "map_id": map_id,
            "intents": [mine],
            "others": [],
        }
        assert seen.json() == {
            "map_id": map_id,
            "intents": [],
            "others": [
                {
                    key: mine[key]
                    for key in (
                        "departure_at",
                        "arrival_at",
                        "expires_at",
                        "radius_m",
                        "safety_distance_m",
                        "waypoints",
                        "state",
                        "priority",
                        "volumes",
                    )
                }
            ],
        }
        # only the owner may delete it: to anyone else it does not exist
        ovn = {"ovn": mine["ovn"]}  # even with it: another tenant's intent is unknown
        refused = client.delete(f"{url}/{secret}", params=ovn, headers=SECOND)
        assert refused.status_code == 404 and refused.json()["code"] == "unknown_intent"
        assert [i["intent_id"] for i in client.get(url, headers=FIRST).json()["intents"]] == [
            secret
        ]
        # a conflict with it, and a plan around it, do not name it
        clash = client.post(url, json=_intent(EAST, departure), headers=SECOND)
        assert clash.status_code == 409 and clash.json()["code"] == "intent_conflict"
        assert "intent_id" not in clash.json() and secret not in clash.text
        plan = {
            "map_id": map_id,
            "start": [5, 20],
            "goal": [95, 20],
            "departure_at": departure,
            "deconflict": True,
        }
        around = client.post("/v1/plan", json=plan, headers=SECOND)
        assert around.status_code == 200, around.text
        assert secret not in around.text
        assert [s["obstacle_id"] for s in around.json()["metrics"]["separations"]] == ["reserved-1"]
        own = client.post("/v1/plan", json=plan, headers=FIRST).json()
        assert [s["obstacle_id"] for s in own["metrics"]["separations"]] == [secret]
        assert client.delete(f"{url}/{secret}", params=ovn, headers=FIRST).status_code == 204
        metrics = _metrics(client)
        assert _intents_counted(metrics) == {
            ("key-1", "accepted"): 1.0,
            ("key-2", "conflict"): 1.0,
            ("key-1", "released"): 1.0,
        }
        assert "key1" not in metrics and "key2" not in metrics


def test_named_keys_are_what_logs_and_metrics_show(make_client, tmp_path, caplog):
    keys = "alice:alice-s3cret,bob:bob-s3cret"
    caplog.set_level(logging.INFO, logger="skyroute.service")
    with make_client(api_keys=keys, state_dir=tmp_path) as client:
        alice, bob = {"X-API-Key": "alice-s3cret"}, {"Authorization": "Bearer bob-s3cret"}
        map_id = client.post("/v1/maps", json=_map(), headers=alice).json()["map_id"]
        url = f"/v1/airspace/{map_id}/intents"
        mine = client.post(url, json=_intent(EAST, time.time() + 60), headers=bob)
        assert mine.status_code == 201, mine.text
        ovn = {"ovn": mine.json()["ovn"]}
        gone = client.delete(f"{url}/{mine.json()['intent_id']}", params=ovn, headers=alice)
        assert gone.status_code == 404
        metrics = _metrics(client)
    assert _intents_counted(metrics) == {("bob", "accepted"): 1.0}
    assert "s3cret" not in metrics
    logged = [r.getMessage() for r in caplog.records]
    assert any("bob" in line and mine.json()["intent_id"] in line for line in logged), logged
    assert not any("s3cret" in line for line in logged)


def test_without_keys_everything_is_one_anonymous_tenant(make_client, store_settings):
    with make_client(intent_margin_s=5.0, **store_settings) as client:
        map_id = client.post("/v1/maps", json=_map()).json()["map_id"]
        url = f"/v1/airspace/{map_id}/intents"
        mine = client.post(url, json=_intent(EAST, time.time() + 60)).json()
        assert client.get(url).json() == {"map_id": map_id, "intents": [mine], "others": []}
        released = client.delete(f"{url}/{mine['intent_id']}", params={"ovn": mine["ovn"]})
        assert released.status_code == 204
        assert _intents_counted(_metrics(client)) == {
            ("anonymous", "accepted"): 1.0,
            ("anonymous", "released"): 1.0,
        }


@pytest.mark.parametrize("ahead_s", [1e300, 3_601.0])
def test_departures_are_bounded(make_client, store_settings, ahead_s):
    with make_client(intent_max_ahead_s=3_600.0, **store_settings) as client:
        map_id = client.post("/v1/maps", json=_map()).json()["map_id"]
        url = f"/v1/airspace/{map_id}/intents"
        far = client.post(url, json=_intent(EAST, time.time() + ahead_s))
        assert far.status_code == 422, far.text
        assert far.json()["code"] == "departure_too_far"
        assert far.json()["field"] == "departure_at"
        assert client.get(url).json()["intents"] == []
        soon = client.post(url, json=_intent(EAST, time.time() + 3_000.0))
        assert soon.status_code == 201, soon.text


def test_the_default_bound_refuses_the_issues_departure(make_client, tmp_path):
    with make_client(state_dir=tmp_path) as client:
        far = client.post("/v1/airspace/demo/intents", json=_intent(EAST, 1e300))
        assert far.status_code == 422 and far.json()["code"] == "departure_too_far"


def _stored_far_intent(intent_id, departure_at):
    """What an older version stored for ``departure_at: 1e300``: readable, and never expiring."""
    document = {
        "intent_id": intent_id,
        "departure_at": departure_at,
        "expires_at": departure_at + 52.5,
        "radius_m": 0.5,
        "safety_distance_m": 0.6,
        "times_s": [0.0, 22.5],
        "points_m": [[5.0, 20.0], [95.0, 20.0]],
    }
    return IntentRecord(intent_id, departure_at + 52.5, json.dumps(document).encode())


def test_plans_and_fleets_read_the_same_intents(make_client, store_settings):
    """Intents departing after the planner's horizon (a day ahead, 1e300) are in no one's way."""
    with make_client(intent_max_ahead_s=2 * 86_400.0, **store_settings) as client:
        map_id = client.post("/v1/maps", json=_map()).json()["map_id"]
        url = f"/v1/airspace/{map_id}/intents"
        now = time.time()
        tomorrow = client.post(url, json=_intent(EAST, now + 86_400.0))
        assert tomorrow.status_code == 201, tomorrow.text
        store = client.app.state.runtime.store
        old = _stored_far_intent("old", 1e300)
        assert store.accept_intent(map_id, old, lambda active: None, now) is None
        soon = client.post(url, json=_intent(NORTH, now + 60.0)).json()
        plan = {"map_id": map_id, "start": [5, 20], "goal": [95, 20], "deconflict": True}
        planned = client.post("/v1/plan", json={**plan, "departure_at": now + 30.0})
        assert planned.status_code == 200, planned.text
        separations = planned.json()["metrics"]["separations"]
        assert [s["obstacle_id"] for s in separations] == [soon["intent_id"]]
        mission = {"id": "m", "start": [5, 20], "goal": [95, 20], "departure_s": 30.0}
        fleet = client.post(
            "/v1/fleet/plan", json={"map_id": map_id, "missions": [mission], "departure_at": now}
        )
        assert fleet.status_code == 200, fleet.text
        assert fleet.json()["intents_avoided"] == 1 and fleet.json()["planned"] == 1


def test_a_listing_is_written_as_its_model_would_write_it(make_client, tmp_path):
    # the list and query answers are written from their JSON, not from the model: the JSON
    # must be what IntentList makes of itself, on a map with and without a georeference
    local = _map()
    geo = {**_map(), "origin": {"lon": 9.9937, "lat": 53.5511}}
    with make_client(api_keys="key1,key2", state_dir=tmp_path) as client:
        for body in (local, geo):
            map_id = client.post("/v1/maps", json=body, headers=FIRST).json()["map_id"]
            url = f"/v1/airspace/{map_id}/intents"
            departure = time.time() + 120
            assert client.post(url, json=_intent(NORTH, departure), headers=FIRST).is_success
            assert client.post(url, json=_intent(EAST, departure + 600), headers=SECOND).is_success
            for headers in (FIRST, SECOND):
                listing = client.get(url, headers=headers).json()
                assert len(listing["intents"]) == len(listing["others"]) == 1
                model = IntentList.model_validate(listing)
                assert model.model_dump(mode="json", by_alias=True) == listing
            if body is geo:
                circle = {
                    "outline_circle": {
                        "center": {"lng": 9.9937, "lat": 53.5511},
                        "radius": {"value": 500, "units": "M"},
                    }
                }
                found = client.post(
                    f"{url}/query", json={"area_of_interest": {"volume": circle}}, headers=FIRST
                )
                assert found.status_code == 200, found.text
                assert len(found.json()["intents"]) == len(found.json()["others"]) == 1
                assert (
                    IntentList.model_validate(found.json()).model_dump(mode="json", by_alias=True)
                    == found.json()
                )
