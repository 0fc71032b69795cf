"""/v1/airspace/{map_id}/intents: F3548 operational intents (strategic deconfliction).

POST creates, GET lists, ``GET/PUT/DELETE .../{intent_id}`` read, change and release one
(a change and a release present its ``ovn``), ``POST .../intents/query`` finds those that meet
a 4D volume; ``GET .../suggestions/{suggestion_id}`` hands out a refusal's suggestion that was
still planning when the refusal was answered.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Annotated

import orjson
from fastapi import APIRouter, Path, Query, Response

from service.app.runtime import ApiKey, Runtime, RuntimeDep, Tenant
from service.flows import airspace, intent_updates
from service.flows.suggestion_hand_off import kept_suggestion
from service.flows.suggestions import answered
from service.problems.openapi import problem_responses
from service.schemas.airspace import IntentChange, IntentQuery, IntentRequest
from service.schemas.intent_answers import IntentList, IntentResponse
from service.schemas.suggestions import KeptSuggestion

__all__ = ["router"]

router = APIRouter(prefix="/v1/airspace", tags=["airspace"], dependencies=[ApiKey])

MapIdPath = Annotated[
    str,
    Path(max_length=100, description="A registered map id, or 'demo'.", examples=["demo"]),
]
SuggestionIdPath = Annotated[
    str, Path(max_length=100, description="From a 409's suggestion_url.", examples=["9b1c..."])
]
IntentIdPath = Annotated[
    str, Path(max_length=100, description="An intent id from POST.", examples=["3f2a..."])
]
OvnQuery = Annotated[
    str,
    Query(
        min_length=1,
        max_length=128,
        description="The intent's current ovn (as F3548's DELETE asks).",
    ),
]

# OpenAPI links: the new intent can be listed, and released by its map, id and ovn.
_ONE = {"map_id": "$response.body#/map_id", "intent_id": "$response.body#/intent_id"}
_INTENT_LINKS = {
    "ReleaseIntent": {
        "operationId": "release_intent_v1_airspace__map_id__intents__intent_id__delete",
        "parameters": {**_ONE, "query.ovn": "$response.body#/ovn"},
    },
    "ListIntents": {
        "operationId": "list_intents_v1_airspace__map_id__intents_get",
        "parameters": {"map_id": "$response.body#/map_id"},
    },
}

_CONFLICT_RULE = """Two intents conflict when one of their F3548 volumes meets one of the
other's, exactly in 4D: outlines within 1 cm, altitude bands and time windows overlapping. An
intent is refused (409 ``intent_conflict``) only by an active intent of equal or higher
priority; a lower one it meets is accepted over, and that one's ``GET`` lists the conflict.
The refusal names the intent met (``intent_id``) when it is the caller's own; another
tenant's is not named. A refusal of waypoints carries a ``suggestion``: the same mission
planned to clear the airspace, as the body to send instead (a POST's to POST; a PUT's to PUT
to its ``intent_id``, with the ``ovn`` the refused PUT presented: a refusal leaves the intent's
ovn as it was); sent at once it is accepted unless the airspace changed meanwhile. Without one
(extents, a change of state or priority alone, no plan by the service's
``intent_suggestion_deadline_s``, a busy service) it is null and ``suggestion_reason`` says
why; when another check arrived while it was planning, the refusal is answered at once and
``suggestion_url`` says where to GET it. Waypoints are made into volumes (each stretch buffered
by the radius, safety distance and the service's position uncertainty, its heights widened by
the vertical uncertainty, its window by the time uncertainty); extents are F3548 Volume4D (on a
georeferenced map: else 422 ``format_needs_georeference``), 422 ``invalid_volume`` when their
times or altitudes are missing or out of order, a polygon is not simple or a volume has ended,
``too_many_vertices`` past 10,000 in all. Every position must be on the map (422
``position_out_of_range``, ``position_outside_map``) and the departure at most the service's
``intent_max_ahead_s`` ahead (422 ``departure_too_far``). Atomic across every process and
replica that shares the state store."""


async def _written(runtime: Runtime, work: Callable[..., object], *args: object) -> Response:
    """``work(*args)``'s answer written from its JSON as it is, both on a worker thread.

    The JSON is the model's dump (a test holds them equal): building the model would validate
    every intent's hundreds of vertices, and FastAPI would dump it, validate the dump and dump
    it again; a listing's megabytes are not written on the event loop either.
    """
    content = await runtime.run(lambda: orjson.dumps(work(*args)))
    return Response(content, media_type="application/json")


@router.post(
    "/{map_id}/intents",
    status_code=201,
    response_model=IntentResponse,
    summary="Reserve airspace: a 4D path or F3548 extents",
    responses={
        201: {"links": _INTENT_LINKS},
        **problem_responses(400, 401, 404, 409, 413, 415, 422, 500, 503, 507),
    },
    description="Accept the intent for the caller's API key, or refuse it.\n\n" + _CONFLICT_RULE,
)
async def accept_intent(
    map_id: MapIdPath,
    body: IntentRequest,
    runtime: RuntimeDep,
    tenant: Tenant,
) -> Response:
    """Accept the intent, or refuse it (409 ``intent_conflict``, with a ``suggestion``).

    The answer is written straight from its JSON (``intent_views.response_json``), which is
    the model's dump: building the model would validate an 18 kB answer's hundreds of
    vertices, and FastAPI would dump it, validate the dump and dump it again.
    """
    arrived_at = time.monotonic()  # the suggestion's deadline counts from here
    accept = airspace.accept_intent
    accepted = await answered(runtime, accept, runtime, map_id, body, tenant, arrived_at)
    return Response(
        orjson.dumps(accepted),
        status_code=201,
        media_type="application/json",
        headers={"Location": f"/v1/airspace/{map_id}/intents/{accepted['intent_id']}"},
    )


@router.get(
    "/{map_id}/intents",
    response_model=IntentList,
    summary="The active intents of a map",
    responses=problem_responses(401, 404, 422, 500, 503),
)
async def list_intents(map_id: MapIdPath, runtime: RuntimeDep, tenant: Tenant) -> Response:
    """Every intent not yet expired, as the caller's API key may see it.

    Its own are in full under ``intents`` (ordered by id, with their ``ovn`` and
    ``conflicts``); under ``others`` is the airspace other API keys' intents take (volumes,
    path and times; ordered by departure), without id, owner, version or ovn.
    """
    return await _written(runtime, airspace.list_intents, runtime, map_id, tenant)


@router.post(
    "/{map_id}/intents/query",
    response_model=IntentList,
    summary="The active intents that meet a 4D volume",
    responses=problem_responses(400, 401, 404, 413, 415, 422, 500, 503),
)
async def query_intents(
    map_id: MapIdPath, body: IntentQuery, runtime: RuntimeDep, tenant: Tenant
) -> Response:
    """The intents whose volumes meet ``area_of_interest`` (an F3548 Volume4D), as the list.

    The caller's own in full, the others' airspace only. Without altitudes or times the area
    is unbounded there; it needs a georeferenced map.
    """
    return await _written(runtime, airspace.query_intents, runtime, map_id, body, tenant)


@router.get(
    "/{map_id}/intents/{intent_id}",
    response_model=IntentResponse,
    summary="One of the caller's intents",
    responses=problem_responses(401, 404, 422, 500, 503),
)
async def get_intent(
    map_id: MapIdPath, intent_id: IntentIdPath, runtime: RuntimeDep, tenant: Tenant
) -> IntentResponse:
    """The caller's intent whole: its ``ovn``, ``version``, F3548 ``operational_intent``.

    ``conflicts`` lists the active intents of equal or higher priority its volumes meet now.
    404 ``unknown_intent`` if it is not active or not the caller's.
    """
    return await runtime.run(airspace.get_intent, runtime, map_id, intent_id, tenant)


@router.put(
    "/{map_id}/intents/{intent_id}",
    response_model=IntentResponse,
    summary="Change an intent (with its ovn)",
    responses=problem_responses(400, 401, 404, 409, 413, 415, 422, 500, 503),
    description="New waypoints or extents, another state or priority, given the intent's "
    "current ``ovn``; answers its next version with a new ``ovn``. 409 ``stale_ovn`` (with "
    "``current_version``) when the ovn is not its current one; 409 "
    "``invalid_state_transition`` for a change F3548 does not allow from its state now "
    "(Accepted -> Activated; Activated <-> Nonconforming; Activated or Nonconforming -> "
    "Contingent); entering or in Nonconforming or Contingent, new volumes are its "
    "off-nominal ones and the change is not checked for conflicts.\n\n" + _CONFLICT_RULE,
)
async def change_intent(
    map_id: MapIdPath,
    intent_id: IntentIdPath,
    body: IntentChange,
    runtime: RuntimeDep,
    tenant: Tenant,
) -> IntentResponse:
    """Change the caller's intent if its ovn is still ``body.ovn`` (a conflict: a suggestion)."""
    arrived_at = time.monotonic()  # the suggestion's deadline counts from here
    change = intent_updates.change_intent
    return await answered(runtime, change, runtime, map_id, intent_id, body, tenant, arrived_at)


