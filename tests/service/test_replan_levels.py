"""Streams and sessions at a level: the first plan is /v1/plan's, replans stay at its level.

The map holds a 10 m shed on the line between the ends, lower than the band (40-120 m): the
flight goes over it at 40 m (climb 40 / 3 s, stretch 180 m / 4 m/s = 45 s, descent 40 / 1.5 s).
The lurker (band 20-60 m, meeting the level) stands beside the line until t = 39 s, then
crosses it where the UAV is; the helicopter (200-300 m) is far above the envelope.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from service.schemas import STREAM_EVENTS
from tests.service.replan_requests import GOAL, OPEN_MAP, START, stream_events

SHED = {"id": "shed", "polygon": [[90, 40], [110, 40], [110, 60], [90, 60]], "height_m": 10}
SHED_MAP = {**OPEN_MAP, "obstacles": [SHED]}
UAV = {"altitude": {"min_m": 40, "max_m": 120, "cruise_m": 40}}
LURKER = {
    "id": "lurker",
    "radius_m": 2.0,
    "z_min_m": 20.0,
    "z_max_m": 60.0,
    "samples": [
        {"t": 0.0, "position": [140.0, 20.0]},
        {"t": 39.0, "position": [140.0, 20.0]},
        {"t": 55.0, "position": [140.0, 100.0]},
    ],
}
HELI = {
    "id": "heli",
    "radius_m": 5.0,
    "z_min_m": 200.0,
    "z_max_m": 300.0,
    "t": 0.0,
    "position": [100.0, 0.0],
    "velocity": [0.0, 2.0],
}
CLIMB_S, STRETCH_S, DESCENT_S = 40.0 / 3.0, 45.0, 40.0 / 1.5


def _body(observe: str) -> dict[str, Any]:
    return {
        "map": SHED_MAP,
        "start": START,
        "goal": GOAL,
        "uav": UAV,
        "moving_obstacles": [LURKER, HELI],
        "simulation": {"observe": observe},
    }


def _xyzt(waypoints: list[dict[str, float]]) -> list[tuple[float, float, float, float]]:
    return [(w["x"], w["y"], w["z"], w["t"]) for w in waypoints]


def test_the_first_plan_of_a_stream_is_the_plan_of_v1_plan(client):
    body = _body("full")
    answer = client.post("/v1/plan", json={k: v for k, v in body.items() if k != "simulation"})
    assert answer.status_code == 200, answer.text
    name, _, first = stream_events(client, body)[0]
    assert name == "plan"
    assert _xyzt(first["plan"]["waypoints"]) == _xyzt(answer.json()["waypoints"])
    assert first["plan"]["metrics"]["cruise_m"] == answer.json()["metrics"]["cruise_m"] == 40


@pytest.fixture(scope="module")
def history(client):
    return stream_events(client, _body("history"))


def test_a_stream_flies_over_the_shed_and_replans_at_its_level(history):
    names = [name for name, _, _ in history]
    assert names[0] == "plan" and names[-1] == "done" and names.count("replan") == 1
    for name, _, data in history:
        STREAM_EVENTS[name].model_validate(data)
    first = history[0][2]["plan"]
    ends = [0.0, CLIMB_S, CLIMB_S + STRETCH_S, CLIMB_S + STRETCH_S + DESCENT_S]
    expected = [(*START, 0.0), (*START, 40.0), (*GOAL, 40.0), (*GOAL, 0.0)]
    flown = _xyzt(first["waypoints"])
    assert [p[:3] for p in flown] == expected  # over the shed, not round it
    assert [p[3] for p in flown] == pytest.approx(ends)
    (replan,) = [data for name, _, data in history if name == "replan"]
    assert replan["reason"]["obstacle_id"] == "lurker" and replan["time_s"] > 39.0
    heights = [w["z"] for w in replan["plan"]["waypoints"]]
    assert set(heights[:-1]) == {40.0} and heights[-1] == 0.0  # at its level, then down
    assert replan["plan"]["metrics"]["cruise_m"] == 40.0


def test_the_done_event_carries_the_z_profile_flown(history):
    name, _, done = history[-1]
    assert name == "done" and done["status"] == "reached"
    times = np.array([w["t"] for w in done["waypoints"]])
    heights = np.array([w["z"] for w in done["waypoints"]])
    profile = np.minimum.reduce([3.0 * times, np.full(len(times), 40.0), 1.5 * (times[-1] - times)])
    assert heights == pytest.approx(profile)  # climb at 3 m/s, 40 m, descent at 1.5 m/s
    metrics = done["metrics"]
    assert (metrics["cruise_m"], metrics["climb_m"], metrics["descent_m"]) == (40.0, 40.0, 40.0)
    assert metrics["clearance_3d_m"] == pytest.approx(30.0)
    assert metrics["nearest_obstacle"] == "below"
    assert [s["obstacle_id"] for s in metrics["separations"]] == ["lurker"]  # not the heli
    assert (metrics["collisions"], metrics["separation_losses"]) == (0, 0)


def test_a_session_plans_at_the_level_of_v1_plan_and_replans_there(client):
    start = {"type": "start", "map": SHED_MAP, "start": START, "goal": GOAL, "uav": UAV}
    answer = client.post("/v1/plan", json={k: v for k, v in start.items() if k != "type"})
    assert answer.status_code == 200, answer.text
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json(start)
        first = ws.receive_json()
        assert first["type"] == "plan"
        assert _xyzt(first["plan"]["waypoints"]) == _xyzt(answer.json()["waypoints"])
        here = [10.0 + (30.0 - CLIMB_S) * 4.0, 50.0]  # on its plan at t = 30 s, at 40 m
        ws.send_json({"type": "position", "t": 30.0, "position": here})
        observed = {"type": "observation", "obstacle_id": "uav-9", "radius_m": 1.0}
        ws.send_json({**observed, "t": 30.0, "position": [170.0, 50.0]})  # on the line
        ws.send_json({"type": "ping"})
        replies = []
        while (reply := ws.receive_json())["type"] != "pong":
            replies.append(reply)
    assert [r["type"] for r in replies] == ["replan"]
    waypoints = replies[0]["plan"]["waypoints"]
    assert waypoints[0]["t"] == 30.0
    assert [waypoints[0]["x"], waypoints[0]["y"]] == pytest.approx([76.6667, 50.0])
    heights = [w["z"] for w in waypoints]
    assert set(heights[:-1]) == {40.0} and heights[-1] == 0.0
