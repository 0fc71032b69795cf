"""POST /v1/fleet/plan in 3D: missions on levels apart cross; a conflicting one changes level.

The oracle of "clear" is the planner's own exact check, fed with motions the test makes from
the answer's waypoints and their heights (z), each band z +- the vertical uncertainty (5 m).
"""

from __future__ import annotations

import time

import pytest

from planner import FleetSeparation, Motion, TimedPath, conflicting_pairs
from service.flows.airspace_reads import readable_intents

OPEN = {"bounds": [0, 0, 100, 100], "obstacles": []}
EAST = {"id": "east", "start": [10, 50], "goal": [90, 50]}
NORTH = {"id": "north", "start": [50, 10], "goal": [50, 90]}
UNCERTAINTY_M = 5.0  # intent_vertical_uncertainty_m's default
HOLD_S = 10.0


def _at(mission: dict, cruise_m: float, **band: float) -> dict:
    return {**mission, "uav": {"altitude": {"cruise_m": cruise_m, **band}}}


def _motions(answer: dict, widen_m: float = UNCERTAINTY_M) -> list[Motion]:
    """The answer's plans as motions on the fleet clock, each in its waypoints' heights."""
    motions = []
    for item in answer["plans"]:
        times = [item["departure_s"] + w["t"] for w in item["waypoints"]]
        points = [[w["x"], w["y"]] for w in item["waypoints"]]
        heights = {w["z"] for w in item["waypoints"]}
        assert len(heights) == 1  # a flat plan, at one height throughout
        (z,) = heights
        held = TimedPath(points, times).held_until(times[-1] + HOLD_S)
        motions.append(Motion(item["id"], 0.5, 0.6, held, (z - widen_m, z + widen_m)))
    return motions


@pytest.fixture
def levels_client(make_client, tmp_path):
    with make_client(state_dir=tmp_path, intent_margin_s=HOLD_S, fleet_level_step_m=15) as c:
        yield c


def test_missions_crossing_at_heights_far_apart_both_fly_solo(make_client, tmp_path):
    low = {**EAST, "uav": {"cruise_altitude_m": 40}}
    high = {**NORTH, "uav": {"cruise_altitude_m": 100}}
    with make_client(state_dir=tmp_path, intent_margin_s=HOLD_S) as client:  # default settings
        body = client.post("/v1/fleet/plan", json={"map": OPEN, "missions": [low, high]}).json()
    assert (body["solo_conflicts"], body["conflicts"]) == (0, 0)
    east, north = body["plans"]
    assert (east["method"], north["method"]) == ("solo", "solo")
    assert (east["delay_s"], north["delay_s"]) == (0, 0)
    assert (east["cruise_m"], north["cruise_m"]) == (40, 100)
    assert {w["z"] for w in north["waypoints"]} == {100} and north["metrics"]["cruise_m"] == 100
    # their paths cross: at one height the same plans would conflict
    flat = [m.at_band((0.0, 0.0)) for m in _motions(body)]
    assert len(conflicting_pairs(flat)) == 1


def test_a_conflict_at_one_height_moves_a_mission_to_another_level(levels_client):
    missions = [_at(EAST, 40), _at(NORTH, 40)]
    answer = levels_client.post("/v1/fleet/plan", json={"map": OPEN, "missions": missions})
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert (body["solo_conflicts"], body["conflicts"]) == (1, 0)
    east, north = body["plans"]
    assert east["method"] == "solo" and north["method"] == "level"
    assert north["delay_s"] == 0 and north["extra_length_m"] == 0
    heights = [{w["z"] for w in item["waypoints"]} for item in (east, north)]
    assert heights[0] == {40} and heights[1] == {north["cruise_m"]}
    apart = abs(north["cruise_m"] - 40) - 2 * UNCERTAINTY_M
    assert apart >= FleetSeparation().vertical_m
    assert conflicting_pairs(_motions(body)) == []
    moved_back = [m.at_band((35.0, 45.0)) for m in _motions(body)]
    assert len(conflicting_pairs(moved_back)) == 1  # the level, not a detour, clears it


def test_a_mission_whose_band_has_no_other_level_is_planned_around(levels_client):
    narrow = _at(NORTH, 40, min_m=35, max_m=50)  # 25 and 55 m are outside it
    body = levels_client.post(
        "/v1/fleet/plan", json={"map": OPEN, "missions": [_at(EAST, 40), narrow]}
    ).json()
    east, north = body["plans"]
    assert north["method"] == "time_aware" and north["cruise_m"] == 40 and north["delay_s"] > 0
    assert body["conflicts"] == 0 and conflicting_pairs(_motions(body)) == []


def test_an_intent_at_another_height_is_not_in_a_missions_way(levels_client):
    map_id = levels_client.post("/v1/maps", json=OPEN).json()["map_id"]
    now = time.time() + 30
    crossing = {
        "waypoints": [{"x": 50, "y": 90, "t": 0}, {"x": 50, "y": 10, "t": 20}],
        "departure_at": now,
        "uav": {"cruise_altitude_m": 100},
    }
    assert levels_client.post(f"/v1/airspace/{map_id}/intents", json=crossing).status_code == 201
    request = {"map_id": map_id, "missions": [EAST], "departure_at": now}
    body = levels_client.post("/v1/fleet/plan", json=request).json()
    assert body["intents_avoided"] == 1 and body["solo_conflicts"] == 0
    assert body["plans"][0]["method"] == "solo"
    at_its_height = {**request, "missions": [_at(EAST, 100)]}
    body = levels_client.post("/v1/fleet/plan", json=at_its_height).json()
    assert body["solo_conflicts"] == 1
    (east,) = body["plans"]
    assert east["method"] == "level" and abs(east["cruise_m"] - 100) >= 15


def test_a_reserved_mission_reserves_its_band_at_its_cruise_height(make_client, tmp_path):
    georeferenced = {**OPEN, "origin": {"lon": 9.99, "lat": 53.55}}
    with make_client(state_dir=tmp_path) as client:
        map_id = client.post("/v1/maps", json=georeferenced).json()["map_id"]
        request = {"map_id": map_id, "reserve": True, "missions": [_at(EAST, 80)]}
        body = client.post("/v1/fleet/plan", json=request).json()
        assert body["reservation"]["reserved"], body
        (plan,) = body["plans"]
        assert plan["cruise_m"] == 80 and {w["z"] for w in plan["waypoints"]} == {80}
        runtime = client.app.state.runtime
        records = runtime.store.active_intents(map_id, runtime.clock.unix_s())
        entry = runtime.cache.get(map_id)
        ((_, intent),) = readable_intents(runtime, entry, records)
    volumes = intent.airspace
    assert {(v.lower_m, v.upper_m) for v in volumes} == {(80 - UNCERTAINTY_M, 80 + UNCERTAINTY_M)}
