"""uvicorn on a broken store: a state file of garbage, or removed under two workers; Redis down.

None stops the service: ``/livez`` stays 200 and the demo map plans, ``/readyz`` answers 503
``store_unavailable`` with the reason while the store cannot be used (and 200 again once
Redis is back), and what needs the store answers 503 ``store_unavailable``. The issue's two
workers (the file removed, one worker restarted on a new one) never accept two conflicting
intents nor list two different sets: the worker left on the removed file refuses. The servers
on a hostile state file run under an address-space limit, as the other hostile-input tests do.
"""

from __future__ import annotations

import os
import resource
import signal
import time
from collections import Counter
from contextlib import ExitStack
from pathlib import Path

import httpx
import pytest

from bench.common.redis_server import redis_available, start_redis
from bench.common.service_process import start_server
from bench.suites.replica_race import post_all, radial_intent

ADDRESS_SPACE = 12 * 1024**3  # numba and BLAS reserve a lot of address space
WAIT_S = 120.0  # for the warm-up on a loaded machine; each wait ends as soon as it is met
DEMO_PLAN = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))


def _intent() -> dict:
    points = [{"x": 8, "y": 8, "t": 0}, {"x": 8, "y": 200, "t": 48}]
    return {"waypoints": points, "departure_at": time.time() + 60}


def _until(answer, met) -> httpx.Response:
    """Ask again (every 0.1 s, ``WAIT_S`` at most) until the answer meets the condition."""
    deadline = time.monotonic() + WAIT_S
    while True:
        response = answer()
        if met(response):
            return response
        assert time.monotonic() < deadline, response.text
        time.sleep(0.1)


def _store_down(response: httpx.Response) -> bool:
    return response.status_code == 503 and response.json().get("status") == "store_unavailable"


def _is_store_problem(response: httpx.Response) -> bool:
    return response.status_code == 503 and response.json()["code"] == "store_unavailable"


def test_a_state_file_of_garbage_leaves_the_service_up_and_says_why(
    start_uvicorn_process, tmp_path: Path
):
    garbage = b"\xde\xad\xbe\xef garbage, not SQLite " * 4096
    (tmp_path / "state.sqlite3").write_bytes(garbage)
    env = {"SKYROUTE_STATE_DIR": str(tmp_path)}
    with start_uvicorn_process(env, preexec_fn=_limit_memory, up_path="/livez") as (base, _):
        ready = httpx.get(f"{base}/readyz", timeout=10)
        assert _store_down(ready), ready.text
        assert "state.sqlite3 is not a SQLite database" in ready.json()["detail"]
        assert ready.headers["Retry-After"] == "2"
        planned = _until(
            lambda: httpx.post(f"{base}/v1/plan", json=DEMO_PLAN, timeout=60),
            lambda r: r.status_code != 503 or r.json()["code"] != "not_ready",  # warmed up
        )
        assert planned.status_code == 200, planned.text
        assert planned.json()["reached"]
        refused = httpx.post(f"{base}/v1/airspace/demo/intents", json=_intent(), timeout=10)
        assert _is_store_problem(refused), refused.text
        assert "is not a SQLite database" in refused.json()["detail"]
        assert httpx.get(f"{base}/livez", timeout=10).status_code == 200
        assert _store_down(httpx.get(f"{base}/readyz", timeout=10))
    assert (tmp_path / "state.sqlite3").read_bytes() == garbage


def test_readyz_follows_a_redis_server_that_stops_and_starts_again(start_uvicorn):
    missing = redis_available()
    if missing is not None:
        pytest.skip(missing)
    with ExitStack() as server, ExitStack() as redis_alive:
        url = redis_alive.enter_context(start_redis())
        port = int(url.rsplit(":", 1)[1].split("/")[0])
        base = server.enter_context(start_uvicorn(SKYROUTE_REDIS_URL=url))
        intents = f"{base}/v1/airspace/demo/intents"
        assert httpx.post(intents, json=_intent(), timeout=10).status_code == 201
        redis_alive.close()  # the redis-server stops
        down = _until(lambda: httpx.get(f"{base}/readyz", timeout=10), _store_down)
        assert "redis" in down.json()["detail"]
        assert _is_store_problem(httpx.post(intents, json=_intent(), timeout=10))
        assert httpx.post(f"{base}/v1/plan", json=DEMO_PLAN, timeout=60).status_code == 200
        redis_alive.enter_context(start_redis(port))  # and starts again on the same port
        _until(lambda: httpx.get(f"{base}/readyz", timeout=10), lambda r: r.status_code == 200)
        assert httpx.post(intents, json=_intent(), timeout=10).status_code == 201


def _workers(supervisor: int) -> list[int]:
    """The pids of a uvicorn supervisor's worker processes (not multiprocessing's tracker)."""
    found = []
    for child in Path(f"/proc/{supervisor}/task/{supervisor}/children").read_text().split():
        command = Path(f"/proc/{child}/cmdline").read_bytes()
        if b"spawn_main" in command:
            found.append(int(child))
    return found


def test_two_workers_on_a_removed_state_file_never_split(tmp_path: Path):
    """The issue's case: the file removed while serving, then one of two workers restarted."""
    with start_server(2, {"SKYROUTE_STATE_DIR": str(tmp_path)}) as server:
        base = f"http://{server.host}:{server.port}"
        (tmp_path / "state.sqlite3").unlink()
        killed = _workers(server.pid)[0]
        os.kill(killed, signal.SIGKILL)  # uvicorn starts another worker in its place
        seen: Counter[tuple[int, str]] = Counter()

        def both_answered(response: httpx.Response) -> bool:
            seen[(response.status_code, response.json().get("status", ""))] += 1
            return bool(seen[(200, "ready")] and seen[(503, "store_unavailable")])

        _until(lambda: httpx.get(f"{base}/readyz", timeout=10), both_answered)
        assert killed not in _workers(server.pid)
        body = radial_intent(0.0, time.time() + 600)  # the same intent: each conflicts
        intents = f"{base}/v1/airspace/demo/intents"
        accepted: list[str] = []
        for _ in range(3):  # a race; then one at a time until the restarted worker takes one
            answers = post_all([(server, "demo", body) for _ in range(20)])
            if not accepted:
                answers += [_until(lambda: httpx.post(intents, json=body, timeout=10), _taken)]
            outcomes = Counter((a.status_code, a.json().get("code")) for a in answers)
            assert set(outcomes) <= {(201, None), (409, "intent_conflict"), (503, _DOWN)}
            accepted += [a.json()["intent_id"] for a in answers if a.status_code == 201]
            assert len(accepted) == 1, outcomes
        for _ in range(10):
            listed = httpx.get(intents, timeout=10)
            if listed.status_code == 200:
                assert [i["intent_id"] for i in listed.json()["intents"]] == accepted
            else:
                assert _is_store_problem(listed), listed.text


_DOWN = "store_unavailable"


def _taken(response: httpx.Response) -> bool:
    """Accepted, or refused for the one accepted before: not the worker that has no store."""
    return response.status_code in (201, 409)
