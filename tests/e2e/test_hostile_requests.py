"""The issue's hostile requests against uvicorn under a memory limit: bounded memory and time.

Issue 20's hostile extents too: a volume past F3548's 10,000 vertices, 200 volumes at once or
one after another, a circle of 10,000 km, a polygon round the world, a query over them.

The server (:mod:`tests.e2e.limited_server`) runs under an address-space limit, with a 64 MiB
cache and a 3 s deadline. Each request must be answered (never a 500, never a dropped
connection) within its deadline plus a margin, and the server's peak RSS must stay within the
cache budget plus 512 MiB of its RSS after warm-up. The clients that hold on (a body that
trickles, a stream that waits, a client that leaves) are test_hostile_clients.py's.
"""

from __future__ import annotations

import math
import time

import httpx

from tests.e2e.limited_server import CACHE_BYTES, DEADLINE_S, MARGIN_S, status_kib
from tests.e2e.limited_server import maze as maze_of


def _triangle(size_m: float) -> list[list[float]]:
    return [[-size_m, -size_m], [size_m, -size_m], [0, size_m]]


def _hostile_requests() -> list[tuple[str, str, dict]]:
    world = [[-170, -80], [0, -80], [170, -80], [170, 80], [0, 80], [-170, 80], [-170, -80]]
    slivers_40 = [
        {"polygon": [[0, 50 * i], [2000, 50 * i + 20], [2000, 50 * i + 20.05]]} for i in range(40)
    ]
    slivers_20k = [
        {"polygon": [[0, i * 0.1], [2000, i * 0.1 + 1], [2000, i * 0.1 + 1.01]]}
        for i in range(20_000)
    ]
    maze = maze_of()
    return [
        (
            "triangle 1e6 m",
            "/v1/maps",
            {"bounds": [0, 0, 100, 100], "obstacles": [{"polygon": _triangle(1e6)}]},
        ),
        (
            "triangle 1e7 m at 0.1 m",
            "/v1/maps",
            {
                "bounds": [0, 0, 100, 100],
                "resolution_m": 0.1,
                "obstacles": [{"polygon": _triangle(1e7)}],
            },
        ),
        (
            "tiny bbox, world polygon",
            "/v1/maps",
            {
                "type": "FeatureCollection",
                "bbox": [9.99, 53.55, 9.992, 53.552],
                "features": [
                    {
                        "type": "Feature",
                        "properties": {},
                        "geometry": {"type": "Polygon", "coordinates": [world]},
                    }
                ],
            },
        ),
        (
            "40 slivers over 2 km",
            "/v1/maps",
            {"bounds": [0, 0, 2000, 2000], "obstacles": slivers_40},
        ),
        ("20,000 slivers", "/v1/maps", {"bounds": [0, 0, 2000, 2000], "obstacles": slivers_20k}),
        (
            "2 km maze",
            "/v1/plan",
            {"map": maze, "start": [5, 5], "goal": [1995, 1995], "compare": ["astar", "apf"]},
        ),
        (
            "batch of 100 on the maze",
            "/v1/plan/batch",
            {
                "map": maze,
                "pairs": [{"start": [5, 5], "goal": [1995, 1995 - i]} for i in range(100)],
            },
        ),
    ]


def test_hostile_requests_are_answered_in_time_within_memory(limited_server):
    base, process = limited_server
    baseline_kib = status_kib(process.pid, "VmRSS")
    with httpx.Client(base_url=base, timeout=60) as client:
        for name, path, body in _hostile_requests():
            started = time.monotonic()
            response = client.post(path, json=body)
            elapsed = time.monotonic() - started
            assert response.status_code < 500 or response.json()["code"] == "overloaded", (
                name,
                response.text[:300],
            )
            assert elapsed <= DEADLINE_S + MARGIN_S, (name, elapsed, response.text[:200])
            print(f"{name}: {response.status_code} in {elapsed:.2f} s")  # shown with -s
        assert client.get("/livez").status_code == 200
    peak_kib = status_kib(process.pid, "VmHWM")
    growth = (peak_kib - baseline_kib) * 1024
    print(f"peak RSS {peak_kib / 1024:.0f} MiB, {growth / 2**20:.0f} MiB over the warm server")
    assert growth <= CACHE_BYTES + 512 * 1024**2, f"RSS grew by {growth / 2**20:.0f} MiB"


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
        (
            "one volume of 10,001 vertices",
            "intents",
            {"extents": [_extent(too_many, now, now + 60)]},
        ),
        (
            "200 volumes of 49 vertices at once",
            "intents",
            {"extents": [_extent(polygon, now, now + 600) for _ in range(200)]},
        ),
        (
            "200 volumes of 49 vertices one after the other",
            "intents",
            {"extents": [_extent(polygon, now + 10 * k, now + 10 * k + 15) for k in range(200)]},
        ),
        (
            "a circle of 10,000 km",
            "intents",
            {
                "extents": [
                    _extent(
                        {
                            "outline_circle": {
                                "center": {"lng": LON0, "lat": LAT0},
                                "radius": {"value": 1e7, "units": "M"},
                            }
                        },
                        now,
                        now + 60,
                    )
                ]
            },
        ),
        (
            "a polygon round the world",
            "intents",
            {
                "extents": [
                    _extent(
                        {
                            "outline_polygon": {
                                "vertices": [
                                    {"lng": -170, "lat": -80},
                                    {"lng": 170, "lat": -80},
                                    {"lng": 170, "lat": 80},
                                    {"lng": -170, "lat": 80},
                                ]
                            }
                        },
                        now,
                        now + 60,
                    )
                ]
            },
        ),
        (
            "a query of the map for 100 minutes",
            "intents/query",
            {"area_of_interest": _extent(polygon, now, now + 6000)},
        ),
    ]


def test_hostile_extents_are_answered_in_time_within_memory(limited_server):
    base, process = limited_server
    baseline_kib = status_kib(process.pid, "VmRSS")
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
    peak_kib = status_kib(process.pid, "VmHWM")
    growth = (peak_kib - baseline_kib) * 1024
    assert growth <= CACHE_BYTES + 512 * 1024**2, f"RSS grew by {growth / 2**20:.0f} MiB"
