"""The issue's hostile requests against uvicorn under a memory limit: bounded memory and time.

Issue 20's hostile extents too: a volume past F3548's 10,000 vertices, 200 volumes at once or
one after another, a circle of 10,000 km, a polygon round the world, a query over them.

The server runs with an address-space limit (RLIMIT_AS) as a safety net, a 64 MiB cache and a
3 s deadline. Each request must be answered (never a 500, never a dropped connection) within
its deadline plus a margin, and the server's peak RSS must stay within the cache budget plus
512 MiB of its RSS after warm-up. A client that goes away has its work cancelled. Hostile
clients hold no planning place: ten connections that send the headers and then trickle their
body (from another loopback address, another client), ten realtime streams that wait between
their events; meanwhile a plan on the demo map is answered 200 and ``/readyz`` stays 200.
"""

from __future__ import annotations

import json
import math
import re
import resource
import socket
import subprocess
import time
from collections.abc import Iterator
from contextlib import ExitStack
from pathlib import Path

import httpx
import pytest

CACHE_BYTES = 64 * 1024 * 1024
DEADLINE_S = 3.0
# The bound is deadline + 1 s (bench/suites/service.py measures it); here a loose bound
# that catches a request the deadline does not stop, on two cores shared with other work.
MARGIN_S = 5.0
ADDRESS_SPACE = 12 * 1024**3  # numba and BLAS reserve a lot of address space; RSS is checked


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))


def _status_kib(pid: int, field: str) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise AssertionError(f"{field} not in /proc/{pid}/status")


@pytest.fixture(scope="module")
def limited_server(start_uvicorn_process) -> Iterator[tuple[str, subprocess.Popen[bytes]]]:
    env = {
        "SKYROUTE_CACHE_BYTES": str(CACHE_BYTES),
        "SKYROUTE_PLANNING_DEADLINE_S": str(DEADLINE_S),
        "SKYROUTE_PLANNING_THREADS": "2",
    }
    with start_uvicorn_process(env, preexec_fn=_limit_memory) as (base, process):
        yield base, process


def _triangle(size_m: float) -> list[list[float]]:
    return [[-size_m, -size_m], [size_m, -size_m], [0, size_m]]


def _maze(first_x: int = 20) -> dict:
    """98 walls of 2 km, alternately open at the bottom and the top: a 194 km path."""
    walls = [{"polygon": [[x, 0 if k % 2 else 8], [x + 2, 0 if k % 2 else 8],
                          [x + 2, 1992 if k % 2 else 2000], [x, 1992 if k % 2 else 2000]]}
             for k, x in enumerate(range(first_x, first_x + 1960, 20))]  # fmt: skip
    return {"bounds": [0, 0, 2000, 2000], "obstacles": walls}


def _hostile_requests() -> list[tuple[str, str, dict]]:
    world = [[-170, -80], [0, -80], [170, -80], [170, 80], [0, 80], [-170, 80], [-170, -80]]
    slivers_40 = [{"polygon": [[0, 50 * i], [2000, 50 * i + 20], [2000, 50 * i + 20.05]]}
                  for i in range(40)]  # fmt: skip
    slivers_20k = [{"polygon": [[0, i * 0.1], [2000, i * 0.1 + 1], [2000, i * 0.1 + 1.01]]}
                   for i in range(20_000)]  # fmt: skip
    maze = _maze()
    return [
        ("triangle 1e6 m", "/v1/maps",
         {"bounds": [0, 0, 100, 100], "obstacles": [{"polygon": _triangle(1e6)}]}),
        ("triangle 1e7 m at 0.1 m", "/v1/maps",
         {"bounds": [0, 0, 100, 100], "resolution_m": 0.1,
          "obstacles": [{"polygon": _triangle(1e7)}]}),
        ("tiny bbox, world polygon", "/v1/maps",
         {"type": "FeatureCollection", "bbox": [9.99, 53.55, 9.992, 53.552],
          "features": [{"type": "Feature", "properties": {},
                        "geometry": {"type": "Polygon", "coordinates": [world]}}]}),
        ("40 slivers over 2 km", "/v1/maps",
         {"bounds": [0, 0, 2000, 2000], "obstacles": slivers_40}),
        ("20,000 slivers", "/v1/maps", {"bounds": [0, 0, 2000, 2000], "obstacles": slivers_20k}),
        ("2 km maze", "/v1/plan", {"map": maze, "start": [5, 5], "goal": [1995, 1995],
                                  "compare": ["astar", "apf"]}),
        ("batch of 100 on the maze", "/v1/plan/batch",
         {"map": maze, "pairs": [{"start": [5, 5], "goal": [1995, 1995 - i]} for i in range(100)]}),
    ]  # fmt: skip


