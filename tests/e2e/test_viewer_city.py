"""The viewer on a city in a real browser: canvas tiles draw what is in view, at the view's detail.

9,801 huts of 0.8 x 0.8 m on a 40 m pitch over 4 x 4 km: the whole city is drawn from a coarse
raster, no hut as a polygon; at 1 pixel a metre no hut is as wide as a pixel, so each is a dot;
zoomed in, only the huts of the view's tiles are polygons, a small fraction of the city, and each
shows its height's colour (read from a screenshot, the pixels a user sees) and its tooltip.
Counts come from the page (``state.drawn``, ``state.dots``, ``state.rasterTiles``), their bounds
from the map's geometry computed here. No timing.
"""

from __future__ import annotations

import io
import json

from PIL import Image

from tests.e2e.viewer_page import TILES_SHOWN, colour_for, legend, set_view, wall_colour

PITCH_M, SIDE_M, HUT_M = 40, 4000, 0.8
HEIGHTS = (6, 40)

# every tile of the view drawn and faded in (Leaflet fades a loaded tile in over 200 ms)
SETTLED = (
    """() => { const s = window.skyrouteViewer.state;
  return s.zonesInView !== null && (s.city === null || s.city.counts().pending === 0)
    && s.drawn + s.dots + s.rasterTiles > 0
    && """
    + TILES_SHOWN
    + "; }"
)
VIEW = """() => { const m = window.skyrouteViewer.state.leaflet, b = m.getBounds();
  return [m.getZoom(), b.getWest(), b.getSouth(), b.getEast(), b.getNorth()]; }"""


