"""The replanning stream and the WebSocket session across a city map, past one window.

They answered 422 ``not_on_city_map`` before (a stream or session ran in one fine window round
its route). The city is 3 x 2 km with nothing in it (6,000,000 cells, past one window of
4,000,000), the flight corner to corner; the mover is placed across the flight's first plan
(the time-aware plan ``POST /v1/plan`` gives) where the UAV will be. The separation is checked
by this test's own closed form (:func:`tests.service.test_city_maps.closest_to_linear_mover`).
"""

from __future__ import annotations

import numpy as np
import pytest

from service.schemas import STREAM_EVENTS, ReplanData
from tests.service.replan_requests import stream_events, untimed
from tests.service.test_city_maps import closest_to_linear_mover

START, GOAL = np.array([5.0, 5.0]), np.array([2995.0, 1995.0])
VELOCITY = np.array([0.0, 3.0])
REQUIRED_M = 1.1 + 2.0  # the UAV's clearance (radius 0.5 + safety 0.6) plus the mover's radius
AT_REST = {"id": "lurker", "radius_m": 2.0, "position": [2990.0, 10.0], "velocity": [0.0, 0.0]}


def position_at(waypoints, t_s: float) -> np.ndarray:
    """Where the timed path of ``waypoints`` is at ``t_s``."""
    times = [w["t"] for w in waypoints]
    return np.array([np.interp(t_s, times, [w[k] for w in waypoints]) for k in ("x", "y")])


def lurker(crossing: np.ndarray, crossing_s: float, moves_at_s: float) -> dict:
    """At rest until ``moves_at_s``, then north at 3 m/s through ``crossing`` at ``crossing_s``."""
    rest = (crossing - VELOCITY * (crossing_s - moves_at_s)).tolist()
    return {
        "id": "lurker",
        "radius_m": 2.0,
        "samples": [
            {"t": 0.0, "position": rest},
            {"t": moves_at_s, "position": rest},
            {"t": crossing_s + 60.0, "position": (crossing + VELOCITY * 60.0).tolist()},
        ],
    }


@pytest.fixture(scope="module")
def city_client(tmp_path_factory):
    from tests.service.conftest import running

    with running(max_cells=40_000, state_dir=tmp_path_factory.mktemp("city")) as client:
        yield client


@pytest.fixture(scope="module")
def wide_id(city_client):
    wide = city_client.post("/v1/maps", json={"bounds": [0, 0, 3000, 2000], "obstacles": []})
    assert wide.status_code == 201 and wide.json()["kind"] == "city", wide.text
    return wide.json()["map_id"]


def _body(wide_id, **extra):
    return {
        "map_id": wide_id,
        "start": START.tolist(),
        "goal": GOAL.tolist(),
        "simulation": {"dt_s": 1.0, "progress_every": 100},
        **extra,
    }


@pytest.fixture(scope="module")
def unhindered(city_client, wide_id):
    """The time-aware plan the flight's first plan is, with the mover at rest far from it."""
    body = {"map_id": wide_id, "start": START.tolist(), "goal": GOAL.tolist()}
    answer = city_client.post("/v1/plan", json={**body, "moving_obstacles": [AT_REST]})
    assert answer.status_code == 200, answer.text
    return answer.json()["waypoints"]


@pytest.fixture(scope="module")
def crossing(unhindered):
    """Where and when the unhindered plan is at 60 % of its flight, and when the lurker moves."""
    crossing_s = 0.6 * unhindered[-1]["t"]
    return position_at(unhindered, crossing_s), crossing_s, crossing_s - 20.0


@pytest.fixture(scope="module")
def city_events(city_client, wide_id, crossing):
    return stream_events(city_client, _body(wide_id, moving_obstacles=[lurker(*crossing)]))


def test_a_stream_across_a_city_reaches_the_goal_with_events_as_on_a_small_map(city_events):
    names = [name for name, _, _ in city_events]
    assert names[0] == "plan" and names[-1] == "done" and "error" not in names
    assert [event_id for _, event_id, _ in city_events] == [str(i) for i in range(len(names))]
    for name, _, data in city_events:
        STREAM_EVENTS[name].model_validate(data)
    done = city_events[-1][2]
    assert done["status"] == "reached"
    flown = done["waypoints"]
    assert [flown[0]["x"], flown[0]["y"]] == START.tolist()
    assert [flown[-1]["x"], flown[-1]["y"]] == GOAL.tolist()
    assert done["metrics"]["collisions"] == 0 and done["metrics"]["separation_losses"] == 0


