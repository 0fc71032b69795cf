"""POST /v1/fleet/plan over uvicorn with SKYROUTE_FLEET_LEVEL_STEP_M: a mission changes level."""

from __future__ import annotations

import httpx

OPEN = {"bounds": [0, 0, 100, 100], "obstacles": []}
AT_40 = {"altitude": {"cruise_m": 40}}
MISSIONS = [
    {"id": "east", "start": [10, 50], "goal": [90, 50], "uav": AT_40},
    {"id": "north", "start": [50, 10], "goal": [50, 90], "uav": AT_40},
]


def test_a_mission_conflicting_at_one_height_flies_another_level(start_uvicorn):
    with start_uvicorn(SKYROUTE_FLEET_LEVEL_STEP_M="15") as base:
        answer = httpx.post(
            f"{base}/v1/fleet/plan", json={"map": OPEN, "missions": MISSIONS}, timeout=120
        )
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert (body["solo_conflicts"], body["conflicts"]) == (1, 0)
    east, north = body["plans"]
    assert (east["method"], north["method"]) == ("solo", "level")
    assert {w["z"] for w in east["waypoints"]} == {40}
    (height,) = {w["z"] for w in north["waypoints"]}
    # bands +- 5 m (the vertical uncertainty) and 5 m between them (the vertical separation)
    assert abs(height - 40) >= 15 and height == north["cruise_m"] and north["delay_s"] == 0
