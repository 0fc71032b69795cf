"""The real Hamburg OpenStreetMap footprints plan through the API as they are (buildings only)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely

from bench.common.datasets import HAMBURG_DATASETS, load_footprints
from planner import AltitudeConfig, HeightRule, obstacles_from_geojson


@pytest.mark.shared_data
def test_raw_osm_footprints_register_and_plan_in_lon_lat(bench_data, client):
    path = bench_data / HAMBURG_DATASETS["hamburg_1km2"]
    collection = json.loads(path.read_text())
    collection["only_buildings"] = True  # the file itself is untouched OSM output
    registered = client.post("/v1/maps", json=collection)
    assert registered.status_code in (200, 201), registered.text
    summary = registered.json()
    footprints = load_footprints(bench_data, "hamburg_1km2")
    assert summary["frame"] == "wgs84"
    assert summary["obstacle_count"] == len(footprints.obstacles)
    assert summary["bounds_m"] == pytest.approx(footprints.bounds)

    route = json.loads((path.parent / "waypoints.geojson").read_text())
    stops = route["features"][0]["geometry"]["coordinates"]
    pairs = [{"start": a, "goal": b} for a, b in zip(stops[:-1], stops[1:], strict=True)]
    batch = client.post("/v1/plan/batch", json={"map_id": summary["map_id"], "pairs": pairs})
    assert batch.status_code == 200, batch.text
    answer = batch.json()
    assert answer["frame"] == "wgs84" and answer["succeeded"] >= len(pairs) // 2

    is_building = lambda feature: bool((feature["properties"] or {}).get("building"))  # noqa: E731
    raised, _ = obstacles_from_geojson(collection, footprints.frame, is_building, HeightRule())
    clearance_m = AltitudeConfig().vertical_clearance_m  # building:levels: a plan at a level
    for pair, result in zip(pairs, answer["results"], strict=True):
        if result["error"] is not None:
            assert result["error"]["code"] in {"start_in_margin", "goal_in_margin"} | {
                "start_not_joined",
                "goal_not_joined",
                "start_in_obstacle",
                "goal_in_obstacle",
                "goal_unreachable",
            }
            continue
        lonlat = np.array([[w["x"], w["y"]] for w in result["waypoints"]])
        assert lonlat[0] == pytest.approx(pair["start"], abs=1e-9)
        assert lonlat[-1] == pytest.approx(pair["goal"], abs=1e-9)
        x, y = footprints.frame.to_local(lonlat[:, 0], lonlat[:, 1])
        line = shapely.LineString(np.column_stack([x, y]))
        cruise_m = result["metrics"]["cruise_m"]  # round what reaches it, over what is lower
        union = shapely.union_all([o.geometry for o in raised if o.top_m + clearance_m > cruise_m])
        assert not line.intersects(union)
        metrics = result["metrics"]
        assert metrics["min_clearance_m"] >= 1.1  # in 3D: the roofs below count too
        assert shapely.distance(line, union) == pytest.approx(
            metrics["min_clearance_horizontal_m"], abs=1e-6
        )
        assert metrics["min_clearance_m"] <= metrics["min_clearance_horizontal_m"] + 1e-6
