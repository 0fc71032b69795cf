"""A first start: /readyz says how far the warm-up is, plans are refused at once, a stop ends it."""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

import pytest
from fastapi.testclient import TestClient

from planner import Deadline, PlanningCancelledError, WarmUpProgress
from service.app.settings import Settings
from service.main import create_app

WAIT_S = 60.0  # the most any wait below takes (each waits for an event, never for a time)
PLAN = {"bounds": [0, 0, 100, 100], "obstacles": [], "start": [1, 1], "goal": [90, 90]}


class HeldWarmUp:
    """A warm-up of three steps that stops after the first until released (or cancelled)."""

    def __init__(self) -> None:
        self.told, self.release, self.cancelled = (threading.Event() for _ in range(3))
        self.processes: int | None = None

    def __call__(self, *, processes: int, progress, deadline: Deadline) -> float:
        self.processes = processes
        progress(WarmUpProgress(0, 3))
        progress(WarmUpProgress(1, 3, "static", "compiled the search", 2.0, 1.5))
        self.told.set()
        while not self.release.wait(0.01):
            if deadline.cancelled:
                self.cancelled.set()
                raise PlanningCancelledError("warm-up")
        progress(WarmUpProgress(3, 3, "load", "loaded every kernel here", 0.5, 0.5))
        return 2500.0


@contextmanager
def warming(**settings: object) -> Iterator[tuple[TestClient, HeldWarmUp]]:
    """A client of an app whose warm-up has done its first step and waits."""
    held = HeldWarmUp()
    app = create_app(Settings(**{"demo_map": False, **settings}), warm_up=held)
    try:
        with TestClient(app, raise_server_exceptions=False) as client:
            assert held.told.wait(WAIT_S)
            yield client, held
    finally:
        held.release.set()


def _wait_ready(client: TestClient) -> None:
    until = time.monotonic() + WAIT_S
    while client.get("/readyz").status_code != 200:
        assert time.monotonic() < until, "the service never became ready"
        time.sleep(0.01)


def test_readyz_while_warming_says_how_many_steps_are_done():
    with warming(warm_up_processes=2) as (client, held):
        answer = client.get("/readyz")
        assert answer.status_code == 503
        assert answer.headers["content-type"] == "application/json"
        assert answer.headers["Retry-After"] == "1"
        body = answer.json()
        assert {k: body[k] for k in ("status", "done", "total")} == {
            "status": "warming",
            "done": 1,
            "total": 3,
        }
        assert "1 of 3 steps done" in body["detail"]
        assert held.processes == 2
        held.release.set()
        _wait_ready(client)
        assert client.get("/readyz").json()["status"] == "ready"


def test_the_demo_map_is_the_warm_ups_last_step():
    with warming(demo_map=True) as (client, held):
        assert client.get("/readyz").json()["total"] == 4
        assert client.post("/v1/plan", json={**PLAN, "map_id": "demo"}).status_code == 503
        held.release.set()
        _wait_ready(client)
        assert client.get("/readyz").json()["status"] == "ready"
        demo = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
        assert client.post("/v1/plan", json=demo).status_code == 200


def test_once_ready_what_start_up_built_is_frozen_out_of_the_collector():
    """Requests that allocate a million objects (a large body) then trigger collections that
    scan only what requests made, not the kernels and maps of the start-up."""
    import gc

    gc.unfreeze()
    with warming() as (client, held):
        assert gc.get_freeze_count() == 0
        held.release.set()
        _wait_ready(client)
        assert gc.get_freeze_count() > 0
    gc.unfreeze()


@pytest.mark.parametrize(
    ("method", "path"),
    [
        ("POST", "/v1/plan"),
        ("POST", "/v1/plan/batch"),
        ("POST", "/v1/maps"),
        ("GET", "/v1/maps/abc"),
        ("POST", "/v1/replan/stream"),
        ("POST", "/v1/fleet/plan"),
    ],
)
def test_planning_before_readiness_is_refused_at_once_with_retry_after(method, path):
    # The warm-up cannot end while the request waits: an answer at all is one given at once.
    with warming(planning_deadline_s=60) as (client, _):
        answer = client.request(method, path, json=PLAN)
        assert answer.status_code == 503, answer.text
        assert answer.headers["content-type"] == "application/problem+json"
        assert answer.json()["code"] == "not_ready"
        assert "warming up (1 of 3 steps done)" in answer.json()["detail"]
        assert answer.headers["Retry-After"] == "1"
        assert client.get("/livez").status_code == 200


def test_each_step_of_the_warm_up_is_logged(caplog):
    caplog.set_level(logging.INFO, logger="skyroute.service")
    with warming() as (client, held):
        held.release.set()
        _wait_ready(client)
    lines = [record.getMessage() for record in caplog.records]
    assert "warming up the planner's kernels: 3 steps" in lines
    assert "warm-up 1/3: compiled the search in 2.0 s (1.5 s of CPU)" in lines
    assert "warm-up 3/3: loaded every kernel here in 0.5 s (0.5 s of CPU)" in lines
    assert any(line.startswith("ready after") for line in lines)


def test_the_stop_cancels_the_warm_up_and_readyz_says_it_is_shutting_down():
    with warming() as (client, held):
        client.app.state.runtime.work.stop(grace_s=0)
        assert held.cancelled.wait(WAIT_S)
        answer = client.get("/readyz")
        assert answer.status_code == 503
        assert answer.headers["content-type"] == "application/problem+json"
        assert answer.json()["detail"] == "the service is shutting down"
