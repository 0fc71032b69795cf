"""Zones with active periods through the API: which hold for a plan, refusals, maps unchanged."""

from __future__ import annotations

import json
import re

import pytest

from planner import build_map, plan
from tests.service.conftest import running

BLOCK = [[40, 20], [60, 20], [60, 80], [40, 80]]
START, GOAL = [10, 50], [90, 50]
NOW = 1_800_000_000.0  # the manual clock's UNIX time
UTC_NOW = "2027-01-15T08:00:00Z"  # NOW as an RFC 3339 instant


def _zone(**fields) -> dict:
    return {"id": "zone", "kind": "no_fly", "polygon": BLOCK, **fields}


def _map(*obstacles: dict) -> dict:
    return {"bounds": [0, 0, 100, 100], "obstacles": list(obstacles)}


def _plan(client, body: dict, status: int = 200) -> dict:
    response = client.post("/v1/plan", json=body)
    assert response.status_code == status, response.text
    return response.json()


def _length(answer: dict) -> float:
    return answer["metrics"]["length_m"]


def _without_timings(answer: dict) -> dict:
    metrics = {k: v for k, v in answer["metrics"].items() if k != "planning_ms"}
    return {**answer, "metrics": metrics}


@pytest.fixture(scope="module")
def clocked():
    from tests.service.conftest import ManualClock

    with running(clock=ManualClock(NOW).clock()) as client:
        yield client


def test_the_manual_clock_and_the_instant_agree():
    from planner import read_instant

    assert read_instant(UTC_NOW) == NOW


@pytest.mark.parametrize(
    ("period", "straight"),
    [
        ({"start": 30, "end": 90}, True),  # opens after the flight has crossed (t = 7 to 13 s)
        ({"start": 5, "end": 90}, False),  # holds while it would cross
        ({"start": "2027-01-15T10:00:00Z", "end": "2027-01-15T11:00:00Z"}, True),  # 2 h on
        ({"start": "2027-01-15T07:00:00Z", "end": "2027-01-15T09:00:00+01:00"}, True),  # closed
        ({"start": "2027-01-15T07:00:00Z", "end": "2027-01-15T08:30:00Z"}, False),
    ],
)
def test_a_zone_holds_for_a_plan_only_while_the_flight_may_meet_it(clocked, period, straight):
    body = {"map": _map(_zone(active=[period])), "start": START, "goal": GOAL}
    answer = _plan(clocked, body)  # departs now: the app's clock
    assert (_length(answer) == pytest.approx(80.0)) is straight
    assert (_length(answer) > 81.0) is not straight


def test_departure_at_moves_the_flight_against_the_periods(clocked):
    period = {"start": "2027-01-15T10:00:00Z", "end": "2027-01-15T11:00:00Z"}
    body = {"map": _map(_zone(active=[period])), "start": START, "goal": GOAL}
    assert _length(_plan(clocked, {**body, "departure_at": NOW + 7195})) > 81.0
    assert _length(_plan(clocked, {**body, "departure_at": NOW + 10_800})) == pytest.approx(80.0)


@pytest.mark.parametrize(
    ("period", "says"),
    [
        ({"start": 90, "end": 30}, "zone 'zone': its active period 0 must start before it ends"),
        ({"start": 30, "end": "2027-01-15T10:00:00Z"}, "both RFC 3339 instants or both numbers"),
        ({"start": "2027-01-15T10:00:00", "end": "2027-01-15T11:00:00"}, "with an offset"),
        ({"start": "tomorrow", "end": "later"}, "RFC 3339"),
    ],
)
def test_periods_that_say_no_time_are_refused_naming_the_zone(client, period, says):
    problem = client.post("/v1/maps", json=_map(_zone(active=[period]))).json()
    assert problem["code"] == "invalid_map", problem
    assert says in problem["detail"]


def test_only_zones_take_periods(client):
    building = {"id": "shed", "polygon": BLOCK, "active": [{"start": 0, "end": 1}]}
    problem = client.post("/v1/maps", json=_map(building)).json()
    assert problem["code"] == "validation_error"
    assert re.search("a building takes height_m and min_height_m, not active", json.dumps(problem))


def test_a_geojson_zone_takes_periods_too(clocked):
    ring = [[9.9895, 53.5495], [9.9905, 53.5495], [9.9905, 53.5505], [9.9895, 53.5505]]
    feature = {
        "type": "Feature",
        "id": "zone-1",
        "properties": {"kind": "no_fly", "active": [{"start": 5, "end": 90}]},
        "geometry": {"type": "Polygon", "coordinates": [[*ring, ring[0]]]},
    }
    city = {"type": "FeatureCollection", "features": [feature], "margin_m": 40.0}
    body = {"map": city, "start": [9.9890, 53.55], "goal": [9.9910, 53.55]}
    around = _length(_plan(clocked, body))
    feature["properties"]["active"] = [{"start": 300, "end": 900}]  # after it has crossed
    straight = _length(_plan(clocked, body))
    assert straight == pytest.approx(133.0, abs=1.0) and around > straight + 5
    feature["properties"]["active"] = [{"start": 900, "end": 300}]
    problem = _plan(clocked, body, 422)
    assert problem["code"] == "invalid_map" and "'zone-1'" in problem["detail"]


