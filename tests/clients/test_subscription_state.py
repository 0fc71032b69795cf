"""A subscription's resumption, line by line: what to resume after, when to reconnect or stop.

The oracle is the SSE protocol and the service's documented stream: every event's id is what
``Last-Event-ID`` resumes after; ``shutting_down`` asks to reconnect, other errors end it.
"""

from __future__ import annotations

import json

import httpx
import pytest

from clients import errors as e
from clients.base import BaseClient
from clients.subscriptions import Expired, IntentChanged, SubscriptionState

OWN = {
    "intent_id": "i1",
    "version": 2,
    "ovn": "o" * 16,
    "departure_at": 100.0,
    "arrival_at": None,
    "expires_at": 400.0,
    "radius_m": None,
    "safety_distance_m": None,
    "waypoints": None,
    "state": "Activated",
    "priority": 0,
    "volumes": [],
    "reserved_area_time_m2s": 1.0,
    "operational_intent": None,
}


def _block(name: str, id: str | None, data: dict) -> list[str]:
    lines = [f"event: {name}"] + ([f"id: {id}"] if id is not None else [])
    return [*lines, f"data: {json.dumps(data)}", ""]


def _feed(state: SubscriptionState, lines: list[str]) -> list:
    return [event for line in lines if (event := state.take(line)) is not None]


def _state(retries: int = 2) -> SubscriptionState:
    return SubscriptionState(BaseClient("http://127.0.0.1:9", retries=retries), "m1", None)


def test_a_change_is_typed_and_the_next_connection_resumes_after_it():
    state = _state()
    change = {
        "seq": 9,
        "kind": "changed",
        "changed_at": 150.0,
        "inside": True,
        "intent": OWN,
        "airspace": None,
    }
    (event,) = _feed(state, _block("changed", "9", change))
    assert isinstance(event, IntentChanged) and (event.kind, event.seq, event.inside) == (
        "changed",
        9,
        True,
    )
    assert event.intent is not None and (event.intent.map_id, event.intent.version) == ("m1", 2)
    assert state.delay_after_break(httpx.ReadError("cut")) == pytest.approx(0.25)
    assert state.request_headers()["Last-Event-ID"] == "9"


def test_shutting_down_asks_to_reconnect_and_other_errors_raise():
    state = _state()
    problem = {"status": 503, "code": "shutting_down", "detail": "bye"}
    assert _feed(state, _block("error", None, problem)) == [] and state.reconnect
    assert "Last-Event-ID" not in state.request_headers() and not state.reconnect
    with pytest.raises(e.UnknownMapError):
        _feed(state, _block("error", None, {"status": 404, "code": "unknown_map"}))


def test_expired_ends_it_and_breaks_in_a_row_are_bounded():
    state = _state(retries=1)
    assert state.delay_after_break(httpx.ReadTimeout("quiet")) == 0.0  # not counted
    state.delay_after_break(None)  # ended early: one break
    with pytest.raises(e.StreamBrokenError):
        state.delay_after_break(None)
    (done,) = _feed(state, _block("expired", "12", {"time_end": 500.0}))
    assert isinstance(done, Expired) and state.done and state.breaks == 0
    with pytest.raises(e.RequestTimeoutError):
        state.delay_after_break(httpx.WriteTimeout("stuck"))  # not worth resuming
