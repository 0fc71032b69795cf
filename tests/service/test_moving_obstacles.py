"""Moving obstacles in POST /v1/plan and /v1/plan/batch: plans that keep their separation.

Every plan keeps its separation from every mover at every instant, waits where it must (two
waypoints at one position, a loiter item in missions), reads positions on GeoJSON maps as
lon/lat, and flies under a mover above its heights. The track contract (bad tracks, limits) is
test_track_contract.py's.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from planner import LocalFrame, TimedPath, Track, closest_approach
from tests.service.mover_requests import GOAL, OPEN_MAP, ORIGIN, START, body_with, problem_of

# --- plans that keep their separation --------------------------------------------------------

CROSSING = {
    "id": "heli-1",
    "radius_m": 3.0,
    "samples": [{"t": 0.0, "position": [100.0, 0.0]}, {"t": 25.0, "position": [100.0, 100.0]}],
}


HEAD_ON = {
    "id": "uav-7",
    "radius_m": 0.5,
    "t": 0.0,
    "position": [190.0, 52.0],
    "velocity": [-4.0, 0.0],
}


def _track(obstacle, frame=None):
    if "samples" in obstacle:
        samples = [(s["t"], s["position"]) for s in obstacle["samples"]]
        return Track.from_samples(obstacle["id"], obstacle["radius_m"], samples)
    return Track.constant_velocity(
        obstacle["id"],
        obstacle["radius_m"],
        obstacle["t"],
        obstacle["position"],
        obstacle["velocity"],
    )


def test_a_plan_keeps_its_separation_from_every_mover_at_every_instant(client):
    answer = client.post("/v1/plan", json=body_with(CROSSING, HEAD_ON))
    assert answer.status_code == 200, answer.text
    plan = answer.json()
    assert plan["reached"]
    times = np.array([w["t"] for w in plan["waypoints"]])
    points = np.array([[w["x"], w["y"]] for w in plan["waypoints"]])
    assert times[0] == 0 and np.all(np.diff(times) >= 0)
    metrics = plan["metrics"]
    by_id = {s["obstacle_id"]: s for s in metrics["separations"]}
    assert set(by_id) == {"heli-1", "uav-7"}
    for obstacle in (CROSSING, HEAD_ON):
        distance, when = closest_approach(TimedPath(points, times), _track(obstacle))
        required = 0.5 + obstacle["radius_m"] + 0.6
        assert distance >= required - 1e-6
        assert by_id[obstacle["id"]]["distance_m"] == pytest.approx(distance)
        assert by_id[obstacle["id"]]["time_s"] == pytest.approx(when)
    assert metrics["min_separation_m"] == pytest.approx(
        min(s["distance_m"] for s in by_id.values())
    )
    assert metrics["arrival_s"] == pytest.approx(times[-1])
    waits = [
        b - a
        for a, b, p, q in zip(times[:-1], times[1:], points[:-1], points[1:], strict=True)
        if (p == q).all()
    ]
    assert metrics["wait_s"] == pytest.approx(sum(waits))


def test_without_movers_the_separation_is_null_and_nothing_waits(client):
    plan = client.post("/v1/plan", json=body_with()).json()
    assert plan["metrics"]["min_separation_m"] is None
    assert plan["metrics"]["separations"] == [] and plan["metrics"]["wait_s"] == 0


def test_a_wait_is_two_waypoints_at_one_position_and_a_loiter_item_in_missions(client):
    """A mover parks in the only corridor for 40 s, too wide to pass: the UAV waits, then goes."""
    walls = [
        {"id": "north", "polygon": [[60, 54], [140, 54], [140, 100], [60, 100]]},
        {"id": "south", "polygon": [[60, 0], [140, 0], [140, 46], [60, 46]]},
    ]
    body = {
        "map": {"bounds": [0, 0, 200, 100], "obstacles": walls, "origin": ORIGIN},
        "start": START,
        "goal": GOAL,
        "moving_obstacles": [
            {
                "id": "parked",
                "radius_m": 2.5,
                "samples": [
                    {"t": 0.0, "position": [100.0, 50.0]},
                    {"t": 40.0, "position": [100.0, 50.0]},
                    {"t": 50.0, "position": [300.0, 50.0]},
                ],
            },
        ],
    }
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 200, response.text
    plan = response.json()
    points = [(w["x"], w["y"]) for w in plan["waypoints"]]
    times = [w["t"] for w in plan["waypoints"]]
    waits = [
        (points[i], times[i + 1] - times[i])
        for i in range(len(points) - 1)
        if points[i] == points[i + 1]
    ]
    assert waits and all(duration > 0 for _, duration in waits)
    assert plan["metrics"]["wait_s"] == pytest.approx(sum(d for _, d in waits))
    holds, run = [], 0.0  # consecutive waits at one position fly as one loiter
    for index in range(len(points) - 1):
        if points[index] == points[index + 1]:
            run += times[index + 1] - times[index]
        elif run:
            holds, run = [*holds, run], 0.0
    holds += [run] if run else []
    mission = client.post("/v1/plan", json={**body, "format": "qgc_plan"}).json()
    loiters = [i for i in mission["mission"]["items"] if i["command"] == 19]
    assert [i["params"][0] for i in loiters] == pytest.approx(holds)
    feature = client.post("/v1/plan", json={**body, "format": "geojson"}).json()
    assert feature["properties"]["times"] == pytest.approx(times)
    wpl = client.post("/v1/plan", json={**body, "format": "wpl"}).text
    assert sum(line.split("\t")[3] == "19" for line in wpl.splitlines()[1:]) == len(loiters)


def test_a_vehicle_that_cannot_hover_never_waits(client):
    body = {**body_with(CROSSING), "uav": {"can_hover": False}}
    response = client.post("/v1/plan", json=body)
    if response.status_code == 200:
        plan = response.json()
        assert plan["metrics"]["wait_s"] == 0
        points = [(w["x"], w["y"]) for w in plan["waypoints"]]
        assert all(a != b for a, b in itertools.pairwise(points))
    else:
        assert response.json()["code"] == "no_safe_plan"


def test_an_unavoidable_conflict_is_no_safe_plan_with_the_obstacle_and_time(client):
    """A mover sits on the goal for ever: no plan can keep the separation."""
    squatter = {"id": "squatter", "radius_m": 2.0, "position": GOAL, "velocity": [0.0, 0.0]}
    problem = problem_of(client, body_with(squatter))
    assert problem["code"] == "no_safe_plan"
    assert problem["obstacle_id"] == "squatter"
    assert problem["time_s"] is not None and math.isfinite(problem["time_s"])


def test_positions_on_geojson_maps_are_lon_lat_and_velocities_metres_per_second(client):
    bbox = [9.9890, 53.5490, 9.9920, 53.5510]
    frame = LocalFrame.centred_on(bbox)
    start_lonlat = frame.to_lonlat(np.array(-80.0), np.array(0.0))
    goal_lonlat = frame.to_lonlat(np.array(80.0), np.array(0.0))
    heli_lonlat = frame.to_lonlat(np.array(0.0), np.array(-60.0))
    body = {
        "map": {"type": "FeatureCollection", "bbox": bbox, "features": []},
        "start": [float(v) for v in start_lonlat],
        "goal": [float(v) for v in goal_lonlat],
        "moving_obstacles": [
            {
                "id": "heli",
                "radius_m": 3.0,
                "t": 0.0,
                "position": [float(v) for v in heli_lonlat],
                "velocity": [0.0, 3.0],
            },
        ],
    }
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 200, response.text
    plan = response.json()
    lon = np.array([w["x"] for w in plan["waypoints"]])
    lat = np.array([w["y"] for w in plan["waypoints"]])
    x, y = frame.to_local(lon, lat)
    times = np.array([w["t"] for w in plan["waypoints"]])
    heli = Track.constant_velocity("heli", 3.0, 0.0, (0.0, -60.0), (0.0, 3.0))
    distance, _ = closest_approach(TimedPath(np.column_stack([x, y]), times), heli)
    assert distance >= 0.5 + 3.0 + 0.6 - 1e-3
    assert plan["metrics"]["separations"][0]["distance_m"] == pytest.approx(distance, abs=1e-3)


def test_a_batch_plans_every_pair_around_the_movers(client):
    body = {
        "map": OPEN_MAP,
        "pairs": [{"start": START, "goal": GOAL}, {"start": [10.0, 20.0], "goal": [190.0, 80.0]}],
        "moving_obstacles": [CROSSING],
    }
    response = client.post("/v1/plan/batch", json=body)
    assert response.status_code == 200, response.text
    for item in response.json()["results"]:
        assert item["reached"]
        separation = item["metrics"]["separations"][0]
        assert separation["obstacle_id"] == "heli-1"
        assert separation["distance_m"] >= 0.5 + 3.0 + 0.6 - 1e-6


# --- an endpoint no grid joins: the static route's code, not no_safe_plan ---------------------

COURTYARD = [[10.5, 10.5], [12.9, 10.5], [12.9, 12.9], [10.5, 12.9]]  # no centre keeps 1.1 m


YARD_MAP = {
    "bounds": [0, 0, 40, 40],
    "resolution_m": 1.0,
    "obstacles": [{"polygon": [[5, 5], [20, 5], [20, 20], [5, 20]], "holes": [COURTYARD]}],
}


@pytest.mark.parametrize("which", ["start", "goal"])
@pytest.mark.parametrize("moving", [False, True])
def test_a_point_in_a_courtyard_no_grid_reaches_is_not_joined(client, which, moving):
    yard, open_end = [11.7, 11.7], [35.0, 35.0]  # the yard point keeps 1.2 m from its walls
    ends = (
        {"start": yard, "goal": open_end} if which == "start" else {"start": open_end, "goal": yard}
    )
    crossing = {"id": "c", "radius_m": 1.0, "position": [30.0, 0.0], "velocity": [0.0, 2.0]}
    body = {"map": YARD_MAP, **ends, "moving_obstacles": [crossing] if moving else []}
    problem = problem_of(client, body)
    assert (problem["code"], problem["field"]) == (f"{which}_not_joined", which)


# --- a band of heights ------------------------------------------------------------------------

HELI = {
    "id": "heli",
    "radius_m": 5.0,
    "t": 0.0,
    "position": [100.0, -10.0],
    "velocity": [0.0, 60.0 / 22.5],
}  # (on the line when the UAV gets there)


def test_a_helicopter_above_the_uav_s_heights_is_flown_under_and_one_at_them_avoided(client):
    envelope = {"altitude": {"min_m": 20, "max_m": 60, "cruise_m": 40}}
    alone = client.post("/v1/plan", json={**body_with(), "uav": envelope}).json()
    high = {**HELI, "z_min_m": 150.0, "z_max_m": 300.0}
    under = client.post("/v1/plan", json={**body_with(high), "uav": envelope}).json()
    assert under["waypoints"] == alone["waypoints"]  # at its level, as without the helicopter
    assert under["metrics"]["separations"] == []
    level = {**HELI, "z_min_m": 20.0, "z_max_m": 60.0}
    met = client.post("/v1/plan", json={**body_with(level), "uav": envelope}).json()
    (separation,) = met["metrics"]["separations"]
    assert separation["distance_m"] >= 0.5 + 0.6 + 5.0 - 1e-6
    flat = client.post("/v1/plan", json=body_with(high)).json()  # no envelope: every mover counts
    assert [s["obstacle_id"] for s in flat["metrics"]["separations"]] == ["heli"]
    assert flat["metrics"]["separations"][0]["distance_m"] >= 0.5 + 0.6 + 5.0 - 1e-6
