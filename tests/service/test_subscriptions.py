"""Airspace subscriptions in the app: which logged changes a subscriber gets, a gap, the end.

The app runs on a manual clock, so a subscription's polls pass no real time: a stream that
resumes after change 0 reads every change made before it, then ends with ``expired`` once the
clock (moved by its polls) passes the area's ``time_end``. Which events must come is plain
geometry: intents far inside or far outside the area, in space or in time.
"""

from __future__ import annotations

import dataclasses
import math
import uuid
from datetime import UTC, datetime

import pytest
from httpx_sse import connect_sse

from service.store import IntentChange
from tests.intent_calls import TenantIntents, two_point_path

LON0, LAT0 = 9.9937, 53.5511
NOW = 1_800_000_000.0  # the manual clock's start
AREA_M = ((0, 0), (200, 0), (200, 200), (0, 200))
AREA_END_S = NOW + 100  # the area's time_end


def _lonlat(x_m: float, y_m: float) -> dict[str, float]:
    """A point x east, y north of the origin, flat-earth (good to 0.3 % here)."""
    lat = LAT0 + y_m / 111_320.0
    lon = LON0 + x_m / (111_320.0 * math.cos(math.radians(LAT0)))
    return {"lng": lon, "lat": lat}


def _rfc3339(unix_s: float) -> dict[str, str]:
    moment = datetime.fromtimestamp(unix_s, UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    return {"value": moment, "format": "RFC3339"}


AREA = {
    "extents": {
        "volume": {"outline_polygon": {"vertices": [_lonlat(x, y) for x, y in AREA_M]}},
        "time_end": _rfc3339(AREA_END_S),
    }
}


@pytest.fixture
def app_on_a_manual_clock(make_client, manual_clock, tmp_path):
    body = {"bounds": [0, 0, 400, 400], "obstacles": [], "origin": {"lon": LON0, "lat": LAT0}}
    settings = {"state_dir": tmp_path, "subscription_poll_s": 1.0}
    with make_client(clock=manual_clock.clock(), **settings) as client:
        answer = client.post("/v1/maps", json=body)
        assert answer.status_code in (200, 201), answer.text
        yield client, answer.json()["map_id"]


def _create(client, map_id: str, ends, departure_at: float) -> str:
    answer = client.post(f"/v1/airspace/{map_id}/intents", json=two_point_path(ends, departure_at))
    assert answer.status_code == 201, answer.text
    return str(answer.json()["intent_id"])


def _events(client, map_id: str, last_event_id: str) -> list:
    path = f"/v1/airspace/{map_id}/subscriptions/stream"
    headers = {"Last-Event-ID": last_event_id}
    with connect_sse(client, "POST", path, json=AREA, headers=headers) as source:
        return list(source.iter_sse())


def test_only_changes_that_meet_the_area_in_space_and_time_come_then_it_expires(
    app_on_a_manual_clock,
):
    client, map_id = app_on_a_manual_clock
    inside = _create(client, map_id, ((40, 40), (160, 150)), NOW + 60)
    _create(client, map_id, ((260, 260), (380, 370)), NOW + 60)  # elsewhere
    _create(client, map_id, ((40, 150), (160, 40)), NOW + 1_000)  # there, after the area ends
    events = _events(client, map_id, "0")
    names = [event.event for event in events]
    assert names == ["subscribed", "created", "expired"]
    assert events[1].json()["intent"]["intent_id"] == inside
    assert (events[1].id, events[1].json()["seq"]) == ("1", 1)
    assert events[2].json() == {"time_end": AREA_END_S}
    assert events[2].id == "3"  # every change was read: resume after the third


class _ForgetfulStore:
    """The app's store, but its log keeps only the changes after ``forgotten`` (as retention)."""

    def __init__(self, store, forgotten: int) -> None:
        self._store, self._forgotten = store, forgotten

    def intent_changes(self, map_id: str, after_seq: int, limit: int) -> list[IntentChange]:
        return self._store.intent_changes(map_id, max(after_seq, self._forgotten), limit)

    def __getattr__(self, name: str):
        return getattr(self._store, name)


def test_a_resumed_stream_whose_next_change_the_log_dropped_opens_with_a_gap(
    app_on_a_manual_clock,
):
    client, map_id = app_on_a_manual_clock
    for k in range(3):
        _create(client, map_id, ((40, 40 + 30 * k), (160, 40 + 30 * k)), NOW + 10)  # 30 m apart
    runtime = client.app.state.runtime
    runtime.store = _ForgetfulStore(runtime.store, forgotten=2)  # changes 1 and 2 are gone
    events = _events(client, map_id, "1")
    assert events[0].event == "gap"
    assert events[0].json() == {
        "map_id": map_id,
        "requested_after": 1,
        "oldest_kept": 3,
        "after_seq": 3,
    }
    assert events[0].id == "3"
    assert [event.event for event in events[1:]] == ["expired"]  # nothing after the latest


def test_a_resumed_stream_whose_next_change_is_kept_goes_on_from_it(app_on_a_manual_clock):
    client, map_id = app_on_a_manual_clock
    for k in range(3):
        _create(client, map_id, ((40, 40 + 30 * k), (160, 40 + 30 * k)), NOW + 10)  # 30 m apart
    events = _events(client, map_id, "1")
    assert [(event.event, event.id) for event in events] == [
        ("subscribed", "1"),
        ("created", "2"),
        ("created", "3"),
        ("expired", "3"),
    ]


def test_a_subscription_documents_every_event_in_openapi(app_on_a_manual_clock):
    client, _ = app_on_a_manual_clock
    operation = client.get("/openapi.json").json()["paths"][
        "/v1/airspace/{map_id}/subscriptions/stream"
    ]["post"]
    variants = operation["responses"]["200"]["content"]["text/event-stream"]["itemSchema"]
    names = [variant["properties"]["event"]["const"] for variant in variants["oneOf"]]
    assert names == ["subscribed", "gap", "created", "changed", "deleted", "expired", "error"]


def _inside(k: int):
    """The k-th path far inside the area (30 m apart: none meets another)."""
    return (40, 40 + 30 * k), (160, 40 + 30 * k)


def _outside(k: int):
    """The k-th path far outside it (40 m and more beyond its edge)."""
    return (240, 240 + 30 * k), (360, 240 + 30 * k)


@pytest.fixture(params=["sqlite", "redis"])
def app_on_each_store(request, make_client, manual_clock, tmp_path):
    """The app on a manual clock over a fresh map, on the embedded store and on redis-server."""
    settings = {"state_dir": tmp_path, "subscription_poll_s": 1.0}
    if request.param == "redis":
        settings["redis_url"] = request.getfixturevalue("redis_url")
    corner = [[390, 0], [398, 0], [398, 8], [390, 8]]  # far from every path; its id: a new map
    body = {
        "bounds": [0, 0, 400, 400],
        "obstacles": [{"id": uuid.uuid4().hex, "polygon": corner}],
        "origin": {"lon": LON0, "lat": LAT0},
    }
    with make_client(clock=manual_clock.clock(), **settings) as client:
        answer = client.post("/v1/maps", json=body)
        assert answer.status_code in (200, 201), answer.text
        yield client, answer.json()["map_id"]


def _seen(events) -> list[tuple]:
    """The change events as (name, id, the intent's id, inside)."""
    return [
        (e.event, e.id, e.json()["intent"]["intent_id"], e.json()["inside"])
        for e in events
        if e.event in ("created", "changed", "deleted")
    ]


def test_a_resumed_stream_learns_of_every_intent_that_left_the_area_while_it_was_away(
    app_on_each_store,
):
    client, map_id = app_on_each_store
    mine, t = TenantIntents(client, map_id), NOW + 10
    a, b = mine.create(_inside(0), t), mine.create(_outside(0), t)  # changes 1, 2
    c, d = mine.create(_inside(1), t), mine.create(_inside(2), t)  # 3, 4
    e = mine.create(_outside(1), t)  # 5: the subscriber saw up to here, then went away
    mine.change(a, _outside(2), t)  # 6: a leaves the area
    mine.change(c, _outside(3), t)  # 7: c leaves it,
    mine.delete(c)  # 8: then goes (it was announced as gone at 7)
    mine.change(b, _outside(4), t)  # 9: b moves, never inside
    mine.delete(d)  # 10: d goes from inside
    mine.change(e, _inside(3), t)  # 11: e comes in
    events = _events(client, map_id, "5")
    assert (events[0].event, events[0].id) == ("subscribed", "5")
    assert _seen(events) == [
        ("changed", "6", a, False),
        ("changed", "7", c, False),
        ("deleted", "10", d, False),
        ("changed", "11", e, True),
    ]
    assert (events[-1].event, events[-1].id) == ("expired", "11")


class _OlderLog:
    """The app's store, but its log's changes lack the version they replaced (as an older
    version of the service wrote them)."""

    def __init__(self, store) -> None:
        self._store = store

    def intent_changes(self, map_id: str, after_seq: int, limit: int) -> list[IntentChange]:
        changes = self._store.intent_changes(map_id, after_seq, limit)
        return [dataclasses.replace(change, previous=None) for change in changes]

    def __getattr__(self, name: str):
        return getattr(self._store, name)


def test_a_change_logged_without_the_version_it_replaced_goes_by_what_the_stream_saw(
    app_on_each_store,
):
    client, map_id = app_on_each_store
    mine, t = TenantIntents(client, map_id), NOW + 10
    a = mine.create(_inside(0), t)  # 1
    mine.change(a, _outside(0), t)  # 2: a leaves
    b = mine.create(_outside(1), t)  # 3
    mine.change(b, _outside(2), t)  # 4: outside to outside
    runtime = client.app.state.runtime
    runtime.store = _OlderLog(runtime.store)
    assert _seen(_events(client, map_id, "0")) == [
        ("created", "1", a, True),
        ("changed", "2", a, False),  # the stream saw it come in at 1
    ]
    assert (
        _seen(_events(client, map_id, "1")) == []
    )  # it did not: unknown, as before the log kept it


def test_an_intent_that_expires_while_the_stream_is_open_sends_nothing(app_on_each_store):
    """It is not a change: no log entry (its ``expires_at`` said when it would go)."""
    client, map_id = app_on_each_store
    made = TenantIntents(client, map_id).create(_inside(0), NOW + 1)  # active until NOW + 91
    events = _events(client, map_id, "0")  # polls move the clock on to the area's end
    assert _seen(events) == [("created", "1", made, True)]
    assert (events[-1].event, events[-1].id) == ("expired", "1")
    assert client.app.state.runtime.store.active_intents(map_id, NOW + 100) == []  # it expired
