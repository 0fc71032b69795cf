"""End to end: airspace subscriptions over uvicorn (httpx-sse): an area's intent changes, resumed.

Two tenants on one server; the subscriber watches the south-west quarter of an open,
georeferenced 400 m map. Intents are made far inside or far outside it (40 m and more from its
edge, far beyond any volume's buffer), so which events must come is plain geometry.
"""

from __future__ import annotations

import math
import re
import signal
import time
from collections.abc import Iterator

import httpx
import pytest
from httpx_sse import EventSource, connect_sse
from implicitdict import ImplicitDict
from uas_standards.astm.f3548.v21.api import OperationalIntent

from tests.intent_calls import TenantIntents

LON0, LAT0 = 9.9937, 53.5511
M_PER_DEG_LAT = 111_320.0  # the oracle: a degree of latitude is about this many metres
KEYS = {"ops": "k-ops", "partner": "k-partner"}
TIMEOUT = httpx.Timeout(60.0)
AREA_M = ((0, 0), (200, 0), (200, 200), (0, 200))
INSIDE = ((40, 40), (160, 150))  # a path's ends, far inside the area
OUTSIDE = ((260, 260), (380, 370))  # far outside
BESIDE = ((250, 30), (380, 160))  # outside too, elsewhere


def _lonlat(x_m: float, y_m: float) -> dict[str, float]:
    """A point x east, y north of the origin, flat-earth (good to 0.3 % here)."""
    lat = LAT0 + y_m / M_PER_DEG_LAT
    lon = LON0 + x_m / (M_PER_DEG_LAT * math.cos(math.radians(LAT0)))
    return {"lng": lon, "lat": lat}


AREA = {"extents": {"volume": {"outline_polygon": {"vertices": [_lonlat(*p) for p in AREA_M]}}}}


@pytest.fixture(scope="module")
def server(start_uvicorn, tmp_path_factory) -> Iterator[str]:
    keys = ",".join(f"{name}:{key}" for name, key in KEYS.items())
    state = tmp_path_factory.mktemp("state")
    with start_uvicorn(SKYROUTE_API_KEYS=keys, SKYROUTE_STATE_DIR=str(state)) as base:
        yield base


def _client(base: str, tenant: str, **headers: str) -> httpx.Client:
    return httpx.Client(
        base_url=base, timeout=TIMEOUT, headers={"X-API-Key": KEYS[tenant], **headers}
    )


@pytest.fixture(scope="module")
def map_id(server) -> str:
    body = {"bounds": [0, 0, 400, 400], "obstacles": [], "origin": {"lon": LON0, "lat": LAT0}}
    with _client(server, "ops") as ops:
        answer = ops.post("/v1/maps", json=body)
    assert answer.status_code in (200, 201), answer.text
    return str(answer.json()["map_id"])


def _subscribe(client: httpx.Client, map_id: str, **headers: str):
    path = f"/v1/airspace/{map_id}/subscriptions/stream"
    return connect_sse(client, "POST", path, json=AREA, headers=headers)


def _seen(event) -> tuple:
    """An event as (name, whose: the intent's id or 'other', inside)."""
    data = event.json()
    assert data["seq"] == int(event.id)
    if data["intent"] is not None:
        assert data["airspace"] is None
        return event.event, data["intent"]["intent_id"], data["inside"]
    assert set(data["airspace"]) >= {"volumes", "state", "departure_at"}
    assert not {"intent_id", "ovn", "version", "owner"} & set(data["airspace"])
    return event.event, "other", data["inside"]


def _take(source: EventSource, count: int) -> list:
    events = source.iter_sse()
    return [next(events) for _ in range(count)]


@pytest.fixture(scope="module")
def history(server, map_id):
    """A subscriber's events while both tenants make, change and delete intents (in order)."""
    with _client(server, "ops") as ops_client, _client(server, "partner") as partner_client:
        ops, partner = TenantIntents(ops_client, map_id), TenantIntents(partner_client, map_id)
        with _subscribe(ops_client, map_id) as source:
            events = source.iter_sse()
            first = next(events)  # the stream reads the log from here: nothing made is missed
            assert first.event == "subscribed"
            t = time.time() + 600
            a = ops.create(INSIDE, t)
            b = ops.create(OUTSIDE, t)
            ops.change(a, INSIDE, t + 30)
            ops.change(b, BESIDE, t)
            partner.create(INSIDE, t + 200)
            ops.delete(b)
            d = ops.create(INSIDE, t + 400)
            ops.change(d, OUTSIDE, t + 400)  # it leaves the area
            ops.delete(a)
            sentinel = partner.create(INSIDE, t + 800)
            expected = [
                ("created", a, True),
                ("changed", a, True),
                ("created", "other", True),
                ("created", d, True),
                ("changed", d, False),
                ("deleted", a, False),
                ("created", "other", True),
            ]
            seen = [next(events) for _ in expected]
    assert sentinel not in str([e.data for e in seen])  # another tenant's id is never shown
    return first, seen, expected


