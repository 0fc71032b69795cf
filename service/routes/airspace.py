"""POST, GET /v1/airspace/{map_id}/intents and DELETE .../{intent_id}: strategic deconfliction."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Response

from service.app.runtime import ApiKey, RuntimeDep, Tenant
from service.flows import airspace
from service.problems.openapi import problem_responses
from service.schemas.airspace import IntentList, IntentRequest, IntentResponse

__all__ = ["router"]

router = APIRouter(prefix="/v1/airspace", tags=["airspace"], dependencies=[ApiKey])

MapIdPath = Annotated[
    str,
    Path(max_length=100, description="A registered map id, or 'demo'.", examples=["demo"]),
]
IntentIdPath = Annotated[
    str, Path(max_length=100, description="An intent id from POST.", examples=["3f2a..."])
]

# OpenAPI links: the new intent can be listed and released by its map and id.
_INTENT_LINKS = {
    "ReleaseIntent": {
        "operationId": "release_intent_v1_airspace__map_id__intents__intent_id__delete",
        "parameters": {
            "map_id": "$response.body#/map_id",
            "intent_id": "$response.body#/intent_id",
        },
    },
    "ListIntents": {
        "operationId": "list_intents_v1_airspace__map_id__intents_get",
        "parameters": {"map_id": "$response.body#/map_id"},
    },
}


@router.post(
    "/{map_id}/intents",
    status_code=201,
    response_model=IntentResponse,
    summary="Reserve a 4D path in the map's airspace",
    responses={
        201: {"links": _INTENT_LINKS},
        **problem_responses(400, 401, 404, 409, 413, 415, 422, 500, 503, 507),
    },
)
async def accept_intent(
    map_id: MapIdPath,
    body: IntentRequest,
    runtime: RuntimeDep,
    response: Response,
    tenant: Tenant,
) -> IntentResponse:
    """Accept the intent for the caller's API key, or refuse it (409 ``intent_conflict``).

    Two intents conflict when at some instant both are in the airspace (departure until
    arrival plus the service's margin) and their centres come closer than the sum of their
    radii plus the larger safety distance, checked exactly. The refusal names the intent met
    (``intent_id``) when it is the caller's own; another tenant's is not named. Every
    waypoint must be on the map (422 ``position_out_of_range``, ``position_outside_map``) and
    the departure at most the service's ``intent_max_ahead_s`` ahead (422
    ``departure_too_far``). Accepting is atomic across every process and replica that shares
    the state store.
    """
    accepted = await runtime.run(airspace.accept_intent, runtime, map_id, body, tenant)
    response.headers["Location"] = f"/v1/airspace/{map_id}/intents/{accepted.intent_id}"
    return accepted


@router.get(
    "/{map_id}/intents",
    response_model=IntentList,
    summary="The active intents of a map",
    responses=problem_responses(401, 404, 422, 500, 503),
)
async def list_intents(map_id: MapIdPath, runtime: RuntimeDep, tenant: Tenant) -> IntentList:
    """Every intent not yet expired, as the caller's API key may see it.

    Its own are in full under ``intents`` (ordered by id); under ``others`` is the airspace
    other API keys' intents take (path, times, radius; ordered by departure), without id,
    owner or version.
    """
    return await runtime.run(airspace.list_intents, runtime, map_id, tenant)


@router.delete(
    "/{map_id}/intents/{intent_id}",
    status_code=204,
    summary="Release an intent",
    responses=problem_responses(401, 404, 422, 500, 503),
)
async def release_intent(
    map_id: MapIdPath, intent_id: IntentIdPath, runtime: RuntimeDep, tenant: Tenant
) -> Response:
    """Remove the caller's intent from the airspace.

    404 ``unknown_intent`` if it is not active or not the caller's: another API key's intent
    cannot be deleted, and is not confirmed to exist.
    """
    await runtime.run(airspace.release_intent, runtime, map_id, intent_id, tenant)
    return Response(status_code=204)
