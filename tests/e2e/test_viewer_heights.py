"""The web viewer's heights in a real browser: colours by height, the height profile.

Buildings are coloured by their top and zones by their floor (dashed when they hold only at
times), a GeoJSON map's heights are read from its tags, and a plan at a level shows its
profile, linked to the map both ways. Debian's chromium, headless, driven by playwright.
"""

from __future__ import annotations

import re

import httpx
import pytest

from tests.e2e.viewer_page import (
    box,
    centre,
    colour_for,
    drawn,
    ground_zone_colour,
    hover_at,
    legend,
    plan_by_clicking,
    tooltip_says,
    upload,
    wall_colour,
)

# A yard with heights: the straight line from YARD_START to YARD_GOAL crosses an 8 m shed and
# passes under a zone whose floor is 60 m; a 50 m tower and a wall (no height) stand beside it,
# and two zones hold only at times (seconds after departure; two instants).
HOURS = {"start": "2026-06-01T10:00:00Z", "end": "2026-06-01T12:00:00Z"}
YARD = {
    "bounds": [0, 0, 200, 120],
    "obstacles": [
        {"id": "shed", "polygon": box(60, 40, 80, 80), "height_m": 8},
        {"id": "tower", "polygon": box(100, 95, 120, 115), "height_m": 50},
        {"id": "wall", "polygon": box(140, 0, 150, 20)},
        {"id": "high-zone", "kind": "no_fly", "polygon": box(110, 30, 130, 85), "floor_m": 60},
        {
            "id": "timed-zone",
            "kind": "no_fly",
            "polygon": box(20, 90, 40, 110),
            "active": [{"start": 30, "end": 90}],
        },
        {
            "id": "hours-zone",
            "kind": "no_fly",
            "polygon": box(160, 90, 180, 110),
            "floor_m": 25,
            "active": [HOURS],
        },
    ],
}


YARD_START, YARD_GOAL = (10, 60), (190, 60)


def _profile_points(page) -> list[tuple[float, float]]:
    points = page.get_attribute("polyline.sky-profile-line", "points")
    return [tuple(float(v) for v in pair.split(",")) for pair in points.split()]


def _attributes(page, selector: str, *names: str) -> list[float]:
    return [float(page.get_attribute(selector, name)) for name in names]


def test_a_plan_at_a_level_shows_its_height_profile_linked_to_the_map(page, server, tmp_path):
    body = {"map": YARD, "start": list(YARD_START), "goal": list(YARD_GOAL)}
    answer = httpx.post(f"{server}/v1/plan", json=body, timeout=60).raise_for_status().json()
    level = max(w["z"] for w in answer["waypoints"])  # the service's own plan, asked directly
    upload(page, tmp_path / "yard.json", YARD)
    plan_by_clicking(page, YARD_START, YARD_GOAL)
    page.wait_for_selector("#profile-box:not([hidden])")
    assert page.locator("#profile-note").is_hidden()
    profile = page.locator("#profile")
    assert level > 0 and float(profile.get_attribute("data-max-z")) == pytest.approx(level)
    assert float(profile.get_attribute("data-level")) == pytest.approx(level)
    assert profile.get_attribute("data-legs") == "2"  # the climb at the start, the descent
    # the clearance drawn in plan view is the horizontal one; the label adds the 3D figure
    # (the clicked ends are within a pixel of the asked ones: the figures within 0.1 m)
    metrics = answer["metrics"]
    label = page.locator(".sky-label", has_text="smallest clearance").inner_text()
    drawn_m, in_3d_m, where = re.fullmatch(
        r"smallest clearance ([\d.]+) m \(\S+\); in 3D ([\d.]+) m, (\w+)", label
    ).groups()
    assert float(drawn_m) == pytest.approx(metrics["min_clearance_horizontal_m"], abs=0.1)
    assert float(in_3d_m) == pytest.approx(metrics["min_clearance_m"], abs=0.1)
    assert where == metrics["nearest_obstacle"] == "below"  # 12 m over the shed's roof
    assert page.locator("line.sky-profile-leg").count() == 2
    assert f"level {level:g} m" in page.locator(".sky-profile-level-label").text_content()
    # drawn: the highest point of the line is on the level line, both ends on the ground
    x, y, width, height = _attributes(page, "rect.sky-profile-plot", "x", "y", "width", "height")
    ys = [py for _, py in _profile_points(page)]
    (level_y,) = _attributes(page, "line.sky-profile-level", "y1")
    assert min(ys) == pytest.approx(level_y, abs=0.01)
    assert ys[0] == ys[-1] == pytest.approx(y + height, abs=0.01)
    # flown over: the shed from 50 m to 70 m along; under: the zone's floor from 100 m to 120 m
    shed = page.locator('rect.sky-profile-obstacle[data-id="shed"]')
    zone = page.locator('rect.sky-profile-obstacle[data-id="high-zone"]')
    assert float(shed.get_attribute("data-from-m")) == pytest.approx(50, abs=0.1)
    assert float(shed.get_attribute("data-to-m")) == pytest.approx(70, abs=0.1)
    assert float(zone.get_attribute("data-from-m")) == pytest.approx(100, abs=0.1)
    assert float(shed.get_attribute("y")) > level_y  # its top below the level
    zone_bottom = float(zone.get_attribute("y")) + float(zone.get_attribute("height"))
    assert zone_bottom < level_y  # its floor above the level
    assert page.locator("rect.sky-profile-obstacle").count() == 2  # tower, wall: beside
    # the profile's middle marks the path's middle on the map
    plot = page.locator("rect.sky-profile-plot").bounding_box()
    page.mouse.move(*centre(plot))
    page.wait_for_selector("path.sky-profile-mark", state="attached")
    first, last = answer["waypoints"][0], answer["waypoints"][-1]
    middle = ((first["x"] + last["x"]) / 2, (first["y"] + last["y"]) / 2)
    spot = page.evaluate("(p) => window.skyrouteViewer.pagePoint(p)", list(middle))
    mark = centre(page.locator("path.sky-profile-mark").bounding_box())
    assert mark == pytest.approx((spot["x"], spot["y"]), abs=2)
    # and back: a place on the map's path, 30 m from the start, is marked on the profile
    hover_at(page, (YARD_START[0] + 30, first["y"]))
    page.wait_for_function(
        "Math.abs(Number(document.querySelector('.sky-profile-cursor').dataset.d) - 30) < 0.5"
    )
    (cursor_x,) = _attributes(page, ".sky-profile-cursor circle", "cx")
    assert cursor_x == pytest.approx(x + width * 30 / 180, abs=0.5)
    shot = tmp_path / "viewer-profile.png"
    page.screenshot(path=str(shot))
    print(f"screenshot: {shot}")


