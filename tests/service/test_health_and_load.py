"""Health, readiness, Prometheus metrics, and an event loop that stays free while plans run."""

from __future__ import annotations

import threading
import time

import anyio
import httpx
import pytest
from fastapi.testclient import TestClient

import planner
from service.app import registry as maps
from service.app.settings import Settings
from service.flows import plan_job
from service.main import create_app


def test_livez_and_readyz(client):
    assert client.get("/livez").json() == {"status": "alive"}
    ready = client.get("/readyz").json()
    assert ready["status"] == "ready" and ready["warm_up_ms"] > 0


def test_readyz_is_503_until_the_kernels_are_warm():
    release = threading.Event()

    def slow_warm_up(**options) -> float:
        assert release.wait(60)
        return planner.warm_up(**options)

    with TestClient(create_app(Settings(), warm_up=slow_warm_up)) as client:
        assert client.get("/livez").status_code == 200
        response = client.get("/readyz")
        assert response.status_code == 503
        assert response.headers["content-type"] == "application/json"
        assert response.json()["status"] == "warming"
        release.set()
        deadline = time.monotonic() + 60
        while client.get("/readyz").status_code != 200:
            assert time.monotonic() < deadline
            time.sleep(0.01)


def test_metrics_count_requests_plans_cache_and_rejections(make_client):
    with make_client() as client:
        body = {"map_id": "demo", "start": [8, 8], "goal": [392, 388], "compare": ["astar"]}
        assert client.post("/v1/plan", json=body).status_code == 200
        assert client.post("/v1/plan", json={**body, "start": [-1, 0]}).status_code == 422
        text = client.get("/metrics").text
    lines = set(text.splitlines())
    assert 'skyroute_http_requests_total{method="POST",route="/v1/plan",status="200"} 1.0' in lines
    assert 'skyroute_http_requests_total{method="POST",route="/v1/plan",status="422"} 1.0' in lines
    assert 'skyroute_plans_total{algorithm="astar_apf",outcome="reached"} 1.0' in lines
    assert 'skyroute_plans_total{algorithm="astar",outcome="reached"} 1.0' in lines
    assert 'skyroute_plan_duration_seconds_count{algorithm="astar_apf"} 1.0' in lines
    assert 'skyroute_map_cache_lookups_total{result="hit"} 2.0' in lines
    assert 'skyroute_rejections_total{code="start_out_of_bounds"} 1.0' in lines
    assert "skyroute_map_cache_entries 1.0" in lines
    assert any(line.startswith("skyroute_http_request_duration_seconds_bucket") for line in lines)


@pytest.fixture
def anyio_backend():
    return "asyncio"


@pytest.mark.anyio
async def test_livez_answers_while_a_big_plan_is_in_flight(monkeypatch):
    started, finished = threading.Event(), threading.Event()
    real_build, real_plan = maps.build_entry, plan_job.plan

    def observed_build(*args, **kwargs):
        started.set()
        return real_build(*args, **kwargs)

    def observed_plan(*args, **kwargs):
        try:
            return real_plan(*args, **kwargs)
        finally:
            finished.set()

    monkeypatch.setattr(maps, "build_entry", observed_build)
    monkeypatch.setattr(plan_job, "plan", observed_plan)
    city = maps.demo_map().model_dump(mode="json")
    city["resolution_m"] = 0.25  # 1600 x 1600 cells: grid, fields and plan take a while
    body = {"map": city, "start": [8, 8], "goal": [392, 388]}
    app = create_app(Settings(demo_map=False, planning_deadline_s=120))  # slow on shared cores
    app.state.runtime.ready.set()  # no lifespan here: the session warmed the kernels up
    transport = httpx.ASGITransport(app=app)
    answered_in_flight = 0
    async with httpx.AsyncClient(transport=transport, base_url="http://testserver") as client:
        plan_status: list[int] = []

        async def big_plan() -> None:
            response = await client.post("/v1/plan", json=body, timeout=120)
            plan_status.append(response.status_code)

        async with anyio.create_task_group() as group:
            group.start_soon(big_plan)
            with anyio.fail_after(60):
                while not started.is_set():
                    await anyio.sleep(0.001)
                while not finished.is_set():
                    response = await client.get("/livez")
                    assert response.status_code == 200
                    answered_in_flight += not finished.is_set()
    assert plan_status == [200]
    assert answered_in_flight >= 1
