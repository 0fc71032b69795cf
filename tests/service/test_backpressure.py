"""Bounded work: a bounded queue, one deadline from arrival, shutdown, truthful readiness."""

from __future__ import annotations

import threading
import time

import pytest
from fastapi.testclient import TestClient

import planner
from planner import Deadline, PlanningTimeoutError, build_map
from service.app.settings import Settings
from service.flows import plan_job
from service.main import create_app

PLAN = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
JSON_HEADERS = {"Content-Type": "application/json"}


def _held_plan(monkeypatch, release: threading.Event, started: threading.Event, check=True):
    """Make every plan wait for ``release`` (checking its deadline if told), then plan."""
    real_plan = plan_job.plan

    def held(*args, deadline, **kwargs):
        started.set()
        while not release.wait(0.01):
            if check:
                deadline.check("held")
        return real_plan(*args, deadline=deadline, **kwargs)

    monkeypatch.setattr(plan_job, "plan", held)


def _in_background(client, path, body):
    answers = []
    thread = threading.Thread(target=lambda: answers.append(client.post(path, json=body)))
    thread.start()
    return thread, answers


def test_beyond_the_queue_the_answer_is_503_overloaded_with_retry_after(make_client, monkeypatch):
    release, started = threading.Event(), threading.Event()
    _held_plan(monkeypatch, release, started)
    with make_client(planning_threads=1, planning_queue=0, planning_deadline_s=60) as client:
        thread, answers = _in_background(client, "/v1/plan", PLAN)
        assert started.wait(30)
        refused = client.post("/v1/plan", json=PLAN)
        assert refused.status_code == 503, refused.text
        assert refused.json()["code"] == "overloaded" and refused.headers["Retry-After"] == "1"
        assert client.get("/readyz").status_code == 503
        assert client.post("/v1/maps", json={"bounds": [0, 0, 10, 10]}).status_code == 503
        release.set()
        thread.join(60)
        assert answers[0].status_code == 200
        metrics = client.get("/metrics").text
        assert 'skyroute_rejections_total{code="overloaded"} 2.0' in metrics
        assert "skyroute_planning_in_flight 0.0" in metrics
        assert client.get("/readyz").status_code == 200


def test_a_full_queue_refuses_before_the_body_is_read_or_validated(make_client):
    """Malformed JSON, a body that is not a plan: still 503, so nothing of it was parsed."""
    with make_client(planning_threads=1, planning_queue=0) as client:
        work = client.app.state.runtime.work
        with work.admitted():  # the one place is taken
            for path in ("/v1/plan", "/v1/plan/batch", "/v1/maps", "/v1/replan/stream"):
                refused = client.post(path, content=b"{not json", headers=JSON_HEADERS)
                assert refused.status_code == 503, (path, refused.text)
                assert refused.json()["code"] == "overloaded"
            assert client.get("/v1/maps/" + "f" * 64).json()["code"] == "overloaded"
            assert client.get("/livez").status_code == 200
        assert (
            client.post("/v1/plan", content=b"{not json", headers=JSON_HEADERS).status_code == 400
        )
        assert work.in_flight == 0


def test_every_deadline_of_a_request_shares_its_place_s_cancel_flag(make_client):
    with make_client(planning_threads=1, planning_queue=0) as client:
        work = client.app.state.runtime.work
        with work.admitted(admitted_at=100.0) as place:
            short, long = place.deadline(1.0), place.deadline(600.0)
            assert (short.expires_at, long.expires_at, long.budget_s) == (101.0, 700.0, 600.0)
            work.cancel_all()
            assert short.cancelled and long.cancelled


def test_waiting_for_a_thread_until_the_deadline_is_503_overloaded(make_client, monkeypatch):
    """The wait counts against the deadline; running out of it there is load, not a timeout."""
    release, started = threading.Event(), threading.Event()
    _held_plan(monkeypatch, release, started, check=False)  # holds the only thread
    with make_client(planning_threads=1, planning_queue=1, planning_deadline_s=0.5) as client:
        thread, answers = _in_background(client, "/v1/plan", PLAN)
        assert started.wait(30)
        waited = client.post("/v1/plan", json=PLAN)  # the only thread is held past 0.5 s
        problem = waited.json()
        assert (waited.status_code, problem["code"]) == (503, "overloaded"), problem
        assert waited.headers["Retry-After"] == "1"
        assert "waiting for a thread" in problem["detail"]
        release.set()
        thread.join(60)
        assert answers[0].json()["code"] == "planning_timeout"  # held past its own deadline


