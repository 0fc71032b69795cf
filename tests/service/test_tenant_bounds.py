"""Issue 22, defect 6: maps and intents bounded per tenant, idle maps expired (both stores).

A tenant (API key) has at most ``max_maps_per_tenant`` maps registered, inline maps
included, and ``max_intents_per_tenant`` intents active; past either it is answered 507 with
a code of its own, and another tenant is not affected. A map nobody used for
``map_idle_expiry_s`` is removed when the next map is registered, unless an intent on it is
active; the clock is the test's.
"""

from __future__ import annotations

import uuid

import pytest

KEYS = "ops:k1,partner:k2"
OPS, PARTNER = {"X-API-Key": "k1"}, {"X-API-Key": "k2"}


@pytest.fixture(params=["sqlite", "redis"])
def store_settings(request, tmp_path):
    if request.param == "sqlite":
        return {"state_dir": tmp_path}
    return {"state_dir": tmp_path, "redis_url": request.getfixturevalue("redis_url")}


def _map():
    """A 60 m square with an obstacle of its own name (a fresh map id)."""
    box = [[20, 20], [30, 20], [30, 30], [20, 30]]
    return {"bounds": [0, 0, 60, 60], "obstacles": [{"id": uuid.uuid4().hex, "polygon": box}]}


def _intent(y, departure_at=None):
    body = {"waypoints": [{"x": 5, "y": y, "t": 0}, {"x": 55, "y": y, "t": 12.5}]}
    return body if departure_at is None else {**body, "departure_at": departure_at}


def test_a_tenant_registers_at_most_its_bound_of_maps_inline_ones_too(make_client, store_settings):
    with make_client(api_keys=KEYS, max_maps_per_tenant=2, **store_settings) as client:
        first, second = _map(), _map()
        assert client.post("/v1/maps", json=first, headers=OPS).status_code == 201
        plan = {"map": second, "start": [5, 5], "goal": [55, 55]}
        assert client.post("/v1/plan", json=plan, headers=OPS).status_code == 200
        refused = client.post("/v1/maps", json=_map(), headers=OPS)
        assert refused.status_code == 507, refused.text
        problem = refused.json()
        assert (problem["code"], problem["field"]) == ("too_many_maps", "map")
        inline = client.post("/v1/plan", json={**plan, "map": _map()}, headers=OPS)
        assert inline.json()["code"] == "too_many_maps"
        assert client.post("/v1/maps", json=first, headers=OPS).status_code == 200  # its own
        assert client.post("/v1/maps", json=_map(), headers=PARTNER).status_code == 201


def test_a_tenant_has_at_most_its_bound_of_active_intents(make_client, store_settings):
    with make_client(api_keys=KEYS, max_intents_per_tenant=2, **store_settings) as client:
        map_id = client.post("/v1/maps", json=_map(), headers=OPS).json()["map_id"]
        path = f"/v1/airspace/{map_id}/intents"
        taken = [client.post(path, json=_intent(y), headers=OPS) for y in (5, 55)]
        assert [answer.status_code for answer in taken] == [201, 201]
        refused = client.post(path, json=_intent(45), headers=OPS)
        assert refused.status_code == 507, refused.text
        assert refused.json()["code"] == "too_many_intents"
        assert client.post(path, json=_intent(45), headers=PARTNER).status_code == 201
        released, ovn = taken[0].json()["intent_id"], taken[0].json()["ovn"]
        gone = client.delete(f"{path}/{released}", params={"ovn": ovn}, headers=OPS)
        assert gone.status_code == 204
        assert client.post(path, json=_intent(15), headers=OPS).status_code == 201


def test_an_idle_map_expires_but_one_with_an_active_intent_stays(
    make_client, store_settings, manual_clock
):
    settings = {"map_idle_expiry_s": 1_000.0, "clock": manual_clock.clock(), **store_settings}
    with make_client(**settings) as client, make_client(**settings) as other:
        runtime = client.app.state.runtime
        idle = client.post("/v1/maps", json=_map()).json()["map_id"]
        assert other.get(f"/v1/maps/{idle}").status_code == 200  # in the other's cache now
        flown = client.post("/v1/maps", json=_map()).json()["map_id"]
        used = client.post("/v1/maps", json=_map()).json()["map_id"]
        intent = _intent(5, departure_at=manual_clock.unix + 2_000.0)  # active past the expiry
        assert client.post(f"/v1/airspace/{flown}/intents", json=intent).status_code == 201
        manual_clock.advance(600.0)
        assert client.get(f"/v1/maps/{used}").status_code == 200  # used since
        manual_clock.advance(600.0)  # idle is 1,200 s idle, used 600 s
        assert client.post("/v1/maps", json=_map()).status_code == 201  # the expiry runs
        assert client.get(f"/v1/maps/{idle}").json()["code"] == "unknown_map"
        assert runtime.cache.get(idle) is None and runtime.store.get_map(idle) is None
        assert other.get(f"/v1/maps/{idle}").json()["code"] == "unknown_map"  # its copy too
        assert other.app.state.runtime.cache.get(idle) is None
        assert client.get(f"/v1/maps/{flown}").status_code == 200
        assert client.get(f"/v1/maps/{used}").status_code == 200
        assert client.get("/v1/maps/demo").status_code == 200  # never in the store


def test_a_tenant_at_its_bound_gets_the_place_of_its_map_that_went_idle(
    make_client, tmp_path, manual_clock
):
    settings = {"api_keys": KEYS, "max_maps_per_tenant": 1, "map_idle_expiry_s": 1_000.0}
    with make_client(state_dir=tmp_path, clock=manual_clock.clock(), **settings) as client:
        first = client.post("/v1/maps", json=_map(), headers=OPS).json()["map_id"]
        manual_clock.advance(990.0)
        assert client.post("/v1/maps", json=_map(), headers=PARTNER).status_code == 201
        manual_clock.advance(11.0)  # the first is idle now; the last look for idle maps: 11 s ago
        assert client.post("/v1/maps", json=_map(), headers=OPS).status_code == 201
        assert client.get(f"/v1/maps/{first}", headers=OPS).json()["code"] == "unknown_map"
