"""Many processes, one state: uvicorn with two workers, and two replicas on one redis-server.

Maps registered on any process plan on every other one from the first request (never 404).
"""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest

from bench.service_suite import Server, start_server

TIMEOUT_S = 60.0


def _url(server: Server) -> str:
    return f"http://{server.host}:{server.port}"


@pytest.fixture(scope="module")
def replicas(redis_url) -> Iterator[tuple[Server, Server]]:
    """Two single-worker uvicorn processes sharing one redis-server."""
    env = {"SKYROUTE_REDIS_URL": redis_url}
    with start_server(1, env) as first, start_server(1, env) as second:
        yield first, second


@pytest.fixture(scope="module")
def two_workers(tmp_path_factory) -> Iterator[Server]:
    """One uvicorn with two worker processes on the embedded store (a fresh state folder)."""
    state = tmp_path_factory.mktemp("state")
    with start_server(2, {"SKYROUTE_STATE_DIR": str(state)}) as server:
        yield server


def _map(size: float, tower: float) -> dict:
    lo, hi = size / 2 - tower, size / 2 + tower
    polygon = [[lo, lo], [hi, lo], [hi, hi], [lo, hi]]
    return {"bounds": [0, 0, size, size], "obstacles": [{"id": "tower", "polygon": polygon}]}


def _plan(server: Server, map_id: str, size: float) -> httpx.Response:
    body = {"map_id": map_id, "start": [3, 3], "goal": [size - 3, size - 4]}
    return httpx.post(f"{_url(server)}/v1/plan", json=body, timeout=TIMEOUT_S)


def test_two_workers_never_answer_404_for_a_registered_map(two_workers):
    """Fresh connections until the other worker answers; every answer is 200 on the way.

    Each worker reports its own ``build_ms``: a different one is the other worker, which built
    the map from the store at its first request for it.
    """
    body = _map(120, 15)
    registered = httpx.post(f"{_url(two_workers)}/v1/maps", json=body, timeout=TIMEOUT_S)
    assert registered.status_code == 201
    map_id, built_ms = registered.json()["map_id"], registered.json()["build_ms"]
    assert _plan(two_workers, map_id, 120).status_code == 200
    builds = set()
    for _ in range(200):
        answer = httpx.get(f"{_url(two_workers)}/v1/maps/{map_id}", timeout=TIMEOUT_S)
        assert answer.status_code == 200, answer.text
        builds.add(answer.json()["build_ms"])
        if builds - {built_ms}:
            break
    assert builds - {built_ms}, "the second worker never answered"
    assert _plan(two_workers, map_id, 120).status_code == 200


def test_a_map_registered_on_one_replica_plans_on_the_other_at_once(replicas):
    first, second = replicas
    for origin, other, size in ((first, second, 110), (second, first, 130)):
        registered = httpx.post(f"{_url(origin)}/v1/maps", json=_map(size, 12), timeout=TIMEOUT_S)
        assert registered.status_code == 201
        map_id = registered.json()["map_id"]
        planned = _plan(other, map_id, size)
        assert planned.status_code == 200, planned.text
        assert planned.json()["reached"] and planned.json()["map_id"] == map_id
        document = httpx.get(f"{_url(other)}/v1/maps/{map_id}", timeout=TIMEOUT_S)
        assert document.status_code == 200 and document.json()["map_id"] == map_id
