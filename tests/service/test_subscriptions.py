"""Airspace subscriptions in the app: which logged changes a subscriber gets, a gap, the end.

The app runs on a manual clock, so a subscription's polls pass no real time: a stream that
resumes after change 0 reads every change made before it, then ends with ``expired`` once the
clock (moved by its polls) passes the area's ``time_end``. Which events must come is plain
geometry: intents far inside or far outside the area, in space or in time.
"""

from __future__ import annotations

import math
from datetime import UTC, datetime

import pytest
from httpx_sse import connect_sse

from service.store import IntentChange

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


def _path(ends, departure_at: float) -> dict:
    (x0, y0), (x1, y1) = ends
    waypoints = [{"x": x0, "y": y0, "t": 0}, {"x": x1, "y": y1, "t": 60}]
    return {"waypoints": waypoints, "departure_at": departure_at}


@pytest.fixture
def app_on_a_manual_clock(make_client, manual_clock, tmp_path):
    body = {"bounds": [0, 0, 400, 400], "obstacles": [], "origin": {"lon": LON0, "lat": LAT0}}
    settings = {"state_dir": tmp_path, "subscription_poll_s": 1.0}
    with make_client(clock=manual_clock.clock(), **settings) as client:
        answer = client.post("/v1/maps", json=body)
        assert answer.status_code in (200, 201), answer.text
        yield client, answer.json()["map_id"]


def _create(client, map_id: str, ends, departure_at: float) -> str:
    answer = client.post(f"/v1/airspace/{map_id}/intents", json=_path(ends, departure_at))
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