@router.delete(
    "/{map_id}/intents/{intent_id}",
    status_code=204,
    summary="Release an intent (with its ovn)",
    responses=problem_responses(401, 404, 409, 422, 500, 503),
)
async def release_intent(
    map_id: MapIdPath, intent_id: IntentIdPath, ovn: OvnQuery, runtime: RuntimeDep, tenant: Tenant
) -> Response:
    """Remove the caller's intent from the airspace, given its current ``ovn``.

    409 ``stale_ovn`` (with ``current_version``) when the ovn is not its current one; 404
    ``unknown_intent`` if it is not active or not the caller's: another API key's intent
    cannot be deleted, and is not confirmed to exist.
    """
    await runtime.run(intent_updates.release_intent, runtime, map_id, intent_id, ovn, tenant)
    return Response(status_code=204)


@router.get(
    "/{map_id}/suggestions/{suggestion_id}",
    response_model=KeptSuggestion,
    summary="A refusal's suggestion, from its 409's suggestion_url",
    responses={
        202: {"description": "Still planning (state planning): GET again after Retry-After."},
        **problem_responses(401, 404, 422, 500, 503),
    },
)
async def read_suggestion(
    map_id: MapIdPath, suggestion_id: SuggestionIdPath, runtime: RuntimeDep, tenant: Tenant
) -> Response:
    """The suggestion a refusal was answered without, once planned, to the caller whose it is.

    200 ``planned`` (``suggestion``: post it as a 409's) or ``failed`` (``suggestion_reason``);
    202 ``planning`` with ``Retry-After``; 404 ``unknown_suggestion`` once
    ``intent_suggestion_keep_s`` has passed, or for another API key's.
    """
    kept = await runtime.run(kept_suggestion, runtime, map_id, suggestion_id, tenant)
    planning = kept.state == "planning"
    return Response(
        orjson.dumps(kept.model_dump(mode="json")),
        status_code=202 if planning else 200,
        media_type="application/json",
        headers={"Retry-After": "1"} if planning else None,
    )
