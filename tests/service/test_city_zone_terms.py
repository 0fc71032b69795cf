"""The zone terms on a city map: the plan crosses what each case of the zone-terms map says."""

from __future__ import annotations

import pytest

from tests.service.zone_terms_map import (
    CASE_IDS,
    CASES,
    GOAL,
    START,
    crossings,
    reaches_goal,
    zone_map,
)


@pytest.fixture(scope="module")
def city_map(tmp_path_factory):
    from tests.service.conftest import running

    state = tmp_path_factory.mktemp("city-zones")
    with running(max_cells=10_000, state_dir=state) as client:  # 20,000 cells: a city
        answer = client.post("/v1/maps", json=zone_map())
        assert answer.status_code == 201, answer.text
        assert answer.json()["kind"] == "city"
        yield client, answer.json()["map_id"]


@pytest.mark.parametrize(("terms", "crossed"), CASES, ids=CASE_IDS)
def test_a_city_plan_crosses_what_the_case_says(city_map, terms, crossed):
    client, map_id = city_map
    body = {"map_id": map_id, "start": START, "goal": GOAL, **terms}
    answer = client.post("/v1/plan", json=body)
    assert answer.status_code == 200, answer.text
    waypoints = answer.json()["waypoints"]
    assert reaches_goal(waypoints) and crossings(waypoints) == crossed
