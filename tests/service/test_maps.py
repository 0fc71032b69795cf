"""POST /v1/maps and GET /v1/maps/{map_id}: content ids, the cache, GeoJSON rules, holes."""

from __future__ import annotations

import hashlib
import json

import pytest


def _register(client, map_body):
    response = client.post("/v1/maps", json=map_body)
    assert response.status_code in (200, 201), response.text
    return response


def test_register_then_get_a_map(client, square_map):
    body = square_map(resolution_m=0.5)
    first = _register(client, body)
    again = _register(client, body)
    assert (first.status_code, again.status_code) == (201, 200)
    summary = first.json()
    map_id = summary["map_id"]
    assert again.json()["map_id"] == map_id
    assert first.headers["location"] == f"/v1/maps/{map_id}"
    assert summary["grid"] == {"rows": 200, "cols": 200, "resolution_m": 0.5}
    assert summary["obstacle_count"] == 1 and summary["vertex_count"] == 4
    assert summary["frame"] == "local" and summary["bounds_m"] == [0, 0, 100, 100]
    document = client.get(f"/v1/maps/{map_id}").json()
    assert {k: v for k, v in document.items() if k != "map"} == summary
    assert document["map"]["obstacles"][0]["polygon"] == body["obstacles"][0]["polygon"]
    canonical = json.dumps(document["map"], sort_keys=True, separators=(",", ":"))
    assert hashlib.sha256(canonical.encode()).hexdigest() == map_id


def test_the_id_is_the_content_not_the_spelling(client, square_map):
    spelled = {"obstacles": square_map()["obstacles"], "bounds": [0.0, 0, 100, 100.0]}
    same = _register(client, spelled).json()["map_id"]
    assert same == _register(client, square_map()).json()["map_id"]
    other = square_map(resolution_m=2.0)
    assert _register(client, other).json()["map_id"] != same


def test_plan_by_id_equals_plan_inline(client, square_map):
    map_id = _register(client, square_map()).json()["map_id"]
    by_id = client.post("/v1/plan", json={"map_id": map_id, "start": [5, 5], "goal": [95, 90]})
    inline = client.post("/v1/plan", json={"map": square_map(), "start": [5, 5], "goal": [95, 90]})
    for answer in (by_id.json(), inline.json()):
        answer["metrics"].pop("planning_ms")
        assert answer == by_id.json() | {"metrics": answer["metrics"]}
    assert by_id.json()["waypoints"] == inline.json()["waypoints"]
    assert by_id.json()["map_id"] == inline.json()["map_id"] == map_id


def test_unknown_map_is_a_404_problem(client):
    missing = "0" * 64
    response = client.get(f"/v1/maps/{missing}")
    assert response.status_code == 404
    assert response.headers["content-type"] == "application/problem+json"
    assert response.json()["code"] == "unknown_map"
    planned = client.post("/v1/plan", json={"map_id": missing, "start": [1, 1], "goal": [2, 2]})
    assert planned.status_code == 404
    assert (planned.json()["code"], planned.json()["field"]) == ("unknown_map", "map_id")


def test_the_demo_map_is_registered_at_start(client):
    document = client.get("/v1/maps/demo").json()
    assert document["map_id"] == "demo" and document["frame"] == "local"
    assert document["bounds_m"] == [0, 0, 400, 400] and document["obstacle_count"] > 40
    kinds = {o["kind"] for o in document["map"]["obstacles"]}
    assert kinds == {"building", "no_fly"}


def test_the_demo_map_can_be_switched_off(make_client):
    with make_client(demo_map=False) as client:
        assert client.get("/v1/maps/demo").status_code == 404


def test_the_cache_evicts_the_least_recently_used_map(make_client, square_map, tmp_path):
    # 100 x 100 cells: about 1.2 MB per map with its derived fields at their budget and its
    # A* and time-aware working arrays, so only one map fits in 1.5 MB.
    with make_client(cache_bytes=1_500_000, demo_map=False, state_dir=tmp_path) as client:
        cache = client.app.state.runtime.cache
        first = _register(client, square_map()).json()["map_id"]
        second = _register(client, square_map(obstacles=[])).json()["map_id"]
        assert cache.keys() == [second]
        assert client.get(f"/v1/maps/{second}").status_code == 200
        # evicted here, still in the state store: built again from the stored map
        assert client.get(f"/v1/maps/{first}").status_code == 200
        assert cache.keys() == [first]
        assert _register(client, square_map(obstacles=[])).status_code == 201


