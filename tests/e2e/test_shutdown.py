"""End to end: SIGTERM drains uvicorn; new requests are 503 while it still accepts, streams resume.

The order of the scene is fixed by what the server reports, never by the clock: a request whose
body is still arriving keeps the drain open (the grace period and the body timeout are long),
so the socket must still accept while the test looks, and the drain ends when that body is in.
"""

from __future__ import annotations

import json
import re
import signal
import socket
import time
from contextlib import ExitStack

import httpx
from httpx_sse import connect_sse

LONG_S = "50"  # the grace period and the body timeout: far longer than the scene
OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}
# A flight of hours (180 m at 0.1 m/s in 0.05 s steps): unpaced it streams without end
NORMAL = {
    "map": OPEN_MAP,
    "start": [10.0, 50.0],
    "goal": [190.0, 50.0],
    "uav": {"speed_mps": 0.1},
    "simulation": {"dt_s": 0.05, "progress_every": 1, "max_steps": 100_000},
}
PACED = {**NORMAL, "simulation": {"realtime": True, "progress_every": 1}}  # 0.5 s per event


def _metric(base: str, name: str) -> float:
    text = httpx.get(f"{base}/metrics", timeout=10).text
    found = re.search(rf"^{re.escape(name)} ([0-9.e+-]+)$", text, re.MULTILINE)
    return float(found.group(1)) if found else 0.0


def _until(condition, what: str, bound_s: float = 30.0) -> None:
    until = time.monotonic() + bound_s
    while not condition():
        assert time.monotonic() < until, what
        time.sleep(0.02)


def _held(base: str) -> float:
    """Requests the server holds: a body still arriving, or admitted planning work."""
    return _metric(base, "skyroute_request_bodies_pending") + _metric(
        base, "skyroute_planning_in_flight"
    )


def _rest_of(events) -> list[tuple[str, str, dict]]:
    return [(event.event, event.id, event.json()) for event in events]


def test_sigterm_drains_streams_resumably_and_answers_new_requests_503(start_uvicorn_process):
    env = {"SKYROUTE_SHUTDOWN_GRACE_S": LONG_S, "SKYROUTE_BODY_READ_TIMEOUT_S": LONG_S}
    with start_uvicorn_process(env) as (base, process), ExitStack() as stack:
        port = int(base.rsplit(":", 1)[1])
        plan = json.dumps({"map_id": "demo", "start": [8, 8], "goal": [392, 388]}).encode()
        pending = stack.enter_context(socket.create_connection(("127.0.0.1", port), 60))
        pending.sendall(
            b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
            + f"Content-Length: {len(plan)}\r\n\r\n".encode()
            + plan[:5]
        )
        _until(lambda: _held(base) == 1, "the server never had the request")
        client = stack.enter_context(httpx.Client(base_url=base, timeout=60))
        streams = {}
        for name, body in (("normal", NORMAL), ("paced", PACED)):
            stream = connect_sse(client, "POST", "/v1/replan/stream", json=body)
            events = stack.enter_context(stream).iter_sse()
            first = next(events)
            assert (first.event, first.id) == ("plan", "0")
            streams[name] = events

        process.send_signal(signal.SIGTERM)
        for name, events in streams.items():
            seen = [("plan", "0", {}), *_rest_of(events)]
            (last_name, last_id, problem), before = seen[-1], seen[-2]
            assert (last_name, problem["code"]) == ("error", "shutting_down"), (name, seen[-1])
            assert last_id == before[1], (name, seen[-2:])  # resume after the last event sent
            assert f"Last-Event-ID: {last_id}" in problem["detail"]

        with httpx.Client(base_url=base, timeout=30) as late:  # a new connection: accepted
            assert late.get("/readyz").status_code == 503
            refused = late.post("/v1/plan", json=json.loads(plan))
            assert (refused.status_code, refused.json()["code"]) == (503, "shutting_down")
            assert refused.headers["Retry-After"] == "5"
        pending.sendall(plan[5:])  # the last request in flight: answered, then the drain ends
        assert pending.recv(4096).startswith(b"HTTP/1.1 503")
        process.wait(timeout=30)
