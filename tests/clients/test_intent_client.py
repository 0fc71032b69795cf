"""F3548 intents through the sync and async clients, against the real app in this process.

The oracle of every typed answer is what the test sent (the volume's vertices, altitudes and
times; a plan's waypoints) and the rules of issue 20 (a version and a new ovn per change, a
stale ovn refused with the current version, F3548's state transitions).
"""

from __future__ import annotations

import threading
import time
import uuid
from collections.abc import Iterator
from datetime import UTC, datetime

import httpx
import pytest

from clients import AsyncSkyrouteClient, Intent, Mission, SkyrouteClient
from clients import errors as e
from clients.cli.inprocess import INPROCESS_URL, InProcessService
from clients.intent_calls import post_suggestion_call
from clients.results import Problem, Suggestion
from clients.utm import Circle, LatLng, State, Volume4D
from tests.service.intent_airspace import held_planner

ORIGIN = {"lon": 9.9937, "lat": 53.5511}
GROUND_W84_M = 40.0


def _map() -> dict:
    """A 200 m square on Hamburg's ground, with an obstacle id of its own (a fresh map id)."""
    tower = [[150, 150], [170, 150], [170, 170], [150, 170]]
    return {
        "bounds": [0, 0, 200, 200],
        "origin": ORIGIN,
        "ground_altitude_w84_m": GROUND_W84_M,
        "obstacles": [{"id": uuid.uuid4().hex, "polygon": tower}],
    }


def _moment(unix_s: float) -> datetime:
    return datetime.fromtimestamp(round(unix_s), UTC)


def _box(start_s: float, end_s: float, d_lng: float = 0.0) -> Volume4D:
    """A polygon some 20..80 m east and north of the origin, 50..80 m W84, start to end."""
    lng, lat = ORIGIN["lon"] + d_lng, ORIGIN["lat"]
    corners = ((0.0003, 0.0002), (0.0012, 0.0002), (0.0012, 0.0007), (0.0003, 0.0007))
    return Volume4D(
        vertices=tuple(LatLng(lng + a, lat + b) for a, b in corners),
        altitude_lower_m=50.0,
        altitude_upper_m=80.0,
        time_start=_moment(start_s),
        time_end=_moment(end_s),
    )


@pytest.fixture(scope="module")
def service(tmp_path_factory) -> Iterator[InProcessService]:
    state = tmp_path_factory.mktemp("intents")
    with InProcessService(api_keys="", demo_map=False, state_dir=state) as running:
        running.wait_ready()
        yield running


@pytest.fixture
def client(service) -> Iterator[SkyrouteClient]:
    with service.client() as ready:
        yield ready


def test_an_intent_sent_as_extents_reads_back_typed_without_a_path(client):
    map_id = client.register_map(_map()).map_id
    now = time.time()
    sent = _box(now + 600, now + 900)
    intent = client.create_intent(map_id, extents=[sent], priority=2)
    assert isinstance(intent, Intent) and intent.version == 1 and intent.priority == 2
    assert intent.state is State.ACCEPTED and len(intent.ovn) >= 16
    assert intent.waypoints == () and intent.arrival_at is None and intent.radius_m is None
    assert intent.volumes is not None and len(intent.volumes) == 1
    (back,) = intent.volumes
    assert (back.time_start, back.time_end) == (sent.time_start, sent.time_end)
    assert (back.altitude_lower_m, back.altitude_upper_m) == pytest.approx((50.0, 80.0))
    for got, want in zip(back.vertices, sent.vertices, strict=True):
        assert (got.lng, got.lat) == pytest.approx((want.lng, want.lat), abs=1e-9)
    assert intent.expires_at == pytest.approx(sent.end_s)
    assert intent.reserved_area_time_m2s > 0
    operational = intent.operational_intent
    assert operational is not None and operational.reference.ovn == intent.ovn
    assert operational.reference.id == intent.intent_id and operational.priority == 2
    assert operational.volumes == intent.volumes and operational.off_nominal_volumes == ()
    assert client.get_intent(map_id, intent.intent_id) == intent