def test_a_mover_that_starts_late_is_met_with_a_replan_across_the_windows(city_events, crossing):
    point, crossing_s, moves_at_s = crossing
    replans = [data for name, _, data in city_events if name == "replan"]
    assert replans, "the history-only UAV never replanned for the lurker"
    reason = replans[0]["reason"]
    assert reason["obstacle_id"] == "lurker" and reason["method"] == "replan"
    assert replans[0]["time_s"] >= moves_at_s  # it could not know before the lurker moved
    waypoints = replans[-1]["plan"]["waypoints"]
    assert waypoints[0]["t"] == pytest.approx(replans[-1]["time_s"])
    assert [waypoints[-1]["x"], waypoints[-1]["y"]] == GOAL.tolist()  # to the goal, far away
    # the flown path keeps its separation from the true lurker once it moves
    flown = city_events[-1][2]["waypoints"]
    after = [w for w in flown if w["t"] >= moves_at_s]
    mover_start = point - VELOCITY * crossing_s
    assert closest_to_linear_mover(after, mover_start, VELOCITY) >= REQUIRED_M - 1e-6


def test_a_stream_across_a_city_resumes_after_last_event_id_as_the_same_flight(
    city_client, wide_id, crossing, city_events
):
    # its windows are kept by now: the flight does not depend on what the cache holds
    body = _body(wide_id, moving_obstacles=[lurker(*crossing)])
    resumed = stream_events(city_client, body, headers={"Last-Event-ID": "1"})
    assert resumed[0][1] == "2"
    assert untimed(resumed) == untimed(city_events[2:])


def test_zones_published_during_a_flight_across_a_city_are_refused_by_name(city_client, wide_id):
    zone = {"id": "z", "polygon": [[100, 100], [120, 100], [120, 120], [100, 120]]}
    body = _body(wide_id, published_zones=[{"at_s": 5.0, "zone": zone}])
    answer = city_client.post("/v1/replan/stream", json=body)
    assert answer.status_code == 422, answer.text
    problem = answer.json()
    assert problem["code"] == "not_on_city_map" and problem["field"] == "published_zones"


def test_a_session_across_a_city_replans_for_an_observed_mover(city_client, wide_id):
    start = {"type": "start", **_body(wide_id)}
    del start["simulation"]
    with city_client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json(start)
        first = ws.receive_json()
        assert first["type"] == "plan", first
        waypoints = first["plan"]["waypoints"]
        assert [waypoints[-1]["x"], waypoints[-1]["y"]] == GOAL.tolist()
        crossing_s = 0.5 * waypoints[-1]["t"]
        point, now = position_at(waypoints, crossing_s), crossing_s - 15.0
        here = position_at(waypoints, now)
        ws.send_json({"type": "position", "t": now, "position": here.tolist()})
        for t in (now - 1.0, now):  # the lurker seen twice, moving north towards the plan
            position = point - VELOCITY * (crossing_s - t)
            observation = {"obstacle_id": "lurker", "radius_m": 2.0, "t": t}
            ws.send_json({"type": "observation", **observation, "position": position.tolist()})
        replies = []
        ws.send_json({"type": "ping"})
        while (reply := ws.receive_json())["type"] != "pong":
            replies.append(reply)
    assert replies and replies[-1]["type"] == "replan", replies
    replan = ReplanData.model_validate({k: v for k, v in replies[-1].items() if k != "type"})
    assert replan.reason.obstacle_id == "lurker" and replan.reason.method == "replan"
    planned = replies[-1]["plan"]["waypoints"]
    assert planned[0]["t"] == pytest.approx(now)
    assert [planned[-1]["x"], planned[-1]["y"]] == GOAL.tolist()
    mover_start = point - VELOCITY * crossing_s
    assert closest_to_linear_mover(planned, mover_start, VELOCITY) >= REQUIRED_M - 1e-6
