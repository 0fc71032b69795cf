"""Every error is application/problem+json with a stable code, the field, and no leaked text."""

from __future__ import annotations

import pytest

from planner import PlanningTimeoutError, PointNotJoinedError
from service.flows import plan_job
from service.problems.bodies import problem_for

SQUARE = {
    "bounds": [0, 0, 100, 100],
    "obstacles": [{"id": "tower", "polygon": [[40, 40], [60, 40], [60, 60], [40, 60]]}],
}
WALLED = {  # a ring of wall around (80, 80): the goal there cannot be reached
    "bounds": [0, 0, 100, 100],
    "obstacles": [
        {
            "id": "wall",
            "polygon": [[70, 70], [95, 70], [95, 95], [70, 95]],
            "holes": [[[75, 75], [90, 75], [90, 90], [75, 90]]],
        }
    ],
}


def _body(**changes):
    return {"map": SQUARE, "start": [10, 10], "goal": [90, 90], **changes}


def _problem(response, status):
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == "application/problem+json"
    problem = response.json()
    assert problem["status"] == status
    assert problem["type"] == f"urn:skyroute:problem:{problem['code']}"
    assert problem["title"] and problem["detail"]
    return problem


CASES = {
    "wrong type": (_body(start="here"), 422, "validation_error", "start"),
    "missing field": ({"map": SQUARE, "start": [1, 1]}, 422, "validation_error", "goal"),
    "both map and map_id": (_body(map_id="demo"), 422, "validation_error", "body"),
    "unknown field": (_body(speed=3), 422, "validation_error", "speed"),
    "bad algorithm": (_body(planner={"algorithm": "rrt"}), 422, "validation_error", None),
    "negative radius": (_body(uav={"radius_m": -1}), 422, "validation_error", "uav.radius_m"),
    "bad bounds": (_body(map={"bounds": [0, 0, 0, 10]}), 422, "validation_error", "map"),
    "polygon of two points": (
        _body(map={"bounds": [0, 0, 10, 10], "obstacles": [{"polygon": [[1, 1], [2, 2]]}]}),
        422,
        "validation_error",
        "map.obstacles[0].polygon",
    ),
    "start outside": (_body(start=[-1, 10]), 422, "start_out_of_bounds", "start"),
    "goal outside": (_body(goal=[90, 101]), 422, "goal_out_of_bounds", "goal"),
    "start in obstacle": (_body(start=[50, 50]), 422, "start_in_obstacle", "start"),
    "goal in obstacle": (_body(goal=[41, 59]), 422, "goal_in_obstacle", "goal"),
    "start in margin": (_body(start=[39.5, 50]), 422, "start_in_margin", "start"),
    "goal in margin": (_body(goal=[50, 60.5]), 422, "goal_in_margin", "goal"),
    "goal unreachable": (_body(map=WALLED, goal=[82, 82]), 422, "goal_unreachable", "goal"),
    "unrepairable polygon": (
        _body(map={"bounds": [0, 0, 10, 10], "obstacles": [{"polygon": [[1, 1], [2, 2], [3, 3]]}]}),
        422,
        "invalid_map",
        "map",
    ),
    "unknown map": (
        {"map_id": "f" * 64, "start": [1, 1], "goal": [2, 2]},
        404,
        "unknown_map",
        "map_id",
    ),
    "malformed map id": (
        {"map_id": "city", "start": [1, 1], "goal": [2, 2]},
        404,
        "unknown_map",
        "map_id",
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_each_bad_request_has_its_code_and_field(client, case):
    body, status, code, field = CASES[case]
    problem = _problem(client.post("/v1/plan", json=body), status)
    if code is not None:
        assert problem["code"] == code
    if field is not None:
        assert problem["field"] == field


def test_a_start_that_keeps_the_clearance_beside_the_tower_is_planned(client):
    # 1.2 m from the tower: its 1 m cell is not free, a checked leg joins it to the grid
    answer = client.post("/v1/plan", json=_body(start=[38.8, 50]))
    assert answer.status_code == 200, answer.text
    plan = answer.json()
    assert plan["reached"] and plan["metrics"]["min_clearance_m"] >= 1.1
    assert [plan["waypoints"][0]["x"], plan["waypoints"][0]["y"]] == [38.8, 50]


def test_a_valid_point_the_grid_cannot_join_has_its_own_code():
    error = PointNotJoinedError(
        "not joined",
        which="goal",
        point=(1.0, 2.0),
        clearance_m=1.2,
        required_m=1.1,
        radius_m=3.0,
        resolution_m=1.0,
    )
    problem = problem_for(error)
    assert (problem.status, problem.code, problem.field) == (422, "goal_not_joined", "goal")


def test_a_repaired_polygon_is_planned_around(client):
    bowtie = [[40, 40], [60, 60], [60, 40], [40, 60]]
    body = _body(map={"bounds": [0, 0, 100, 100], "obstacles": [{"polygon": bowtie}]})
    assert client.post("/v1/plan", json=body).json()["reached"]


def test_obstacle_errors_name_the_obstacle(client):
    problem = _problem(client.post("/v1/plan", json=_body(start=[50, 50])), 422)
    assert problem["obstacle_id"] == "tower"


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e999"])
def test_non_finite_numbers_are_rejected_with_their_field(client, literal):
    raw = '{"map_id": "demo", "start": [8, ' + literal + '], "goal": [392, 388]}'
    headers = {"content-type": "application/json"}
    problem = _problem(client.post("/v1/plan", content=raw, headers=headers), 422)
    assert (problem["code"], problem["field"]) == ("non_finite_number", "start[1]")


def test_non_finite_numbers_are_rejected_in_free_form_properties(client):
    raw = (
        '{"type": "FeatureCollection", "features": [{"type": "Feature", "geometry": null,'
        ' "properties": {"height": NaN}}]}'
    )
    headers = {"content-type": "application/json"}
    problem = _problem(client.post("/v1/maps", content=raw, headers=headers), 422)
    assert problem["code"] == "non_finite_number"
    assert problem["field"] == "features[0].properties.height"


def test_malformed_json_is_a_400(client):
    headers = {"content-type": "application/json"}
    problem = _problem(client.post("/v1/plan", content='{"map_id": ', headers=headers), 400)
    assert problem["code"] == "malformed_json"


def test_a_body_that_is_not_json_is_a_415(client):
    response = client.post("/v1/plan", content="map_id=demo")  # curl -d without a header
    assert _problem(response, 415)["code"] == "unsupported_media_type"


def test_limits_come_from_settings(make_client):
    limits = {"max_cells": 5_000, "max_obstacles": 2, "max_vertices": 12, "demo_map": False}
    with make_client(**limits, max_city_side_m=99) as client:  # 100 m: too wide for a city
        big = client.post("/v1/plan", json=_body())  # 100 x 100 cells
        assert _problem(big, 422)["code"] == "map_too_large"
    with make_client(**limits) as client:  # past max_cells, within a city's side: a city
        assert client.post("/v1/plan", json=_body()).status_code == 200
        tower = {"polygon": SQUARE["obstacles"][0]["polygon"]}
        small = {"bounds": [0, 0, 50, 50], "obstacles": [tower] * 3}
        many = client.post("/v1/maps", json=small)
        assert (_problem(many, 422)["code"], many.json()["field"]) == ("too_many_obstacles", "map")
        ring = [[10 + i, 10 + (i % 2) * 5] for i in range(13)]
        dense = client.post(
            "/v1/maps", json={"bounds": [0, 0, 50, 50], "obstacles": [{"polygon": ring}]}
        )
        assert _problem(dense, 422)["code"] == "too_many_vertices"


def test_bodies_over_the_limit_are_413_whether_declared_or_streamed(make_client):
    with make_client(max_body_bytes=1_000) as client:
        big = {
            "map": {**SQUARE, "obstacles": SQUARE["obstacles"] * 30},
            "start": [1, 1],
            "goal": [2, 2],
        }
        declared = client.post("/v1/plan", json=big)
        assert _problem(declared, 413)["code"] == "body_too_large"

        def chunks():
            yield b'{"map_id": "demo", "start": [8, 8], "goal": [392, 388], "pad": "'
            for _ in range(20):
                yield b"x" * 100
            yield b'"}'

        headers = {"content-type": "application/json"}
        streamed = client.post("/v1/plan", content=chunks(), headers=headers)
        assert _problem(streamed, 413)["code"] == "body_too_large"
        assert (
            client.post(
                "/v1/plan", json={"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
            ).status_code
            == 200
        )


def test_the_deadline_stops_a_plan(make_client):
    with make_client(planning_deadline_s=1e-6) as client:
        response = client.post(
            "/v1/plan", json={"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
        )
        problem = _problem(response, 422)
        assert problem["code"] == "planning_timeout"
        assert "1e-06 s" in problem["detail"]


def test_a_baseline_that_fails_is_reported_beside_the_plan(make_client, monkeypatch):
    real_plan = plan_job.plan

    def slow_apf(*args, **kwargs):
        if kwargs.get("algorithm") == "apf":
            raise PlanningTimeoutError(0.5)
        return real_plan(*args, **kwargs)

    monkeypatch.setattr(plan_job, "plan", slow_apf)
    with make_client() as client:
        body = {"map_id": "demo", "start": [8, 8], "goal": [392, 388], "compare": ["apf"]}
        answer = client.post("/v1/plan", json=body).json()
        baseline = answer["baselines"]["apf"]
        assert baseline["reached"] is False and baseline["metrics"] is None
        assert baseline["error"]["code"] == "planning_timeout"


def test_a_500_never_shows_the_exception(make_client, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("secret internals /etc/passwd")

    monkeypatch.setattr(plan_job, "plan", broken)
    with make_client() as client:
        response = client.post(
            "/v1/plan", json={"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
        )
        problem = _problem(response, 500)
        assert problem["code"] == "internal_error"
        assert "secret" not in response.text and "RuntimeError" not in response.text


def test_unknown_routes_and_methods(client):
    assert _problem(client.get("/v2/plan"), 404)["code"] == "not_found"
    assert _problem(client.get("/v1/plan"), 405)["code"] == "method_not_allowed"


def test_api_keys_guard_v1_but_not_health(make_client):
    body = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
    with make_client(api_keys="first-key, second-key") as client:
        missing = client.post("/v1/plan", json=body)
        assert _problem(missing, 401)["code"] == "unauthorized"
        assert missing.headers["www-authenticate"].startswith("Bearer")
        wrong = client.post("/v1/plan", json=body, headers={"X-API-Key": "first-key-not"})
        assert _problem(wrong, 401)["code"] == "unauthorized"
        assert (
            client.post("/v1/plan", json=body, headers={"X-API-Key": "second-key"}).status_code
            == 200
        )
        bearer = {"Authorization": "Bearer first-key"}
        assert client.get("/v1/maps/demo", headers=bearer).status_code == 200
        assert _problem(client.get("/v1/maps/demo"), 401)["code"] == "unauthorized"
        for open_path in ("/livez", "/readyz", "/metrics"):
            assert client.get(open_path).status_code == 200


def test_the_schema_declares_problems_for_errors(client):
    schema = client.get("/openapi.json").json()
    responses = schema["paths"]["/v1/plan"]["post"]["responses"]
    assert set(responses) >= {"200", "400", "401", "404", "413", "415", "422", "500", "503"}
    for status, response in responses.items():
        if status != "200":
            assert list(response["content"]) == ["application/problem+json"]
    assert set(responses["200"]["content"]) == {
        "application/json",
        "application/geo+json",
        "text/plain",
    }
