"""Issue 22, defect 3: one bad intent never poisons a map's airspace.

Every coordinate of an intent is checked before anything is stored (lon/lat ranges, finite
projections, the map's extent plus the margin, in both frames), and an entry in the store that
cannot be read (an older version's, or one written by hand) is skipped with a log line and a
metric while every other request goes on. Both state stores run these tests.
"""

from __future__ import annotations

import json
import logging
import math
import time
import uuid

import numpy as np
import pytest

from planner import LocalFrame
from service.store import IntentRecord

BBOX = [9.99, 53.55, 10.0, 53.556]  # about 660 m x 670 m in Hamburg
FRAME = LocalFrame.centred_on((BBOX[0], BBOX[1], BBOX[2], BBOX[3]))


@pytest.fixture(params=["sqlite", "redis"])
def store_settings(request, tmp_path):
    """The settings of one state store: the embedded SQLite file or a real Redis."""
    if request.param == "sqlite":
        return {"state_dir": tmp_path}
    return {"state_dir": tmp_path, "redis_url": request.getfixturevalue("redis_url")}


def _unique_geojson_map():
    """A GeoJSON map of its own (a fresh content id: no intents of other tests on it)."""
    tag = uuid.uuid4().hex
    marker = {
        "type": "Feature",
        "geometry": {"type": "Point", "coordinates": [BBOX[0], BBOX[1]]},
        "properties": {"tag": tag},
    }
    return {"type": "FeatureCollection", "bbox": BBOX, "features": [marker]}


def _unique_local_map():
    tag = uuid.uuid4().hex
    return {
        "bounds": [0, 0, 100, 100],
        "obstacles": [{"id": tag, "polygon": [[40, 40], [60, 40], [60, 60], [40, 60]]}],
    }


def _lonlat(x, y):
    lon, lat = FRAME.to_lonlat(np.array(float(x)), np.array(float(y)))
    return float(lon), float(lat)


def _intent(points, departure_at=None):
    body = {"waypoints": [{"x": x, "y": y, "t": t} for x, y, t in points]}
    if departure_at is not None:
        body["departure_at"] = departure_at
    return body


def _geo_path(y_m, x0_m=-200.0, x1_m=200.0, seconds=60.0):
    return [(*_lonlat(x0_m, y_m), 0.0), (*_lonlat(x1_m, y_m), seconds)]


def _metric(client, name):
    for line in client.get("/metrics").text.splitlines():
        if line.startswith(name + " "):
            return float(line.split()[1])
    return 0.0


@pytest.mark.parametrize(
    ("bad", "code"),
    [
        ((392.0, 388.0), "position_out_of_range"),  # the waypoint: not a lon/lat at all
        ((10.0, 95.0), "position_out_of_range"),
        ((-181.0, 53.55), "position_out_of_range"),
        ((179.0, -89.0), "position_outside_map"),  # a lon/lat, but nowhere near the map
        (_lonlat(3_000.0, 0.0), "position_outside_map"),  # 3 km east: beyond the 1 km margin
    ],
)
def test_a_bad_waypoint_on_a_geojson_map_is_refused_and_nothing_is_stored(
    make_client, store_settings, bad, code
):
    with make_client(demo_map=False, **store_settings) as client:
        map_id = client.post("/v1/maps", json=_unique_geojson_map()).json()["map_id"]
        url = f"/v1/airspace/{map_id}/intents"
        points = [(*_lonlat(-100.0, 0.0), 0.0), (*bad, 10.0)]
        refused = client.post(url, json=_intent(points))
        assert refused.status_code == 422, refused.text
        assert refused.json()["code"] == code
        assert refused.json()["field"] == "waypoints[1]"
        if code == "position_outside_map":  # in the caller's terms: the extent in lon/lat
            assert "m outside the map's extent lon 9.98" in refused.json()["detail"]
        assert client.get(url).json()["intents"] == []
        # the airspace is as it was: a good intent and a deconflicted plan go on
        good = client.post(url, json=_intent(_geo_path(0.0)))
        assert good.status_code == 201, good.text
        assert all(math.isfinite(w["x"]) for w in good.json()["waypoints"])
        plan = {
            "map_id": map_id,
            "start": list(_lonlat(-150.0, 100.0)),
            "goal": list(_lonlat(150.0, 100.0)),
            "deconflict": True,
        }
        assert client.post("/v1/plan", json=plan).status_code == 200


