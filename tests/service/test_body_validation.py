"""Large bodies validated on a planning thread, within the request's deadline, as FastAPI would.

The body here is large enough to take that path (two tracks of 1,000 samples, far from the
route); its validation is held on an event where a test needs it to last.
"""

from __future__ import annotations

import json
import threading
from typing import Any

import pytest

from service.app import validation
from service.app.validation import LARGE_BODY_BYTES

PLAN = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}


def _track(name: str, x: float) -> dict[str, Any]:
    samples = [{"t": float(k), "position": [x, 395.0]} for k in range(1_000)]
    return {"id": name, "radius_m": 1.0, "samples": samples}


LARGE = {**PLAN, "moving_obstacles": [_track("far-1", 100.0), _track("far-2", 300.0)]}


def test_the_body_is_large_enough_to_be_validated_off_the_loop():
    assert len(json.dumps(LARGE)) > LARGE_BODY_BYTES > len(json.dumps(PLAN))


def _held_validation(monkeypatch, hold_s: float = 30.0):
    """Hold every large body's validation until ``release``, ``hold_s`` at most; ``started``
    is set when one begins."""
    started, release = threading.Event(), threading.Event()
    real = validation.json_body

    def held(body):
        started.set()
        release.wait(hold_s)
        return real(body)

    monkeypatch.setattr(validation, "json_body", held)
    return started, release


def _posted(client, path: str, body: Any) -> tuple[threading.Thread, list[Any]]:
    answers: list[Any] = []
    thread = threading.Thread(target=lambda: answers.append(client.post(path, json=body)))
    thread.start()
    return thread, answers


def test_while_a_large_body_validates_the_service_answers_others(make_client, monkeypatch):
    started, release = _held_validation(monkeypatch)
    with make_client(planning_threads=2, planning_deadline_s=60) as client:
        thread, answers = _posted(client, "/v1/plan", LARGE)
        try:
            assert started.wait(30)
            assert client.get("/livez").status_code == 200  # the loop is not validating
            assert client.get("/readyz").status_code == 200
            assert client.post("/v1/plan", json=PLAN).status_code == 200  # the other thread
        finally:
            release.set()
            thread.join(60)
    assert answers[0].status_code == 200, answers[0].text
    assert answers[0].json()["metrics"]["min_separation_m"] > 0  # it planned around the tracks


def test_validation_counts_against_the_deadline(make_client, monkeypatch):
    """A validation that lasts 1 s, with a deadline of 0.2 s: planning_timeout, said so."""
    _held_validation(monkeypatch, hold_s=1.0)
    with make_client(planning_deadline_s=0.2) as client:
        answer = client.post("/v1/plan", json=LARGE)
    problem = answer.json()
    assert (answer.status_code, problem["code"]) == (422, "planning_timeout"), problem
    assert "deadline of 0.2 s (during validating the request body)" in problem["detail"]


def _large_with(**change: Any) -> bytes:
    return json.dumps({**LARGE, **change}).encode()


@pytest.mark.parametrize(
    ("raw", "status", "code", "field"),
    [
        (_large_with(start=[8, "eight"]), 422, "validation_error", "start[1]"),
        (_large_with(start=[8, 8], teleport=True), 422, "validation_error", "teleport"),
        (_large_with()[:-1], 400, "malformed_json", None),
        (
            _large_with(start=[8, 8]).replace(b"[8, 8]", b"[8, NaN]", 1),
            422,
            "non_finite_number",
            "start[1]",
        ),
    ],
)
def test_a_large_body_s_failure_is_the_problem_a_small_one_s_is(client, raw, status, code, field):
    """Off the loop or on it (the same body without its tracks), the same problem."""
    assert len(raw) > LARGE_BODY_BYTES
    small = raw.replace(json.dumps(LARGE["moving_obstacles"]).encode(), b"[]")
    assert len(small) < LARGE_BODY_BYTES
    headers = {"Content-Type": "application/json"}
    answers = [client.post("/v1/plan", content=body, headers=headers) for body in (raw, small)]
    problems = [answer.json() for answer in answers]
    assert [answer.status_code for answer in answers] == [status, status], problems
    assert [p["code"] for p in problems] == [code, code]
    assert problems[0].get("field") == problems[1].get("field") == field
    if code != "malformed_json":  # the decode error's position differs with the length
        assert problems[0]["errors"] == problems[1]["errors"]