def test_a_flat_plan_says_so_and_a_level_asked_for_is_drawn(page):
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    plan_by_clicking(page, (8, 8), (392, 388))  # the demo has no heights: a flat plan
    note = page.locator("#profile-note")
    assert note.is_visible() and note.inner_text().startswith("A flat plan: every waypoint at 30 m")
    assert page.locator("#profile-box").is_hidden()
    assert page.locator("polyline.sky-profile-line").count() == 0
    page.fill("#level", "45")  # uav.altitude of one level: a plan at 45 m with its legs
    plan_by_clicking(page, (8, 8), (392, 388))
    page.wait_for_selector("#profile-box:not([hidden])")
    assert note.is_hidden()
    assert page.get_attribute("#profile", "data-max-z") == "45"
    assert page.get_attribute("#profile", "data-legs") == "2"


def test_buildings_by_their_top_and_zones_by_their_floor(page, tmp_path):
    upload(page, tmp_path / "yard.json", YARD)
    buildings, zones = legend(page, "building"), legend(page, "zone")
    assert drawn(page, "shed")["fill"] == colour_for(buildings, 8)
    assert drawn(page, "tower")["fill"] == colour_for(buildings, 50) != colour_for(buildings, 8)
    assert drawn(page, "wall")["fill"] == wall_colour(page)
    assert drawn(page, "high-zone") == {"fill": colour_for(zones, 60), "dash": None}
    ground = ground_zone_colour(page)  # a floor on the ground: a colour of its own
    assert drawn(page, "timed-zone")["fill"] == ground not in {c for _, _, c in zones}
    assert drawn(page, "timed-zone")["dash"] and drawn(page, "hours-zone")["dash"]
    assert drawn(page, "hours-zone")["fill"] == colour_for(zones, 25)
    for name, says in [
        ("timed-zone", "active 30 s to 90 s after departure"),
        ("hours-zone", "from 25 m up; active 2026-06-01 10:00 to 12:00 UTC"),
        ("high-zone", "from 60 m up; at every time"),
        ("shed", "building shed: top 8 m"),
        ("wall", "a wall at every height"),
    ]:
        tooltip_says(page, name, says)


def _geo_box(lon: float, lat: float) -> list[list[list[float]]]:
    ring = [[lon, lat], [lon + 0.0003, lat], [lon + 0.0003, lat + 0.0002], [lon, lat + 0.0002]]
    return [[*ring, ring[0]]]


def test_a_geojson_map_reads_levels_heights_and_its_defaults(page, tmp_path):
    tags = {  # feature: properties, and the height its colour stands for
        "levels": ({"building": "yes", "building:levels": 6}, 24),  # 6 x the map's 4 m
        "height": ({"building": "yes", "height": "25 m", "building:levels": 2}, 25),
        "untagged": ({"building": "yes"}, 7),  # the map's default_height_m
        "zero-levels": ({"building": "yes", "building:levels": 0}, 7),  # says nothing
        "zone": ({"kind": "no_fly", "floor_m": 60, "ceiling_m": 150}, 60),
    }
    features = [
        {
            "type": "Feature",
            "id": name,
            "properties": properties,
            "geometry": {"type": "Polygon", "coordinates": _geo_box(9.99 + 0.001 * i, 53.55)},
        }
        for i, (name, (properties, _)) in enumerate(tags.items())
    ]
    document = {
        "type": "FeatureCollection",
        "features": features,
        "level_height_m": 4,
        "default_height_m": 7,
    }
    upload(page, tmp_path / "heights.geojson", document)
    buildings, zones = legend(page, "building"), legend(page, "zone")
    for name, (properties, height) in tags.items():
        bands = zones if properties.get("kind") == "no_fly" else buildings
        assert drawn(page, name)["fill"] == colour_for(bands, height), name
    assert colour_for(buildings, 24) != colour_for(buildings, 18)  # 6 x 3 m would be another
