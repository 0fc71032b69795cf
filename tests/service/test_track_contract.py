"""The track contract of POST /v1/plan and /v1/plan/batch: one stable code per bad track.

Every bad track is a problem with its own code and field, never a 500; the limits come from the
settings, a batch with a bad track is refused before any pair is planned, and the OpenAPI
document lists the codes.
"""

from __future__ import annotations

import pytest

from tests.service.mover_requests import GOAL, OPEN_MAP, START, body_with, problem_of


@pytest.mark.parametrize(
    ("obstacle", "code", "field"),
    [
        (
            {
                "id": "a",
                "radius_m": 1.0,
                "samples": [{"t": 0.0, "position": [50, 50]}, {"t": 0.0, "position": [60, 50]}],
            },
            "track_times_not_increasing",
            "moving_obstacles[0].samples",
        ),
        (
            {
                "id": "a",
                "radius_m": 1.0,
                "samples": [{"t": 5.0, "position": [50, 50]}, {"t": 2.0, "position": [60, 50]}],
            },
            "track_times_not_increasing",
            "moving_obstacles[0].samples",
        ),
        (
            {"id": "a", "radius_m": 0.0, "position": [50, 50], "velocity": [1, 0]},
            "track_radius_not_positive",
            "moving_obstacles[0].radius_m",
        ),
        (
            {"id": "a", "radius_m": -2.0, "samples": [{"t": 0.0, "position": [50, 50]}]},
            "track_radius_not_positive",
            "moving_obstacles[0].radius_m",
        ),
        (
            {"id": "a", "radius_m": 1.0, "position": [50, 50], "velocity": [151.0, 0.0]},
            "track_too_fast",
            "moving_obstacles[0]",
        ),
        (
            {
                "id": "a",
                "radius_m": 1.0,
                "samples": [{"t": 0.0, "position": [0, 50]}, {"t": 1.0, "position": [200, 50]}],
            },
            "track_too_fast",
            "moving_obstacles[0]",
        ),
        (
            {
                "id": "a",
                "radius_m": 1.0,
                "samples": [{"t": 0.0, "position": [50, 50]}, {"t": 100.0, "position": [1250, 50]}],
            },
            "track_outside_map",
            "moving_obstacles[0].samples[1].position",
        ),
        (
            {"id": "a", "radius_m": 1.0, "position": [50, -1001], "velocity": [0, 0]},
            "track_outside_map",
            "moving_obstacles[0].position",
        ),
    ],
)
def test_a_bad_track_is_a_problem_with_its_own_code(client, obstacle, code, field):
    problem = problem_of(client, body_with(obstacle))
    assert (problem["code"], problem["field"], problem["obstacle_id"]) == (code, field, "a")
    assert problem["status"] == 422 and problem["type"].endswith(code)


@pytest.mark.parametrize(
    ("obstacle", "message"),
    [
        ({"id": "a", "radius_m": 1.0}, "either 'samples' or"),
        ({"id": "a", "radius_m": 1.0, "position": [5, 5]}, "needs both"),
        ({"id": "a", "radius_m": 1.0, "velocity": [5, 5]}, "needs both"),
        (
            {
                "id": "a",
                "radius_m": 1.0,
                "samples": [{"t": 0, "position": [5, 5]}],
                "velocity": [1, 1],
            },
            "either 'samples' or",
        ),
        ({"id": "a", "radius_m": 1.0, "samples": []}, "at least 1"),
        ({"id": "", "radius_m": 1.0, "position": [5, 5], "velocity": [0, 0]}, "at least 1"),
        ({"id": "a", "radius_m": "1", "position": [5, 5], "velocity": [0, 0]}, "valid number"),
        (
            {
                "id": "a",
                "radius_m": 1.0,
                "position": [5, 5],
                "velocity": [0, 0],
                "z_min_m": 60,
                "z_max_m": 60,
            },
            "z_max_m must be above z_min_m",
        ),
        (
            {"id": "a", "radius_m": 1.0, "position": [5, 5], "velocity": [0, 0], "z_min_m": -5},
            "greater than or equal to 0",
        ),
    ],
)
def test_a_malformed_track_is_a_validation_problem(client, obstacle, message):
    problem = problem_of(client, body_with(obstacle))
    assert problem["code"] == "validation_error"
    assert problem["field"].startswith("moving_obstacles[0]")
    assert message in problem["detail"]


