"""Issue 20: intents in ASTM F3548's shapes over HTTP: extents, OVNs, versions, states, priority.

Every answer that carries an ``operational_intent`` (or volumes) is parsed with the InterUSS
``uas-standards`` types, the independent judge of the wire format.
"""

from __future__ import annotations

import json
import time
import uuid
from urllib.parse import urlsplit

import numpy as np
import pytest
from implicitdict import ImplicitDict
from uas_standards.astm.f3548.v21.api import OperationalIntent, Volume4D

from planner import LocalFrame
from service.app.settings import Settings
from service.flows.intent_documents import V1_OVN
from service.flows.utm_wire import time_json
from service.store import IntentRecord

ORIGIN = {"lon": 9.9937, "lat": 53.5511}
FRAME = LocalFrame(ORIGIN["lon"], ORIGIN["lat"])
GROUND_W84_M = 40.0
FIRST, SECOND = {"X-API-Key": "key1"}, {"X-API-Key": "key2"}


def _map(**extra):
    """A 200 m square on Hamburg's ground (40 m W84), an obstacle id of its own (a fresh id)."""
    tower = [[90, 90], [110, 90], [110, 110], [90, 110]]
    return {
        "bounds": [0, 0, 200, 200],
        "origin": ORIGIN,
        "ground_altitude_w84_m": GROUND_W84_M,
        "obstacles": [{"id": uuid.uuid4().hex, "polygon": tower}],
        **extra,
    }


@pytest.fixture
def airspace(make_client, tmp_path, manual_clock):
    """A client (two API keys, the manual clock) and the intents URL of a fresh map."""
    with make_client(api_keys="key1,key2", state_dir=tmp_path, clock=manual_clock.clock()) as c:
        map_id = c.post("/v1/maps", json=_map(), headers=FIRST).json()["map_id"]
        yield c, f"/v1/airspace/{map_id}/intents", manual_clock.unix


def _box(now, x0, y0, x1, y1, start_s=60.0, end_s=120.0, lower=50.0, upper=80.0):
    """A Volume4D over the local box, W84 altitudes, ``start_s``..``end_s`` after ``now``."""
    xs, ys = np.array([x0, x1, x1, x0], float), np.array([y0, y0, y1, y1], float)
    lon, lat = FRAME.to_lonlat(xs, ys)
    vertices = [{"lng": float(a), "lat": float(b)} for a, b in zip(lon, lat, strict=True)]
    return {
        "volume": {
            "outline_polygon": {"vertices": vertices},
            "altitude_lower": {"value": lower, "reference": "W84", "units": "M"},
            "altitude_upper": {"value": upper, "reference": "W84", "units": "M"},
        },
        "time_start": time_json(now + start_s),
        "time_end": time_json(now + end_s),
    }


def _whole(answer):
    """The answer's operational intent, parsed by uas-standards (raises if it does not parse)."""
    return ImplicitDict.parse(answer["operational_intent"], OperationalIntent)


