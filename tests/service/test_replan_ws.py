"""WS /v1/replan/ws on the real app: a live session, malformed messages, close codes, API keys."""

from __future__ import annotations

import gc
import threading

import pytest
from starlette.websockets import WebSocketDisconnect

from planner import PlanningCancelledError, PlanningMap, build_map
from service.flows import sessions
from service.maps.cache import estimate_bytes
from service.routes.replan_ws import (
    CLOSE_IDLE,
    CLOSE_OVERLOADED,
    CLOSE_SHUTTING_DOWN,
    CLOSE_TOO_BIG,
    CLOSE_UNAUTHORIZED,
    SUBPROTOCOL,
)
from service.schemas import PlanData, ReplanData

OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}
START_MESSAGE = {"type": "start", "map": OPEN_MAP, "start": [10.0, 50.0], "goal": [190.0, 50.0]}


def _start(ws):
    ws.send_json(START_MESSAGE)
    reply = ws.receive_json()
    assert reply["type"] == "plan", reply
    PlanData.model_validate({k: v for k, v in reply.items() if k != "type"})
    return reply


def test_a_session_plans_then_replans_when_an_observed_mover_threatens_the_plan(client):
    with client.websocket_connect("/v1/replan/ws") as ws:
        first = _start(ws)
        waypoints = first["plan"]["waypoints"]
        assert [waypoints[0]["x"], waypoints[0]["y"]] == [10.0, 50.0]
        # A mover seen twice, coming down the line head-on at 4 m/s.
        for t, x in ((0.0, 150.0), (1.0, 146.0)):
            ws.send_json(
                {"type": "observation", "obstacle_id": "uav-9", "radius_m": 1.0, "t": t,
                 "position": [x, 50.0]}
            )  # fmt: skip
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
        ('{"type": "observation", "obstacle_id": "a", "t": 0, "position": [1, 1]}',
         "validation_error"),
    ],
)  # fmt: skip
def test_a_malformed_message_is_answered_and_the_session_stays_open(client, text, code):
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_text(text)
        reply = ws.receive_json()
        assert reply["type"] == "error" and reply["problem"]["code"] == code
        _start(ws)  # still open, and still usable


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
        _start(ws)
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
        _start(ws)


def test_an_idle_session_is_closed_with_its_code(make_client):
    with make_client(ws_idle_timeout_s=0.3) as quick:
        with quick.websocket_connect("/v1/replan/ws") as ws:
            with pytest.raises(WebSocketDisconnect) as closed:
                ws.receive_json()
    assert closed.value.code == CLOSE_IDLE


def test_a_message_over_the_body_limit_closes_the_session(make_client):
    with make_client(max_body_bytes=1_000) as small:
        with small.websocket_connect("/v1/replan/ws") as ws:
            ws.send_text("x" * 2_000)
            with pytest.raises(WebSocketDisconnect) as closed:
                ws.receive_json()
    assert closed.value.code == CLOSE_TOO_BIG


def test_the_api_key_works_as_query_parameter_subprotocol_or_header(make_client):
    with make_client(api_keys="sesame") as locked:
        with locked.websocket_connect("/v1/replan/ws") as ws:
            with pytest.raises(WebSocketDisconnect) as closed:
                ws.receive_json()
        assert closed.value.code == CLOSE_UNAUTHORIZED
        with locked.websocket_connect("/v1/replan/ws?api_key=wrong") as ws:
            with pytest.raises(WebSocketDisconnect) as closed:
                ws.receive_json()
        assert closed.value.code == CLOSE_UNAUTHORIZED
        with locked.websocket_connect("/v1/replan/ws?api_key=sesame") as ws:
            _start(ws)
        with locked.websocket_connect(
            "/v1/replan/ws", subprotocols=[SUBPROTOCOL, "key.sesame"]
        ) as ws:
            assert ws.accepted_subprotocol == SUBPROTOCOL
            _start(ws)
        with locked.websocket_connect("/v1/replan/ws", headers={"X-API-Key": "sesame"}) as ws:
            _start(ws)


def test_a_session_does_not_open_when_the_planning_queue_is_full(make_client):
    with make_client(planning_threads=1, planning_queue=0) as small:
        with small.app.state.runtime.work.admitted():  # the one place is taken
            with small.websocket_connect("/v1/replan/ws") as ws:
                with pytest.raises(WebSocketDisconnect) as closed:
                    ws.receive_json()
    assert closed.value.code == CLOSE_OVERLOADED


