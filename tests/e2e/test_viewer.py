"""The web viewer in a real browser: Debian's chromium, headless, driven by playwright."""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
ROOT = Path(__file__).resolve().parents[2]
TIMEOUT_MS = 120_000


# A yard with heights: the straight line from YARD_START to YARD_GOAL crosses an 8 m shed and
# passes under a zone whose floor is 60 m; a 50 m tower and a wall (no height) stand beside it,
# and two zones hold only at times (seconds after departure; two instants).
def _box(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


HOURS = {"start": "2026-06-01T10:00:00Z", "end": "2026-06-01T12:00:00Z"}
YARD = {
    "bounds": [0, 0, 200, 120],
    "obstacles": [
        {"id": "shed", "polygon": _box(60, 40, 80, 80), "height_m": 8},
        {"id": "tower", "polygon": _box(100, 95, 120, 115), "height_m": 50},
        {"id": "wall", "polygon": _box(140, 0, 150, 20)},
        {"id": "high-zone", "kind": "no_fly", "polygon": _box(110, 30, 130, 85), "floor_m": 60},
        {"id": "timed-zone", "kind": "no_fly", "polygon": _box(20, 90, 40, 110),
         "active": [{"start": 30, "end": 90}]},
        {"id": "hours-zone", "kind": "no_fly", "polygon": _box(160, 90, 180, 110), "floor_m": 25,
         "active": [HOURS]},
    ],
}  # fmt: skip
YARD_START, YARD_GOAL = (10, 60), (190, 60)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    if shutil.which(CHROMIUM) is None:
        pytest.skip(f"{CHROMIUM} is missing: apt-get install -y chromium (.ci/run does)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield launched
        launched.close()


@pytest.fixture
def page(browser, server) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1500, "height": 900})
    opened = context.new_page()
    opened.set_default_timeout(TIMEOUT_MS)
    errors: list[str] = []
    opened.on("pageerror", lambda error: errors.append(str(error)))
    opened.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    opened.goto(server + "/")
    opened.errors = errors  # a test that expects a failed request removes its message
    yield opened
    context.close()
    assert not errors, errors


def _click_at(page, point: tuple[float, float]) -> None:
    spot = page.evaluate("(p) => window.skyrouteViewer.pagePoint(p)", list(point))
    page.mouse.click(spot["x"], spot["y"])


def _hover_at(page, point: tuple[float, float]) -> None:
    spot = page.evaluate("(p) => window.skyrouteViewer.pagePoint(p)", list(point))
    page.mouse.move(spot["x"], spot["y"])


def _upload(page, path: Path, document: dict[str, Any]) -> None:
    path.write_text(json.dumps(document))
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    page.set_input_files("#upload", str(path))
    page.wait_for_function("document.getElementById('map-choice').value.length === 64")


def _plan_by_clicking(page, start: tuple[float, float], goal: tuple[float, float]) -> None:
    _click_at(page, start)
    _click_at(page, goal)
    page.wait_for_selector("path.sky-path", state="attached")  # a straight path has no height
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")


def _centre(box: dict[str, float]) -> tuple[float, float]:
    return box["x"] + box["width"] / 2, box["y"] + box["height"] / 2


def _legend(page, kind: str) -> list[tuple[float, float, str]]:
    """The legend's bands for ``building`` or ``zone``: (min, max, colour), as the page shows."""
    script = f"""[...document.querySelectorAll('#legend ul[data-kind={kind}] li[data-min]')]
        .map((li) => [Number(li.dataset.min), Number(li.dataset.max), li.dataset.colour])"""
    return [tuple(band) for band in page.evaluate(script)]


def _colour_for(bands: list[tuple[float, float, str]], height: float) -> str:
    (colour,) = [colour for low, high, colour in bands if low <= height < high]
    return colour.lower()


def _wall_colour(page) -> str:
    return page.get_attribute("#legend li[data-wall]", "data-colour").lower()