def test_create_read_change_and_delete_with_the_ovn(airspace):
    client, url, now = airspace
    sent = [_box(now, 10, 10, 60, 60)]
    created = client.post(url, json={"extents": sent}, headers=FIRST)
    assert created.status_code == 201, created.text
    first = created.json()
    intent = _whole(first)
    assert (
        intent.reference.id == first["intent_id"] == str(uuid.UUID(first["intent_id"], version=4))
    )
    assert (intent.reference.version, intent.reference.state, intent.reference.ovn) == (
        1,
        "Accepted",
        first["ovn"],
    )
    (volume,) = intent.details.volumes
    assert (volume.volume.altitude_lower.value, volume.volume.altitude_upper.value) == (50, 80)
    assert volume.time_start.value.datetime.timestamp() == pytest.approx(now + 60, abs=1e-6)
    assert first["waypoints"] is None and first["departure_at"] == pytest.approx(now + 60, abs=1e-6)
    assert first["reserved_area_time_m2s"] == pytest.approx(50 * 50 * 60, rel=0.01)
    one = f"{url}/{first['intent_id']}"
    read = client.get(one, headers=FIRST)
    assert read.status_code == 200 and read.json() == first
    # Activated: a new version and OVN
    activated = client.put(one, json={"ovn": first["ovn"], "state": "Activated"}, headers=FIRST)
    assert activated.status_code == 200, activated.text
    second = activated.json()
    assert (second["version"], second["state"]) == (2, "Activated")
    assert second["ovn"] != first["ovn"] and _whole(second).reference.version == 2
    assert client.get(one, headers=FIRST).json() == second
    # the first OVN is stale now: 409 with the current version, nothing changed
    stale = client.put(one, json={"ovn": first["ovn"], "extents": sent}, headers=FIRST)
    assert stale.status_code == 409 and stale.json()["code"] == "stale_ovn"
    assert stale.json()["current_version"] == 2
    assert client.get(one, headers=FIRST).json() == second
    # deleting needs the current OVN too
    assert client.delete(one, headers=FIRST).status_code == 422
    gone = client.delete(one, params={"ovn": first["ovn"]}, headers=FIRST)
    assert gone.status_code == 409 and gone.json()["current_version"] == 2
    other = client.delete(one, params={"ovn": second["ovn"]}, headers=SECOND)
    assert other.status_code == 404 and other.json()["code"] == "unknown_intent"
    assert client.delete(one, params={"ovn": second["ovn"]}, headers=FIRST).status_code == 204
    assert client.get(one, headers=FIRST).status_code == 404


def test_states_change_as_f3548_allows(airspace):
    client, url, now = airspace
    first = client.post(url, json={"extents": [_box(now, 10, 10, 60, 60)]}, headers=FIRST).json()
    one = f"{url}/{first['intent_id']}"
    wrong = client.put(one, json={"ovn": first["ovn"], "state": "Nonconforming"}, headers=FIRST)
    assert wrong.status_code == 409 and wrong.json()["code"] == "invalid_state_transition"
    active = client.put(one, json={"ovn": first["ovn"], "state": "Activated"}, headers=FIRST).json()
    astray = [_box(now, 50, 50, 90, 80)]
    off = client.put(
        one, json={"ovn": active["ovn"], "state": "Nonconforming", "extents": astray}, headers=FIRST
    ).json()
    details = _whole(off).details
    assert off["state"] == "Nonconforming" and len(details.volumes) == 1
    assert len(details.off_nominal_volumes) == 1  # where it may be now
    lost = client.put(one, json={"ovn": off["ovn"], "state": "Contingent"}, headers=FIRST).json()
    details = _whole(lost).details
    assert details.volumes == [] and len(details.off_nominal_volumes) == 2  # F3548: none nominal
    back = client.put(one, json={"ovn": lost["ovn"], "state": "Activated"}, headers=FIRST)
    assert back.status_code == 409 and back.json()["code"] == "invalid_state_transition"
    created = client.post(url, json={"extents": astray, "state": "Contingent"}, headers=FIRST)
    assert created.status_code == 422  # F3548 creates Accepted or Activated only


def test_a_higher_priority_intent_is_accepted_over_a_lower_one_which_learns_of_it(airspace):
    client, url, now = airspace
    low = client.post(url, json={"extents": [_box(now, 10, 10, 60, 60)]}, headers=FIRST).json()
    same = client.post(url, json={"extents": [_box(now, 40, 40, 80, 80)]}, headers=SECOND)
    assert same.status_code == 409 and same.json()["code"] == "intent_conflict"
    assert "intent_id" not in same.json() and same.json()["field"] == "extents"
    assert same.json()["conflict_at"] == pytest.approx(now + 60, abs=1e-6)
    high_body = {"extents": [_box(now, 40, 40, 80, 80)], "priority": 5}
    high = client.post(url, json=high_body, headers=SECOND)
    assert high.status_code == 201, high.text
    assert high.json()["conflicts"] == []
    # the lower one's owner learns of it, without its id (another tenant's)
    (conflict,) = client.get(f"{url}/{low['intent_id']}", headers=FIRST).json()["conflicts"]
    assert conflict == {
        "intent_id": None,
        "priority": 5,
        "starts_at": pytest.approx(now + 60, abs=1e-6),
        "ends_at": pytest.approx(now + 120, abs=1e-6),
    }
    assert client.get(f"{url}/{high.json()['intent_id']}", headers=SECOND).json()["conflicts"] == []
    # an intent of equal priority meeting the higher one is refused; apart in time it is not
    equal = client.post(url, json={**high_body, "priority": 5}, headers=FIRST)
    assert equal.status_code == 409
    later = [_box(now, 40, 40, 80, 80, start_s=130.0, end_s=200.0)]
    assert client.post(url, json={"extents": later}, headers=FIRST).status_code == 201
    above = [_box(now, 40, 40, 80, 80, lower=81.0, upper=90.0)]  # above it: the bands apart
    assert client.post(url, json={"extents": above}, headers=FIRST).status_code == 201


