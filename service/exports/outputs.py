"""A plan outcome as the HTTP answer in the requested format: JSON, GeoJSON, QGC .plan or WPL."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from fastapi import Response

from planner import PlanningError, PlanResult
from service.exports import formats
from service.exports.fences import FenceTerms, plan_geofence
from service.exports.geojson import geojson_feature
from service.flows import convert
from service.flows.planning import PlanOutcome
from service.flows.utm_wire import wire_volumes
from service.maps.cache import MapEntry
from service.problems.bodies import problem_for
from service.schemas import (
    AlgorithmName,
    BaselineResult,
    BatchItem,
    BatchRequest,
    BatchResponse,
    LineStringFeature,
    OutputFormat,
    PlanRequest,
    PlanResponse,
    QGCPlanDocument,
    UAVSettings,
)

__all__ = [
    "batch_response",
    "plan_response",
    "plan_responses",
    "render_plan",
]

GEOJSON_MEDIA_TYPE = "application/geo+json"
WPL_MEDIA_TYPE = "text/plain"


def plan_responses() -> dict[int | str, dict[str, Any]]:
    """OpenAPI: the 200 answer of POST /v1/plan in each format (a new dict for each app)."""
    return {
        200: {
            "model": PlanResponse | QGCPlanDocument,
            "description": "The plan: JSON (format json), a QGroundControl .plan (format "
            "qgc_plan), a GeoJSON Feature (format geojson) or a QGC WPL 110 mission (format wpl).",
            "content": {
                GEOJSON_MEDIA_TYPE: {"schema": LineStringFeature.model_json_schema()},
                WPL_MEDIA_TYPE: {"schema": {"type": "string"}},
            },
        }
    }


def _baseline(
    algorithm: str, outcome: PlanResult | PlanningError, cruise_m: float
) -> BaselineResult:
    name = AlgorithmName(algorithm)
    if isinstance(outcome, PlanningError):
        return BaselineResult(algorithm=name, reached=False, error=problem_for(outcome))
    return BaselineResult(
        algorithm=name,
        status=outcome.status,
        reached=outcome.reached,
        metrics=convert.metrics_out(outcome, cruise_m),
    )


def plan_response(outcome: PlanOutcome, map_id: str, uav: UAVSettings) -> PlanResponse:
    """The JSON answer of a plan; a flat plan's waypoints are at the vehicle's cruise height."""
    result, cruise_m = outcome.result, convert.flat_cruise_m(uav)
    cleared = outcome.cleared
    return PlanResponse(
        map_id=map_id,
        frame="wgs84" if outcome.entry.geographic else "local",
        algorithm=AlgorithmName(result.algorithm),
        status=result.status,
        reached=result.reached,
        waypoints=convert.waypoints_3d(outcome.entry, result, cruise_m),
        metrics=convert.metrics_out(result, cruise_m),
        baselines={name: _baseline(name, b, cruise_m) for name, b in outcome.baselines.items()},
        departure_at=None if cleared is None else cleared.departure_at,
        volumes=None if cleared is None else wire_volumes(outcome.entry, cleared.flight.volumes),
        reserved_area_time_m2s=None if cleared is None else cleared.flight.reserved_m2s,
    )


def _mission(
    outcome: PlanOutcome, uav: UAVSettings, format: OutputFormat, near_m: float
) -> Response:
    result = outcome.result
    path = result.path
    lon, lat = convert.lonlat_of(outcome.entry, path.points)
    times = path.times_s  # waits (one position twice) become loiter items
    altitude, speed = convert.flat_cruise_m(uav), uav.speed_mps
    heights = result.level.heights_m if result.level is not None else None  # else flat
    if format == "qgc_plan":
        envelope = convert.altitude_config(uav, at_level=True)
        assert envelope is not None
        terms = FenceTerms(outcome.zones, near_m, envelope.vertical_clearance_m)
        fence = plan_geofence(outcome.entry, result, terms)
        document = formats.qgc_plan(
            lon, lat, altitude, speed, times_s=times, heights_m=heights, geofence=fence
        )
        return _download(json.dumps(document), "application/json", "skyroute.plan")
    text = formats.qgc_wpl(lon, lat, altitude, speed, times_s=times, heights_m=heights)
    return _download(text, WPL_MEDIA_TYPE, "skyroute.waypoints")


def _download(content: str, media_type: str, filename: str) -> Response:
    """A mission file, with the name a browser or ``curl -OJ`` saves it under."""
    headers = {"Content-Disposition": f'attachment; filename="{filename}"'}
    return Response(content, media_type=media_type, headers=headers)


def render_plan(
    outcome: PlanOutcome, request: PlanRequest, map_id: str, geofence_near_m: float
) -> Response:
    """The answer in the request's format; a ``.plan``'s geofence holds the zones near.

    ``geofence_near_m`` is how near (:mod:`service.exports.fences`).
    """
    if request.format in ("qgc_plan", "wpl"):
        return _mission(outcome, request.uav, request.format, geofence_near_m)
    answer = plan_response(outcome, map_id, request.uav)
    if request.format == "json":
        return Response(answer.model_dump_json(), media_type="application/json")
    path = outcome.result.path
    lon, lat = convert.lonlat_of(outcome.entry, path.points)  # RFC 7946: WGS84
    properties = {**answer.model_dump(mode="json", exclude={"waypoints"}), "frame": "wgs84"}
    heights = convert.heights_of(outcome.result, convert.flat_cruise_m(request.uav))
    coords = np.column_stack([lon, lat, heights])  # metres above ground, the third position
    feature = geojson_feature(coords, path.times_s, properties)
    return _download(json.dumps(feature), GEOJSON_MEDIA_TYPE, "skyroute.geojson")


def batch_response(
    entry: MapEntry,
    map_id: str,
    outcomes: list[PlanResult | PlanningError],
    request: BatchRequest,
) -> BatchResponse:
    """The answer of a batch: every pair's plan or problem, in request order."""
    pairs, cruise_m = request.pairs, convert.flat_cruise_m(request.uav)
    results = []
    for index, (pair, outcome) in enumerate(zip(pairs, outcomes, strict=True)):
        if isinstance(outcome, PlanningError):
            problem = problem_for(outcome, field_prefix=f"pairs[{index}]")
            results.append(BatchItem(index=index, id=pair.id, error=problem))
            continue
        results.append(
            BatchItem(
                index=index,
                id=pair.id,
                status=outcome.status,
                reached=outcome.reached,
                waypoints=convert.waypoints_3d(entry, outcome, cruise_m),
                metrics=convert.metrics_out(outcome, cruise_m),
            )
        )
    failed = sum(item.error is not None for item in results)
    return BatchResponse(
        map_id=map_id,
        frame="wgs84" if entry.geographic else "local",
        succeeded=len(results) - failed,
        failed=failed,
        results=results,
    )
