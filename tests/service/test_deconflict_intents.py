"""Deconflict plans and fleets among the airspace's intents: round them, giving way, later.

The oracles are the service's own acceptance (a deconflicted plan posted at once is 201: the
store's exact 4D check said so), uas-standards' F3548 types, and geometry by hand (how far a
path stays from a square).
"""

from __future__ import annotations

import implicitdict
import pytest
from uas_standards.astm.f3548.v21.api import Volume4D as StandardVolume4D

from tests.service.intent_airspace import (
    NOW,
    deconflict,
    distance_to_square,
    intent_of,
    post,
    square_extent,
    waypoints,
)


def test_a_deconflict_plan_flies_round_an_intent_sent_as_extents_while_it_is_open(empty_airspace):
    client, map_id = empty_airspace
    # the square is open from now on: the straight line through it is not flown
    accepted = post(client, map_id, {"extents": [square_extent(0, 600)]})
    assert accepted.status_code == 201, accepted.text
    plan = deconflict(client, map_id, [10, 100], [190, 100], departure_at=NOW)
    assert plan["departure_at"] == NOW  # round it, not after it
    # kept off by its radius, safety distance and the position uncertainty (0.5 + 0.6 + 2)
    assert distance_to_square(plan["waypoints"]) >= 3.1 - 1e-6
    for volume in plan["volumes"]:
        implicitdict.ImplicitDict.parse(volume, StandardVolume4D)
    body = {"waypoints": plan["waypoints"], "departure_at": plan["departure_at"]}
    assert post(client, map_id, body).status_code == 201


def test_an_intent_sent_as_extents_is_in_no_plans_way_before_it_opens(empty_airspace):
    client, map_id = empty_airspace
    later = square_extent(300, 600)  # opens 5 minutes from now
    assert post(client, map_id, {"extents": [later]}).status_code == 201
    plan = deconflict(client, map_id, [10, 100], [190, 100], departure_at=NOW)
    assert plan["departure_at"] == NOW
    assert plan["metrics"]["length_m"] == pytest.approx(180.0, abs=0.5)  # straight through
    assert plan["reserved_area_time_m2s"] > 0


def test_a_deconflict_plan_gives_way_where_its_volumes_would_meet_an_intents(empty_airspace):
    client, map_id = empty_airspace
    # a path across the route: a plan among paths keeps its separation at every instant, but
    # volumes (10 s stretches, windows 5 s wider) that cross seconds apart still meet
    east = {"waypoints": waypoints([(5, 100, 0), (195, 100, 47.5)]), "departure_at": NOW}
    assert post(client, map_id, east).status_code == 201
    request = {"map_id": map_id, "start": [100, 5], "goal": [100, 195], "departure_at": NOW}
    blind = client.post("/v1/plan", json=request).json()
    assert post(client, map_id, intent_of(blind, NOW)).status_code == 409  # it must give way
    plan = deconflict(client, map_id, [100, 5], [100, 195], departure_at=NOW)
    assert plan["metrics"]["wait_s"] > 0 or plan["departure_at"] > NOW
    assert plan["metrics"]["arrival_s"] + plan["departure_at"] > blind["metrics"]["arrival_s"] + NOW
    assert post(client, map_id, intent_of(plan, plan["departure_at"])).status_code == 201


def test_a_plan_whose_start_is_taken_as_it_departs_departs_later(empty_airspace):
    client, map_id = empty_airspace
    taken = post(client, map_id, {"extents": [square_extent(0, 40)]})  # over the start
    assert taken.status_code == 201, taken.text
    plan = deconflict(client, map_id, [100, 100], [190, 100], departure_at=NOW)
    assert plan["departure_at"] >= NOW + 40  # the square is open until 40 s: no way out before
    body = {"waypoints": plan["waypoints"], "departure_at": plan["departure_at"]}
    assert post(client, map_id, body).status_code == 201


def test_a_fleet_flies_round_an_intent_sent_as_extents_while_it_is_open(empty_airspace):
    client, map_id = empty_airspace
    assert post(client, map_id, {"extents": [square_extent(0, 600)]}).status_code == 201
    mission = {"id": "east", "start": [10, 100], "goal": [190, 100]}
    request = {"map_id": map_id, "missions": [mission], "departure_at": NOW}
    answer = client.post("/v1/fleet/plan", json=request)
    assert answer.status_code == 200, answer.text
    (item,) = answer.json()["plans"]
    # kept off the square's discs: at least its radius, safety distance and the position
    # uncertainty (0.5 + 0.6 + 2) from the square itself
    assert distance_to_square(item["waypoints"]) >= 3.1 - 1e-6
    ignoring = client.post("/v1/fleet/plan", json={**request, "avoid_intents": False}).json()
    assert distance_to_square(ignoring["plans"][0]["waypoints"]) == 0.0  # straight through
