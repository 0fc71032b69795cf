"""On a GeoJSON map every problem speaks lon/lat: no local metres, no grid cells, on any route.

Every documented code is either sent here on a GeoJSON map (and its message checked) or listed
as one whose message names no place, with the reason; a new code must be put in one of them.
"""

from __future__ import annotations

import json
import re
from typing import Any

import pytest

from planner import InvalidPointError, PointNotJoinedError
from service.app.registry import register_map
from service.problems.callers_terms import restate
from service.problems.table import documented_kinds
from service.schemas import GeoJSONMap

LON0, LAT0 = 9.99, 53.55
DLON, DLAT = 0.0015, 0.0009  # about 100 m by 100 m in Hamburg


def _at(fx: float, fy: float) -> list[float]:
    """A point at fractions of the map's width and height."""
    return [round(LON0 + fx * DLON, 8), round(LAT0 + fy * DLAT, 8)]


def _ring(fx0: float, fy0: float, fx1: float, fy1: float) -> list[list[float]]:
    return [_at(fx0, fy0), _at(fx1, fy0), _at(fx1, fy1), _at(fx0, fy1), _at(fx0, fy0)]


def _feature(name: str, *rings: list[list[float]]) -> dict[str, Any]:
    return {
        "type": "Feature",
        "id": name,
        "properties": {},
        "geometry": {"type": "Polygon", "coordinates": list(rings)},
    }


def _map(*features: dict[str, Any], **extra: Any) -> dict[str, Any]:
    return {
        "type": "FeatureCollection",
        "bbox": [*_at(0, 0), *_at(1, 1)],
        "features": list(features),
        **extra,
    }


TOWER = _map(_feature("tower", _ring(0.4, 0.4, 0.6, 0.6)))
# A closed courtyard round the middle: the middle is free but cannot be reached.
COURTYARD = _map(_feature("court", _ring(0.2, 0.2, 0.8, 0.8), _ring(0.3, 0.3, 0.7, 0.7)))
START, GOAL, MIDDLE = _at(0.1, 0.1), _at(0.9, 0.9), _at(0.5, 0.5)
NEAR_TOWER = _at(0.39, 0.5)  # about 1 m west of the tower: inside the 1.1 m margin
OUTSIDE = [9.9, 53.5]


def _plan(**fields: Any) -> dict[str, Any]:
    return {"map": TOWER, "start": START, "goal": GOAL, **fields}


def _mover(**fields: Any) -> list[dict[str, Any]]:
    return [
        {"id": "heli", "radius_m": 2.0, "t": 0.0, "position": MIDDLE, "velocity": [0, 0], **fields}
    ]


# code -> a /v1/plan body that answers it on a GeoJSON map
PLACED: dict[str, dict[str, Any]] = {
    "start_out_of_bounds": _plan(start=OUTSIDE),
    "goal_out_of_bounds": _plan(goal=OUTSIDE),
    "start_in_obstacle": _plan(start=MIDDLE),
    "goal_in_obstacle": _plan(goal=MIDDLE),
    "start_in_margin": _plan(start=NEAR_TOWER),
    "goal_in_margin": _plan(goal=NEAR_TOWER),
    "goal_unreachable": _plan(map=COURTYARD, goal=MIDDLE),
    "map_too_large": _plan(map={**TOWER, "bbox": [9.0, 53.0, 10.0, 54.0]}),
    "invalid_map": _plan(
        map=_map(_feature("bad", _ring(0.4, 0.4, 0.6, 0.6), _ring(0.7, 0.7, 0.8, 0.8)))
    ),
    "track_outside_map": _plan(moving_obstacles=_mover(position=[10.5, 53.55])),
    "track_too_fast": _plan(moving_obstacles=_mover(velocity=[500, 0])),
    "no_safe_plan": _plan(moving_obstacles=_mover(position=GOAL, radius_m=30.0)),
    "track_times_not_increasing": _plan(
        moving_obstacles=[
            {
                "id": "heli",
                "radius_m": 2.0,
                "samples": [{"t": 1.0, "position": START}, {"t": 1.0, "position": GOAL}],
            }
        ]
    ),
    "duplicate_track_id": _plan(moving_obstacles=_mover() * 2),
}
TIGHT_SETTINGS = {"max_edge_cells": 10}  # map_too_complex needs a low limit of its own
PLACED_WITH_SETTINGS = {"map_too_complex": _plan()}