def _drawn(page, obstacle_id: str) -> dict[str, str | None]:
    """An SVG-drawn obstacle's fill and dash, read from its element."""
    element = page.locator(f'path.sky-obstacle[data-obstacle-id="{obstacle_id}"]')
    return {
        "fill": element.get_attribute("fill").lower(),
        "dash": element.get_attribute("stroke-dasharray"),
    }


def _metrics(page) -> dict[str, list[str]]:
    rows = page.locator("#metrics tbody tr")
    return {
        rows.nth(i).get_attribute("data-algorithm"): rows.nth(i).locator("td").all_inner_texts()
        for i in range(rows.count())
    }


def test_plan_on_the_demo_map_by_clicking(page, tmp_path):
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    assert page.locator("path.sky-obstacle").count() > 50
    _click_at(page, (8, 8))
    _click_at(page, (392, 388))
    page.wait_for_selector("path.sky-path")
    page.wait_for_selector("#metrics:not([hidden])")
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")
    metrics = _metrics(page)
    assert metrics["astar_apf"][1] == "reached" and metrics["astar"][1] == "reached"
    assert float(metrics["astar_apf"][3]) >= 1.1  # min clearance, metres
    assert page.locator("path.sky-baseline-astar").count() == 1
    assert page.locator("path.sky-clearance").count() == 1
    assert "smallest clearance" in page.locator(".sky-label").inner_text()
    shot = tmp_path / "viewer-demo.png"
    page.screenshot(path=str(shot))
    assert shot.stat().st_size > 10_000
    print(f"screenshot: {shot}")
    page.click("#replay")  # a replanning run from the stream, played back
    page.wait_for_selector("#events li.done")
    assert page.locator("#events li.plan").count() == 1
    replans = page.locator("#events li.replan")
    assert replans.count() >= 1 and " for courier " in replans.first.inner_text()
    assert page.locator("path.sky-replan").count() == replans.count()
    assert "done: reached" in page.locator("#events li.done").inner_text()
    page.wait_for_function(
        "document.getElementById('status').textContent.startsWith('Replanning run')"
    )
    assert page.locator("path.sky-mover").count() == 2 and page.locator("path.sky-uav").count() == 1
    shot = tmp_path / "viewer-replay.png"
    page.screenshot(path=str(shot))
    print(f"screenshot: {shot}")


def test_upload_a_geojson_map_and_plan_in_lon_lat(page, tmp_path):
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    page.set_input_files("#upload", str(ROOT / "docs" / "district.geojson"))
    page.wait_for_function("document.getElementById('map-choice').value.length === 64")
    page.wait_for_function(
        "document.getElementById('status').textContent.startsWith('31 obstacles')"
    )
    _click_at(page, (9.990181, 53.545109))
    _click_at(page, (9.993961, 53.547261))
    page.wait_for_selector("path.sky-path")
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")
    assert _metrics(page)["astar_apf"][1] == "reached"
    shot = tmp_path / "viewer-geojson.png"
    page.screenshot(path=str(shot))
    print(f"screenshot: {shot}")


def test_a_problem_is_shown_not_thrown(page):
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    _click_at(page, (8, 8))
    _click_at(page, (50, 50))  # inside a building
    page.wait_for_selector("#status.error")
    assert "(goal_in_obstacle)" in page.locator("#status").inner_text()
    expected = "Failed to load resource: the server responded with a status of 422"
    page.errors[:] = [error for error in page.errors if not error.startswith(expected)]


