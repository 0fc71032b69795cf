"""The web viewer in a real browser: Debian's chromium, headless, driven by playwright.

Plans by clicking on the demo map and on an uploaded GeoJSON map, a problem shown on the page,
a replanning run played back, and a city drawn by what is in view. Heights (colours, the
profile) are test_viewer_heights.py's.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

from PIL import Image

from tests.e2e.viewer_page import (
    TILES_SHOWN,
    box,
    click_at,
    colour_for,
    legend,
    metrics_of,
    set_view,
    wall_colour,
)
from tests.e2e.zone_file_docs import circle, layer, origin, zone, zone_file

ROOT = Path(__file__).resolve().parents[2]


# what the canvas drew: each layer's obstacle, fill, dash and whether it is a circle
DRAWN_LAYERS = """window.skyrouteViewer.state.drawnGroup.getLayers().map((l) => [l.obstacleId,
    l.options.fillColor.toLowerCase(), l.options.dashArray, l instanceof L.Circle])"""
# every tile of a city's view drawn (canvas tiles) and faded in, and its zones drawn as layers
CITY_DRAWN = (
    """() => { const s = window.skyrouteViewer.state;
    return s.city !== null && s.zonesInView !== null && s.city.counts().pending === 0
    && """
    + TILES_SHOWN
    + "; }"
)


def test_plan_on_the_demo_map_by_clicking(page, tmp_path):
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    assert page.locator("path.sky-obstacle").count() > 50
    click_at(page, (8, 8))
    click_at(page, (392, 388))
    page.wait_for_selector("path.sky-path")
    page.wait_for_selector("#metrics:not([hidden])")
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")
    metrics = metrics_of(page)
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
    click_at(page, (9.990181, 53.545109))
    click_at(page, (9.993961, 53.547261))
    page.wait_for_selector("path.sky-path")
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")
    assert metrics_of(page)["astar_apf"][1] == "reached"
    shot = tmp_path / "viewer-geojson.png"
    page.screenshot(path=str(shot))
    print(f"screenshot: {shot}")


def test_a_problem_is_shown_not_thrown(page):
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    click_at(page, (8, 8))
    click_at(page, (50, 50))  # inside a building
    page.wait_for_selector("#status.error")
    assert "(goal_in_obstacle)" in page.locator("#status").inner_text()
    expected = "Failed to load resource: the server responded with a status of 422"
    page.errors[:] = [error for error in page.errors if not error.startswith(expected)]


def test_a_city_of_20000_buildings_draws_what_is_in_view(page, tmp_path):
    # 3 x 3 km (a city: 9,000,000 cells), 20,164 huts of 6 x 6 m on a 21 m pitch, a third of
    # them without a height (walls), a third 6 m and a third 40 m high; a zone of hours and a
    # zone file's circle from 60 m, far from the route
    heights, centres = {}, {}
    huts = []
    for x in range(10, 2990, 21):
        for y in range(10, 2990, 21):
            name, height = f"h{len(huts)}", (None, 6, 40)[len(huts) % 3]
            hut = {"id": name, "polygon": [[x, y], [x + 6, y], [x + 6, y + 6], [x, y + 6]]}
            huts.append(hut if height is None else {**hut, "height_m": height})
            heights[name] = height
            centres[name] = (x + 3, y + 3)
    hours_zone = {
        "id": "zone",
        "kind": "no_fly",
        "polygon": box(2978, 2978, 2998, 2998),
        "floor_m": 30,
        "active": [{"start": 0, "end": 60}],
    }
    published = circle((2950, 40), 20, layer(60, 120))
    zones = [{"format": "ed318", "document": zone_file(zone("far", "PROHIBITED", published))}]
    city = tmp_path / "city.json"
    document = {"bounds": [0, 0, 3000, 3000], "obstacles": [*huts, hours_zone]}
    city.write_text(json.dumps({**document, "origin": origin(), "zone_files": zones}))
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    page.set_input_files("#upload", str(city))
    page.wait_for_function(
        f"document.getElementById('status').textContent.startsWith('{len(huts) + 2} obstacles, ')"
    )
    page.wait_for_function(CITY_DRAWN)
    drawn, raster = page.evaluate(
        "[window.skyrouteViewer.state.drawn, window.skyrouteViewer.state.rasterTiles]"
    )
    status = page.locator("#status").inner_text()
    assert drawn == 2 and raster > 0  # the two zones; the huts: the city's raster, zoomed out
    assert "the city as a coarse raster" in status and "left out" not in status
    assert "planned flat" not in status  # a city keeps heights: a plan at a level, as on a grid
    assert page.locator("path.sky-obstacle").count() == 0  # canvas tiles, no SVG path per hut
    # the zones as layers by their floor, the one of hours dashed, the zone file's as its circle
    floors = legend(page, "zone")
    layers = page.evaluate(DRAWN_LAYERS)
    assert sorted((name, fill, dash, is_circle) for name, fill, dash, is_circle in layers) == [
        ("far", colour_for(floors, 60), None, True),
        ("zone", colour_for(floors, 30), "6 4", False),
    ]
    click_at(page, (5, 5))
    click_at(page, (2000, 1500))
    page.wait_for_selector("path.sky-path")
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")
    assert metrics_of(page)["astar_apf"][1] == "reached"
    assert "smallest clearance" in page.locator(".sky-label").inner_text()
    assert page.locator("#profile-box").is_visible()  # over the 6 m huts, round the rest
    assert not page.locator("#profile-note").is_visible()
    set_view(page, (1500, 2000), 2)  # zoomed in
    page.wait_for_function("window.skyrouteViewer.state.drawn < 1000")
    assert "far" not in {name for name, *_ in page.evaluate(DRAWN_LAYERS)}  # out of view
    page.wait_for_function(CITY_DRAWN)
    # on the tiles, each hut in its height's colour (the screenshot's pixel at its centre)
    shot = Image.open(io.BytesIO(page.screenshot())).convert("RGB")
    buildings, wall = legend(page, "building"), wall_colour(page)
    shown = {}
    spots = page.evaluate(  # one round trip for all 20,164 centres, not one each
        "(points) => points.map((p) => window.skyrouteViewer.pagePoint(p))",
        [list(centre) for centre in centres.values()],
    )
    for name, spot in zip(centres, spots, strict=True):
        if 100 < spot["x"] < 700 and 200 < spot["y"] < 800:  # on the map, off the path and labels
            pixel = shot.getpixel((round(spot["x"]), round(spot["y"])))
            shown[name] = "#" + "".join(f"{channel:02x}" for channel in pixel)
    expected = {
        name: wall if heights[name] is None else colour_for(buildings, heights[name])
        for name in shown
    }
    mismatched = [name for name in shown if shown[name] != expected[name]]
    assert len(shown) > 30 and len(mismatched) <= len(shown) // 10, (
        mismatched
    )  # the path covers a few
    assert {expected[name] for name in shown} == {
        wall,
        *(colour_for(buildings, h) for h in (6, 40)),
    }
    shot = tmp_path / "viewer-city.png"
    page.screenshot(path=str(shot))
    print(f"screenshot: {shot}")