UNJOINED = {"clearance_m": 1.2, "required_m": 1.1, "radius_m": 3.0, "resolution_m": 2.0}
# code -> the planner's error, restated directly: invalid_* is only reachable with a non-finite
# point, which validation refuses first; *_not_joined needs a point the grid cannot reach.
RESTATED = {
    "invalid_start": InvalidPointError(
        "start must be two finite numbers", which="start", point=(0.0, 0.0)
    ),
    "invalid_goal": InvalidPointError(
        "goal must be two finite numbers", which="goal", point=(0.0, 0.0)
    ),
    "start_not_joined": PointNotJoinedError(
        "start (-41.2, -44.5) is not joined", which="start", point=(-41.2, -44.5), **UNJOINED
    ),
    "goal_not_joined": PointNotJoinedError(
        "goal (41.2, 44.5) is not joined", which="goal", point=(41.2, 44.5), **UNJOINED
    ),
}

# code -> why its message names no place (so there is nothing to say in lon/lat)
PLACELESS = {
    "malformed_json": "the body's form",
    "unsupported_media_type": "the body's form",
    "validation_error": "the field's name and pydantic's words",
    "non_finite_number": "the field's name",
    "not_found": "a path",
    "method_not_allowed": "a method",
    "body_too_large": "a byte count",
    "internal_error": "a fixed text",
    "unauthorized": "the key",
    "invalid_track": "the planner's reason; the service's own track checks come first",
    "planning_timeout": "a time",
    "cancelled": "a fixed text",
    "planning_failed": "the base of planner errors, each with its own code",
    "unknown_map": "a map id",
    "too_many_obstacles": "counts",
    "too_many_vertices": "counts",
    "batch_too_large": "counts",
    "format_needs_georeference": "local maps only",
    "not_on_city_map": "a feature, on a city map",
    "too_many_tracks": "counts",
    "too_many_track_samples": "counts",
    "too_many_published_zones": "counts",
    "invalid_zone": "a zone id and the field",
    "inside_zone": "a zone id and a time",
    "track_radius_not_positive": "a radius (refused by validation first)",
    "track_not_finite": "a track id (refused by validation first)",
    "session_not_started": "message order",
    "session_started": "message order",
    "not_ready": "readiness",
    "overloaded": "the queue",
    "shutting_down": "the process",
    "body_timeout": "a time",
    "too_many_requests": "counts",
    "store_unavailable": "the store",
    "map_memory_full": "byte counts of the map cache",
    "too_many_maps": "counts",
    "too_many_intents": "counts",
    "intent_conflict": "distances in metres between two intents, and the other intent's id",
    "departure_too_far": "a time",
    "unknown_intent": "an intent id",
    "unknown_suggestion": "a suggestion id",
    "position_out_of_range": "the intent's waypoint as sent: it is no lon/lat to restate",
    "position_outside_map": "an intent's waypoint: test_intent_inputs checks its lon/lat extent",
    "stale_ovn": "a version",
    "airspace_not_clear": "plans tried and seconds of delay",
    "invalid_state_transition": "two F3548 states",
    "invalid_volume": "the order of times or altitudes, a polygon's form, a radius",
}

_PAIR = re.compile(r"[(\[](-?\d+(?:\.\d+)?), (-?\d+(?:\.\d+)?)[)\]]")
_RANGE = re.compile(r"\b(lon|lat) (-?\d+(?:\.\d+)?)\.\.(-?\d+(?:\.\d+)?)")
_EXTENT_CODES = {"map_too_large", "map_too_complex", "track_outside_map"} | {
    f"{which}_out_of_bounds" for which in ("start", "goal")
}


def _assert_in_callers_terms(code: str, detail: str) -> None:
    """No grid cell, no local x/y, and every point and range of the message is lon/lat."""
    assert not re.search(r"\bcells? *[(\[]", detail), detail  # grid coordinates
    assert not re.search(r"\b[xy] -?\d", detail), detail  # a local extent
    for lon, lat in _PAIR.findall(detail):
        assert abs(float(lon) - LON0) < 2 and abs(float(lat) - LAT0) < 2, detail
    for axis, low, high in _RANGE.findall(detail):
        centre = LON0 if axis == "lon" else LAT0
        assert abs(float(low) - centre) < 2 and abs(float(high) - centre) < 2, detail
    if code in _EXTENT_CODES:
        assert {axis for axis, _, _ in _RANGE.findall(detail)} == {"lon", "lat"}, detail


def _problem(response: Any, code: str) -> dict[str, Any]:
    assert response.status_code == 422, response.text
    problem = response.json()
    assert problem["code"] == code, problem
    return problem


def test_every_code_is_checked_or_says_why_it_names_no_place():
    codes = {code for kind in documented_kinds() for code in kind.codes()}
    placed = set(PLACED) | set(PLACED_WITH_SETTINGS) | set(RESTATED)
    assert placed.isdisjoint(PLACELESS)
    assert placed | set(PLACELESS) == codes


