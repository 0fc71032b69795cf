"""The replanning flight the stream tests ask for, and its events read with an SSE client.

:func:`flight_body` is a flight across the open map with a mover that starts late (the
``LURKER``: a UAV that sees only the history must replan); :func:`stream_events` posts a body
to ``/v1/replan/stream`` and reads every event (name, id, data) with httpx-sse;
:func:`untimed` drops the figures that measure the run itself (times in milliseconds).
"""

from __future__ import annotations

from typing import Any

from httpx_sse import connect_sse

OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}

START, GOAL = [10.0, 50.0], [190.0, 50.0]
# Stands still 30 m beside the line until t = 19 s, then crosses it northwards at 5 m/s, right
# where the UAV (4 m/s) is at t = 25 s: a UAV that sees only the history learns of the motion
# at 19 s and must replan.
LURKER = {
    "id": "lurker",
    "radius_m": 2.0,
    "samples": [
        {"t": 0.0, "position": [110.0, 20.0]},
        {"t": 19.0, "position": [110.0, 20.0]},
        {"t": 35.0, "position": [110.0, 100.0]},
    ],
}

REQUIRED_M = 0.5 + 2.0 + 0.6

TIMING_KEYS = {"took_ms", "planning_ms"}


def flight_body(**extra: Any) -> dict[str, Any]:
    """The lurker's flight, with ``extra`` members replacing or adding to it."""
    return {
        "map": OPEN_MAP,
        "start": START,
        "goal": GOAL,
        "moving_obstacles": [LURKER],
        "simulation": {"dt_s": 0.5, "progress_every": 4},
        **extra,
    }


def stream_events(client, body, headers=None) -> list[tuple[str, str, dict[str, Any]]]:
    """Every event of the stream of ``body``: (name, id, data)."""
    with connect_sse(
        client, "POST", "/v1/replan/stream", json=body, headers=dict(headers or {})
    ) as source:
        assert source.response.status_code == 200, source.response.read()
        assert source.response.headers["content-type"].startswith("text/event-stream")
        return [(event.event, event.id, event.json()) for event in source.iter_sse()]


def untimed(value: Any) -> Any:
    """The value without its timing figures (``took_ms``, ``planning_ms``), at every depth."""
    if isinstance(value, dict):
        return {k: untimed(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list | tuple):
        return [untimed(v) for v in value]
    return value