def test_a_subscriber_sees_exactly_the_changes_inside_its_area_in_order(history):
    first, seen, expected = history
    assert [_seen(event) for event in seen] == expected
    ids = [int(first.id)] + [int(event.id) for event in seen]
    assert ids == sorted(set(ids))  # the log's numbers, increasing
    assert first.json()["after_seq"] == int(first.id)


def test_the_owner_gets_its_intent_whole_and_it_parses_as_f3548(history):
    _, seen, _ = history
    created = seen[0].json()["intent"]
    changed = seen[1].json()["intent"]
    assert (created["version"], changed["version"]) == (1, 2)
    assert created["ovn"] != changed["ovn"]
    for intent in (created, changed):
        parsed = ImplicitDict.parse(intent["operational_intent"], OperationalIntent)
        assert parsed.reference.id == intent["intent_id"]
        assert parsed.reference.ovn == intent["ovn"]


def test_a_stream_resumed_with_last_event_id_gets_only_the_later_changes(server, map_id, history):
    _, seen, expected = history
    resume = seen[2].id
    with (
        _client(server, "ops") as client,
        _subscribe(client, map_id, **{"Last-Event-ID": resume}) as source,
    ):
        first, *rest = _take(source, 1 + len(expected) - 3)
    assert (first.event, first.json()["after_seq"], first.id) == ("subscribed", int(resume), resume)
    assert [_seen(event) for event in rest] == expected[3:]
    assert [event.id for event in rest] == [event.id for event in seen[3:]]


def test_a_last_event_id_the_log_does_not_hold_opens_with_a_gap(server, map_id, history):
    _, seen, _ = history
    latest = int(seen[-1].id)
    with _client(server, "ops") as client:
        with _subscribe(client, map_id, **{"Last-Event-ID": str(latest + 1000)}) as source:
            (gap,) = _take(source, 1)
    assert gap.event == "gap"
    assert gap.json()["requested_after"] == latest + 1000
    assert gap.json()["after_seq"] == int(gap.id) >= latest


def test_a_subscription_needs_the_key_and_a_georeferenced_map(server):
    with httpx.Client(base_url=server, timeout=TIMEOUT) as anonymous:
        answer = anonymous.post("/v1/airspace/demo/subscriptions/stream", json=AREA)
    assert answer.status_code == 401
    with _client(server, "ops") as ops:
        registered = ops.post("/v1/maps", json={"bounds": [0, 0, 300, 300], "obstacles": []})
        map_id = registered.json()["map_id"]
        answer = ops.post(f"/v1/airspace/{map_id}/subscriptions/stream", json=AREA)
    assert answer.status_code == 422, answer.text  # a local map without an origin
    assert answer.json()["code"] == "format_needs_georeference"


def _subscriptions_open(base: str) -> float:
    text = httpx.get(f"{base}/metrics", timeout=10).text
    found = re.search(r"^skyroute_subscriptions_open ([0-9.e+-]+)$", text, re.MULTILINE)
    assert found is not None
    return float(found.group(1))


def _until(condition, what: str, bound_s: float = 30.0) -> None:
    until = time.monotonic() + bound_s
    while not condition():
        assert time.monotonic() < until, what
        time.sleep(0.02)


def test_streams_are_bounded_hold_their_slot_and_end_resumably_at_sigterm(
    start_uvicorn_process, tmp_path
):
    env = {"SKYROUTE_MAX_SUBSCRIPTIONS": "1", "SKYROUTE_STATE_DIR": str(tmp_path)}
    env |= {"SKYROUTE_API_KEYS": ",".join(f"{name}:{key}" for name, key in KEYS.items())}
    with start_uvicorn_process(env) as (base, process), _client(base, "ops") as ops:
        body = {"bounds": [0, 0, 400, 400], "obstacles": [], "origin": {"lon": LON0, "lat": LAT0}}
        map_id = ops.post("/v1/maps", json=body).json()["map_id"]
        with _subscribe(ops, map_id) as source:
            events = source.iter_sse()  # kept: a dropped iterator closes the response
            assert next(events).event == "subscribed"
            refused = ops.post(f"/v1/airspace/{map_id}/subscriptions/stream", json=AREA)
            assert (refused.status_code, refused.json()["code"]) == (503, "overloaded")
            assert _subscriptions_open(base) == 1
        _until(lambda: _subscriptions_open(base) == 0, "the closed stream kept its slot")
        with _subscribe(ops, map_id) as source:
            events = source.iter_sse()
            assert next(events).event == "subscribed"
            TenantIntents(ops, map_id).create(INSIDE, time.time() + 600)
            created = next(events)
            assert created.event == "created"
            process.send_signal(signal.SIGTERM)
            last = next(events)
            assert (last.event, last.json()["code"]) == ("error", "shutting_down")
            assert last.id == created.id  # resume after the change it had read up to
            assert f"Last-Event-ID: {created.id}" in last.json()["detail"]
            assert list(events) == []
        process.wait(timeout=30)