def test_holes_are_free_space(client, courtyard_map):
    inside_hole = {"map": courtyard_map, "start": [50, 50], "goal": [55, 55]}
    assert client.post("/v1/plan", json=inside_hole).json()["reached"]
    out = client.post("/v1/plan", json={**inside_hole, "goal": [10, 10]})
    assert out.status_code == 422
    assert (out.json()["code"], out.json()["field"]) == ("goal_unreachable", "goal")
    wall = client.post("/v1/plan", json={**inside_hole, "start": [35, 50]}).json()
    assert (wall["code"], wall["obstacle_id"]) == ("start_in_obstacle", "block")


def _feature(geometry, **properties):
    return {"type": "Feature", "properties": properties, "geometry": geometry}


def _ring(lon0, lat0, lon1, lat1):
    return [[lon0, lat0], [lon1, lat0], [lon1, lat1], [lon0, lat1], [lon0, lat0]]


def osm_like():
    """A building, a landuse area that covers everything, a road line and a point of interest."""
    return {
        "type": "FeatureCollection",
        "name": "foreign members are ignored",
        "features": [
            _feature(
                {"type": "Polygon", "coordinates": [_ring(9.9995, 53.5495, 10.0005, 53.5505)]},
                building="yes",
            ),
            _feature(
                {"type": "Polygon", "coordinates": [_ring(9.99, 53.54, 10.01, 53.56)]},
                landuse="residential",
            ),
            _feature({"type": "LineString", "coordinates": [[9.99, 53.55], [10.01, 53.55]]}),
            _feature({"type": "Point", "coordinates": [10.0, 53.55]}, amenity="cafe"),
        ],
        "bbox": [9.998, 53.548, 10.002, 53.552],
    }


def test_every_polygon_is_an_obstacle_unless_only_buildings(client):
    body = {"start": [9.9985, 53.5485], "goal": [10.0015, 53.5515]}
    everything = client.post("/v1/plan", json={"map": osm_like(), **body})
    assert everything.status_code == 422 and everything.json()["code"] == "start_in_obstacle"
    buildings = client.post(
        "/v1/plan", json={"map": {**osm_like(), "only_buildings": True}, **body}
    )
    assert buildings.status_code == 200 and buildings.json()["frame"] == "wgs84"
    summary = _register(client, {**osm_like(), "only_buildings": True}).json()
    assert summary["obstacle_count"] == 1 and summary["frame"] == "wgs84"
    assert summary["origin"] == {"lon": pytest.approx(10.0), "lat": pytest.approx(53.55)}


def test_no_fly_zones_and_multipolygons_with_holes(client):
    donut = [_ring(9.9990, 53.5490, 10.0010, 53.5510), _ring(9.9995, 53.5495, 10.0005, 53.5505)]
    collection = {
        "type": "FeatureCollection",
        "bbox": [9.998, 53.548, 10.002, 53.552],
        "features": [
            _feature({"type": "MultiPolygon", "coordinates": [donut]}, kind="no_fly"),
        ],
    }
    inside = {"map": collection, "start": [10.0, 53.55], "goal": [10.0001, 53.5501]}
    assert client.post("/v1/plan", json=inside).json()["reached"]
    escape = client.post("/v1/plan", json={**inside, "goal": [9.9985, 53.5485]})
    assert escape.json()["code"] == "goal_unreachable"


def _arrays(item, seen=None):
    """Every numpy array reachable from a planning map (fields, derived fields, indexes)."""
    import dataclasses

    import numpy as np

    seen = set() if seen is None else seen
    if id(item) in seen:
        return []
    seen.add(id(item))
    if isinstance(item, np.ndarray):
        return [item]
    if isinstance(item, dict):
        return [a for value in item.values() for a in _arrays(value, seen)]
    if dataclasses.is_dataclass(item) and not isinstance(item, type):
        return [a for f in dataclasses.fields(item) for a in _arrays(getattr(item, f.name), seen)]
    return []


def test_the_cache_counts_every_array_a_map_holds_and_derived_fields_are_bounded(client):
    body = {"map_id": "demo", "start": [8, 8], "goal": [392, 388], "planner": {}}
    runtime = client.app.state.runtime
    entry = runtime.lookup("demo")
    for weight in (1, 2, 5, 10, 20, 40, 80):  # seven potential weights, each its own fields
        body["planner"] = {"potential_weight": weight}
        assert client.post("/v1/plan", json=body).status_code == 200
    held = sum(array.nbytes for array in _arrays(entry.city))
    assert held <= entry.city.max_nbytes <= entry.nbytes
    assert held > entry.city.clearance_m.nbytes * 3  # the derived fields are counted...
    fixed = entry.city.clearance_m.nbytes + entry.city.scratch_nbytes
    assert entry.city.nbytes - fixed <= entry.city.derived_budget_bytes
    assert runtime.cache.current_bytes >= entry.nbytes  # ...and the cache charges the bound


