"""Many processes, one state: uvicorn with two workers, and two replicas on one redis-server.

Maps registered on any process plan on every other one from the first request (never 404);
airspace intents raced across two replicas: the accepted set has no conflict, nothing accepted
is lost, and stopping one replica mid-run leaves the other serving; a subscriber on one replica
sees the changes made through the other, and one resumed on the other learns of the intent that
left its area meanwhile.
"""

from __future__ import annotations

import math
import time
import uuid
from collections.abc import Iterator
from contextlib import ExitStack

import httpx
import pytest
from httpx_sse import connect_sse

from bench.common.service_process import Server, start_server
from bench.suites.replica_race import listed_motions, post_all, radial_intent
from planner import Motion, conflicting_pairs

TIMEOUT_S = 60.0


def _url(server: Server) -> str:
    return f"http://{server.host}:{server.port}"


@pytest.fixture(scope="module")
def replicas(redis_url) -> Iterator[tuple[Server, Server]]:
    """Two single-worker uvicorn processes sharing one redis-server."""
    env = {"SKYROUTE_REDIS_URL": redis_url}
    with start_server(1, env) as first, start_server(1, env) as second:
        yield first, second


@pytest.fixture(scope="module")
def two_workers(tmp_path_factory) -> Iterator[Server]:
    """One uvicorn with two worker processes on the embedded store (a fresh state folder)."""
    state = tmp_path_factory.mktemp("state")
    with start_server(2, {"SKYROUTE_STATE_DIR": str(state)}) as server:
        yield server


def _map(size: float, tower: float) -> dict:
    lo, hi = size / 2 - tower, size / 2 + tower
    polygon = [[lo, lo], [hi, lo], [hi, hi], [lo, hi]]
    return {"bounds": [0, 0, size, size], "obstacles": [{"id": "tower", "polygon": polygon}]}


def _plan(server: Server, map_id: str, size: float) -> httpx.Response:
    body = {"map_id": map_id, "start": [3, 3], "goal": [size - 3, size - 4]}
    return httpx.post(f"{_url(server)}/v1/plan", json=body, timeout=TIMEOUT_S)


def test_two_workers_never_answer_404_for_a_registered_map(two_workers):
    """Fresh connections until the other worker answers; every answer is 200 on the way.

    Each worker reports its own ``build_ms``: a different one is the other worker, which built
    the map from the store at its first request for it.
    """
    body = _map(120, 15)
    registered = httpx.post(f"{_url(two_workers)}/v1/maps", json=body, timeout=TIMEOUT_S)
    assert registered.status_code == 201
    map_id, built_ms = registered.json()["map_id"], registered.json()["build_ms"]
    assert _plan(two_workers, map_id, 120).status_code == 200
    builds = set()
    for _ in range(200):
        answer = httpx.get(f"{_url(two_workers)}/v1/maps/{map_id}", timeout=TIMEOUT_S)
        assert answer.status_code == 200, answer.text
        builds.add(answer.json()["build_ms"])
        if builds - {built_ms}:
            break
    assert builds - {built_ms}, "the second worker never answered"
    assert _plan(two_workers, map_id, 120).status_code == 200


def test_a_map_registered_on_one_replica_plans_on_the_other_at_once(replicas):
    first, second = replicas
    for origin, other, size in ((first, second, 110), (second, first, 130)):
        registered = httpx.post(f"{_url(origin)}/v1/maps", json=_map(size, 12), timeout=TIMEOUT_S)
        assert registered.status_code == 201
        map_id = registered.json()["map_id"]
        planned = _plan(other, map_id, size)
        assert planned.status_code == 200, planned.text
        assert planned.json()["reached"] and planned.json()["map_id"] == map_id
        document = httpx.get(f"{_url(other)}/v1/maps/{map_id}", timeout=TIMEOUT_S)
        assert document.status_code == 200 and document.json()["map_id"] == map_id


# --- airspace intents raced across the two replicas -------------------------------------------


def _motions(listed: dict) -> list[Motion]:
    return listed_motions(listed, epoch_s=1.8e9)


def _register_open_map(server: Server) -> str:
    """A map of the test's own (a corner obstacle with a fresh id): its airspace starts empty.

    The tests' intents last about a minute as volumes (F3548's, since issue 20), so one test's
    would meet another's on a shared map.
    """
    corner = {"id": uuid.uuid4().hex, "polygon": [[0, 0], [1, 0], [0, 1]]}
    body = {"bounds": [0, 0, 200, 200], "obstacles": [corner]}
    answer = httpx.post(f"{_url(server)}/v1/maps", json=body, timeout=TIMEOUT_S)
    assert answer.status_code in (200, 201)
    return str(answer.json()["map_id"])


