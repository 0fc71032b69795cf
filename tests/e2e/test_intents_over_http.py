"""Issue 20 over real HTTP (uvicorn on 127.0.0.1): an F3548 intent's versions and its OVN.

Create, activate (a new version and OVN), a change with the stale OVN (409 with the current
version), then delete with the current OVN; the bodies parse with the uas-standards types.
"""

from __future__ import annotations

import time
import uuid

import httpx
import numpy as np
from implicitdict import ImplicitDict
from uas_standards.astm.f3548.v21.api import OperationalIntent

from planner import LocalFrame
from service.flows.utm_wire import time_json

ORIGIN = {"lon": 10.0, "lat": 53.0}


def _extent(start_unix_s: float) -> dict:
    lon, lat = LocalFrame(ORIGIN["lon"], ORIGIN["lat"]).to_lonlat(
        np.array([10.0, 50.0, 50.0, 10.0]), np.array([10.0, 10.0, 50.0, 50.0])
    )
    return {
        "volume": {
            "outline_polygon": {
                "vertices": [
                    {"lng": float(a), "lat": float(b)} for a, b in zip(lon, lat, strict=True)
                ]
            },
            "altitude_lower": {"value": 20.0, "reference": "W84", "units": "M"},
            "altitude_upper": {"value": 60.0, "reference": "W84", "units": "M"},
        },
        "time_start": time_json(start_unix_s),
        "time_end": time_json(start_unix_s + 600.0),
    }


def test_an_intent_is_created_activated_refused_stale_and_deleted_over_http(server):
    square = {
        "bounds": [0, 0, 60, 60],
        "origin": ORIGIN,
        "obstacles": [{"id": uuid.uuid4().hex, "polygon": [[0, 0], [1, 0], [1, 1]]}],
    }
    with httpx.Client(base_url=server, timeout=30) as http:
        map_id = http.post("/v1/maps", json=square).json()["map_id"]
        url = f"/v1/airspace/{map_id}/intents"
        created = http.post(url, json={"extents": [_extent(time.time() + 300.0)]})
        assert created.status_code == 201, created.text
        first = created.json()
        assert (
            ImplicitDict.parse(first["operational_intent"], OperationalIntent).reference.version
            == 1
        )
        one = created.headers["location"]
        activated = http.put(one, json={"ovn": first["ovn"], "state": "Activated"})
        assert activated.status_code == 200, activated.text
        second = activated.json()
        parsed = ImplicitDict.parse(second["operational_intent"], OperationalIntent)
        assert (parsed.reference.version, parsed.reference.state) == (2, "Activated")
        stale = http.put(one, json={"ovn": first["ovn"], "state": "Nonconforming"})
        assert stale.status_code == 409
        assert stale.headers["content-type"].startswith("application/problem+json")
        assert (stale.json()["code"], stale.json()["current_version"]) == ("stale_ovn", 2)
        assert http.get(one).json()["state"] == "Activated"
        assert http.delete(one, params={"ovn": second["ovn"]}).status_code == 204
        assert http.get(one).status_code == 404
