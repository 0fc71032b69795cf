"""Fleet plans and airspace intents through the sync and async clients, against the real app."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

import httpx
import pytest

from clients import (
    Airspace,
    AsyncSkyrouteClient,
    FleetResult,
    Intent,
    Mission,
    ReservedAirspace,
    SkyrouteClient,
)
from clients import errors as e
from clients.cli.inprocess import INPROCESS_URL, InProcessService

# The README's fleet: east and west fly one street head-on, north crosses it 3 s later.
STREET = {
    "bounds": [0, 0, 200, 200],
    "obstacles": [{"id": "tower", "polygon": [[130, 130], [170, 130], [170, 170], [130, 170]]}],
}
MISSIONS = [
    Mission("east", (10, 100), (190, 100)),
    {"id": "west", "start": [190, 100], "goal": [10, 100], "priority": 1},
    Mission("north", (100, 10), (100, 190), departure_s=3),
]


@pytest.fixture(scope="module")
def airspace(tmp_path_factory) -> Iterator[InProcessService]:
    """An app of its own: its state store (and so its intents) is shared with no other test."""
    state = tmp_path_factory.mktemp("airspace")
    with InProcessService(api_keys="", demo_map=False, state_dir=state) as running:
        running.wait_ready()
        yield running


@pytest.fixture
def client(airspace) -> Iterator[SkyrouteClient]:
    with airspace.client() as ready:
        yield ready


def test_a_fleet_plan_is_typed_and_deconflicted(client):
    fleet = client.fleet_plan(MISSIONS, map=STREET)
    assert isinstance(fleet, FleetResult) and fleet.frame == "local"
    assert (fleet.planned, fleet.failed, fleet.solo_conflicts, fleet.conflicts) == (3, 0, 1, 0)
    assert [item.id for item in fleet.plans] == ["east", "west", "north"]
    west, east, north = fleet.by_id["west"], fleet.by_id["east"], fleet.by_id["north"]
    assert west.method == "solo" and west.delay_s == 0 and east.method != "solo"
    assert north.departure_s == 3 and north.reached and north.error is None
    assert east.waypoints[0].t_s == 0 and east.waypoints[-1].x == 190
    assert east.cruise_m == 30 and {w.z_m for w in east.waypoints} == {30}  # the default height
    assert east.metrics is not None and east.metrics.waypoint_count == len(east.waypoints)
    assert fleet.makespan_s >= max(item.waypoints[-1].t_s for item in fleet.plans)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fleet.planned = 0  # type: ignore[misc]


def test_a_mission_that_cannot_plan_gets_its_problem(client):
    inside = {"id": "inside", "start": [150, 150], "goal": [10, 10]}
    fleet = client.fleet_plan([MISSIONS[0], inside], map=STREET, algorithm="astar")
    assert (fleet.planned, fleet.failed) == (1, 1)
    failed = fleet.by_id["inside"]
    assert failed.error is not None and failed.error.code == "start_in_obstacle"
    assert failed.waypoints == () and failed.metrics is None and not failed.reached
    with pytest.raises(e.ValidationError):
        client.fleet_plan([MISSIONS[0], MISSIONS[0]], map=STREET)  # ids must be unique


def test_an_intent_is_kept_listed_avoided_and_released(client):
    map_id = client.register_map(STREET).map_id
    route = client.plan((10, 60), (190, 60), map_id=map_id, algorithm="astar")
    uav = {"radius_m": 0.5, "safety_distance_m": 0.6}
    intent = client.create_intent(map_id, route.waypoints, uav=uav)
    assert isinstance(intent, Intent) and intent.map_id == map_id and intent.radius_m == 0.5
    assert intent.waypoints == route.waypoints  # t_s in, t on the wire, t_s back
    arrival = intent.departure_at + route.waypoints[-1].t_s
    assert intent.arrival_at == pytest.approx(arrival) and intent.expires_at > intent.arrival_at
    assert client.list_intents(map_id) == (intent,)
    with pytest.raises(e.IntentConflictError) as met:
        client.create_intent(map_id, [w.to_json() for w in route.waypoints])
    assert met.value.status == 409 and met.value.problem.intent_id == intent.intent_id
    head_on = client.fleet_plan([Mission("back", (190, 60), (10, 60))], map_id=map_id)
    assert (head_on.intents_avoided, head_on.solo_conflicts, head_on.conflicts) == (1, 1, 0)
    client.delete_intent(map_id, intent.intent_id, intent.ovn)
    assert client.list_intents(map_id) == ()
    with pytest.raises(e.UnknownIntentError):
        client.delete_intent(map_id, intent.intent_id, intent.ovn)


def test_the_async_client_has_the_same_fleet_and_intent_calls(airspace):
    async def scenario() -> tuple[FleetResult, Intent, tuple[Intent, ...], tuple[Intent, ...]]:
        transport = httpx.ASGITransport(app=airspace.app)
        async with AsyncSkyrouteClient(INPROCESS_URL, transport=transport) as client:
            fleet = await client.fleet_plan(MISSIONS, map=STREET, avoid_intents=False)
            intent = await client.create_intent(fleet.map_id, fleet.by_id["north"].waypoints)
            listed = await client.list_intents(fleet.map_id)
            await client.delete_intent(fleet.map_id, intent.intent_id, intent.ovn)
            return fleet, intent, listed, await client.list_intents(fleet.map_id)

    assert airspace.portal is not None
    fleet, intent, listed, after = airspace.portal.call(scenario)
    assert fleet.conflicts == 0 and fleet.intents_avoided == 0
    assert intent in listed and after == ()


def test_another_keys_intent_is_read_as_airspace_without_its_id(tmp_path):
    keys = "alice:alice-key-0123456789,bob:bob-key-0123456789"
    with InProcessService(api_keys=keys, demo_map=False, state_dir=tmp_path) as service:
        service.wait_ready()
        with service.client("alice-key-0123456789") as alice:
            map_id = alice.register_map(STREET).map_id
            route = alice.plan((10, 60), (190, 60), map_id=map_id, algorithm="astar")
            intent = alice.create_intent(map_id, route.waypoints)
        with service.client("bob-key-0123456789") as bob:
            seen = bob.airspace(map_id)
            assert bob.list_intents(map_id) == ()
    assert isinstance(seen, Airspace) and seen.map_id == map_id and seen.intents == ()
    (other,) = seen.others
    assert isinstance(other, ReservedAirspace) and not hasattr(other, "intent_id")
    assert other.waypoints == intent.waypoints and other.expires_at == intent.expires_at