def test_racing_replicas_accept_one_of_twenty_pairwise_conflicting_intents(replicas):
    first, second = replicas
    map_id = _register_open_map(first)
    departure = time.time() + 600
    bodies = [
        radial_intent(math.pi * k / 20, departure) for k in range(20)
    ]  # all meet at the centre
    answers = post_all([(replicas[k % 2], map_id, body) for k, body in enumerate(bodies)])
    statuses = sorted(a.status_code for a in answers)
    assert statuses == [201] + [409] * 19
    accepted = [a.json()["intent_id"] for a in answers if a.status_code == 201]
    refused = {a.json()["intent_id"] for a in answers if a.status_code == 409}
    assert refused == set(accepted)  # every refusal names the one that won
    for server in replicas:
        listed = httpx.get(f"{_url(server)}/v1/airspace/{map_id}/intents", timeout=TIMEOUT_S)
        assert [i["intent_id"] for i in listed.json()["intents"]] == accepted


def test_racing_replicas_keep_one_intent_of_each_conflicting_pair(replicas):
    map_id = _register_open_map(replicas[0])
    base = time.time() + 1200
    bodies = []
    for pair in range(10):  # pairs 100 s apart never meet; the two of a pair always do
        for angle in (0.0, math.pi / 2):
            bodies.append(radial_intent(angle, base + 100 * pair))
    answers = post_all([(replicas[k % 2], map_id, body) for k, body in enumerate(bodies)])
    accepted = {a.json()["intent_id"] for a in answers if a.status_code == 201}
    assert len(accepted) == 10 and sum(a.status_code == 409 for a in answers) == 10
    for server in replicas:
        listed = httpx.get(f"{_url(server)}/v1/airspace/{map_id}/intents", timeout=TIMEOUT_S)
        ids = {i["intent_id"] for i in listed.json()["intents"]}
        assert accepted <= ids  # nothing accepted is lost
        assert conflicting_pairs(_motions(listed.json())) == []


def _lonlat(x_m: float, y_m: float, lon0: float = 9.99, lat0: float = 53.55) -> dict:
    """A point x east, y north of (lon0, lat0), flat-earth (good to 0.3 % within 200 m)."""
    return {
        "lng": lon0 + x_m / (111_320.0 * math.cos(math.radians(lat0))),
        "lat": lat0 + y_m / 111_320.0,
    }


def test_a_subscriber_on_one_replica_sees_a_change_made_through_the_other(replicas):
    first, second = replicas
    body = {"bounds": [0, 0, 200, 200], "obstacles": [], "origin": {"lon": 9.99, "lat": 53.55}}
    map_id = httpx.post(f"{_url(first)}/v1/maps", json=body, timeout=TIMEOUT_S).json()["map_id"]
    corners = [_lonlat(x, y) for x, y in ((0, 0), (100, 0), (100, 100), (0, 100))]
    area = {"extents": {"volume": {"outline_polygon": {"vertices": corners}}}}
    path = {"waypoints": [{"x": 20, "y": 20, "t": 0}, {"x": 80, "y": 80, "t": 40}]}
    with httpx.Client(base_url=_url(second), timeout=TIMEOUT_S) as watcher:
        stream = f"/v1/airspace/{map_id}/subscriptions/stream"
        with connect_sse(watcher, "POST", stream, json=area) as source:
            events = source.iter_sse()
            assert next(events).event == "subscribed"
            made = httpx.post(
                f"{_url(first)}/v1/airspace/{map_id}/intents",
                json={**path, "departure_at": time.time() + 600},
                timeout=TIMEOUT_S,
            )
            assert made.status_code == 201, made.text
            created = next(events)
    assert created.event == "created"
    assert created.json()["intent"]["intent_id"] == made.json()["intent_id"]
    assert created.json()["intent"]["ovn"] == made.json()["ovn"]