@pytest.mark.parametrize(
    "raw",
    [
        '{"id": "a", "radius_m": NaN, "position": [5, 5], "velocity": [0, 0]}',
        '{"id": "a", "radius_m": 1, "position": [5, 5], "velocity": [Infinity, 0]}',
        '{"id": "a", "radius_m": 1, "samples": [{"t": -Infinity, "position": [5, 5]}]}',
    ],
)
def test_non_finite_track_values_are_rejected(client, raw):
    text = (
        '{"map": {"bounds": [0, 0, 200, 100]}, "start": [10, 50], "goal": [190, 50], '
        f'"moving_obstacles": [{raw}]}}'
    )
    response = client.post("/v1/plan", content=text, headers={"content-type": "application/json"})
    assert response.status_code == 422, response.text
    assert response.json()["code"] == "non_finite_number"
    assert response.json()["field"].startswith("moving_obstacles[0]")


def test_limits_come_from_the_settings(make_client):
    still = {"radius_m": 1.0, "position": [50, 50], "velocity": [0, 0]}
    samples = [{"t": float(t), "position": [50 + t, 50]} for t in range(4)]
    with make_client(max_tracks=2, max_track_samples=3, max_track_speed_mps=5.0) as small:
        problem = problem_of(small, body_with(*({"id": f"m{i}", **still} for i in range(3))))
        assert (problem["code"], problem["field"]) == ("too_many_tracks", "moving_obstacles")
        assert "3, more than the limit of 2" in problem["detail"]
        problem = problem_of(small, body_with({"id": "long", "radius_m": 1.0, "samples": samples}))
        assert problem["code"] == "too_many_track_samples"
        assert problem["field"] == "moving_obstacles[0].samples"
        fast = {"id": "f", "radius_m": 1.0, "position": [50, 50], "velocity": [3.0, 4.01]}
        assert problem_of(small, body_with(fast))["code"] == "track_too_fast"
    with make_client(track_extent_margin_m=0.0) as strict:
        outside = {"id": "o", "radius_m": 1.0, "position": [200.5, 50], "velocity": [0, 0]}
        assert problem_of(strict, body_with(outside))["code"] == "track_outside_map"


def test_duplicate_ids_are_refused(client):
    still = {"radius_m": 1.0, "position": [50, 50], "velocity": [0, 0]}
    problem = problem_of(client, body_with({"id": "x", **still}, {"id": "x", **still}))
    assert (problem["code"], problem["field"]) == ("duplicate_track_id", "moving_obstacles[1].id")


def test_a_batch_with_a_bad_track_is_refused_before_any_pair_is_planned(client):
    body = {
        "map": OPEN_MAP,
        "pairs": [{"start": START, "goal": GOAL}],
        "moving_obstacles": [{"id": "a", "radius_m": 0.0, "position": [5, 5], "velocity": [0, 0]}],
    }
    problem = problem_of(client, body, path="/v1/plan/batch")
    assert problem["code"] == "track_radius_not_positive"


def test_the_openapi_documents_the_track_codes(client):
    spec = client.get("/openapi.json").json()
    described = spec["paths"]["/v1/plan"]["post"]["responses"]["422"]["description"]
    for code in ("track_times_not_increasing", "track_too_fast", "track_outside_map"):
        assert code in described
    request = spec["components"]["schemas"]["MovingObstacleIn"]
    assert {"id", "radius_m", "samples", "position", "velocity", "t"} <= set(request["properties"])