def test_one_deadline_covers_the_whole_batch(make_client, monkeypatch):
    """Every pair plans by the batch's one deadline: each is handed the same expiry, and a
    pair whose plan runs past it is planning_timeout (each plan here waits for that expiry,
    so no pair can finish in time whatever the machine's speed)."""
    real_plan = plan_job.plan
    expiries: list[float] = []

    def held_past_the_deadline(*args, deadline, **kwargs):
        expiries.append(deadline.expires_at)
        while deadline.remaining_s() > 0:  # ends with the deadline: 0.5 s after admission
            threading.Event().wait(0.01)
        deadline.check("held search")
        return real_plan(*args, deadline=deadline, **kwargs)

    monkeypatch.setattr(plan_job, "plan", held_past_the_deadline)
    pairs = [{"start": [8, 8], "goal": [392, 388]} for _ in range(12)]
    with make_client(planning_threads=2, planning_deadline_s=0.5) as client:
        answer = client.post("/v1/plan/batch", json={"map_id": "demo", "pairs": pairs}).json()
    codes = [item["error"]["code"] for item in answer["results"] if item["error"]]
    assert answer["failed"] == 12 and set(codes) == {"planning_timeout"}
    assert expiries and len(set(expiries)) == 1  # one deadline, not one per pair


def test_shutdown_refuses_new_work_and_cancels_work_past_the_grace_period(make_client, monkeypatch):
    release, started = threading.Event(), threading.Event()
    _held_plan(monkeypatch, release, started)
    with make_client(planning_deadline_s=60) as client:
        thread, answers = _in_background(client, "/v1/plan", PLAN)
        assert started.wait(30)
        client.app.state.runtime.work.stop(grace_s=0.2)
        thread.join(30)
        assert not thread.is_alive()
        stopped = answers[0]
        assert stopped.status_code == 503 and stopped.json()["code"] == "shutting_down"
        assert "grace period" in stopped.json()["detail"]
        assert client.post("/v1/plan", json=PLAN).json()["code"] == "shutting_down"
        elsewhere = client.get("/v1/airspace/demo/intents")  # every new /v1 request
        assert (elsewhere.status_code, elsewhere.json()["code"]) == (503, "shutting_down")
        assert elsewhere.headers["connection"] == "close"
        assert client.get("/readyz").json()["detail"] == "the service is shutting down"
        release.set()


def test_a_failed_warm_up_is_retried_until_ready():
    calls = []

    def flaky(**options) -> float:
        calls.append(1)
        if len(calls) == 1:
            raise PlanningTimeoutError(10.0, stage="warm-up")
        return planner.warm_up(**options)

    with TestClient(create_app(Settings(), warm_up=flaky)) as client:
        until = time.monotonic() + 120
        while client.get("/readyz").status_code != 200:
            assert time.monotonic() < until, client.get("/readyz").text
            time.sleep(0.05)
        assert client.app.state.runtime.warm_up_failures == 1 and len(calls) == 2


def test_map_building_stops_at_its_deadline():
    with pytest.raises(PlanningTimeoutError, match="map build"):
        build_map(
            [[(4, 4), (6, 4), (6, 6), (4, 6)]], bounds=(0, 0, 10, 10), deadline=Deadline.after(0.0)
        )


def test_without_a_key_the_answer_is_401_whatever_the_body(make_client):
    limits = {"max_body_bytes": 1000, "max_map_body_bytes": 1000}  # POST /v1/maps has its own
    with make_client(api_keys="k1", **limits) as client:
        headers = {"Content-Type": "application/json"}
        malformed = client.post("/v1/plan", content=b"{not json", headers=headers)
        assert (malformed.status_code, malformed.json()["code"]) == (401, "unauthorized")
        huge = client.post("/v1/maps", content=b"x" * 5000, headers=headers)
        assert (huge.status_code, huge.json()["code"]) == (401, "unauthorized")
        assert huge.headers["WWW-Authenticate"].startswith("Bearer")
        keyed = client.post("/v1/plan", content=b"{not json", headers=headers | {"X-API-Key": "k1"})
        assert keyed.status_code == 400
        bearer = {"Authorization": "Bearer k1"} | headers
        assert client.post("/v1/maps", content=b"x" * 5000, headers=bearer).status_code == 413