def test_a_city_of_20000_buildings_draws_what_is_in_view(page, tmp_path):
    # 3 x 3 km (a city: 9,000,000 cells), 20,164 huts of 6 x 6 m on a 21 m pitch, a third of
    # them without a height (walls), a third 6 m and a third 40 m high; a zone of hours far from
    # the route
    heights = {}
    huts = []
    for x in range(10, 2990, 21):
        for y in range(10, 2990, 21):
            name, height = f"h{len(huts)}", (None, 6, 40)[len(huts) % 3]
            hut = {"id": name, "polygon": [[x, y], [x + 6, y], [x + 6, y + 6], [x, y + 6]]}
            huts.append(hut if height is None else {**hut, "height_m": height})
            heights[name] = height
    zone = {"id": "zone", "kind": "no_fly", "polygon": _box(2978, 2978, 2998, 2998),
            "floor_m": 30, "active": [{"start": 0, "end": 60}]}  # fmt: skip
    city = tmp_path / "city.json"
    city.write_text(json.dumps({"bounds": [0, 0, 3000, 3000], "obstacles": [*huts, zone]}))
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    page.set_input_files("#upload", str(city))
    page.wait_for_function(
        f"document.getElementById('status').textContent.startsWith('{len(huts) + 1} obstacles, ')"
    )
    drawn = page.evaluate("window.skyrouteViewer.state.drawn")
    status = page.locator("#status").inner_text()
    assert 0 < drawn <= 15000 and "left out: zoom in" in status
    assert "A city map: planned flat, every obstacle a wall" in status
    assert page.locator("path.sky-obstacle").count() == 0  # one canvas, no SVG path per hut
    # on the canvas too, each hut in its height's colour and the zone by its floor, dashed
    buildings, zones = _legend(page, "building"), _legend(page, "zone")
    layers = page.evaluate(
        "window.skyrouteViewer.state.drawnGroup.getLayers()"
        ".map((l) => [l.obstacleId, l.options.fillColor.toLowerCase(), l.options.dashArray])"
    )
    assert len(layers) == drawn
    wall = _wall_colour(page)
    for name, fill, dash in layers:
        if name == "zone":
            assert (fill, dash) == (_colour_for(zones, 30), "6 4")
        else:
            expected = wall if heights[name] is None else _colour_for(buildings, heights[name])
            assert (fill, dash) == (expected, None), name
    assert {fill for _, fill, _ in layers} == {wall, *(_colour_for(buildings, h) for h in (6, 40)),
                                               _colour_for(zones, 30)}  # fmt: skip
    _click_at(page, (5, 5))
    _click_at(page, (2000, 1500))
    page.wait_for_selector("path.sky-path")
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")
    assert _metrics(page)["astar_apf"][1] == "reached"
    assert "smallest clearance" in page.locator(".sky-label").inner_text()
    assert page.locator("#profile-note").inner_text().startswith("A flat plan")
    page.evaluate("window.skyrouteViewer.state.leaflet.setView([1500, 2000], 2)")  # zoomed in
    page.wait_for_function("window.skyrouteViewer.state.drawn < 1000")
    shot = tmp_path / "viewer-city.png"
    page.screenshot(path=str(shot))
    print(f"screenshot: {shot}")


def _profile_points(page) -> list[tuple[float, float]]:
    points = page.get_attribute("polyline.sky-profile-line", "points")
    return [tuple(float(v) for v in pair.split(",")) for pair in points.split()]


def _attributes(page, selector: str, *names: str) -> list[float]:
    return [float(page.get_attribute(selector, name)) for name in names]


