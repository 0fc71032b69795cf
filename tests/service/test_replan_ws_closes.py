"""WS /v1/replan/ws: when a session is closed or refused, with which code, and its API key.

Idle too long, a message over the body limit, a wrong key, a full planning queue, a shutdown
during a step: each closes with its own code; a step takes a planning place and gives it back.
"""

from __future__ import annotations

import threading

import pytest
from starlette.websockets import WebSocketDisconnect

from planner import PlanningCancelledError
from service.flows import sessions
from service.routes.replan_ws import (
    CLOSE_IDLE,
    CLOSE_OVERLOADED,
    CLOSE_SHUTTING_DOWN,
    CLOSE_TOO_BIG,
    CLOSE_UNAUTHORIZED,
    SUBPROTOCOL,
)
from tests.service.ws_session import START_MESSAGE, start_session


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
            start_session(ws)
        with locked.websocket_connect(
            "/v1/replan/ws", subprotocols=[SUBPROTOCOL, "key.sesame"]
        ) as ws:
            assert ws.accepted_subprotocol == SUBPROTOCOL
            start_session(ws)
        with locked.websocket_connect("/v1/replan/ws", headers={"X-API-Key": "sesame"}) as ws:
            start_session(ws)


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