def test_a_step_takes_a_planning_place_and_is_refused_when_none_is_free(make_client, monkeypatch):
    held, release, seen = threading.Event(), threading.Event(), []
    real_handle = sessions.handle

    def holding(runtime, state, message, step):
        seen.append(runtime.work.in_flight)
        held.set()
        assert release.wait(30)
        return real_handle(runtime, state, message, step)

    monkeypatch.setattr(sessions, "handle", holding)
    with make_client(planning_threads=1, planning_queue=0) as small:
        work = small.app.state.runtime.work
        with small.websocket_connect("/v1/replan/ws") as ws:
            ws.send_json(START_MESSAGE)
            assert held.wait(30)
            assert work.full  # the running step holds the one place
            with small.websocket_connect("/v1/replan/ws") as other:
                with pytest.raises(WebSocketDisconnect) as closed:
                    other.receive_json()
            assert closed.value.code == CLOSE_OVERLOADED
            release.set()
            assert ws.receive_json()["type"] == "plan"
            assert work.in_flight == 0  # given back after the step
            with work.admitted():  # someone else holds the place now
                ws.send_json({"type": "position", "t": 1.0, "position": [12.0, 50.0]})
                refused = ws.receive_json()
            assert refused["type"] == "error" and refused["problem"]["code"] == "overloaded"
            ws.send_json({"type": "ping"})
            assert ws.receive_json() == {"type": "pong"}  # the session stays open
    assert seen == [1]


def test_a_step_cancelled_by_a_shutdown_closes_the_session_as_a_restart(make_client, monkeypatch):
    entered, release = threading.Event(), threading.Event()

    def cancelled(runtime, state, message, step):
        entered.set()
        assert release.wait(30)
        raise PlanningCancelledError("the step was cancelled")

    monkeypatch.setattr(sessions, "handle", cancelled)
    with make_client() as stopping:
        with stopping.websocket_connect("/v1/replan/ws") as ws:
            ws.send_json(START_MESSAGE)
            assert entered.wait(30)
            stopping.app.state.runtime.work.stop(grace_s=60)
            release.set()
            with pytest.raises(WebSocketDisconnect) as closed:
                ws.receive_json()
    assert closed.value.code == CLOSE_SHUTTING_DOWN


def _map_of_width(width: int) -> dict[str, object]:
    """An open map of its own size (so its planning map is known by its bounds)."""
    return {"bounds": [0, 0, width, 61], "resolution_m": 1.0, "obstacles": []}


def _session_start(width: int) -> dict[str, object]:
    return {"type": "start", "map": _map_of_width(width), "start": [5.0, 30.0],
            "goal": [width - 5.0, 30.0]}  # fmt: skip


def _live_maps(widths: set[int]) -> list[object]:
    """The planning maps of these widths that anything in the process still refers to."""
    gc.collect()
    return [
        o for o in gc.get_objects()
        if isinstance(o, PlanningMap) and o.world.bounds.max_x in widths
    ]  # fmt: skip


def test_session_maps_stay_in_the_cache_s_budget_and_a_closed_session_keeps_none(
    make_client, tmp_path
):
    """Three sessions on maps two of which fill the budget: the third is refused, not kept.

    Every map an open session plans on is the cache's own entry, counted in its bytes; a
    closed session gives its map back (the next session may take the room) and keeps none.
    """
    widths = {171, 172, 173, 174}
    size = max(estimate_bytes(build_map([], bounds=(0, 0, w, 61)), 0, 200) for w in widths)
    with make_client(cache_bytes=int(2.5 * size), demo_map=False, state_dir=tmp_path) as small:
        cache = small.app.state.runtime.cache
        with small.websocket_connect("/v1/replan/ws") as first:
            first.send_json(_session_start(171))
            assert first.receive_json()["type"] == "plan"
            with small.websocket_connect("/v1/replan/ws") as second:
                second.send_json(_session_start(172))
                assert second.receive_json()["type"] == "plan"
                with small.websocket_connect("/v1/replan/ws") as third:
                    third.send_json(_session_start(173))
                    refused = third.receive_json()
                    assert refused["type"] == "error", refused
                    assert refused["problem"]["code"] == "map_memory_full"
                    assert refused["problem"]["status"] == 503
                    cached = {id(cache.get(key).city) for key in cache.keys()}
                    live = {id(m) for m in _live_maps(widths)}
                    assert live <= cached and len(live) == 2  # the cache's, nothing else
                    assert cache.current_bytes <= cache.max_bytes
            with small.websocket_connect("/v1/replan/ws") as fourth:  # the second gave it back
                fourth.send_json(_session_start(174))
                assert fourth.receive_json()["type"] == "plan"
        assert cache.held_bytes == 0
        cached = {id(cache.get(key).city) for key in cache.keys()}
        assert {id(m) for m in _live_maps(widths)} <= cached
        assert cache.current_bytes <= cache.max_bytes


def _held_until_its_deadline(deadline):
    """Hold the step, checking its deadline, for at most 20 s (far past the one under test)."""
    for _ in range(2_000):
        deadline.check("held")
        threading.Event().wait(0.01)