def test_a_plan_at_a_level_shows_its_height_profile_linked_to_the_map(page, server, tmp_path):
    body = {"map": YARD, "start": list(YARD_START), "goal": list(YARD_GOAL)}
    answer = httpx.post(f"{server}/v1/plan", json=body, timeout=60).raise_for_status().json()
    level = max(w["z"] for w in answer["waypoints"])  # the service's own plan, asked directly
    _upload(page, tmp_path / "yard.json", YARD)
    _plan_by_clicking(page, YARD_START, YARD_GOAL)
    page.wait_for_selector("#profile-box:not([hidden])")
    assert page.locator("#profile-note").is_hidden()
    profile = page.locator("#profile")
    assert level > 0 and float(profile.get_attribute("data-max-z")) == pytest.approx(level)
    assert float(profile.get_attribute("data-level")) == pytest.approx(level)
    assert profile.get_attribute("data-legs") == "2"  # the climb at the start, the descent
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
    page.mouse.move(*_centre(plot))
    page.wait_for_selector("path.sky-profile-mark", state="attached")
    first, last = answer["waypoints"][0], answer["waypoints"][-1]
    middle = ((first["x"] + last["x"]) / 2, (first["y"] + last["y"]) / 2)
    spot = page.evaluate("(p) => window.skyrouteViewer.pagePoint(p)", list(middle))
    mark = _centre(page.locator("path.sky-profile-mark").bounding_box())
    assert mark == pytest.approx((spot["x"], spot["y"]), abs=2)
    # and back: a place on the map's path, 30 m from the start, is marked on the profile
    _hover_at(page, (YARD_START[0] + 30, first["y"]))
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
    _plan_by_clicking(page, (8, 8), (392, 388))  # the demo has no heights: a flat plan
    note = page.locator("#profile-note")
    assert note.is_visible() and note.inner_text().startswith("A flat plan: every waypoint at 30 m")
    assert page.locator("#profile-box").is_hidden()
    assert page.locator("polyline.sky-profile-line").count() == 0
    page.fill("#level", "45")  # uav.altitude of one level: a plan at 45 m with its legs
    _plan_by_clicking(page, (8, 8), (392, 388))
    page.wait_for_selector("#profile-box:not([hidden])")
    assert note.is_hidden()
    assert page.get_attribute("#profile", "data-max-z") == "45"
    assert page.get_attribute("#profile", "data-legs") == "2"


def test_buildings_by_their_top_and_zones_by_their_floor(page, tmp_path):
    _upload(page, tmp_path / "yard.json", YARD)
    buildings, zones = _legend(page, "building"), _legend(page, "zone")
    assert _drawn(page, "shed")["fill"] == _colour_for(buildings, 8)
    assert _drawn(page, "tower")["fill"] == _colour_for(buildings, 50) != _colour_for(buildings, 8)
    assert _drawn(page, "wall")["fill"] == _wall_colour(page)
    assert _drawn(page, "high-zone") == {"fill": _colour_for(zones, 60), "dash": None}
    assert _drawn(page, "timed-zone")["fill"] == _colour_for(zones, 0) != _colour_for(zones, 60)
    assert _drawn(page, "timed-zone")["dash"] and _drawn(page, "hours-zone")["dash"]
    assert _drawn(page, "hours-zone")["fill"] == _colour_for(zones, 25)
    for name, says in [
        ("timed-zone", "active 30 s to 90 s after departure"),
        ("hours-zone", "from 25 m up; active 2026-06-01 10:00 to 12:00 UTC"),
        ("high-zone", "from 60 m up; at every time"),
        ("shed", "building shed: top 8 m"),
        ("wall", "a wall at every height"),
    ]:
        page.hover(f'path.sky-obstacle[data-obstacle-id="{name}"]')
        page.wait_for_function(
            "(says) => [...document.querySelectorAll('.leaflet-tooltip')]"
            ".some((t) => t.textContent.includes(says))",
            arg=says,
        )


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
        {"type": "Feature", "id": name, "properties": properties,
         "geometry": {"type": "Polygon", "coordinates": _geo_box(9.99 + 0.001 * i, 53.55)}}
        for i, (name, (properties, _)) in enumerate(tags.items())
    ]  # fmt: skip
    document = {
        "type": "FeatureCollection",
        "features": features,
        "level_height_m": 4,
        "default_height_m": 7,
    }
    _upload(page, tmp_path / "heights.geojson", document)
    buildings, zones = _legend(page, "building"), _legend(page, "zone")
    for name, (properties, height) in tags.items():
        bands = zones if properties.get("kind") == "no_fly" else buildings
        assert _drawn(page, name)["fill"] == _colour_for(bands, height), name
    assert _colour_for(buildings, 24) != _colour_for(buildings, 18)  # 6 x 3 m would be another