def test_one_replica_stops_mid_run_and_the_other_goes_on(redis_url):
    env = {"SKYROUTE_REDIS_URL": redis_url}
    with ExitStack() as keep, ExitStack() as doomed:
        survivor = keep.enter_context(start_server(1, env))
        victim = doomed.enter_context(start_server(1, env))
        map_id = _register_open_map(victim)
        base = time.time() + 1800
        bodies = [radial_intent(math.pi * k / 20, base + 100 * (k // 2)) for k in range(20)]
        split = zip([victim, survivor] * 5, bodies[:10], strict=True)
        before = post_all([(server, map_id, body) for server, body in split])
        doomed.close()  # SIGTERM: the victim stops serving
        with pytest.raises(httpx.TransportError):
            httpx.get(f"{_url(victim)}/livez", timeout=5)
        after = post_all([(survivor, map_id, body) for body in bodies[10:]])
        accepted = {a.json()["intent_id"] for a in before + after if a.status_code == 201}
        assert len(accepted) == 10  # one of each pair, before and after the stop
        assert all(a.status_code in (201, 409) for a in before + after)
        listed = httpx.get(f"{_url(survivor)}/v1/airspace/{map_id}/intents", timeout=TIMEOUT_S)
        assert {i["intent_id"] for i in listed.json()["intents"]} >= accepted
        assert conflicting_pairs(_motions(listed.json())) == []
        planned = _plan(survivor, map_id, 200)
        assert planned.status_code == 200  # the map the victim registered plans on


def test_a_subscriber_resumed_on_the_other_replica_learns_its_intent_left_the_area(replicas):
    """It goes away after the intent's creation; meanwhile another client moves the intent
    out of the area, and makes one outside and moves it (never inside), then a sentinel."""
    first, second = replicas
    corner = {"id": uuid.uuid4().hex, "polygon": [[190, 0], [199, 0], [199, 9]]}  # a new map
    body = {
        "bounds": [0, 0, 200, 200],
        "obstacles": [corner],
        "origin": {"lon": 9.99, "lat": 53.55},
    }
    map_id = httpx.post(f"{_url(first)}/v1/maps", json=body, timeout=TIMEOUT_S).json()["map_id"]
    corners = [_lonlat(x, y) for x, y in ((0, 0), (100, 0), (100, 100), (0, 100))]
    area = {"extents": {"volume": {"outline_polygon": {"vertices": corners}}}}
    stream, intents = (
        f"/v1/airspace/{map_id}/subscriptions/stream",
        f"/v1/airspace/{map_id}/intents",
    )
    departs = time.time() + 600

    def path(x0: float, y0: float, x1: float, y1: float) -> dict:
        points = [{"x": x0, "y": y0, "t": 0}, {"x": x1, "y": y1, "t": 40}]
        return {"waypoints": points, "departure_at": departs}

    with httpx.Client(base_url=_url(first), timeout=TIMEOUT_S) as watcher:
        with connect_sse(watcher, "POST", stream, json=area) as source:
            events = source.iter_sse()
            assert next(events).event == "subscribed"
            made = watcher.post(intents, json=path(20, 20, 80, 80)).json()
            created = next(events)
    assert (created.event, created.json()["intent"]["intent_id"]) == ("created", made["intent_id"])
    with httpx.Client(base_url=_url(second), timeout=TIMEOUT_S) as other:
        moved = other.put(
            f"{intents}/{made['intent_id']}", json={**path(120, 120, 180, 180), "ovn": made["ovn"]}
        )
        assert moved.status_code == 200, moved.text
        beside = other.post(intents, json=path(120, 20, 180, 80)).json()
        again = {**path(120, 30, 180, 90), "ovn": beside["ovn"]}
        assert other.put(f"{intents}/{beside['intent_id']}", json=again).status_code == 200
        sentinel = other.post(intents, json=path(20, 80, 80, 20)).json()
        resume = {"Last-Event-ID": created.id}
        with connect_sse(other, "POST", stream, json=area, headers=resume) as source:
            events = source.iter_sse()
            opened, left, last = next(events), next(events), next(events)
    assert (opened.event, opened.id) == ("subscribed", created.id)
    assert (left.event, left.id, left.json()["inside"]) == (
        "changed",
        str(int(created.id) + 1),
        False,
    )
    gone = left.json()["intent"]
    assert (gone["intent_id"], gone["version"], gone["ovn"]) == (
        made["intent_id"],
        2,
        moved.json()["ovn"],
    )
    assert (last.event, last.json()["intent"]["intent_id"]) == ("created", sentinel["intent_id"])
    assert last.json()["inside"] and int(last.id) == int(created.id) + 4  # nothing of the other
