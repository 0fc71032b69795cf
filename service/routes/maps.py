"""POST /v1/maps and GET /v1/maps/{map_id}: register a map once, plan on it many times.

Both answers are made on the planning thread, JSON included: a summary of many zone-file zones
is megabytes of positions.
"""

from __future__ import annotations

import gzip
from typing import Annotated

from fastapi import APIRouter, Body, Path, Request, Response

from planner import Deadline
from service.app import registry as maps
from service.app.runtime import ApiKey, Runtime, RuntimeDep, Tenant
from service.app.validation import off_loop_validation
from service.flows import map_summary as summaries
from service.problems.openapi import problem_responses
from service.schemas import MapDocument, MapIn, MapSummary

__all__ = ["router"]

_GZIP_FROM_BYTES = 1 << 16  # a map answer this large goes gzipped to a client that takes it

router = APIRouter(
    prefix="/v1", tags=["maps"], dependencies=[ApiKey], route_class=off_loop_validation()
)

MapBody = Annotated[
    MapIn,
    Body(description="A local map in metres, or a GeoJSON FeatureCollection in lon/lat."),
]
MapIdPath = Annotated[
    str,
    Path(
        max_length=100,
        description="A map id from POST /v1/maps (64 hex digits), or 'demo'.",
        examples=["demo"],
    ),
]

# OpenAPI links: what a client (and schemathesis's stateful run) can do with the new map's id.
_MAP_ID = {"map_id": "$response.body#/map_id"}
_MAP_LINKS = {
    "GetMap": {"operationId": "get_map_v1_maps__map_id__get", "parameters": _MAP_ID},
    "AcceptIntent": {
        "operationId": "accept_intent_v1_airspace__map_id__intents_post",
        "parameters": _MAP_ID,
    },
    "ListIntents": {
        "operationId": "list_intents_v1_airspace__map_id__intents_get",
        "parameters": _MAP_ID,
    },
}


def _registered(
    runtime: Runtime, body: MapIn, tenant: str, deadline: Deadline
) -> tuple[str, bool, bytes]:
    """The map registered: its id, whether it was built now, and its summary's JSON."""
    entry, built = maps.register_map(runtime, body, tenant, deadline)
    return entry.map_id, built, summaries.map_summary(entry).model_dump_json().encode()


def _document(
    runtime: Runtime, map_id: str, deadline: Deadline, gzip_ok: bool
) -> tuple[bytes, bool]:
    """A registered map's summary and canonical content as JSON, and whether it is gzipped.

    Gzipped (fast, level 1) when the client takes it and the answer is large: a city's is a
    hundred megabytes or more.
    """
    entry = maps.lookup_map(runtime, map_id, "map_id", deadline)
    summary = summaries.map_summary(entry, map_id).model_dump_json()
    # The document is stored as canonical JSON: splice it in rather than parse it again.
    content = summary[:-1].encode() + b',"map":' + entry.document + b"}"
    if gzip_ok and len(content) >= _GZIP_FROM_BYTES:
        return gzip.compress(content, compresslevel=1, mtime=0), True
    return content, False


def _takes_gzip(request: Request) -> bool:
    """Whether ``Accept-Encoding`` takes gzip: named with a q above 0, else ``*`` so."""
    weights = {}
    for part in request.headers.get("accept-encoding", "").split(","):
        name, *params = (piece.strip() for piece in part.split(";"))
        q = next((param[2:] for param in params if param.startswith("q=")), "1")
        weights[name.lower()] = _weight(q)
    return weights.get("gzip", weights.get("*", 0.0)) > 0


def _weight(q: str) -> float:
    """A q-value; one that is no number refuses."""
    try:
        return float(q)
    except ValueError:
        return 0.0


@router.post(
    "/maps",
    status_code=201,
    response_model=MapSummary,
    summary="Register a map",
    responses={
        201: {"links": _MAP_LINKS},
        200: {
            "model": MapSummary,
            "description": "The map was already registered.",
            "links": _MAP_LINKS,
        },
        **problem_responses(400, 401, 413, 415, 422, 500, 507),
    },
)
async def register_map(
    body: MapBody, runtime: RuntimeDep, request: Request, tenant: Tenant
) -> Response:
    """Build the map's grid and fields and keep them; the id is the hash of the canonical map.

    201 when built now, 200 when this process already had it. The canonical map goes to the
    state store, so every worker process and replica plans on the id from then on (each
    builds its own grids from the stored map at its first request). It counts among the
    tenant's maps (``max_maps_per_tenant``, else 507 ``too_many_maps``) until nobody has used
    it for ``map_idle_expiry_s``.
    """
    deadline = runtime.work.deadline_for(request)
    map_id, built, content = await runtime.work.run(
        request, deadline, _registered, runtime, body, tenant, deadline
    )
    headers = {"Location": f"/v1/maps/{map_id}"}
    status = 201 if built else 200
    return Response(content, status, headers, media_type="application/json")


@router.get(
    "/maps/{map_id}",
    response_model=MapDocument,
    summary="A registered map and what was built from it",
    responses=problem_responses(401, 404, 422, 500, 503),
)
async def get_map(map_id: MapIdPath, runtime: RuntimeDep, request: Request) -> Response:
    """The summary of a registered map and its canonical content.

    Gzipped (``Content-Encoding: gzip``) from 64 KiB when the request's ``Accept-Encoding``
    takes gzip, as browsers and HTTP clients send by default.

    A map registered by another worker or replica is built here from the state store first,
    as planning work (queue and deadline).
    """
    deadline = runtime.work.deadline_for(request)
    content, gzipped = await runtime.work.run(
        request, deadline, _document, runtime, map_id, deadline, _takes_gzip(request)
    )
    headers = {"Vary": "Accept-Encoding"} | ({"Content-Encoding": "gzip"} if gzipped else {})
    return Response(content, headers=headers, media_type="application/json")