def test_versions_states_and_the_ovn_of_every_change(client):
    map_id = client.register_map(_map()).map_id
    now = time.time()
    first = client.create_intent(map_id, extents=[_box(now + 600, now + 900)])
    second = client.update_intent(map_id, first.intent_id, first.ovn, state="Activated")
    assert (second.version, second.state, second.intent_id) == (2, State.ACTIVATED, first.intent_id)
    assert second.ovn != first.ovn
    with pytest.raises(e.StaleOvnError) as stale:
        client.update_intent(map_id, first.intent_id, first.ovn, state=State.NONCONFORMING)
    assert stale.value.status == 409 and stale.value.problem.current_version == 2
    with pytest.raises(e.InvalidStateTransitionError):
        client.update_intent(map_id, first.intent_id, second.ovn, state="Accepted")
    later = _box(now + 1200, now + 1500)
    third = client.update_intent(map_id, first.intent_id, second.ovn, extents=[later])
    assert third.version == 3 and third.volumes is not None
    assert third.volumes[0].time_start == later.time_start
    with pytest.raises(e.StaleOvnError):
        client.delete_intent(map_id, first.intent_id, second.ovn)
    client.delete_intent(map_id, first.intent_id, third.ovn)
    with pytest.raises(e.UnknownIntentError):
        client.get_intent(map_id, first.intent_id)


def test_a_query_finds_the_intents_whose_volumes_meet_the_area(client):
    map_id = client.register_map(_map()).map_id
    now = time.time()
    kept = client.create_intent(map_id, extents=[_box(now + 600, now + 900)])
    centre = LatLng(ORIGIN["lon"] + 0.0007, ORIGIN["lat"] + 0.0004)  # inside the box
    over = Volume4D(circle=Circle(centre, 5.0))  # no altitudes, no times: unbounded there
    found = client.query_intents(map_id, over)
    assert [i.intent_id for i in found.intents] == [kept.intent_id] and found.others == ()
    before = Volume4D(
        circle=Circle(centre, 5.0), time_start=_moment(now + 60), time_end=_moment(now + 300)
    )
    assert client.query_intents(map_id, before).intents == ()
    assert client.query_intents(map_id, before.to_json()).intents == ()  # its JSON, the same


def test_an_intent_from_a_plan_keeps_its_waypoints_and_refuses_its_twin(client):
    map_id = client.register_map(_map()).map_id
    route = client.plan((10, 60), (190, 60), map_id=map_id, algorithm="astar")
    intent = client.create_intent(map_id, route, uav={"radius_m": 0.5, "safety_distance_m": 0.6})
    flat = [value for w in route.waypoints for value in (w.x, w.y, w.t_s)]
    assert [value for w in intent.waypoints for value in (w.x, w.y, w.t_s)] == pytest.approx(flat)
    assert {w.z_m for w in intent.waypoints} == {30.0}  # the default cruise: the plan is flat
    assert intent.radius_m == 0.5 and intent.volumes  # volumes made from the path
    with pytest.raises(e.IntentConflictError) as met:
        client.create_intent(map_id, route.waypoints)
    assert met.value.problem.intent_id == intent.intent_id
    assert met.value.problem.conflict_at is not None
    with pytest.raises(ValueError, match="waypoints .* or extents, not both"):
        client.create_intent(map_id, route, extents=[_box(0, 1)])


def test_the_async_client_has_the_same_intent_calls(service):
    async def scenario() -> tuple[Intent, Intent, int, Intent]:
        transport = httpx.ASGITransport(app=service.app)
        async with AsyncSkyrouteClient(INPROCESS_URL, transport=transport) as client:
            map_id = (await client.register_map(_map())).map_id
            now = time.time()
            made = await client.create_intent(map_id, extents=[_box(now + 600, now + 900)])
            active = await client.update_intent(map_id, made.intent_id, made.ovn, state="Activated")
            area = Volume4D(circle=Circle(LatLng(ORIGIN["lon"] + 0.0007, ORIGIN["lat"]), 50.0))
            found = len((await client.query_intents(map_id, area)).intents)
            read = await client.get_intent(map_id, made.intent_id)
            await client.delete_intent(map_id, made.intent_id, active.ovn)
            return made, active, found, read

    assert service.portal is not None
    made, active, found, read = service.portal.call(scenario)
    assert (made.version, active.version, found) == (1, 2, 1) and read == active