UNKNOWN_IDS = {"well-formed": "0" * 64, "malformed": "city", "upper-case hex": "F" * 64}
_POINTS = {"start": [8, 8], "goal": [20, 8]}
_BODIES = {
    "POST /v1/plan": _POINTS,
    "POST /v1/plan/batch": {"pairs": [_POINTS]},
    "POST /v1/fleet/plan": {"missions": [{"id": "a", **_POINTS}]},
    "POST /v1/replan/stream": _POINTS,
}


def _ask(client, route, map_id):
    """The problem a route answers for ``map_id`` (the ws session's error message's problem)."""
    if route == "WS /v1/replan/ws":
        with client.websocket_connect("/v1/replan/ws") as ws:
            ws.send_json({"type": "start", "map_id": map_id, **_POINTS})
            return 404, ws.receive_json()["problem"]
    if route in _BODIES:
        response = client.post(route.split()[1], json={"map_id": map_id, **_BODIES[route]})
    else:
        method, path = route.split()
        intent = {"waypoints": [{"x": 8, "y": 8, "t": 0}, {"x": 20, "y": 8, "t": 3}]}
        body = {"json": intent} if method == "POST" else {}
        response = client.request(method, path.format(map_id=map_id), **body)
    return response.status_code, response.json()


@pytest.mark.parametrize("kind", sorted(UNKNOWN_IDS))
@pytest.mark.parametrize(
    "route",
    [
        *_BODIES,
        "WS /v1/replan/ws",
        "GET /v1/maps/{map_id}",
        "GET /v1/airspace/{map_id}/intents",
        "POST /v1/airspace/{map_id}/intents",
        "GET /v1/airspace/{map_id}/intents/abc",
        "DELETE /v1/airspace/{map_id}/intents/abc?ovn=abc",
    ],
)
def test_an_unknown_map_id_is_404_unknown_map_on_every_route_well_formed_or_not(
    client, route, kind
):
    status, problem = _ask(client, route, UNKNOWN_IDS[kind])
    assert (status, problem["code"], problem["status"]) == (404, "unknown_map", 404), problem
    assert problem["field"] == "map_id"


@pytest.mark.parametrize(
    ("accept", "gzipped"),
    [
        ("gzip, deflate", True),
        ("br;q=1.0, gzip;q=0.5", True),
        ("*", True),
        ("gzip;q=0, *", False),  # named and refused: the wildcard does not bring it back
        ("identity", False),
        ("gzip;q=nonsense", False),
    ],
)
def test_a_large_map_answer_is_gzipped_when_the_client_takes_it(client, accept, gzipped):
    # 2,000 huts: a map answer of about 300 kB, past the 64 KiB from which it is gzipped
    huts = [
        {"id": f"h{i}", "polygon": [[x, y], [x + 2, y], [x + 2, y + 2], [x, y + 2]]}
        for i, (x, y) in enumerate((5 + 10 * (k % 45), 5 + 10 * (k // 45)) for k in range(2000))
    ]
    map_id = _register(client, {"bounds": [0, 0, 460, 460], "obstacles": huts}).json()["map_id"]
    plain = client.get(f"/v1/maps/{map_id}", headers={"Accept-Encoding": "identity"})
    answer = client.get(f"/v1/maps/{map_id}", headers={"Accept-Encoding": accept})
    assert answer.headers["vary"] == "Accept-Encoding"
    assert answer.headers.get("content-encoding") == ("gzip" if gzipped else None)
    assert len(plain.content) > 1 << 16 and "content-encoding" not in plain.headers
    # the same answer either way (httpx decodes gzip), and gzip makes it much smaller
    assert answer.json() == plain.json()
    if gzipped:
        wire = int(answer.headers["content-length"])
        assert wire < len(plain.content) / 4


def test_a_small_map_answer_goes_as_it_is(client, square_map):
    map_id = _register(client, square_map()).json()["map_id"]
    answer = client.get(f"/v1/maps/{map_id}", headers={"Accept-Encoding": "gzip"})
    assert "content-encoding" not in answer.headers and answer.json()["map_id"] == map_id
