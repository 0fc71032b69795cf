"""End to end: a zone file's CONDITIONAL zone is a soft zone, priced in a plan, over uvicorn.

The server runs with ``SKYROUTE_ZONE_CONDITIONAL_WEIGHT``; the zone is written by
:mod:`tests.e2e.zone_file_docs` over the map's origin (to about 1 cm in metres).
"""

from __future__ import annotations

import httpx
import pytest
import shapely

from tests.e2e.zone_file_docs import layer, origin, polygon, zone, zone_file

BOX = [(20.0, 8.0), (40.0, 8.0), (40.0, 22.0), (20.0, 22.0)]
START, GOAL = [3, 15], [57, 15]


def _map() -> dict:
    conditional = zone("C-1", "CONDITIONAL", polygon(BOX, layer(0, 120)))
    document = zone_file(conditional)
    return {
        "bounds": [0, 0, 60, 30],
        "origin": origin(),
        "zone_files": [{"format": "ed318", "document": document}],
    }


@pytest.mark.parametrize(("weight", "crosses"), [("0", True), ("20", False)])
def test_a_plan_reports_its_length_in_a_conditional_zone(start_uvicorn, weight, crosses):
    with (
        start_uvicorn(SKYROUTE_ZONE_CONDITIONAL_WEIGHT=weight) as url,
        httpx.Client(base_url=url, timeout=60) as client,
    ):
        registered = client.post("/v1/maps", json=_map())
        assert registered.status_code == 201, registered.text
        (read,) = registered.json()["file_zones"]
        assert (read["restriction"], read["weight"]) == ("CONDITIONAL", float(weight))
        body = {"map_id": registered.json()["map_id"], "start": START, "goal": GOAL}
        planned = client.post("/v1/plan", json=body)
    assert planned.status_code == 200, planned.text
    metrics = planned.json()["metrics"]
    line = shapely.LineString([(w["x"], w["y"]) for w in planned.json()["waypoints"]])
    inside = line.intersection(shapely.Polygon(BOX)).length
    assert metrics["soft_zone_length_m"] == pytest.approx(inside, abs=0.01)
    assert (inside > 19.0) is crosses
    assert metrics["weighted_length_m"] == pytest.approx(
        metrics["length_m"] + float(weight) * metrics["soft_zone_length_m"]
    )