def test_nonconforming_changes_are_not_checked_and_list_their_conflicts(airspace):
    client, url, now = airspace
    other = client.post(url, json={"extents": [_box(now, 100, 100, 150, 150)]}, headers=SECOND)
    mine = client.post(url, json={"extents": [_box(now, 10, 10, 60, 60)]}, headers=FIRST).json()
    one = f"{url}/{mine['intent_id']}"
    onto = {"ovn": mine["ovn"], "extents": [_box(now, 90, 90, 120, 120)]}
    assert client.put(one, json=onto, headers=FIRST).status_code == 409  # an Accepted change
    active = client.put(one, json={"ovn": mine["ovn"], "state": "Activated"}, headers=FIRST)
    off = {**onto, "ovn": active.json()["ovn"], "state": "Nonconforming"}
    changed = client.put(one, json=off, headers=FIRST)
    assert changed.status_code == 200, changed.text
    assert [c["priority"] for c in client.get(one, headers=FIRST).json()["conflicts"]] == [0]
    theirs = client.get(f"{url}/{other.json()['intent_id']}", headers=SECOND).json()
    assert [c["intent_id"] for c in theirs["conflicts"]] == [None]  # equal priority: both know


def test_a_query_finds_the_intents_that_meet_a_volume(airspace):
    client, url, now = airspace
    mine = client.post(url, json={"extents": [_box(now, 10, 10, 40, 40)]}, headers=FIRST).json()
    client.post(url, json={"extents": [_box(now, 150, 150, 190, 190)]}, headers=FIRST)
    theirs = client.post(url, json={"extents": [_box(now, 20, 60, 40, 90)]}, headers=SECOND)
    area = _box(now, 0, 0, 50, 100)
    del area["time_start"], area["volume"]["altitude_upper"]  # unbounded there
    found = client.post(f"{url}/query", json={"area_of_interest": area}, headers=FIRST)
    assert found.status_code == 200, found.text
    answer = found.json()
    assert [i["intent_id"] for i in answer["intents"]] == [mine["intent_id"]]
    _whole(answer["intents"][0])
    (seen,) = answer["others"]
    assert theirs.json()["intent_id"] not in found.text and theirs.json()["ovn"] not in found.text
    assert [ImplicitDict.parse(v, Volume4D) for v in seen["volumes"]]
    earlier = _box(now, 0, 0, 50, 100, start_s=0.0, end_s=30.0)  # before any of them
    none = client.post(f"{url}/query", json={"area_of_interest": earlier}, headers=FIRST).json()
    assert none["intents"] == [] and none["others"] == []


def test_waypoints_with_heights_become_volumes_in_w84(airspace):
    client, url, now = airspace
    path = [{"x": 10, "y": 20, "z": 60, "t": 0}, {"x": 150, "y": 20, "z": 60, "t": 35}]
    answer = client.post(url, json={"waypoints": path, "departure_at": now + 10}, headers=FIRST)
    assert answer.status_code == 201, answer.text
    intent = _whole(answer.json())
    lowers = {v.volume.altitude_lower.value for v in intent.details.volumes}
    uppers = {v.volume.altitude_upper.value for v in intent.details.volumes}
    assert lowers == {60 - 5 + GROUND_W84_M} and uppers == {60 + 5 + GROUND_W84_M}
    assert [w["z"] for w in answer.json()["waypoints"]] == [60, 60]
    assert [_whole(i) for i in client.get(url, headers=FIRST).json()["intents"]]
    # the same path 30 m higher is clear of it; at the cruise height (30 m) too
    higher = [{**point, "z": 90} for point in path]
    clear = client.post(url, json={"waypoints": higher, "departure_at": now + 10}, headers=FIRST)
    assert clear.status_code == 201, clear.text
    low = client.post(url, json={"waypoints": [{**p, "z": None} for p in path]}, headers=FIRST)
    assert low.status_code == 201, low.text
    moved = {"ovn": low.json()["ovn"], "waypoints": path, "departure_at": now + 10}
    clash = client.put(f"{url}/{low.json()['intent_id']}", json=moved, headers=FIRST)
    assert clash.status_code == 409 and clash.json()["field"] == "waypoints"
    assert clash.json()["intent_id"] == answer.json()["intent_id"]  # the caller's own: named