@pytest.mark.parametrize("code", sorted(PLACED))
def test_plan_problems_on_a_geojson_map_speak_lon_lat(client, code):
    problem = _problem(client.post("/v1/plan", json=PLACED[code]), code)
    _assert_in_callers_terms(code, problem["detail"])


def test_map_too_complex_gives_the_extent_in_lon_lat(make_client):
    with make_client(**TIGHT_SETTINGS) as tight:
        body = PLACED_WITH_SETTINGS["map_too_complex"]
        problem = _problem(tight.post("/v1/plan", json=body), "map_too_complex")
    _assert_in_callers_terms("map_too_complex", problem["detail"])


def test_the_extent_is_the_maps_own_in_lon_lat(client):
    body = PLACED["start_out_of_bounds"]
    detail = _problem(client.post("/v1/plan", json=body), "start_out_of_bounds")["detail"]
    assert detail.startswith("start (9.9, 53.5) is outside the map's extent lon 9.99")
    (lon, lat) = [r for r in _RANGE.findall(detail)]
    assert float(lon[1]) == pytest.approx(LON0, abs=1e-6)
    assert float(lon[2]) == pytest.approx(LON0 + DLON, abs=1e-6)
    assert float(lat[1]) == pytest.approx(LAT0, abs=1e-6)
    assert float(lat[2]) == pytest.approx(LAT0 + DLAT, abs=1e-6)
    large = _problem(client.post("/v1/plan", json=PLACED["map_too_large"]), "map_too_large")
    assert "extent lon 9.000000..10.000000, lat 53.000000..54.000000" in large["detail"]
    assert "km by" in large["detail"]


def test_goal_unreachable_names_the_points_not_cells(client):
    body = PLACED["goal_unreachable"]
    problem = _problem(client.post("/v1/plan", json=body), "goal_unreachable")
    assert f"goal ({MIDDLE[0]:.7g}, {MIDDLE[1]:.7g})" in problem["detail"]
    assert "cell" not in problem["detail"]


# The point errors through every other route that takes points.
POINT_CODES = ["start_out_of_bounds", "goal_in_obstacle", "start_in_margin", "goal_unreachable"]


def _via_batch(client: Any, body: dict[str, Any]) -> dict[str, Any]:
    batch = {"map": body["map"], "pairs": [{"start": body["start"], "goal": body["goal"]}]}
    response = client.post("/v1/plan/batch", json=batch)
    assert response.status_code == 200, response.text
    return response.json()["results"][0]["error"]


def _via_fleet(client: Any, body: dict[str, Any]) -> dict[str, Any]:
    mission = {"id": "m", "start": body["start"], "goal": body["goal"]}
    response = client.post("/v1/fleet/plan", json={"map": body["map"], "missions": [mission]})
    assert response.status_code == 200, response.text
    return response.json()["plans"][0]["error"]


def _via_stream(client: Any, body: dict[str, Any]) -> dict[str, Any]:
    response = client.post("/v1/replan/stream", json=body)
    if response.status_code != 200:  # refused before the first event
        return response.json()
    events = [block for block in response.text.split("\n\n") if "event: error" in block]
    assert events, response.text
    data = next(line for line in events[0].splitlines() if line.startswith("data:"))
    return json.loads(data.removeprefix("data:"))


def _via_session(client: Any, body: dict[str, Any]) -> dict[str, Any]:
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json({"type": "start", **body})
        reply = ws.receive_json()
    assert reply["type"] == "error", reply
    return reply["problem"]


@pytest.mark.parametrize(
    "route",
    [_via_batch, _via_fleet, _via_stream, _via_session],
    ids=["batch", "fleet", "stream", "session"],
)
@pytest.mark.parametrize("code", POINT_CODES)
def test_point_problems_speak_lon_lat_on_every_route(client, route, code):
    problem = route(client, PLACED[code])
    assert problem["code"] == code, problem
    _assert_in_callers_terms(code, problem["detail"])


@pytest.mark.parametrize("code", sorted(RESTATED))
def test_points_the_routes_cannot_reach_are_restated_as_sent(client, code):
    entry, _ = register_map(client.app.state.runtime, GeoJSONMap.model_validate(TOWER), "anonymous")
    error = RESTATED[code]
    restated = restate(entry, error, START, GOAL)
    assert type(restated) is type(error) and restated.__dict__ == error.__dict__
    sent = START if error.which == "start" else GOAL
    assert str(restated).startswith(f"{error.which} ({sent[0]:.7g}, {sent[1]:.7g}) ")
    _assert_in_callers_terms(code, str(restated))
