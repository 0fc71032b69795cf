"""WS /v1/replan/ws on the real app: a live session, and the messages it answers as errors.

A session plans, then replans when an observed mover threatens the plan; a malformed message,
a bad start or bad JSON is an error whose problem is the HTTP answer's, and the session stays
open. Close codes are test_replan_ws_closes.py's, each step's bounds test_replan_ws_steps.py's.
"""

from __future__ import annotations

import pytest

from service.schemas import ReplanData
from tests.service.ws_session import OPEN_MAP, START_MESSAGE, start_session


def test_a_session_plans_then_replans_when_an_observed_mover_threatens_the_plan(client):
    with client.websocket_connect("/v1/replan/ws") as ws:
        first = start_session(ws)
        waypoints = first["plan"]["waypoints"]
        assert [waypoints[0]["x"], waypoints[0]["y"]] == [10.0, 50.0]
        # A mover seen twice, coming down the line head-on at 4 m/s.
        for t, x in ((0.0, 150.0), (1.0, 146.0)):
            ws.send_json(
                {
                    "type": "observation",
                    "obstacle_id": "uav-9",
                    "radius_m": 1.0,
                    "t": t,
                    "position": [x, 50.0],
                }
            )
        replies = []
        ws.send_json({"type": "ping"})
        while (reply := ws.receive_json())["type"] != "pong":
            replies.append(reply)
        assert replies and replies[-1]["type"] == "replan"
        replan = ReplanData.model_validate({k: v for k, v in replies[-1].items() if k != "type"})
        assert replan.reason.obstacle_id == "uav-9"
        assert replan.reason.method in ("apf_detour", "replan")
        ws.send_json({"type": "position", "t": 2.0, "position": [18.0, 50.0]})
        ws.send_json({"type": "ping"})
        while (reply := ws.receive_json())["type"] != "pong":
            assert reply["type"] == "replan"


@pytest.mark.parametrize(
    ("text", "code"),
    [
        ("{not json", "malformed_json"),
        ('{"type": "teleport"}', "validation_error"),
        ('{"type": "position", "t": "soon", "position": [1, 1]}', "validation_error"),
        ('{"type": "position", "t": NaN, "position": [1, 1]}', "non_finite_number"),
        (
            '{"type": "observation", "obstacle_id": "a", "t": 0, "position": [1, 1]}',
            "validation_error",
        ),
    ],
)
def test_a_malformed_message_is_answered_and_the_session_stays_open(client, text, code):
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_text(text)
        reply = ws.receive_json()
        assert reply["type"] == "error" and reply["problem"]["code"] == code
        start_session(ws)  # still open, and still usable


@pytest.mark.parametrize(
    "change",
    [
        {"start": [10.0, "x"]},
        {"goal": "b", "start": "a"},
        {"map": {**OPEN_MAP, "obstacles": [{"id": "a", "polygon": [[0, 0]]}]}},
        {"uav": {"radius_m": -1}},
        {"bogus": 1},
    ],
)
def test_a_bad_start_is_the_problem_the_stream_s_http_answer_gives(client, change):
    """The same body is the same problem, field paths and all (no message tag in them)."""
    body = {k: v for k, v in START_MESSAGE.items() if k != "type"}
    http = client.post("/v1/replan/stream", json={**body, **change}).json()
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json({**START_MESSAGE, **change})
        problem = ws.receive_json()["problem"]
    assert {k: problem.get(k) for k in http if k != "instance"} == {
        k: v for k, v in http.items() if k != "instance"
    }


@pytest.mark.parametrize("text", ["{not json", ""])
def test_bad_json_is_the_problem_an_http_body_of_it_gives(client, text):
    headers = {"content-type": "application/json"}
    http = client.post("/v1/replan/stream", content=text, headers=headers).json()
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_text(text)
        problem = ws.receive_json()["problem"]
    assert (problem["code"], problem["detail"]) == (http["code"], http["detail"])


def test_messages_out_of_order_are_errors_not_closes(client):
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json({"type": "position", "t": 0.0, "position": [10.0, 50.0]})
        assert ws.receive_json()["problem"]["code"] == "session_not_started"
        start_session(ws)
        ws.send_json(START_MESSAGE)
        assert ws.receive_json()["problem"]["code"] == "session_started"
        ws.send_json({"type": "ping"})
        assert ws.receive_json() == {"type": "pong"}


def test_an_unplannable_start_is_an_error_and_another_start_may_follow(client):
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json({**START_MESSAGE, "goal": [500.0, 50.0]})
        problem = ws.receive_json()["problem"]
        assert (problem["code"], problem["field"]) == ("goal_out_of_bounds", "goal")
        ws.send_json({**START_MESSAGE, "map_id": "f" * 64, "map": None})
        assert ws.receive_json()["problem"]["code"] == "unknown_map"
        start_session(ws)


def test_a_session_with_a_vertical_envelope_carries_z_on_its_plans_waypoints(client):
    envelope = {"altitude": {"min_m": 20, "max_m": 60, "cruise_m": 45}}
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json({**START_MESSAGE, "uav": envelope})
        first = ws.receive_json()
        assert first["type"] == "plan"
        heights = [w["z"] for w in first["plan"]["waypoints"]]  # the band's bottom, as /v1/plan
        assert heights[0] == heights[-1] == 0.0 and set(heights[1:-1]) == {20.0}
        assert first["plan"]["metrics"]["cruise_m"] == 20.0
        for t, x in ((0.0, 150.0), (1.0, 146.0)):  # head-on down the line, as above
            ws.send_json(
                {
                    "type": "observation",
                    "obstacle_id": "uav-9",
                    "radius_m": 1.0,
                    "t": t,
                    "position": [x, 50.0],
                }
            )
        ws.send_json({"type": "ping"})
        replies = []
        while (reply := ws.receive_json())["type"] != "pong":
            replies.append(reply)
        assert replies and replies[-1]["type"] == "replan"
        heights = [w["z"] for w in replies[-1]["plan"]["waypoints"]]
        assert heights[-1] == 0.0 and set(heights[1:-1]) == {20.0}  # at its level, landing
    with client.websocket_connect("/v1/replan/ws") as ws:
        assert all("z" not in w for w in start_session(ws)["plan"]["waypoints"])  # flat: as before
