"""POST /v1/plan/batch: many start/goal pairs on one map, each with its own result or error."""

from __future__ import annotations

import anyio
from fastapi import APIRouter, Request

from planner import PlanningCancelledError, PlanningError, PlanResult
from service.app import registry as maps
from service.app.runtime import ApiKey, RuntimeDep
from service.exports import outputs
from service.flows import planning
from service.flows.tracks import tracks_in
from service.problems.errors import BatchTooLargeError, ShuttingDownError
from service.problems.openapi import problem_responses
from service.schemas import BatchRequest, BatchResponse

__all__ = ["router"]

router = APIRouter(prefix="/v1", tags=["plan"], dependencies=[ApiKey])


@router.post(
    "/plan/batch",
    response_model=BatchResponse,
    summary="Plan many start/goal pairs on one map",
    responses=problem_responses(400, 401, 404, 413, 415, 422, 500, 503),
)
async def plan_batch(body: BatchRequest, runtime: RuntimeDep, request: Request) -> BatchResponse:
    """Plan every pair, in parallel on the planning threads, all within one deadline.

    The deadline runs from the request's arrival and covers the map and every pair: past it
    the pairs not yet planned answer ``planning_timeout`` in their slots at once. A pair that
    cannot be planned gets a problem in its slot; the others are unaffected.
    """
    limit = runtime.settings.max_batch_size
    if len(body.pairs) > limit:
        raise BatchTooLargeError("pairs in the batch", len(body.pairs), limit, field="pairs")
    work = runtime.work
    deadline = work.deadline_for(request)
    entry = await work.run(
        request, deadline, maps.resolve_map, runtime, body.map, body.map_id, deadline
    )
    tracks = await runtime.run(tracks_in, entry, body.moving_obstacles, runtime.settings)
    outcomes: list[PlanResult | PlanningError | None] = [None] * len(body.pairs)
    stopped: list[Exception] = []

    async def plan_one(index: int) -> None:
        pair = body.pairs[index]
        try:
            outcomes[index] = await work.run(
                request,
                deadline,
                planning.plan_pair,
                runtime,
                entry,
                pair,
                body,
                deadline,
                tracks,
            )
        except (PlanningCancelledError, ShuttingDownError) as error:
            stopped.append(error)
        except PlanningError as error:  # timed out waiting for a thread
            outcomes[index] = error

    async with anyio.create_task_group() as group:
        for index in range(len(body.pairs)):
            group.start_soon(plan_one, index)
    if stopped:
        raise stopped[0]
    done = [outcome for outcome in outcomes if outcome is not None]
    map_id = body.map_id or entry.map_id
    return await runtime.run(outputs.batch_response, entry, map_id, done, body)
