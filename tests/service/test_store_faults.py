"""The state store lost while serving, or never opened: 503 store_unavailable, the rest serves.

A state file removed while serving leaves this worker on a database the others no longer
share: it refuses with 503 (never a second file), and ``/readyz`` says why. A state file that
is not a SQLite database does not stop the start: ``/livez`` is 200, the demo map plans, and
what needs the store answers 503 with the reason.
"""

from __future__ import annotations

import time

from fastapi.testclient import TestClient

from service.app.settings import Settings
from service.app.store_check import StoreCheck
from service.main import create_app

READY_TIMEOUT_S = 120.0
DEMO_PLAN = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}


def _intent() -> dict:
    points = [{"x": 8, "y": 8, "t": 0}, {"x": 8, "y": 200, "t": 48}]
    return {"waypoints": points, "departure_at": time.time() + 60}


def _assert_store_problem(answer, words: str) -> None:
    assert answer.status_code == 503, answer.text
    assert answer.headers["content-type"] == "application/problem+json"
    assert answer.json()["code"] == "store_unavailable"
    assert words in answer.json()["detail"]
    assert answer.headers["Retry-After"] == "2"


def _assert_readyz_says(client: TestClient, words: str) -> None:
    answer = client.get("/readyz")
    assert answer.status_code == 503
    assert answer.headers["content-type"] == "application/json"
    assert answer.headers["Retry-After"] == "2"
    assert answer.json()["status"] == "store_unavailable"
    assert words in answer.json()["detail"]


def test_a_state_file_removed_while_serving_is_refused_not_made_again(make_client, tmp_path):
    with make_client(state_dir=tmp_path) as client:
        runtime = client.app.state.runtime
        runtime.store_check = StoreCheck(runtime.store, interval_s=0.0)  # no answer kept
        url = "/v1/airspace/demo/intents"
        assert client.post(url, json=_intent()).status_code == 201
        (tmp_path / "state.sqlite3").unlink()
        _assert_store_problem(client.post(url, json=_intent()), "state.sqlite3 was removed")
        _assert_store_problem(client.get(url), "restart every worker against one file")
        _assert_readyz_says(client, "state.sqlite3 was removed")
        assert client.get("/livez").status_code == 200
        assert client.post("/v1/plan", json=DEMO_PLAN).status_code == 200
        assert not (tmp_path / "state.sqlite3").exists()


def test_a_state_file_that_is_not_a_database_leaves_the_service_up(tmp_path):
    garbage = b"\x00not a database\xff" * 512
    (tmp_path / "state.sqlite3").write_bytes(garbage)
    app = create_app(Settings(state_dir=tmp_path))
    with TestClient(app, raise_server_exceptions=False) as client:
        assert client.get("/livez").status_code == 200
        _assert_readyz_says(client, "state.sqlite3 is not a SQLite database")
        assert app.state.runtime.ready.wait(READY_TIMEOUT_S)  # the warm-up needs no store
        assert client.post("/v1/plan", json=DEMO_PLAN).status_code == 200
        _assert_readyz_says(client, "is not a SQLite database")
        words = "is not a SQLite database"
        _assert_store_problem(client.post("/v1/airspace/demo/intents", json=_intent()), words)
        _assert_store_problem(client.get("/v1/airspace/demo/intents"), words)
        _assert_store_problem(client.get("/v1/maps/" + "a" * 64), words)
        square = {"bounds": [0, 0, 50, 50], "obstacles": []}
        _assert_store_problem(client.post("/v1/maps", json=square), words)
    assert (tmp_path / "state.sqlite3").read_bytes() == garbage
