"""The map the zone-terms tests plan on: two zones across the straight line, and the cases.

A local map (origin 9.99 E, 53.55 N) 200 m x 100 m, flown from (10, 50) to (190, 50): across
the line first ``AUTH_ZONE``, an ED-318 ``REQ_AUTHORIZATION`` zone (x 50..70, y 20..80, from
the ground to 120 m), then ``TIMED_ZONE``, an inline no-fly zone (x 130..150, y 20..80) that
holds only from 2090-01-01 00:00 to 02:00 UTC. Each of :data:`CASES` is a request's zone terms
and which of the two boxes its path crosses: the geometry is the oracle, not the planner.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely

from planner import LocalFrame, read_instant

ORIGIN = {"lon": 9.99, "lat": 53.55}
START, GOAL = [10.0, 50.0], [190.0, 50.0]
AUTH_ZONE, TIMED_ZONE = "HH-AUTH-1", "timed"
AUTH_BOX, TIMED_BOX = shapely.box(50, 20, 70, 80), shapely.box(130, 20, 150, 80)
PERIOD = {"start": "2090-01-01T00:00:00Z", "end": "2090-01-01T02:00:00Z"}
INSIDE = read_instant("2090-01-01T00:30:00Z")  # a departure while the timed zone holds
OUTSIDE = read_instant("2090-01-01T04:30:00Z")  # after it closed, and beyond the horizon

# (the zone terms of a request, (crosses AUTH_BOX, crosses TIMED_BOX))
CASES: list[tuple[dict[str, Any], tuple[bool, bool]]] = [
    ({"departure_at": INSIDE}, (False, False)),
    ({"departure_at": INSIDE, "authorizations": [AUTH_ZONE]}, (True, False)),
    ({"departure_at": OUTSIDE}, (False, True)),
    ({"departure_at": OUTSIDE, "authorizations": [AUTH_ZONE, "another"]}, (True, True)),
]
CASE_IDS = ["inside", "inside-authorised", "outside", "outside-authorised"]


def _ring(box: shapely.Polygon) -> list[list[float]]:
    """The box's outline in lon/lat (closed), in the map's frame."""
    x, y = np.asarray(box.exterior.coords).T
    lon, lat = LocalFrame(ORIGIN["lon"], ORIGIN["lat"]).to_lonlat(x, y)
    return [[float(a), float(b)] for a, b in zip(lon, lat, strict=True)]


def _ed318(identifier: str, box: shapely.Polygon) -> dict[str, Any]:
    """An ED-318 document of one REQ_AUTHORIZATION zone over ``box``, ground to 120 m AGL."""
    layer = {"lower": 0, "lowerReference": "AGL", "upper": 120, "upperReference": "AGL"}
    zone = {
        "type": "Feature",
        "id": 1,
        "properties": {
            "identifier": identifier,
            "country": "DEU",
            "type": "REQ_AUTHORIZATION",
            "variant": "COMMON",
            "zoneAuthority": [{"purpose": "AUTHORIZATION"}],
        },
        "geometry": {
            "type": "Polygon",
            "coordinates": [_ring(box)],
            "layer": {**layer, "uom": "m"},
        },
    }
    metadata = {
        "provider": [{"lang": "en-GB", "text": "skyroute tests"}],
        "issued": PERIOD["start"],
    }
    return {"type": "FeatureCollection", "metadata": metadata, "features": [zone]}


def zone_map() -> dict[str, Any]:
    """The map: the timed zone inline, the zone needing authorisation from its zone file."""
    timed = {
        "id": TIMED_ZONE,
        "kind": "no_fly",
        "polygon": [list(p) for p in TIMED_BOX.exterior.coords][:-1],
        "active": [PERIOD],
    }
    return {
        "bounds": [0, 0, 200, 100],
        "origin": ORIGIN,
        "obstacles": [timed],
        "zone_files": [{"format": "ed318", "document": _ed318(AUTH_ZONE, AUTH_BOX)}],
    }


def crossings(waypoints: list[dict[str, Any]]) -> tuple[bool, bool]:
    """Whether the path of ``waypoints`` crosses (AUTH_BOX, TIMED_BOX)."""
    line = shapely.LineString([(w["x"], w["y"]) for w in waypoints])
    return line.intersects(AUTH_BOX), line.intersects(TIMED_BOX)


def reaches_goal(waypoints: list[dict[str, Any]]) -> bool:
    """Whether the path starts at START and ends at GOAL (within a millimetre)."""
    first, last = waypoints[0], waypoints[-1]
    ends = [(first["x"], first["y"]), (last["x"], last["y"])]
    return bool(np.allclose(ends, [START, GOAL], atol=1e-3))
