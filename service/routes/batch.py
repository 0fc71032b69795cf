"""POST /v1/plan/batch: many start/goal pairs on one map, each with its own result or error."""

from __future__ import annotations

import anyio
from fastapi import APIRouter, Request

from planner import PlanningCancelledError, PlanningError, PlanningTimeoutError, PlanResult
from service.app import registry as maps
from service.app.runtime import ApiKey, RuntimeDep, Tenant
from service.app.validation import off_loop_validation
from service.exports import outputs
from service.flows import batch_pairs, convert
from service.flows.tracks import tracks_in
from service.problems.errors import BatchTooLargeError, OverloadedError, ShuttingDownError
from service.problems.openapi import problem_responses
from service.schemas import BatchRequest, BatchResponse

__all__ = ["router"]

router = APIRouter(
    prefix="/v1", tags=["plan"], dependencies=[ApiKey], route_class=off_loop_validation()
)


@router.post(
    "/plan/batch",
    response_model=BatchResponse,
    summary="Plan many start/goal pairs on one map",
    responses=problem_responses(400, 401, 404, 413, 415, 422, 500, 503, 507),
)
async def plan_batch(
    body: BatchRequest, runtime: RuntimeDep, request: Request, tenant: Tenant
) -> BatchResponse:
    """Plan every pair, in parallel on the planning threads, all within one deadline.

    The deadline runs from the request's admission and covers the map and every pair: past it
    the pairs not yet planned answer ``planning_timeout`` in their slots at once (those that
    waited for a thread too: the batch's pairs share its threads and its deadline). A pair that
    cannot be planned gets a problem in its slot; the others are unaffected.
    """
    limit = runtime.settings.max_batch_size
    if len(body.pairs) > limit:
        raise BatchTooLargeError("pairs in the batch", len(body.pairs), limit, field="pairs")
    work = runtime.work
    deadline = work.deadline_for(request)
    budget_s = deadline.budget_s or 0.0
    entry = await work.run(
        request, deadline, maps.resolve_map, runtime, body.map, body.map_id, tenant, deadline
    )
    tracks = await runtime.run(tracks_in, entry, body.moving_obstacles, runtime.settings, deadline)
    zones = convert.zone_terms(body.departure_at, body.authorizations, runtime.clock.unix_s())
    shared = batch_pairs.BatchShared(entry, tracks, zones)
    outcomes: list[PlanResult | PlanningError | None] = [None] * len(body.pairs)
    stopped: list[Exception] = []

    async def plan_one(index: int) -> None:
        pair = body.pairs[index]
        try:
            outcomes[index] = await work.run(
                request,
                deadline,
                batch_pairs.plan_pair,
                runtime,
                shared,
                pair,
                body,
                deadline,
            )
        except (PlanningCancelledError, ShuttingDownError) as error:
            stopped.append(error)
        except OverloadedError:  # the batch's deadline passed before a thread was free
            outcomes[index] = PlanningTimeoutError(budget_s, stage="waiting for a thread")

    async with anyio.create_task_group() as group:
        for index in range(len(body.pairs)):
            group.start_soon(plan_one, index)
    if stopped:
        raise stopped[0]
    done = [outcome for outcome in outcomes if outcome is not None]
    map_id = body.map_id or entry.map_id
    return await runtime.run(outputs.batch_response, entry, map_id, done, body)
