"""The one problem table: codes, statuses, OpenAPI documentation and names from the planner."""

from __future__ import annotations

import inspect

import pytest

import service.problems.errors
import service.problems.http_errors
import service.problems.track_errors
from planner import Algorithm, PlanningCancelledError, PlanningError, PlanStatus
from service.problems import table as problems
from service.problems.bodies import problem_for
from service.problems.openapi import problem_responses
from service.problems.table import KINDS, kind_for


def test_every_code_of_the_table_is_documented_in_the_openapi_document(client):
    schema = client.get("/openapi.json").json()
    descriptions = " ".join(
        response.get("description", "")
        for operations in schema["paths"].values()
        for operation in operations.values()
        for response in operation.get("responses", {}).values()
    )
    code_doc = schema["components"]["schemas"]["Problem"]["properties"]["code"]["description"]
    for kind in KINDS:
        for code in kind.codes():
            assert code in code_doc, code
    for code in ("invalid_start", "invalid_goal", "goal_unreachable", "planning_timeout"):
        assert code in descriptions, code


def test_codes_are_unique_and_classes_have_one_row():
    codes = [code for kind in KINDS for code in kind.codes()]
    assert len(codes) == len(set(codes))
    classes = [kind.error for kind in KINDS if kind.error is not None]
    assert len(classes) == len(set(classes))


def test_a_new_planner_error_is_picked_up_by_its_code_without_a_row():
    class NoRunwayError(PlanningError):
        """No runway for take-off."""

        code = "no_runway"

    problem = problem_for(NoRunwayError("nothing to take off from"))
    assert (problem.status, problem.code, problem.title) == (
        422,
        "no_runway",
        "No runway for take-off",
    )
    assert "no_runway" in problem_responses(422)[422]["description"]


def test_cancelled_work_is_a_503_that_says_retry():
    kind = kind_for(PlanningCancelledError("search"))
    assert (kind.code, kind.status, kind.retry_after_s) == ("cancelled", 503, 1)


def test_an_unknown_exception_is_an_internal_error_without_its_text():
    problem = problem_for(RuntimeError("secret path /etc/passwd"))
    assert problem.code == "internal_error" and "secret" not in problem.detail


@pytest.mark.parametrize(
    "module",
    [service.problems.errors, service.problems.track_errors, service.problems.http_errors],
)
def test_errors_modules_hold_exception_classes_only(module):
    public = [getattr(module, name) for name in module.__all__]
    assert public and all(inspect.isclass(item) and issubclass(item, Exception) for item in public)
    assert not hasattr(module, "problem_for")
    assert problems.KINDS  # the table lives in service.problems.table


def test_algorithm_and_status_names_are_the_planners(client):
    schemas = client.get("/openapi.json").json()["components"]["schemas"]
    assert set(schemas["Algorithm"]["enum"]) == {a.value for a in Algorithm}
    assert set(schemas["PlanStatus"]["enum"]) == {s.value for s in PlanStatus}


@pytest.mark.parametrize(
    "name",
    ["PlanRequest", "BatchRequest", "GeoJSONMap", "LocalMap", "MapIn", "Problem", "Readiness"]
    + ["DEMO_MAP_ID", "AlgorithmName", "PlanStatusName", "OutputFormat", "Feature", "GridInfo"],
)
def test_schema_names_are_importable_from_the_package(name):
    import service.schemas

    assert name in service.schemas.__all__ and hasattr(service.schemas, name)


def test_an_empty_body_is_a_400_like_malformed_json(client):
    response = client.post("/v1/plan", content=b"", headers={"Content-Type": "application/json"})
    assert response.status_code == 400, response.text
    assert response.json()["code"] == "malformed_json"


def test_astar_smooth_is_accepted_as_an_algorithm_and_a_baseline(client):
    body = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
    body |= {"planner": {"algorithm": "astar_smooth"}, "compare": ["astar"]}
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 200, response.text
    assert response.json()["algorithm"] == "astar_smooth"


def test_moving_obstacle_errors_have_their_rows():
    from planner import InvalidTrackError, NoSafePlanError

    track = problem_for(InvalidTrackError("bad", obstacle_id="bus", reason="empty"))
    assert (track.code, track.field, track.obstacle_id) == (
        "invalid_track",
        "moving_obstacles",
        "bus",
    )
    unsafe = problem_for(NoSafePlanError("no", obstacle_id="uav-2", time_s=12.5))
    assert (unsafe.code, unsafe.status, unsafe.time_s) == ("no_safe_plan", 422, 12.5)