REFUSAL = {
    "type": "urn:skyroute:problem:intent_conflict",
    "title": "Intent conflict",
    "status": 409,
    "detail": "the intent's volume 2 meets volume 0 of accepted intent 'a1'",
    "code": "intent_conflict",
    "intent_id": "a1",
    "time_s": 12.0,
    "conflict_at": 1.8e9 + 12,
    "suggestion": {
        "body": {
            "waypoints": [
                {"x": 10, "y": 60, "z": 30, "t": 0},
                {"x": 190, "y": 60, "z": 30, "t": 40},
            ],
            "departure_at": 1.8e9 + 25,
            "uav": {"radius_m": 0.5},
            "priority": 0,
        },
        "extents": None,
        "reserved_area_time_m2s": 8.0e4,
        "arrival_at": 1.8e9 + 65,
        "later_s": 25.0,
        "planning_ms": 80.0,
    },
}


def test_a_refusal_carries_its_suggestion_typed_and_ready_to_post():
    problem = Problem.from_json(REFUSAL)
    assert problem.conflict_at == 1.8e9 + 12 and "suggestion" not in problem.extra
    suggestion = problem.suggestion
    assert suggestion is not None and suggestion.later_s == 25.0 and suggestion.extents is None
    assert suggestion.departure_at == 1.8e9 + 25 and suggestion.waypoints[-1].z_m == 30.0
    call = post_suggestion_call("m1", e.IntentConflictError(problem))
    assert (call.method, call.path) == ("POST", "/v1/airspace/m1/intents")
    assert call.body == REFUSAL["suggestion"]["body"]  # as the service wrote it
    assert post_suggestion_call("m1", suggestion).body == call.body
    bare = Problem.from_json({**REFUSAL, "suggestion": None, "suggestion_reason": "no plan"})
    with pytest.raises(ValueError, match="no plan"):
        post_suggestion_call("m1", bare)


def test_a_refused_plan_gets_a_suggestion_that_is_accepted_when_posted(client):
    map_id = client.register_map(_map()).map_id
    route = client.plan((10, 60), (190, 60), map_id=map_id, algorithm="astar")
    first = client.create_intent(map_id, route)
    with pytest.raises(e.IntentConflictError) as refused:
        client.create_intent(map_id, route, departure_at=first.departure_at)
    suggestion = refused.value.problem.suggestion
    assert suggestion is not None, refused.value.problem.suggestion_reason
    ends = suggestion.waypoints[0], suggestion.waypoints[-1]
    assert [(w.x, w.y) for w in ends] == [(10, 60), (190, 60)]  # the same mission
    assert suggestion.arrival_at == pytest.approx(first.arrival_at + suggestion.later_s)
    taken = client.post_suggestion(map_id, refused.value)
    assert taken.intent_id != first.intent_id and taken.waypoints == suggestion.waypoints
    assert {i.intent_id for i in client.list_intents(map_id)} == {first.intent_id, taken.intent_id}


def test_a_refused_updates_suggestion_is_put_to_its_intent_with_its_ovn():
    change = {**REFUSAL["suggestion"]["body"], "ovn": "ovn-7"}
    sent = {**REFUSAL["suggestion"], "body": change, "intent_id": "b/2"}
    problem = Problem.from_json({**REFUSAL, "suggestion": sent})
    assert problem.suggestion is not None and problem.suggestion.ovn == "ovn-7"
    call = post_suggestion_call("m1", problem)
    assert (call.method, call.path) == ("PUT", "/v1/airspace/m1/intents/b%2F2")
    assert call.body == change