def test_hostile_requests_are_answered_in_time_within_memory(limited_server):
    base, process = limited_server
    baseline_kib = _status_kib(process.pid, "VmRSS")
    with httpx.Client(base_url=base, timeout=60) as client:
        for name, path, body in _hostile_requests():
            started = time.monotonic()
            response = client.post(path, json=body)
            elapsed = time.monotonic() - started
            assert response.status_code < 500 or response.json()["code"] == "overloaded", (
                name, response.text[:300])  # fmt: skip
            assert elapsed <= DEADLINE_S + MARGIN_S, (name, elapsed, response.text[:200])
            print(f"{name}: {response.status_code} in {elapsed:.2f} s")  # shown with -s
        assert client.get("/livez").status_code == 200
    peak_kib = _status_kib(process.pid, "VmHWM")
    growth = (peak_kib - baseline_kib) * 1024
    print(f"peak RSS {peak_kib / 1024:.0f} MiB, {growth / 2**20:.0f} MiB over the warm server")
    assert growth <= CACHE_BYTES + 512 * 1024**2, f"RSS grew by {growth / 2**20:.0f} MiB"


def _metric(base: str, name: str) -> float:
    text = httpx.get(f"{base}/metrics", timeout=10).text
    found = re.search(rf"^{re.escape(name)} ([0-9.e+-]+)$", text, re.MULTILINE)
    return float(found.group(1)) if found else 0.0


def _until(condition, what: str, bound_s: float = 30.0) -> None:
    until = time.monotonic() + bound_s
    while not condition():
        assert time.monotonic() < until, what
        time.sleep(0.02)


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
    body = json.dumps({"map": _maze(first_x=30), "pairs": pairs}).encode()
    cancelled_before = _metric(base, CANCELLED)
    with socket.create_connection(("127.0.0.1", port), timeout=10) as connection:
        connection.sendall(
            b"POST /v1/plan/batch HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
            + f"Content-Length: {len(body)}\r\n\r\n".encode()
            + body
        )
        _until(lambda: _metric(base, IN_FLIGHT) >= 1, "the batch was never seen in flight")
    _until(
        lambda: _metric(base, CANCELLED) > cancelled_before,
        "the work of a client that went away was not cancelled",
        bound_s=DEADLINE_S + MARGIN_S,
    )
    _until(lambda: _metric(base, IN_FLIGHT) == 0, "the cancelled batch kept its place")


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
    return sum(_metric(base, name) for name in (*held, refused))


def _the_service_still_plans(base: str) -> None:
    plan = httpx.post(f"{base}/v1/plan", json=DEMO_PLAN, timeout=60)
    assert plan.status_code == 200, plan.text[:300]
    assert httpx.get(f"{base}/readyz", timeout=10).status_code == 200


def test_bodies_that_trickle_in_hold_no_planning_place(limited_server):
    """Ten connections of one client send the headers of a 100 kB plan and one byte."""
    base, _ = limited_server
    port = int(base.rsplit(":", 1)[1])
    head = (b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
            b"Content-Length: 100000\r\n\r\n{")  # fmt: skip
    with ExitStack() as stack:
        slow = []
        for _ in range(HOSTILE_CLIENTS):
            connection = socket.create_connection(
                ("127.0.0.1", port), timeout=30, source_address=(ATTACKER, 0)
            )
            stack.enter_context(connection)
            connection.sendall(head)
            slow.append(connection)
        _until(lambda: _held_or_refused(base) == HOSTILE_CLIENTS, "not every slow body arrived")
        _the_service_still_plans(base)
        assert _metric(base, "skyroute_request_bodies_pending") == PER_CLIENT
        # beyond the bound per client: 429 at once; the others 408 after body_read_timeout_s
        statuses = sorted(_status_of(connection) for connection in slow)
    assert statuses == [408] * PER_CLIENT + [429] * (HOSTILE_CLIENTS - PER_CLIENT)
    assert _metric(base, "skyroute_request_bodies_pending") == 0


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
    request = (b"POST /v1/replan/stream HTTP/1.1\r\nHost: x\r\nContent-Type: application/json"
               + f"\r\nContent-Length: {len(body)}\r\n\r\n".encode() + body)  # fmt: skip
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
        assert _metric(base, "skyroute_replan_streams_open") == HOSTILE_CLIENTS
    _until(lambda: _metric(base, "skyroute_replan_streams_open") == 0, "the streams went on")


