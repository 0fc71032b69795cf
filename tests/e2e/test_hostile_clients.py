"""Hostile clients against uvicorn under a memory limit: they hold no planning place.

A client that goes away has its work cancelled; ten connections that send the headers and
then trickle their body (from another loopback address, another client) and ten realtime
streams that wait between their events hold none, and meanwhile a plan on the demo map is
answered 200 and ``/readyz`` stays 200. Every wait is on a metric, polled with a bound
(:func:`tests.e2e.limited_server.until`).
"""

from __future__ import annotations

import json
import re
import socket
from contextlib import ExitStack
from pathlib import Path

import httpx

from tests.e2e.limited_server import DEADLINE_S, MARGIN_S, maze, metric, until

IN_FLIGHT = "skyroute_planning_in_flight"
CANCELLED = 'skyroute_rejections_total{code="cancelled"}'


def test_a_client_that_goes_away_has_its_work_cancelled(limited_server):
    """A batch of 100 plans on a maze no other test has built: far more work than its deadline.

    It is not done before the client leaves: alone it runs into its 3 s deadline (as the in-time
    test's batch does), and the client leaves as soon as the gauge shows it in flight. So the
    only way it ends early is the cancellation; every wait is on a metric, and bounded.
    """
    base, _ = limited_server
    port = int(base.rsplit(":", 1)[1])
    pairs = [{"start": [5, 5], "goal": [1995, 1995 - i]} for i in range(100)]
    body = json.dumps({"map": maze(first_x=30), "pairs": pairs}).encode()
    cancelled_before = metric(base, CANCELLED)
    with socket.create_connection(("127.0.0.1", port), timeout=10) as connection:
        connection.sendall(
            b"POST /v1/plan/batch HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
            + f"Content-Length: {len(body)}\r\n\r\n".encode()
            + body
        )
        until(lambda: metric(base, IN_FLIGHT) >= 1, "the batch was never seen in flight")
    until(
        lambda: metric(base, CANCELLED) > cancelled_before,
        "the work of a client that went away was not cancelled",
        bound_s=DEADLINE_S + MARGIN_S,
    )
    until(lambda: metric(base, IN_FLIGHT) == 0, "the cancelled batch kept its place")


HOSTILE_CLIENTS = 10
PER_CLIENT = 4  # the default max_pending_bodies_per_client
ATTACKER = "127.0.0.2"  # loopback answers on all of 127/8: another client to the service
DEMO_PLAN = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}


def _status_of(connection: socket.socket) -> int:
    head = b""
    while b"\r\n" not in head:
        chunk = connection.recv(4096)
        assert chunk, "the connection closed without an answer"
        head += chunk
    return int(head.split(b" ", 2)[1])


def _held_or_refused(base: str) -> float:
    """Requests the server holds (body pending, or admitted) or refused as too many."""
    held = ("skyroute_request_bodies_pending", "skyroute_planning_in_flight")
    refused = 'skyroute_rejections_total{code="too_many_requests"}'
    return sum(metric(base, name) for name in (*held, refused))


def _the_service_still_plans(base: str) -> None:
    plan = httpx.post(f"{base}/v1/plan", json=DEMO_PLAN, timeout=60)
    assert plan.status_code == 200, plan.text[:300]
    assert httpx.get(f"{base}/readyz", timeout=10).status_code == 200


def test_bodies_that_trickle_in_hold_no_planning_place(limited_server):
    """Ten connections of one client send the headers of a 100 kB plan and one byte."""
    base, _ = limited_server
    port = int(base.rsplit(":", 1)[1])
    head = (
        b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        b"Content-Length: 100000\r\n\r\n{"
    )
    with ExitStack() as stack:
        slow = []
        for _ in range(HOSTILE_CLIENTS):
            connection = socket.create_connection(
                ("127.0.0.1", port), timeout=30, source_address=(ATTACKER, 0)
            )
            stack.enter_context(connection)
            connection.sendall(head)
            slow.append(connection)
        until(lambda: _held_or_refused(base) == HOSTILE_CLIENTS, "not every slow body arrived")
        _the_service_still_plans(base)
        assert metric(base, "skyroute_request_bodies_pending") == PER_CLIENT
        # beyond the bound per client: 429 at once; the others 408 after body_read_timeout_s
        statuses = sorted(_status_of(connection) for connection in slow)
    assert statuses == [408] * PER_CLIENT + [429] * (HOSTILE_CLIENTS - PER_CLIENT)
    assert metric(base, "skyroute_request_bodies_pending") == 0


def _realtime_flight() -> bytes:
    text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    block = re.search(r"curl -N [^\n]*/v1/replan/stream.*?-d '(\{.*?\})'", text, re.S)
    assert block, "the README has no curl -N example of /v1/replan/stream"
    body = json.loads(block.group(1))
    body["simulation"]["realtime"] = True  # the README's flight paced: 141 s of waiting
    return json.dumps(body).encode()


def test_streams_that_wait_between_events_hold_no_planning_place(limited_server):
    base, _ = limited_server
    port = int(base.rsplit(":", 1)[1])
    body = _realtime_flight()
    request = (
        b"POST /v1/replan/stream HTTP/1.1\r\nHost: x\r\nContent-Type: application/json"
        + f"\r\nContent-Length: {len(body)}\r\n\r\n".encode()
        + body
    )
    with ExitStack() as stack:
        for _ in range(HOSTILE_CLIENTS):
            connection = stack.enter_context(socket.create_connection(("127.0.0.1", port), 60))
            connection.sendall(request)
            received = b""
            while b"event: plan" not in received:
                chunk = connection.recv(65536)
                assert chunk, received[:300]
                received += chunk
            assert received.startswith(b"HTTP/1.1 200"), received[:300]
        _the_service_still_plans(base)
        assert metric(base, "skyroute_replan_streams_open") == HOSTILE_CLIENTS
    until(lambda: metric(base, "skyroute_replan_streams_open") == 0, "the streams went on")
