"""The airspace the suggestion, deconflict and window tests share: a map, bodies, a square.

A 200 m georeferenced map without obstacles (origin :data:`LON0`, :data:`LAT0`) on the manual
clock at :data:`NOW`; intent bodies from local ``(x, y, t)`` points; :data:`SQUARE` on the
straight line across it as an F3548 volume (:func:`square_extent`); geometry by hand (how far
a path stays from the square).
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import shapely

from planner import LocalFrame

NOW = 1_800_000_000.0  # 2027-01-15T08:00:00Z on the manual clock
LON0, LAT0 = 9.9937, 53.5511
SQUARE = [(80.0, 80.0), (120.0, 80.0), (120.0, 120.0), (80.0, 120.0)]  # on the straight line


@contextmanager
def open_airspace(make_client, manual_clock, tmp_path) -> Iterator[tuple[object, str]]:
    """A client on the manual clock, and a 200 m georeferenced map without obstacles."""
    with make_client(state_dir=tmp_path, clock=manual_clock.clock()) as client:
        body = {"bounds": [0, 0, 200, 200], "obstacles": [], "origin": {"lon": LON0, "lat": LAT0}}
        map_id = client.post("/v1/maps", json=body).json()["map_id"]
        yield client, map_id


def waypoints(path):
    """Waypoints from local ``(x, y, t)`` points."""
    return [{"x": x, "y": y, "t": t} for x, y, t in path]


def post(client, map_id, body):
    """``POST`` an intent body to the map's airspace."""
    return client.post(f"/v1/airspace/{map_id}/intents", json=body)


def square_extent(start_s, end_s, outline=SQUARE, band=(0.0, 120.0)):
    """An F3548 volume (by default the square from 0 to 120 m W84: the map's ground is 0)."""
    lon, lat = LocalFrame(LON0, LAT0).to_lonlat(*np.array(outline, dtype=float).T)
    corners = [{"lng": float(a), "lat": float(b)} for a, b in zip(lon, lat, strict=True)]
    iso = "2027-01-15T08:{:02d}:{:02d}Z"
    return {
        "volume": {
            "outline_polygon": {"vertices": corners},
            "altitude_lower": {"value": band[0], "reference": "W84", "units": "M"},
            "altitude_upper": {"value": band[1], "reference": "W84", "units": "M"},
        },
        "time_start": {"value": iso.format(*divmod(int(start_s), 60)), "format": "RFC3339"},
        "time_end": {"value": iso.format(*divmod(int(end_s), 60)), "format": "RFC3339"},
    }


def deconflict(client, map_id, start, goal, **extra):
    """A ``deconflict`` plan's answer (200, else the test fails here)."""
    body = {"map_id": map_id, "start": start, "goal": goal, "deconflict": True, **extra}
    answer = client.post("/v1/plan", json=body)
    assert answer.status_code == 200, answer.text
    return answer.json()


def intent_of(plan, departure_at):
    """The intent body of a plan's answer, departing at ``departure_at``."""
    return {"waypoints": plan["waypoints"], "departure_at": departure_at}


def distance_to_square(waypoints):
    """How far a path of waypoints stays from :data:`SQUARE` (0: it crosses it)."""
    line = shapely.LineString([(point["x"], point["y"]) for point in waypoints])
    return line.distance(shapely.Polygon(SQUARE))


def held_planner(monkeypatch) -> tuple[threading.Event, threading.Event]:
    """Suggestions wait for ``release`` once their planning has begun (``entered``)."""
    from service.flows import suggestions

    entered, release = threading.Event(), threading.Event()
    real = suggestions.planned

    def held(*args, **kwargs):
        entered.set()
        release.wait(60)
        return real(*args, **kwargs)

    monkeypatch.setattr(suggestions, "planned", held)
    return entered, release
