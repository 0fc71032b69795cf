"""Two service replicas on one redis-server racing for one airspace: nothing lost, no conflict.

A map registered on one replica is planned on the other at its first request; then 20
pairwise-conflicting intents (straight flights through the centre of an open map) are posted at
once, split across the two. The accepted set must have no conflict and lose nothing (every 201
listed by both replicas).
"""

from __future__ import annotations

import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import httpx

from bench.common.service_process import Server
from planner import Motion, TimedPath, conflicting_pairs

__all__ = ["RaceRow", "listed_motions", "post_all", "race_intents", "radial_intent"]

TIMEOUT_S = 120.0


@dataclass(frozen=True)
class RaceRow:
    """Two replicas on one redis-server racing for the airspace."""

    intents: int
    accepted: int
    refused: int
    errors: int
    lost: int  # accepted but not listed by a replica
    accepted_conflicts: int
    first_request_status: int  # the other replica's first answer for a map registered on one
    first_request_ms: float


CENTRE, ARM_M, CROSS_S = (100.0, 100.0), 80.0, 10.0


def radial_intent(angle: float, departure_at: float) -> dict[str, Any]:
    """A straight flight through the centre of a 200 m map, there CROSS_S after departure."""
    dx, dy = ARM_M * math.cos(angle), ARM_M * math.sin(angle)
    start = {"x": CENTRE[0] - dx, "y": CENTRE[1] - dy, "t": 0.0}
    end = {"x": CENTRE[0] + dx, "y": CENTRE[1] + dy, "t": 2 * CROSS_S}
    return {"waypoints": [start, end], "departure_at": departure_at}


def _url(server: Server) -> str:
    return f"http://{server.host}:{server.port}"


def post_all(targets: list[tuple[Server, str, dict[str, Any]]]) -> list[httpx.Response]:
    """Post every intent at once (one thread each, released together), each to its replica."""
    barrier = threading.Barrier(len(targets))

    def send(target: tuple[Server, str, dict[str, Any]]) -> httpx.Response:
        server, map_id, body = target
        barrier.wait()
        return httpx.post(
            f"{_url(server)}/v1/airspace/{map_id}/intents", json=body, timeout=TIMEOUT_S
        )

    with ThreadPoolExecutor(len(targets)) as pool:
        return list(pool.map(send, targets))


def listed_motions(listed: dict[str, Any], epoch_s: float) -> list[Motion]:
    """The intents of a GET answer as motions (their stored paths, without the hold)."""
    return [
        Motion(
            i["intent_id"],
            i["radius_m"],
            i["safety_distance_m"],
            TimedPath(
                [[w["x"], w["y"]] for w in i["waypoints"]],
                [i["departure_at"] + w["t"] - epoch_s for w in i["waypoints"]],
            ),
        )
        for i in listed["intents"]
    ]


def race_intents(first: Server, second: Server, count: int = 20) -> RaceRow:
    """A map registered on one replica, planned on the other; then ``count`` racing intents."""
    open_map = {"bounds": [0, 0, 200, 200], "obstacles": []}
    registered = httpx.post(f"{_url(first)}/v1/maps", json=open_map, timeout=TIMEOUT_S)
    map_id = registered.json()["map_id"]
    started = time.perf_counter()
    body = {"map_id": map_id, "start": [5, 5], "goal": [195, 190]}
    planned = httpx.post(f"{_url(second)}/v1/plan", json=body, timeout=TIMEOUT_S)
    first_ms = (time.perf_counter() - started) * 1e3
    departure = time.time() + 3600
    bodies = [radial_intent(math.pi * k / count, departure) for k in range(count)]
    replicas = (first, second)
    answers = post_all([(replicas[k % 2], map_id, b) for k, b in enumerate(bodies)])
    accepted = {a.json()["intent_id"] for a in answers if a.status_code == 201}
    lost = 0
    conflicts = 0
    for server in replicas:
        listed = httpx.get(f"{_url(server)}/v1/airspace/{map_id}/intents", timeout=TIMEOUT_S)
        ids = {i["intent_id"] for i in listed.json()["intents"]}
        lost = max(lost, len(accepted - ids))
        conflicts = max(conflicts, len(conflicting_pairs(listed_motions(listed.json(), departure))))
    return RaceRow(
        intents=count,
        accepted=len(accepted),
        refused=sum(a.status_code == 409 for a in answers),
        errors=sum(a.status_code not in (201, 409) for a in answers),
        lost=lost,
        accepted_conflicts=conflicts,
        first_request_status=planned.status_code,
        first_request_ms=first_ms,
    )
