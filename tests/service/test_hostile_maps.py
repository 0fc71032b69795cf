"""Maps of a few hundred bytes that used to take the server down are built quickly or refused."""

from __future__ import annotations

import pytest


def _problem(response, status):
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith("application/problem+json")
    return response.json()


@pytest.mark.parametrize(("size_m", "resolution_m"), [(1e6, 1.0), (1e7, 0.1)])
def test_a_world_sized_triangle_on_a_small_map_is_cut_to_the_map(client, size_m, resolution_m):
    triangle = [[-size_m, -size_m], [size_m, -size_m], [0, size_m]]
    body = {"bounds": [0, 0, 100, 100], "resolution_m": resolution_m}
    body["obstacles"] = [{"id": "everything", "polygon": triangle}]
    response = client.post("/v1/maps", json=body)
    assert response.status_code == 201, response.text
    cells = round(100 / resolution_m)
    grid = response.json()["grid"]
    assert (grid["rows"], grid["cols"]) == (cells, cells)


def test_a_geojson_map_with_a_tiny_bbox_and_a_world_sized_polygon(client):
    ring = [[-170, -80], [0, -80], [170, -80], [170, 80], [0, 80], [-170, 80], [-170, -80]]
    body = {
        "type": "FeatureCollection",
        "bbox": [9.99, 53.55, 9.992, 53.552],
        "features": [
            {
                "type": "Feature",
                "id": "world",
                "properties": {"building": "yes"},
                "geometry": {"type": "Polygon", "coordinates": [ring]},
            },
        ],
    }
    response = client.post("/v1/maps", json=body)
    assert response.status_code in (200, 201), response.text


def test_a_polygon_across_the_antimeridian_says_so(client):
    ring = [[179.9, 0.0], [-179.9, 0.0], [-179.9, 0.1], [179.9, 0.1], [179.9, 0.0]]
    body = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "id": "dateline",
                "properties": {},
                "geometry": {"type": "Polygon", "coordinates": [ring]},
            },
        ],
    }
    problem = _problem(client.post("/v1/maps", json=body), 422)
    assert problem["code"] == "invalid_map" and "antimeridian" in problem["detail"]
    assert problem["obstacle_id"] == "dateline"


def test_many_long_slivers_are_refused_by_the_edge_limit(make_client):
    slivers = [
        {"polygon": [[0, i], [2000, i + 1000], [2000, i + 1000.05]]} for i in range(0, 1000, 2)
    ]
    body = {"bounds": [0, 0, 2000, 2000], "obstacles": slivers}
    with make_client(max_edge_cells=500_000) as client:
        problem = _problem(client.post("/v1/maps", json=body), 422)
        assert problem["code"] == "map_too_complex" and problem["field"] == "map"
        assert "map_too_complex" in client.get("/openapi.json").text


def test_forty_slivers_across_a_2_km_map_are_built(client):
    slivers = [
        {"polygon": [[0, 40 * i], [2000, 40 * i + 400], [2000, 40 * i + 400.05]]} for i in range(40)
    ]
    response = client.post("/v1/maps", json={"bounds": [0, 0, 2000, 2000], "obstacles": slivers})
    assert response.status_code == 201, response.text


def test_a_hole_outside_its_polygon_is_an_invalid_map(client):
    obstacle = {
        "id": "yard",
        "polygon": [[10, 10], [20, 10], [20, 20], [10, 20]],
        "holes": [[[40, 40], [50, 40], [50, 50], [40, 50]]],
    }
    body = {"bounds": [0, 0, 100, 100], "obstacles": [obstacle]}
    problem = _problem(client.post("/v1/maps", json=body), 422)
    assert problem["code"] == "invalid_map" and problem["obstacle_id"] == "yard"
    assert "hole 0 lies outside" in problem["detail"]


def _square_collection(**extra):
    ring = [[9.99, 53.55], [9.991, 53.55], [9.991, 53.551], [9.99, 53.551], [9.99, 53.55]]
    feature = {
        "type": "Feature",
        "properties": {},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }
    return {"type": "FeatureCollection", "features": [feature], **extra}


def test_a_crs_other_than_crs84_is_refused_and_crs84_accepted(client):
    utm = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::25832"}}
    problem = _problem(client.post("/v1/maps", json=_square_collection(crs=utm)), 422)
    assert problem["field"] == "crs" and "not WGS84 lon/lat" in problem["detail"]
    crs84 = {"type": "name", "properties": {"name": "urn:ogc:def:crs:OGC:1.3:CRS84"}}
    plain = client.post("/v1/maps", json=_square_collection()).json()["map_id"]
    same = client.post("/v1/maps", json=_square_collection(crs=crs84))
    assert same.status_code == 200 and same.json()["map_id"] == plain


def _geo_map():
    ring = [[9.99, 53.55], [9.991, 53.55], [9.991, 53.551], [9.99, 53.551], [9.99, 53.55]]
    feature = {
        "type": "Feature",
        "id": "A",
        "properties": {},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }
    return {
        "type": "FeatureCollection",
        "bbox": [9.989, 53.549, 9.992, 53.552],
        "features": [feature],
    }


def test_point_errors_on_a_geojson_map_speak_lon_lat(client):
    inside = {"map": _geo_map(), "start": [9.9889, 53.5495], "goal": [9.9905, 53.5505]}
    inside["start"] = [9.9895, 53.5495]
    problem = _problem(client.post("/v1/plan", json=inside), 422)
    assert problem["code"] == "goal_in_obstacle"
    assert problem["detail"] == "goal (9.9905, 53.5505) is inside obstacle 'A'"
    swapped = {**inside, "goal": [53.5505, 9.9905]}
    problem = _problem(client.post("/v1/plan", json=swapped), 422)
    assert problem["code"] == "goal_out_of_bounds"
    assert "extent lon 9.989" in problem["detail"] and "looks like [lat, lon]" in problem["detail"]
    assert "send [9.9905, 53.5505]" in problem["detail"]
