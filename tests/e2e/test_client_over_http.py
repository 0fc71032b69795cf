"""The Python client over real HTTP against uvicorn on 127.0.0.1."""

from __future__ import annotations

import socket
import time
from datetime import UTC, datetime, timedelta

import pytest

from clients import Circle, LatLng, Mission, SkyrouteClient, State, Volume4D
from clients import errors as e


def test_the_client_plans_registers_and_reports_problems_over_http(server):
    with SkyrouteClient(server) as client:
        assert client.ready()
        plan = client.plan((8, 8), (392, 388), map_id="demo", compare=["astar"])
        assert plan.reached and plan.baselines["astar"].reached
        summary = client.register_map({"bounds": [0, 0, 60, 60], "origin": {"lon": 10, "lat": 53}})
        assert client.get_map(summary.map_id).summary.map_id == summary.map_id
        mission = client.export("qgc_plan", (2, 2), (58, 58), map_id=summary.map_id)
        assert mission.json()["fileType"] == "Plan"
        with pytest.raises(e.StartInObstacleError):
            client.plan((50, 50), (392, 388), map_id="demo")


def test_the_client_plans_a_fleet_and_keeps_an_intent_over_http(server):
    square = {"bounds": [0, 0, 90, 70]}  # a map of this test alone: its airspace starts empty
    with SkyrouteClient(server) as client:
        map_id = client.register_map(square).map_id
        crossing = [Mission("a", (5, 35), (85, 35)), Mission("b", (85, 35), (5, 35), priority=1)]
        fleet = client.fleet_plan(crossing, map_id=map_id)
        assert (fleet.planned, fleet.solo_conflicts, fleet.conflicts) == (2, 1, 0)
        assert fleet.by_id["b"].method == "solo" and fleet.by_id["a"].method != "solo"
        intent = client.create_intent(map_id, fleet.by_id["b"].waypoints)
        assert [i.intent_id for i in client.list_intents(map_id)] == [intent.intent_id]
        with pytest.raises(e.IntentConflictError):
            client.create_intent(map_id, fleet.by_id["b"].waypoints)
        client.delete_intent(map_id, intent.intent_id, intent.ovn)
        assert client.list_intents(map_id) == ()


def test_a_closed_port_is_a_connect_error_after_retries():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]  # bound but never listening: connections are refused
        with SkyrouteClient(f"http://127.0.0.1:{port}", retries=1) as client:
            client.backoff_s = 0.0
            with pytest.raises(e.ConnectError):
                client.ready()


def test_the_client_keeps_an_f3548_intent_over_http(server):
    origin = {"lon": 9.9937, "lat": 53.5511}
    square = {"bounds": [0, 0, 90, 70], "origin": origin, "ground_altitude_w84_m": 40.0}
    start = datetime.fromtimestamp(round(time.time()) + 600, UTC)
    corners = ((0.0002, 0.0001), (0.0008, 0.0001), (0.0008, 0.0005), (0.0002, 0.0005))
    box = Volume4D(
        vertices=tuple(LatLng(origin["lon"] + a, origin["lat"] + b) for a, b in corners),
        altitude_lower_m=50.0,
        altitude_upper_m=80.0,
        time_start=start,
        time_end=start + timedelta(minutes=5),
    )
    with SkyrouteClient(server) as client:
        map_id = client.register_map(square).map_id
        made = client.create_intent(map_id, extents=[box])
        assert made.volumes is not None and made.volumes[0].time_end == box.time_end
        active = client.update_intent(map_id, made.intent_id, made.ovn, state=State.ACTIVATED)
        assert (active.version, active.state) == (2, State.ACTIVATED)
        with pytest.raises(e.StaleOvnError) as stale:
            client.delete_intent(map_id, made.intent_id, made.ovn)
        assert stale.value.problem.current_version == 2
        near = Volume4D(circle=Circle(box.vertices[0], 3.0))
        assert [i.intent_id for i in client.query_intents(map_id, near).intents] == [made.intent_id]
        client.delete_intent(map_id, made.intent_id, active.ovn)
        assert client.list_intents(map_id) == ()
