"""A map registered on one app plans on another sharing its state store, from the first request."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from service.app.settings import Settings
from service.main import create_app
from service.store import MapClaim

READY_TIMEOUT_S = 120.0  # the warm-up on a loaded machine; the wait ends when it is done


@pytest.fixture(params=["sqlite", "redis"])
def store_settings(request, tmp_path):
    if request.param == "sqlite":
        return {"state_dir": tmp_path / "state"}
    return {"redis_url": request.getfixturevalue("redis_url"), "state_dir": tmp_path / "unused"}


def test_a_map_registered_on_one_app_plans_on_the_other(make_client, square_map, store_settings):
    body = square_map(resolution_m=0.5)
    with make_client(**store_settings) as first, make_client(**store_settings) as second:
        map_id = first.post("/v1/maps", json=body).json()["map_id"]
        assert second.app.state.runtime.cache.get(map_id) is None
        planned = second.post(
            "/v1/plan", json={"map_id": map_id, "start": [5, 5], "goal": [95, 90]}
        )
        assert planned.status_code == 200 and planned.json()["reached"]
        assert second.get(f"/v1/maps/{map_id}").json()["grid"]["resolution_m"] == 0.5
        # the second app built it once and keeps it; registering it there builds nothing
        assert second.post("/v1/maps", json=body).status_code == 200


def test_an_app_on_another_store_does_not_know_it(make_client, square_map, tmp_path):
    with (
        make_client(state_dir=tmp_path / "a") as first,
        make_client(state_dir=tmp_path / "b") as other,
    ):
        map_id = first.post("/v1/maps", json=square_map()).json()["map_id"]
        assert other.get(f"/v1/maps/{map_id}").json()["code"] == "unknown_map"


def test_a_tampered_stored_map_is_not_trusted(make_client, square_map, tmp_path):
    with make_client(state_dir=tmp_path) as client:
        store = client.app.state.runtime.store
        fake_id = "f" * 64
        document = b'{"bounds":[0.0,0.0,10.0,10.0],"obstacles":[],"resolution_m":1.0}'
        assert store.claim_map(fake_id, document, MapClaim("anonymous", 0.0, max_maps=1))
        assert client.get(f"/v1/maps/{fake_id}").status_code == 404


def test_the_store_being_down_is_a_503_problem_and_readyz_says_so(square_map, tmp_path):
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    app = create_app(Settings(redis_url=f"redis://127.0.0.1:{port}/0", state_dir=tmp_path))
    with TestClient(app, raise_server_exceptions=False) as client:
        assert app.state.runtime.ready.wait(READY_TIMEOUT_S)  # warm: only the store is down
        response = client.post("/v1/maps", json=square_map())
        assert response.status_code == 503
        problem = response.json()
        assert problem["code"] == "store_unavailable"
        assert str(port) not in problem["detail"]
        assert response.headers["retry-after"] == "2"
        ready = client.get("/readyz")
        assert ready.status_code == 503 and ready.json() == {
            "status": "store_unavailable",
            "detail": problem["detail"],
        }


def test_ids_that_are_no_content_hash_never_reach_the_store(client):
    for odd in ("%ED%A0%80" * 3, "%FF%FE", "x" * 64, "A" * 64, "demo2"):
        response = client.get(f"/v1/maps/{odd}")
        assert response.status_code in (404, 422) and response.json()["code"] in (
            "unknown_map",
            "validation_error",
        ), odd