LON0, LAT0 = 9.9937, 53.5511  # the georeferenced map's origin: extents are WGS84


def _ring(radius_deg: float, vertices: int) -> list[dict]:
    """A polygon of ``vertices`` round the map's centre (100 m east and north of its origin)."""
    lon, lat = LON0 + 0.0015, LAT0 + 0.0009
    turns = [2 * math.pi * k / vertices for k in range(vertices)]
    return [
        {"lng": lon + radius_deg * math.cos(t), "lat": lat + 0.6 * radius_deg * math.sin(t)}
        for t in turns
    ]


def _extent(shape: dict, start_s: float, end_s: float) -> dict:
    stamp = "%Y-%m-%dT%H:%M:%SZ"
    return {
        "volume": {
            **shape,
            "altitude_lower": {"value": 0, "reference": "W84", "units": "M"},
            "altitude_upper": {"value": 120, "reference": "W84", "units": "M"},
        },
        "time_start": {"value": time.strftime(stamp, time.gmtime(start_s)), "format": "RFC3339"},
        "time_end": {"value": time.strftime(stamp, time.gmtime(end_s)), "format": "RFC3339"},
    }


def _hostile_extents() -> list[tuple[str, str, dict]]:
    now = time.time() + 60
    polygon = {"outline_polygon": {"vertices": _ring(0.001, 49)}}
    too_many = {"outline_polygon": {"vertices": _ring(0.001, 10_001)}}
    return [
        ("one volume of 10,001 vertices", "intents",
         {"extents": [_extent(too_many, now, now + 60)]}),
        ("200 volumes of 49 vertices at once", "intents",
         {"extents": [_extent(polygon, now, now + 600) for _ in range(200)]}),
        ("200 volumes of 49 vertices one after the other", "intents",
         {"extents": [_extent(polygon, now + 10 * k, now + 10 * k + 15) for k in range(200)]}),
        ("a circle of 10,000 km", "intents",
         {"extents": [_extent({"outline_circle": {"center": {"lng": LON0, "lat": LAT0},
                                                  "radius": {"value": 1e7, "units": "M"}}},
                              now, now + 60)]}),
        ("a polygon round the world", "intents",
         {"extents": [_extent({"outline_polygon": {"vertices": [
             {"lng": -170, "lat": -80}, {"lng": 170, "lat": -80}, {"lng": 170, "lat": 80},
             {"lng": -170, "lat": 80}]}}, now, now + 60)]}),
        ("a query of the map for 100 minutes", "intents/query",
         {"area_of_interest": _extent(polygon, now, now + 6000)}),
    ]  # fmt: skip


def test_hostile_extents_are_answered_in_time_within_memory(limited_server):
    base, process = limited_server
    baseline_kib = _status_kib(process.pid, "VmRSS")
    with httpx.Client(base_url=base, timeout=60) as client:
        body = {"bounds": [0, 0, 200, 200], "obstacles": [], "origin": {"lon": LON0, "lat": LAT0}}
        map_id = client.post("/v1/maps", json=body).json()["map_id"]
        statuses = {}
        for name, path, request in _hostile_extents():
            started = time.monotonic()
            response = client.post(f"/v1/airspace/{map_id}/{path}", json=request)
            elapsed = time.monotonic() - started
            assert response.status_code < 500, (name, response.text[:300])
            assert elapsed <= DEADLINE_S + MARGIN_S, (name, elapsed)
            statuses[name] = (response.status_code, response.json().get("code"))
            print(f"{name}: {response.status_code} in {elapsed:.2f} s")  # shown with -s
        assert client.get(f"/v1/airspace/{map_id}/intents").status_code == 200
        assert client.get("/livez").status_code == 200
    assert statuses["one volume of 10,001 vertices"][0] == 422  # the schema's vertex bound
    assert statuses["a polygon round the world"][0] == 422
    assert statuses["200 volumes of 49 vertices at once"][0] == 201
    peak_kib = _status_kib(process.pid, "VmHWM")
    growth = (peak_kib - baseline_kib) * 1024
    assert growth <= CACHE_BYTES + 512 * 1024**2, f"RSS grew by {growth / 2**20:.0f} MiB"
