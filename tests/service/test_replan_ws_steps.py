"""WS /v1/replan/ws: the bounds of each step, its map in the cache and its own deadline.

Session maps stay within the cache's budget and a closed session keeps none; each step has the
planning deadline, not the session's; a large message is validated off the event loop, as a
step with its place and its deadline.
"""

from __future__ import annotations

import gc
import threading

import pytest

from planner import PlanningMap, build_map
from service.flows import sessions
from service.maps.cache import estimate_bytes
from tests.service.ws_session import START_MESSAGE


def _map_of_width(width: int) -> dict[str, object]:
    """An open map of its own size (so its planning map is known by its bounds)."""
    return {"bounds": [0, 0, width, 61], "resolution_m": 1.0, "obstacles": []}


def _session_start(width: int) -> dict[str, object]:
    return {
        "type": "start",
        "map": _map_of_width(width),
        "start": [5.0, 30.0],
        "goal": [width - 5.0, 30.0],
    }


def _live_maps(widths: set[int]) -> list[object]:
    """The planning maps of these widths that anything in the process still refers to."""
    gc.collect()
    return [
        o for o in gc.get_objects() if isinstance(o, PlanningMap) and o.world.bounds.max_x in widths
    ]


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