def huts() -> list[dict]:
    corners = range(10, SIDE_M - 10, PITCH_M)
    return [
        {
            "id": f"h{x}_{y}",
            "polygon": [[x, y], [x + HUT_M, y], [x + HUT_M, y + HUT_M], [x, y + HUT_M]],
            "height_m": HEIGHTS[(x // PITCH_M + y // PITCH_M) % 2],
        }
        for x in corners
        for y in corners
    ]


def settle(page) -> tuple[int, int, int, list[float]]:
    """Once every tile of the view is drawn: polygons, dots, raster tiles, the view."""
    page.wait_for_function(SETTLED)
    script = "['drawn', 'dots', 'rasterTiles'].map((k) => window.skyrouteViewer.state[k])"
    polygons, dots, raster = page.evaluate(script)
    return polygons, dots, raster, page.evaluate(VIEW)


def in_view(city: list[dict], view: list[float]) -> list[dict]:
    """The huts whose box meets the view [zoom, west, south, east, north]."""
    _, west, south, east, north = view
    return [
        h
        for h in city
        if west <= h["polygon"][2][0] and h["polygon"][0][0] <= east
        if south <= h["polygon"][2][1] and h["polygon"][0][1] <= north
    ]


def test_a_city_draws_only_its_view_and_no_polygon_under_a_pixel(page, tmp_path):
    city = huts()
    path = tmp_path / "huts.json"
    path.write_text(json.dumps({"bounds": [0, 0, SIDE_M, SIDE_M], "obstacles": city}))
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    page.set_input_files("#upload", str(path))
    page.wait_for_function("document.getElementById('map-choice').value.length === 64")
    polygons, dots, raster, view = settle(page)
    assert (polygons, dots) == (0, 0) and raster > 0  # the whole city: its raster, no hut drawn
    assert "the city as a coarse raster" in page.locator("#status").inner_text()
    assert page.locator("path.sky-obstacle").count() == 0  # no SVG per hut

    set_view(page, (2005, 2005), 0)
    polygons, dots, raster, view = settle(page)
    assert HUT_M * 2 ** view[0] < 1  # CRS.Simple: 2**zoom pixels a metre; a hut is under a pixel
    assert polygons == 0 and raster == 0 and dots >= len(in_view(city, view)) > 0  # each a dot
    assert "under a pixel as dots" in page.locator("#status").inner_text()

    set_view(page, (2005, 2005), 2)  # 4 px a metre
    polygons, dots, raster, view = settle(page)
    seen = in_view(city, view)
    assert view[0] == 2 and dots == 0 and raster == 0
    assert len(seen) <= polygons <= len(city) // 20  # the view's tiles only: under 5 %

    shot = Image.open(io.BytesIO(page.screenshot())).convert("RGB")
    buildings = legend(page, "building")
    centres = [[hut["polygon"][0][0] + HUT_M / 2, hut["polygon"][0][1] + HUT_M / 2] for hut in seen]
    spots = page.evaluate(  # one round trip for every hut in view
        "(points) => points.map((p) => window.skyrouteViewer.pagePoint(p))", centres
    )
    for hut, spot in zip(seen, spots, strict=True):
        pixel = shot.getpixel((int(spot["x"]), int(spot["y"])))  # the pixel holding the centre
        shown = "#" + "".join(f"{channel:02x}" for channel in pixel)
        assert shown == colour_for(buildings, hut["height_m"]), hut["id"]
    # the hut under the mouse is named (looked up in the buckets: a tile has no layer per hut)
    hut = seen[len(seen) // 2]
    x, y = hut["polygon"][0][0] + HUT_M / 2, hut["polygon"][0][1] + HUT_M / 2
    spot = page.evaluate("(p) => window.skyrouteViewer.pagePoint(p)", [x, y])
    page.mouse.move(spot["x"], spot["y"])
    says = f"building {hut['id']}: top {hut['height_m']} m"
    page.wait_for_function(
        "(says) => [...document.querySelectorAll('.leaflet-tooltip')]"
        ".some((t) => t.textContent === says)",
        arg=says,
    )


def test_a_registered_map_opens_by_its_id(page, tmp_path):
    path = tmp_path / "huts.json"
    city = huts()[:6000]
    path.write_text(json.dumps({"bounds": [0, 0, SIDE_M, SIDE_M], "obstacles": city}))
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    page.set_input_files("#upload", str(path))
    page.wait_for_function("document.getElementById('map-choice').value.length === 64")
    map_id = page.evaluate("document.getElementById('map-choice').value")
    page.goto(page.url.split("?")[0] + f"?map={map_id}")
    page.wait_for_function(SETTLED)
    assert page.locator("#status").inner_text().startswith(f"{len(city)} obstacles, ")
    assert page.evaluate("document.getElementById('map-choice').value") == map_id


def test_a_geojson_city_is_drawn_on_tiles_in_lon_lat(page, tmp_path):
    # 6,400 squares of about 5 m (no height: walls) near Hamburg, a GeoJSON map past the 5,000
    # that are drawn as SVG; zoomed in on one, its wall colour is at its centre on the tiles
    lon0, lat0, step, side = 9.98, 53.54, 0.0003, 0.00007
    squares = [(lon0 + i * step, lat0 + j * step * 0.6) for i in range(80) for j in range(80)]
    features = [
        {
            "type": "Feature",
            "id": f"s{k}",
            "properties": {"building": "yes"},
            "geometry": {
                "type": "Polygon",
                "coordinates": [
                    [[x, y], [x + side, y], [x + side, y + side * 0.6], [x, y + side * 0.6], [x, y]]
                ],
            },
        }
        for k, (x, y) in enumerate(squares)
    ]
    path = tmp_path / "squares.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    page.set_input_files("#upload", str(path))
    page.wait_for_function("document.getElementById('map-choice').value.length === 64")
    settle(page)
    x, y = squares[3240][0] + side / 2, squares[3240][1] + side * 0.3
    set_view(page, (y, x), 19)
    polygons, dots, raster, _ = settle(page)
    assert 0 < polygons <= len(features) // 20 and dots == 0 and raster == 0
    spot = page.evaluate("(p) => window.skyrouteViewer.pagePoint(p)", [x, y])
    pixel = (
        Image.open(io.BytesIO(page.screenshot()))
        .convert("RGB")
        .getpixel((int(spot["x"]), int(spot["y"])))
    )
    assert "#" + "".join(f"{channel:02x}" for channel in pixel) == wall_colour(page)