def test_a_refused_update_gets_a_suggestion_that_is_accepted_when_put(client):
    map_id = client.register_map(_map()).map_id
    route = client.plan((10, 60), (190, 60), map_id=map_id, algorithm="astar")
    first = client.create_intent(map_id, route)
    aside = client.plan((10, 20), (190, 20), map_id=map_id, algorithm="astar")
    mine = client.create_intent(map_id, aside, departure_at=first.departure_at)
    with pytest.raises(e.IntentConflictError) as refused:  # onto the first one's route
        client.update_intent(
            map_id, mine.intent_id, mine.ovn, waypoints=route, departure_at=first.departure_at
        )
    suggestion = refused.value.problem.suggestion
    assert suggestion is not None, refused.value.problem.suggestion_reason
    assert suggestion.intent_id == mine.intent_id and suggestion.ovn == mine.ovn
    ends = suggestion.waypoints[0], suggestion.waypoints[-1]
    assert [(w.x, w.y) for w in ends] == [(10, 60), (190, 60)]  # the update's mission
    changed = client.post_suggestion(map_id, refused.value)
    assert (changed.intent_id, changed.version) == (mine.intent_id, mine.version + 1)
    assert changed.waypoints == suggestion.waypoints and changed.ovn != mine.ovn
    assert {i.intent_id for i in client.list_intents(map_id)} == {first.intent_id, mine.intent_id}


def test_a_reserved_fleet_keeps_every_plan_as_an_intent(client):
    map_id = client.register_map(_map()).map_id
    crossing = [Mission("a", (10, 100), (190, 100)), Mission("b", (100, 10), (100, 190))]
    fleet = client.fleet_plan(crossing, map_id=map_id, reserve=True)
    assert fleet.reservation is not None and fleet.reservation.reserved
    assert fleet.reservation.intents == 2 and fleet.reservation.problem is None
    intents = [item.intent for item in fleet.plans]
    assert all(isinstance(i, Intent) and i.map_id == map_id for i in intents)
    listed = {i.intent_id for i in client.list_intents(map_id)}
    assert listed == {i.intent_id for i in intents if i is not None}
    assert all(item.departure_at is not None for item in fleet.plans)
    plain = client.fleet_plan(crossing, map_id=map_id, avoid_intents=False)
    assert plain.reservation is None and all(item.intent is None for item in plain.plans)


def test_a_suggestion_handed_out_after_its_refusal_is_read_and_posted(client, service, monkeypatch):
    # The service answers a refusal at once when another check arrives while its suggestion
    # plans (held here until the clear intent is accepted); post_suggestion reads it first
    entered, release = held_planner(monkeypatch)
    map_id = client.register_map(_map()).map_id
    route = client.plan((10, 60), (190, 60), map_id=map_id, algorithm="astar")
    first = client.create_intent(map_id, route)
    refusals: list[e.IntentConflictError] = []

    def refuse() -> None:
        with pytest.raises(e.IntentConflictError) as refused:
            client.create_intent(map_id, route, departure_at=first.departure_at)
        refusals.append(refused.value)

    refusing = threading.Thread(target=refuse)
    refusing.start()
    assert entered.wait(30)
    client.create_intent(map_id, route, departure_at=first.departure_at + 3_000)  # clear
    refusing.join(30)
    problem = refusals[0].problem
    assert problem.suggestion is None and problem.suggestion_url is not None
    release.set()

    async def read_async() -> Suggestion:
        transport = httpx.ASGITransport(app=service.app)
        async with AsyncSkyrouteClient(INPROCESS_URL, transport=transport) as reader:
            return await reader.wait_suggestion(refusals[0], timeout_s=30)

    assert service.portal is not None
    read = service.portal.call(read_async)  # the async client reads it as the sync one does
    taken = client.post_suggestion(map_id, refusals[0])
    assert taken.waypoints == read.waypoints
    assert taken.intent_id in {i.intent_id for i in client.list_intents(map_id)}
