"""POST /v1/fleet/plan on a city map over uvicorn: missions longer than a window are planned.

A fleet on a city used to plan only in one fine window round all its routes, and a fleet
reaching farther was refused (422 ``not_on_city_map``); now each mission is planned across the
city's windows. The oracle of the plans' separation is the tests' own closest approach
(:mod:`tests.closest_approach`): the two UAVs' positions interpolated on the union of their
waypoint times, and the distance of two straight relative motions minimised in closed form.
"""

from __future__ import annotations

import httpx
import numpy as np

from tests.closest_approach import Timeline, closest_approach_m, held

# 3 x 2 km, nothing in it: a city (6,000,000 cells); a crossing takes three windows
WIDE = {"bounds": [0, 0, 3000, 2000], "obstacles": []}
MISSIONS = [
    {"id": "first", "start": [5, 5], "goal": [2995, 1995]},
    {"id": "second", "start": [6, 5], "goal": [2990, 1995]},  # 1 m apart at take-off
]
HOLD_S = 30.0  # the fleet's hold at a goal (SKYROUTE_FLEET_HOLD_S's default)


def _track(item: dict) -> Timeline:
    points = np.array([[w["x"], w["y"]] for w in item["waypoints"]])
    times = np.array([w["t"] for w in item["waypoints"]]) + item["departure_s"]
    return held(points, times, HOLD_S)


def test_a_fleet_across_a_city_is_planned_mission_by_mission(start_uvicorn):
    with start_uvicorn() as base, httpx.Client(base_url=base, timeout=120) as client:
        registered = client.post("/v1/maps", json=WIDE)
        assert registered.status_code == 201 and registered.json()["kind"] == "city"
        body = {"map_id": registered.json()["map_id"], "missions": MISSIONS}
        answer = client.post("/v1/fleet/plan", json=body)
        assert answer.status_code == 200, answer.text  # was 422 not_on_city_map
        ends = {"start": MISSIONS[1]["start"], "goal": MISSIONS[1]["goal"]}
        alone = client.post("/v1/plan", json={"map_id": body["map_id"], **ends})
    fleet = answer.json()
    assert (fleet["planned"], fleet["solo_conflicts"], fleet["conflicts"]) == (2, 1, 0)
    first, second = fleet["plans"]
    assert first["method"] == "solo" and first["reached"] and second["reached"]
    # it takes off 1 m from the first: no time-aware plan leaves while that one is there (a
    # window by window plan would have to start inside its separation), so it waits on the ground
    assert second["method"] == "ground_delay" and second["delay_s"] > 0
    assert second["waypoints"][0]["t"] == second["delay_s"]
    # its path is the plan across the windows that POST /v1/plan gives
    assert second["metrics"]["length_m"] == alone.json()["metrics"]["length_m"]
    assert second["metrics"]["length_m"] > 3500
    # both radii (0.5 m) and the larger safety distance (0.6 m) kept at every instant
    assert closest_approach_m(_track(first), _track(second)) >= 1.6 - 1e-6