def test_extents_need_a_georeferenced_map(make_client, square_map, tmp_path):
    with make_client(state_dir=tmp_path) as client:
        map_id = client.post("/v1/maps", json=square_map()).json()["map_id"]
        refused = client.post(
            f"/v1/airspace/{map_id}/intents", json={"extents": [_box(1.8e9, 1, 1, 5, 5)]}
        )
        assert refused.status_code == 422 and refused.json()["code"] == "format_needs_georeference"
        assert refused.json()["field"] == "extents"


def test_an_older_document_is_read_as_version_1_accepted_and_can_be_released(airspace):
    client, url, now = airspace
    map_id = url.split("/")[3]
    document = {
        "intent_id": "old",
        "owner": "key-1",
        "departure_at": now + 10,
        "expires_at": now + 100,
        "radius_m": 0.5,
        "safety_distance_m": 0.6,
        "times_s": [0.0, 60.0],
        "points_m": [[10.0, 150.0], [190.0, 150.0]],
    }
    record = IntentRecord("old", now + 100, json.dumps(document).encode(), owner="key-1")
    assert client.app.state.runtime.store.accept_intent(map_id, record, lambda _: None, now) is None
    (old,) = client.get(url, headers=FIRST).json()["intents"]
    assert (old["version"], old["state"], old["priority"], old["ovn"]) == (1, "Accepted", 0, V1_OVN)
    assert {w["z"] for w in old["waypoints"]} == {30.0}
    _whole(old)
    crossing = [_box(now, 90, 140, 110, 160, start_s=20.0, end_s=40.0, lower=60.0, upper=80.0)]
    assert client.post(url, json={"extents": crossing}, headers=SECOND).status_code == 409
    released = client.delete(f"{url}/old", params={"ovn": V1_OVN}, headers=FIRST)
    assert released.status_code == 204


def test_uss_base_url_is_the_absolute_url_of_the_maps_airspace(make_client, tmp_path):
    """F3548's uss_base_url is a URL another USS can call: the request's base, or the setting's."""
    extents = [_box(time.time(), 10, 10, 60, 60)]
    for public_url, base in (
        (None, "http://testserver"),  # TestClient's own address
        ("https://utm.example.org/skyroute/", "https://utm.example.org/skyroute"),
    ):
        with make_client(
            api_keys="key1", state_dir=tmp_path / str(bool(public_url)), public_url=public_url
        ) as c:
            map_id = c.post("/v1/maps", json=_map(), headers=FIRST).json()["map_id"]
            created = c.post(
                f"/v1/airspace/{map_id}/intents", json={"extents": extents}, headers=FIRST
            )
            assert created.status_code == 201, created.text
            url = _whole(created.json()).reference.uss_base_url
            assert url == f"{base}/v1/airspace/{map_id}"
            parts = urlsplit(url)
            assert parts.scheme in ("http", "https") and parts.netloc


def test_a_public_url_that_is_no_absolute_url_is_refused():
    with pytest.raises(ValueError, match="should match pattern"):
        Settings(public_url="/v1")


def test_an_ovn_is_hex_so_no_command_line_reads_it_as_an_option():
    # URL-safe base64 began with "-" once in 64 ovns, and `--ovn -x...` failed in
    # the CLI (a fresh-clone CI run caught it); hex digits never begin an option
    from service.flows.intent_making import new_ovn

    ovns = [new_ovn() for _ in range(500)]
    assert all(len(ovn) == 48 and set(ovn) <= set("0123456789abcdef") for ovn in ovns)
    assert len(set(ovns)) == 500
