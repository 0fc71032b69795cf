"""POST /v1/plan: one plan, with optional baselines, in JSON, GeoJSON, QGC .plan or WPL."""

from __future__ import annotations

from fastapi import APIRouter, Request, Response

from planner import Deadline
from service.app.runtime import ApiKey, Runtime, RuntimeDep, Tenant
from service.app.validation import off_loop_validation
from service.exports import outputs
from service.flows import planning
from service.problems.openapi import problem_responses
from service.schemas import PlanRequest

__all__ = ["router"]

router = APIRouter(
    prefix="/v1", tags=["plan"], dependencies=[ApiKey], route_class=off_loop_validation()
)


def _plan_and_render(
    runtime: Runtime, body: PlanRequest, deadline: Deadline, tenant: str
) -> Response:
    outcome = planning.run_plan(runtime, body, deadline, tenant)
    near_m = runtime.settings.geofence_near_m
    response = outputs.render_plan(outcome, body, body.map_id or outcome.entry.map_id, near_m)
    response.headers["Server-Timing"] = (
        f'plan;dur={outcome.plan_call_ms:.3f};desc="planner call with metrics", '
        f'search;dur={outcome.result.metrics.planning_ms:.3f};desc="metrics.planning_ms"'
    )
    return response


@router.post(
    "/plan",
    response_model=None,
    summary="Plan a path from start to goal",
    responses={
        **outputs.plan_responses(),
        **problem_responses(400, 401, 404, 413, 415, 422, 500, 503, 507),
    },
)
async def create_plan(
    body: PlanRequest, runtime: RuntimeDep, request: Request, tenant: Tenant
) -> Response:
    """Plan on an inline map or a registered one (``map_id``), answer in the map's frame.

    ``compare`` adds the metrics of baseline algorithms on the same problem. A plan that ends
    without reaching the goal (APF in a local minimum) is an answer with ``reached: false``,
    not an error. ``Server-Timing`` gives the main plan's planner call (``plan``, exact
    metrics included) and its search time (``search``, the metrics' ``planning_ms``).
    """
    deadline = runtime.work.deadline_for(request)
    return await runtime.work.run(
        request, deadline, _plan_and_render, runtime, body, deadline, tenant
    )