def test_a_waypoint_far_outside_a_local_map_is_refused(make_client, store_settings):
    with make_client(demo_map=False, track_extent_margin_m=50.0, **store_settings) as client:
        map_id = client.post("/v1/maps", json=_unique_local_map()).json()["map_id"]
        url = f"/v1/airspace/{map_id}/intents"
        far = client.post(url, json=_intent([(5, 20, 0), (5_000, 20, 10)]))
        assert far.status_code == 422 and far.json()["code"] == "position_outside_map"
        assert far.json()["field"] == "waypoints[1]"
        near = client.post(url, json=_intent([(-40, 20, 0), (140, 20, 10)]))  # within 50 m
        assert near.status_code == 201, near.text


def _stored(intent_id, points_m, *, departure_at, times_s=(0.0, 60.0), **extra):
    document = {
        "intent_id": intent_id,
        "departure_at": departure_at,
        "radius_m": 0.5,
        "safety_distance_m": 0.6,
        "times_s": list(times_s),
        "points_m": points_m,
        "expires_at": departure_at + times_s[-1] + 30.0,
        **extra,
    }
    return json.dumps(document).encode()  # json.dumps writes NaN as an older version did


def test_unreadable_stored_intents_are_skipped_logged_and_counted(
    make_client, store_settings, caplog
):
    with make_client(demo_map=False, **store_settings) as client:
        map_id = client.post("/v1/maps", json=_unique_geojson_map()).json()["map_id"]
        store = client.app.state.runtime.store
        now = time.time()
        poisons = {
            "older-nan": _stored(
                "older-nan", [[-100.0, 0.0], [math.nan, math.nan]], departure_at=now
            ),
            "not-json": b"\x00 this is not json",
            "no-times": json.dumps({"intent_id": "no-times", "points_m": [[0, 0]]}).encode(),
            "too-far": _stored("too-far", [[0.0, 0.0], [1e12, 0.0]], departure_at=now),
            "wrong-id": _stored("another-id", [[0.0, 0.0], [1.0, 0.0]], departure_at=now),
        }
        for intent_id, document in poisons.items():
            record = IntentRecord(intent_id, now + 3_600.0, document)
            assert store.accept_intent(map_id, record, lambda active: None, now) is None
        url = f"/v1/airspace/{map_id}/intents"
        caplog.set_level(logging.WARNING, logger="skyroute.service")
        before = _metric(client, "skyroute_unreadable_intents_total")
        assert client.get(url).json()["intents"] == []
        accepted = client.post(url, json=_intent(_geo_path(0.0)))
        assert accepted.status_code == 201, accepted.text
        plan = {
            "map_id": map_id,
            "start": list(_lonlat(-150.0, 100.0)),
            "goal": list(_lonlat(150.0, 100.0)),
            "deconflict": True,
        }
        planned = client.post("/v1/plan", json=plan)
        assert planned.status_code == 200, planned.text
        seen = [s["obstacle_id"] for s in planned.json()["metrics"]["separations"]]
        assert seen == [accepted.json()["intent_id"]]
        mission = {"id": "m", "start": plan["start"], "goal": plan["goal"]}
        fleet = {"map_id": map_id, "missions": [mission]}
        assert client.post("/v1/fleet/plan", json=fleet).status_code == 200
        listed = client.get(url).json()["intents"]
        assert [i["intent_id"] for i in listed] == [accepted.json()["intent_id"]]
        # every read skipped all five: list, accept, plan, fleet, list
        assert _metric(client, "skyroute_unreadable_intents_total") - before == 5 * len(poisons)
        logged = " ".join(r.getMessage() for r in caplog.records if "unreadable" in r.getMessage())
        assert all(intent_id in logged for intent_id in poisons)
        assert "this is not json" not in logged  # the entry is named, never echoed