class _SlowSession(sessions.ReplanSession):
    """A session whose first plan (``slow="start"``) or position step waits out its deadline."""

    slow = "start"

    def __init__(self, problem, *args, **kwargs):
        if self.slow == "start":
            _held_until_its_deadline(problem.deadline)
        super().__init__(problem, *args, **kwargs)

    def update_uav(self, t_s, position):
        _held_until_its_deadline(self.problem.deadline)
        return super().update_uav(t_s, position)


@pytest.mark.parametrize("slow", ["start", "position"])
def test_each_step_has_the_planning_deadline_not_the_session_s(make_client, monkeypatch, slow):
    """A step that outlasts planning_deadline_s is a planning_timeout error; the session goes on."""
    monkeypatch.setattr(_SlowSession, "slow", slow)
    monkeypatch.setattr(sessions, "ReplanSession", _SlowSession)
    with make_client(planning_deadline_s=0.3, stream_deadline_s=600) as client:
        with client.websocket_connect("/v1/replan/ws") as ws:
            ws.send_json(START_MESSAGE)
            if slow == "position":
                assert ws.receive_json()["type"] == "plan"
                ws.send_json({"type": "position", "t": 1.0, "position": [12.0, 50.0]})
            reply = ws.receive_json()
            assert reply["type"] == "error", reply
            assert reply["problem"]["code"] == "planning_timeout"
            assert "deadline of 0.3 s" in reply["problem"]["detail"]
            ws.send_json({"type": "ping"})
            assert ws.receive_json() == {"type": "pong"}


def _far_track(name, x):
    samples = [{"t": float(k), "position": [x, 95.0]} for k in range(1_000)]
    return {"id": name, "radius_m": 1.0, "samples": samples}


LARGE_START = {**START_MESSAGE, "moving_obstacles": [_far_track("a", 50.0), _far_track("b", 150.0)]}


def _held_messages(monkeypatch, hold_s=30.0):
    """Hold each large message's parsing until ``release``, ``hold_s`` at most."""
    from service.routes import replan_ws

    started, release = threading.Event(), threading.Event()
    real = replan_ws.json_body

    def held(text):
        started.set()
        release.wait(hold_s)
        return real(text)

    monkeypatch.setattr(replan_ws, "json_body", held)
    return started, release


def test_a_large_message_is_validated_off_the_loop_as_a_step(make_client, monkeypatch):
    import json

    from service.app.validation import LARGE_BODY_BYTES

    assert len(json.dumps(LARGE_START)) > LARGE_BODY_BYTES
    started, release = _held_messages(monkeypatch)
    with make_client() as client:
        with client.websocket_connect("/v1/replan/ws") as ws:
            ws.send_json(LARGE_START)
            try:
                assert started.wait(30)
                assert client.get("/livez").status_code == 200  # the loop is not validating
                assert client.app.state.runtime.work.in_flight == 1  # a step, with its place
            finally:
                release.set()
            assert ws.receive_json()["type"] == "plan"
            ws.send_json({**LARGE_START, "start": [10.0, "fifty"]})
            error = ws.receive_json()
            assert error["problem"]["code"] == "validation_error"
            assert error["problem"]["field"] == "start[1]"


def test_a_large_message_validated_past_the_step_s_deadline_is_a_timeout(make_client, monkeypatch):
    _held_messages(monkeypatch, hold_s=1.0)  # 1 s of validation, a deadline of 0.2 s
    with make_client(planning_deadline_s=0.2) as client:
        with client.websocket_connect("/v1/replan/ws") as ws:
            ws.send_json(LARGE_START)
            reply = ws.receive_json()
            assert reply["problem"]["code"] == "planning_timeout", reply
            assert "(during validating the message)" in reply["problem"]["detail"]
            ws.send_json({"type": "ping"})
            assert ws.receive_json() == {"type": "pong"}


def test_a_session_with_a_vertical_envelope_carries_z_on_its_plans_waypoints(client):
    envelope = {"altitude": {"min_m": 20, "max_m": 60, "cruise_m": 45}}
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json({**START_MESSAGE, "uav": envelope})
        first = ws.receive_json()
        assert first["type"] == "plan"
        assert {w["z"] for w in first["plan"]["waypoints"]} == {45.0}
        for t, x in ((0.0, 150.0), (1.0, 146.0)):  # head-on down the line, as above
            ws.send_json(
                {"type": "observation", "obstacle_id": "uav-9", "radius_m": 1.0, "t": t,
                 "position": [x, 50.0]}
            )  # fmt: skip
        ws.send_json({"type": "ping"})
        replies = []
        while (reply := ws.receive_json())["type"] != "pong":
            replies.append(reply)
        assert replies and replies[-1]["type"] == "replan"
        assert {w["z"] for w in replies[-1]["plan"]["waypoints"]} == {45.0}
    with client.websocket_connect("/v1/replan/ws") as ws:
        assert all("z" not in w for w in _start(ws)["plan"]["waypoints"])  # flat: as before