def test_a_map_without_periods_answers_exactly_as_before(clocked):
    zone, shed = _zone(), {"id": "shed", "polygon": [[20, 0], [25, 0], [25, 30], [20, 30]]}
    body = {"map": _map(zone, shed), "start": START, "goal": GOAL}
    plain = _plan(clocked, body)
    termed = _plan(clocked, {**body, "departure_at": NOW + 10, "authorizations": ["zone"]})
    assert _without_timings(termed) == _without_timings(plain)
    walls = build_map([BLOCK, shed["polygon"]], bounds=(0, 0, 100, 100))
    flat = plan(walls, START, GOAL)  # the planner without any zone terms
    assert [[w["x"], w["y"]] for w in plain["waypoints"]] == flat.waypoints.tolist()
    assert [w["t"] for w in plain["waypoints"]] == flat.times_s.tolist()


def test_a_plan_waits_at_a_gate_until_its_zone_closes(clocked):
    # A wall across a 60 m x 200 m map with one gate (y 16..24) that a zone fills for the first
    # 40 s; the way round the wall's far end is about 350 m. At 4 m/s the UAV reaches the
    # gate's clearance (x = 26.9) long before 40 s: it waits there, then flies straight on.
    answer = _plan(clocked, _gate_body())
    waits = _waits(answer)
    assert len(waits) == 1
    before, after = waits[0]
    assert before["x"] < 26.9 and after["t"] <= 40.0 + 1e-3  # at the gate's edge until it opens
    assert after["t"] - before["t"] > 30.0
    assert answer["metrics"]["zone_wait_s"] == pytest.approx(after["t"] - before["t"])
    assert answer["metrics"]["length_m"] == pytest.approx(50.0, abs=1.5)  # through the gate
    assert answer["metrics"]["arrival_s"] >= 40.0 + (55 - 26.9) / 4.0


def _gate_body(**gate_fields) -> dict:
    """A wall across a 60 m x 200 m map, its gate (y 16..24) a zone for the first 40 s."""
    walls = [
        {"id": "low", "polygon": [[28, 0], [32, 0], [32, 16], [28, 16]]},
        {"id": "high", "polygon": [[28, 24], [32, 24], [32, 190], [28, 190]]},
    ]
    gate = {
        "id": "gate",
        "kind": "no_fly",
        "polygon": [[28, 16], [32, 16], [32, 24], [28, 24]],
        "active": [{"start": 0, "end": 40}],
        **gate_fields,
    }
    obstacles = [*walls, gate]
    return {
        "map": {"bounds": [0, 0, 60, 200], "obstacles": obstacles},
        "start": [5, 20],
        "goal": [55, 20],
    }


def _waits(answer: dict) -> list[tuple[dict, dict]]:
    """The waits of a plan: two waypoints at one place and height, the time running on."""
    points = answer["waypoints"]
    return [
        (a, b)
        for a, b in zip(points, points[1:], strict=False)
        if (a["x"], a["y"], a.get("z")) == (b["x"], b["y"], b.get("z")) and b["t"] > a["t"]
    ]


LEVEL_30 = {"altitude": {"min_m": 30, "max_m": 30, "cruise_m": 30}}  # climb 10 s, descent 20 s


def test_a_plan_at_a_level_waits_at_the_gate_on_the_zones_clock(clocked):
    flat = _plan(clocked, _gate_body())
    answer = _plan(clocked, {**_gate_body(), "uav": LEVEL_30})
    [(before, after)] = _waits(answer)
    [(_, flat_after)] = _waits(flat)
    # at the gate's edge at 30 m after the 10 s climb, until the flat plan's wait ends (39.75 s)
    assert (before["z"], after["z"]) == (30, 30) and before["x"] < 26.9 and before["t"] > 10.0
    assert after["t"] == pytest.approx(flat_after["t"]) == pytest.approx(39.75)
    metrics = answer["metrics"]
    assert metrics["zone_wait_s"] == pytest.approx(after["t"] - before["t"])
    assert metrics["arrival_s"] == pytest.approx(flat["metrics"]["arrival_s"] + 20.0)
    assert metrics["length_m"] == pytest.approx(flat["metrics"]["length_m"])  # through the gate


def test_a_plan_at_a_level_under_the_gate_zones_floor_flies_straight_without_waiting(clocked):
    answer = _plan(clocked, {**_gate_body(floor_m=40), "uav": LEVEL_30})
    assert _waits(answer) == []
    metrics = answer["metrics"]
    assert metrics["length_m"] == pytest.approx(50.0) and metrics["zone_wait_s"] is None
    assert metrics["arrival_s"] == pytest.approx(10.0 + 50.0 / 4.0 + 20.0)
